#pragma once
// Independent reference for the tests: the Panda's modified-DH chain (Craig) and the inertial
// numbers of PANDA.md, written directly from the tables (not from the MJCF).
#include <array>
#include <cmath>

#include <Eigen/Geometry>

namespace imacatch::test {

using Iso = Eigen::Isometry3d;

// Rows: a_{i-1}, d_i, alpha_{i-1} of PANDA.md; row 7 = flange (theta = 0).
inline constexpr double kPiT = 3.14159265358979323846;
inline constexpr std::array<std::array<double, 3>, 8> kDH{{{0.0, 0.333, 0.0},
                                                          {0.0, 0.0, -kPiT / 2},
                                                          {0.0, 0.316, kPiT / 2},
                                                          {0.0825, 0.0, kPiT / 2},
                                                          {-0.0825, 0.384, -kPiT / 2},
                                                          {0.0, 0.0, kPiT / 2},
                                                          {0.088, 0.0, kPiT / 2},
                                                          {0.0, 0.107, 0.0}}};

// T_{i-1,i} = RotX(alpha) TransX(a) RotZ(theta) TransZ(d).
inline Iso mdh(double a, double d, double alpha, double theta) {
  Iso t = Iso::Identity();
  t.rotate(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
  t.translate(Eigen::Vector3d(a, 0, 0));
  t.rotate(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
  t.translate(Eigen::Vector3d(0, 0, d));
  return t;
}

// frames[i] = base -> link i (i = 1..7), frames[8] = flange, frames[0] = identity.
template <class V>
std::array<Iso, 9> dh_frames(const V& q) {
  std::array<Iso, 9> f;
  f[0] = Iso::Identity();
  for (int i = 0; i < 8; ++i) {
    const auto& r = kDH[static_cast<std::size_t>(i)];
    f[static_cast<std::size_t>(i + 1)] = f[static_cast<std::size_t>(i)] * mdh(r[0], r[1], r[2], i < 7 ? q(i) : 0.0);
  }
  return f;
}

// Catching point in the flange frame: ATI Mini45 (15.7 mm) + 5 mm plate (models/panda_basket.xml).
inline constexpr double kCatchOffset = 0.0157 + 0.005;

// PANDA.md inertials (mass, COM in link frame), links 1..7.
inline constexpr std::array<double, 7> kMass{2.7907, 2.5420, 2.2513, 2.2037, 2.2855, 1.353, 0.35973};
inline constexpr std::array<std::array<double, 3>, 7> kCom{{{0.00033, -0.02204, -0.04762},
                                                           {0.00038, -0.09211, 0.01908},
                                                           {0.05152, 0.01696, -0.02971},
                                                           {-0.05113, 0.05825, 0.01698},
                                                           {-0.00005, 0.03730, -0.09280},
                                                           {0.06572, -0.00371, 0.00153},
                                                           {0.00089, -0.00044, 0.05491}}};
// End effector (flange frame, on the flange axis by symmetry): sensor 0.0917 kg centred at
// 7.85 mm, plate 0.3083 kg at 15.7 + 2.5 mm, rim 4 x 0.0175 kg at 15.7 + 5 + 5 mm.
inline constexpr double kEeMass = 0.0917 + 0.3083 + 0.07;
inline constexpr double kEeComZ = (0.0917 * 0.00785 + 0.3083 * (0.0157 + 0.0025) + 0.07 * (0.0157 + 0.01)) / kEeMass;

// Gravitational potential energy (J) of arm + end effector, g = 9.81 along -z.
template <class V>
double potential_energy(const V& q) {
  const auto f = dh_frames(q);
  double v = 0.0;
  for (int i = 0; i < 7; ++i) {
    const auto& c = kCom[static_cast<std::size_t>(i)];
    v += kMass[static_cast<std::size_t>(i)] * 9.81 * (f[static_cast<std::size_t>(i + 1)] * Eigen::Vector3d(c[0], c[1], c[2])).z();
  }
  v += kEeMass * 9.81 * (f[8] * Eigen::Vector3d(0, 0, kEeComZ)).z();
  return v;
}

}  // namespace imacatch::test
