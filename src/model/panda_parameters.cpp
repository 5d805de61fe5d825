#include "imacatch/model/panda_parameters.hpp"

#include <cmath>

namespace imacatch::model {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Symmetric inertia from Ixx Iyy Izz Ixy Ixz Iyz (MuJoCo's fullinertia order).
Eigen::Matrix3d full_inertia(double xx, double yy, double zz, double xy, double xz, double yz) {
  Eigen::Matrix3d i;
  i << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return i;
}

BodyInertia body(double m, double cx, double cy, double cz, const Eigen::Matrix3d& i) {
  return {m, Eigen::Vector3d(cx, cy, cz), i};
}

// Solid box with half sizes (x, y, z) centred at c; solid cylinder along z, radius r, half height h.
BodyInertia box(double m, const Eigen::Vector3d& half, const Eigen::Vector3d& c) {
  const Eigen::Vector3d s = 2.0 * half;
  const Eigen::Vector3d diag(s.y() * s.y() + s.z() * s.z(), s.x() * s.x() + s.z() * s.z(), s.x() * s.x() + s.y() * s.y());
  return {m, c, (m / 12.0 * diag).asDiagonal()};
}
BodyInertia cylinder(double m, double r, double h, const Eigen::Vector3d& c) {
  const double t = m * (3.0 * r * r + 4.0 * h * h) / 12.0;
  return {m, c, Eigen::Vector3d(t, t, 0.5 * m * r * r).asDiagonal()};
}

Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

// The end effector in the link-7 frame (models/panda_basket.xml): flange 0.107 m along z; the
// sensor's robot-side half (body ft_sensor); the tool side (body basket) 7.85 mm further, rotated
// 45 deg about z: the sensor's other half, the plate and the four rim boxes.
BodyInertia end_effector(Eigen::Isometry3d& catch_point) {
  const double half_sensor = 0.04585, r_sensor = 0.0225, h_sensor = 0.00785 / 2.0;
  const Eigen::Isometry3d sensor = translation(0, 0, 0.107);
  Eigen::Isometry3d tool = sensor * translation(0, 0, 0.00785);
  tool.rotate(Eigen::AngleAxisd(kPi / 4.0, Eigen::Vector3d::UnitZ()));

  BodyInertia basket = cylinder(half_sensor, r_sensor, h_sensor, Eigen::Vector3d(0, 0, h_sensor));
  basket = combine(basket, box(0.3083, Eigen::Vector3d(0.08, 0.08, 0.0025), Eigen::Vector3d(0, 0, 0.01035)),
                   Eigen::Isometry3d::Identity());
  const double rim_z = 0.01785;
  for (int k = 0; k < 4; ++k) {
    const double sign = (k % 2 == 0) ? 1.0 : -1.0;
    const bool along_x = k < 2;
    const Eigen::Vector3d half = along_x ? Eigen::Vector3d(0.0025, 0.08, 0.005) : Eigen::Vector3d(0.075, 0.0025, 0.005);
    const Eigen::Vector3d c = along_x ? Eigen::Vector3d(sign * 0.0775, 0, rim_z) : Eigen::Vector3d(0, sign * 0.0775, rim_z);
    basket = combine(basket, box(0.0175, half, c), Eigen::Isometry3d::Identity());
  }
  catch_point = tool * translation(0, 0, 0.01285);
  BodyInertia ee = combine(BodyInertia{}, cylinder(half_sensor, r_sensor, h_sensor, Eigen::Vector3d(0, 0, h_sensor)), sensor);
  return combine(ee, basket, tool);
}

}  // namespace

BodyInertia combine(const BodyInertia& a, const BodyInertia& b, const Eigen::Isometry3d& pose_of_b) {
  const double m = a.mass_kg + b.mass_kg;
  if (!(m > 0.0)) return a;
  const Eigen::Matrix3d R = pose_of_b.linear();
  const Eigen::Vector3d cb = pose_of_b * b.com_m;
  const Eigen::Vector3d c = (a.mass_kg * a.com_m + b.mass_kg * cb) / m;
  auto shifted = [&c](double mass, const Eigen::Matrix3d& i_com, const Eigen::Vector3d& com) {
    const Eigen::Vector3d r = com - c;
    return Eigen::Matrix3d(i_com + mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose()));
  };
  return {m, c, shifted(a.mass_kg, a.inertia_kgm2, a.com_m) + shifted(b.mass_kg, R * b.inertia_kgm2 * R.transpose(), cb)};
}

PandaParameters panda_parameters() {
  PandaParameters p;
  p.joints = {{{0.0, 0.333, 0.0},
               {0.0, 0.0, -kPi / 2},
               {0.0, 0.316, kPi / 2},
               {0.0825, 0.0, kPi / 2},
               {-0.0825, 0.384, -kPi / 2},
               {0.0, 0.0, kPi / 2},
               {0.088, 0.0, kPi / 2}}};
  p.links = {
      body(2.7907, 0.00033, -0.02204, -0.04762,
           full_inertia(0.01564782655, 0.01439883526, 0.00500443991, 0.00000531236, -0.00003676721, -0.00248480843)),
      body(2.5420, 0.00038, -0.09211, 0.01908,
           full_inertia(0.01662427728, 0.00462501261, 0.01545124526, 0.00003086077, 0.00000835940, 0.00355899830)),
      body(2.2513, 0.05152, 0.01696, -0.02971,
           full_inertia(0.00631741992, 0.00866285493, 0.00657804051, 0.00097309955, 0.00292525834, 0.00093469224)),
      // Link 4: the MJCF's tensor (the 2025 one violates the triangle inequality; the smallest
      // principal moment raised by 0.00110214 along its own axis, models/panda_basket.xml).
      body(2.2037, -0.05113, 0.05825, 0.01698,
           full_inertia(0.00826104687, 0.00717677625, 0.01003640186, -0.00286404702, 0.00163527131, -0.00175299401)),
      body(2.2855, -0.00005, 0.03730, -0.09280,
           full_inertia(0.02297014781, 0.02095060919, 0.00430606551, -0.00000949345, -0.00002063156, 0.00382345782)),
      body(1.353, 0.06572, -0.00371, 0.00153,
           full_inertia(0.00087964522, 0.00277796968, 0.00286701969, -0.00021487814, -0.00011911662, 0.00001274322)),
      body(0.35973, 0.00089, -0.00044, 0.05491,
           full_inertia(0.00019541063, 0.00019210361, 0.00017936256, 0.00000165231, 0.00000148826, -0.00000131132))};
  p.links[6] = combine(p.links[6], end_effector(p.catch_point_in_link7), Eigen::Isometry3d::Identity());
  p.armature_kgm2.setConstant(0.1);
  return p;
}

}  // namespace imacatch::model
