#pragma once
// Closed-form ballistic flight (the tests' truth) and a seeded noisy position sensor.
#include <Eigen/Core>

#include <cmath>
#include <random>

namespace imacatch::test {

struct Ballistic {
  Eigen::Vector3d p0, v0;
  double t0 = 0.0;
  double g = 9.81;
  Eigen::Vector3d position(double t) const {
    const double s = t - t0;
    return p0 + v0 * s + 0.5 * s * s * Eigen::Vector3d(0, 0, -g);
  }
  Eigen::Vector3d velocity(double t) const { return v0 + (t - t0) * Eigen::Vector3d(0, 0, -g); }
  // Descending crossing of height h.
  double crossing_time(double h) const {
    return t0 + (v0.z() + std::sqrt(v0.z() * v0.z() + 2.0 * g * (p0.z() - h))) / g;
  }
};

struct NoisySensor {
  explicit NoisySensor(unsigned seed, double sigma) : rng(seed), noise(0.0, sigma) {}
  Eigen::Vector3d measure(const Ballistic& b, double t) {
    return b.position(t) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  std::mt19937 rng;
  std::normal_distribution<double> noise;
};

// The reference drop: ball centre from z = 0.67 m at rest over the basket (0.45, 0).
inline Ballistic reference_drop() { return {Eigen::Vector3d(0.45, 0.0, 0.67), Eigen::Vector3d::Zero()}; }
// A y-z throw like the paper's multi-axis ones: apex ~0.88 m, ~1.07 m travelled in y to the catch.
inline Ballistic reference_throw() {
  return {Eigen::Vector3d(0.45, -1.5, 0.45), Eigen::Vector3d(0.0, 1.74, 2.9)};
}

}  // namespace imacatch::test
