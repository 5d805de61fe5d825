#pragma once
// The Panda's published kinematic and inertial numbers as one value (PANDA.md), the input of the
// analytic robot model. Nothing here needs MuJoCo; the MuJoCo adapter can extract the same value
// from a compiled mjModel (mujoco_robot_model.hpp), so both models are checked on equal data.
#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace imacatch::model {

// Modified DH (Craig): T_{i-1,i} = RotX(alpha) TransX(a) RotZ(theta_i) TransZ(d).
struct DhRow {
  double a_m = 0.0;
  double d_m = 0.0;
  double alpha_rad = 0.0;
};

// A rigid body's mass, centre of mass and inertia about the COM, in its link frame.
struct BodyInertia {
  double mass_kg = 0.0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_kgm2 = Eigen::Matrix3d::Zero();
};

// b expressed in a frame placed at `pose` of a's frame, merged into a (parallel-axis theorem).
BodyInertia combine(const BodyInertia& a, const BodyInertia& b, const Eigen::Isometry3d& pose_of_b);

struct PandaParameters {
  std::array<DhRow, 7> joints{};       // joint i: the row that places link frame i in frame i-1
  std::array<BodyInertia, 7> links{};  // links 1..7; link 7 includes everything rigidly mounted on it
  Eigen::Matrix<double, 7, 1> armature_kgm2 = Eigen::Matrix<double, 7, 1>::Zero();
  Eigen::Isometry3d catch_point_in_link7 = Eigen::Isometry3d::Identity();  // the catching point site
  Eigen::Vector3d gravity_mps2{0.0, 0.0, -9.81};
};

// The testbed's Panda (models/panda_basket.xml, written from PANDA.md): franka_description 2025
// inertials (link 4's tensor with the triangle-inequality fix of the MJCF), armature 0.1 kg m^2,
// and the paper's end effector on the flange: ATI Mini45 (0.0917 kg, 15.7 mm) and the default flat
// basket (0.16 m plate, 5 mm, 1 cm rim; basket + sensor 0.47 kg) rotated 45 deg about the flange
// axis, the catching point at the centre of the plate's top face.
PandaParameters panda_parameters();

}  // namespace imacatch::model
