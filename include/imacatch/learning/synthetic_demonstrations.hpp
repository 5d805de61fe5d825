#pragma once
// SYNTHETIC human catching demonstrations. The paper's recordings (sec:human_demon) are not
// public, so this generator stands in for them with an explicit model of the paper's protocol:
// a 5 kg box released at rest 1 m above the subject's arms, caught with both arms held forward,
// recorded at 50 Hz as the two-arm average (shoulder, elbow, hand) plus the biceps activation p.
// Every number below is a documented assumption; docs/demonstrations.md derives them. Nothing is
// fitted to the learned stiffness.
//
// Per trial (time 0 = contact):
//  - box at contact: v_c = sqrt(2 g h) (h = release height above the hands);
//  - the catch is perfectly inelastic: the box and the arms' effective endpoint mass m_a move
//    together from v0 = m_box v_c / (m_box + m_a) downwards;
//  - hand height z(t) - z_c is a damped second-order response (spring k, damper c about the
//    catch height, plus the newly added box weight):
//        (m_box + m_a) z'' = -k z - c z' - m_box g,   z(0) = 0, z'(0) = -v0;
//    k = (m_box + m_a) w_n^2, c = 2 zeta sqrt(k (m_box + m_a)); zeta = 1 (critically damped:
//    the fastest stop without rebound). The one kinematic input taken from the paper is the
//    stroke TIME: w_n is solved so that the nominal trial reaches its lowest point at 0.32 s.
//    The stroke DEPTH then follows from the momentum and gravity (about 0.27 m, the paper's
//    d_h, which is therefore a prediction of the model, not an input);
//  - the hand also comes towards the body as it descends: x - x_c = inward_ratio (z - z_c);
//  - shoulder fixed; elbow from planar two-link inverse kinematics in the sagittal plane (upper
//    arm 0.335 m, forearm-to-palm 0.341 m: Winter's segment ratios for a 1.80 m subject), elbow
//    below the shoulder-hand line; catch posture: upper arm 10 deg below horizontal, elbow
//    flexed 25 deg ("arms forward at ninety degrees to the hips");
//  - biceps activation p (normalised, 0 = the unloaded waiting posture): 0 until the response
//    latency (the box mass is unknown to the subject, so the response is reflexive: 50 ms), then
//    a first-order rise of co-contraction p = p_max (1 - exp(-(t - t_lat) / tau_p));
//  - measurement noise: markers sigma 1 mm per coordinate, EMG envelope sigma 0.005 (clipped
//    at 0); the 50 Hz sample clock has a random phase with respect to the contact;
//  - trial-to-trial variation (seeded): release height, w_n, zeta, inward ratio, posture,
//    latency, p_max (sigmas in SyntheticCatchModel).
#include "imacatch/learning/demonstrations.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace imacatch::learning {

inline constexpr std::uint64_t kDefaultDemoSeed = 1;
inline constexpr int kDefaultDemoTrials = 9;

struct SyntheticCatchModel {
  // Protocol (paper).
  double box_mass_kg = 5.0;
  double release_height_m = 1.0;
  double sample_rate_hz = 50.0;
  double stroke_time_s = 0.32;    // identifies w_n (see above)
  // Body (assumptions, docs/demonstrations.md).
  double arm_mass_kg = 3.0;       // effective vertical endpoint mass of both arms together
  double damping_ratio = 1.0;
  double inward_ratio = 0.5;      // hand x travel per unit of descent (towards the body)
  double upper_arm_m = 0.335;
  double forearm_hand_m = 0.341;  // elbow to palm centre
  Eigen::Vector3d shoulder_m{0.0, 0.0, 1.45};  // midpoint of the two shoulders
  double upper_arm_depression_deg = 10.0;
  double elbow_flexion_deg = 25.0;
  double latency_s = 0.05;
  double activation_tau_s = 0.12;
  double activation_max = 0.70;
  // Recording window around the contact.
  double before_contact_s = 0.20;
  double after_contact_s = 0.70;
  // Noise.
  double marker_noise_m = 0.001;
  double emg_noise = 0.005;
  // Trial-to-trial variation (1 sigma).
  double sigma_release_height_m = 0.03;
  double sigma_omega_rel = 0.04;
  double sigma_zeta_rel = 0.05;
  double sigma_inward_ratio = 0.05;
  double sigma_posture_deg = 2.0;
  double sigma_latency_s = 0.01;
  double sigma_activation_rel = 0.08;
};

// w_n (rad/s) such that the NOMINAL trial's lowest point is at model.stroke_time_s.
double identify_natural_frequency(const SyntheticCatchModel& model);

struct SyntheticTrialTruth {
  double stroke_depth_m = 0.0;  // lowest z - z_c (negative)
  double stroke_time_s = 0.0;   // time of the lowest point after contact
};

struct SyntheticDemonstrations {
  std::vector<Demonstration> trials;
  std::vector<SyntheticTrialTruth> truth;
  double omega_n = 0.0;  // nominal
};

// `trials` demonstrations from seed `seed` (std::mt19937_64). Deterministic.
SyntheticDemonstrations generate_synthetic_demonstrations(std::uint64_t seed, int trials,
                                                          const SyntheticCatchModel& model = {});

// Writes DIR/trial_01.csv ... (creates DIR). Returns the file paths.
std::vector<std::string> write_synthetic_demonstrations(const std::string& dir, std::uint64_t seed,
                                                        int trials,
                                                        const SyntheticCatchModel& model = {});

}  // namespace imacatch::learning
