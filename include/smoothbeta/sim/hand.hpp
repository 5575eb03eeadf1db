// The simulated hand and the grasp protocol of paper Sec. 5.1 (Fig. 3): bring the hand above the
// chosen point, descend until contact, close, lift; the trial succeeds if the object is still
// held after lifting. The hand's position has a Gaussian control error, so outcomes are random
// with a probability that depends on where one grasps; MuJoCo's contact physics decides each
// outcome, no formula does.
//
// The hand (hand_mjcf) is a parallel-jaw gripper with a fixed orientation (as in the paper: "the
// hand orientation was fixed and did not consider the object"), fingers closing along world x.
// try_grasp needs only these names, so a user's own MJCF hand that keeps them works too:
//   body "hand"           a child of the world whose frame origin is the tool point (between
//                         the fingertips) and whose axes are the world's; moved by the slide
//                         joints "hand_x", "hand_y", "hand_z" (world axes, qpos 0 = the body's
//                         pos) and position actuators of the same names (ctrl = joint target);
//   actuators "hand_grip*" close the fingers (all get the same command): ctrl = the lower end
//                         of each one's ctrlrange opens, the upper end closes;
//   bodies "hand_finger*" the fingers; "held" means touching the object with at least
//                         GraspOptions::min_fingers of them.
//   Every hand name starts with "hand" (mjcf.hpp); the hand's geoms are in geom group 3, which
//   the renderer hides by default and which the protocol's height probe ignores (so an
//   object's geoms must not be in group 3, nor fully transparent: mj_ray skips those).
//
// The protocol, step by step (try_grasp):
//   1. reset the world; draw the positioning error e (x, y) from the seed;
//   2. place the hand, open, with its fingertips `clearance` above the highest surface under
//      its footprint at target + e (the open-loop approach of Sec. 5.1 happens in free space,
//      so the hand is put there at rest instead of being flown along a path);
//   3. descend at descent_speed until any hand geom touches anything else (the table
//      included), or max_descent; the height servo then holds where contact was made;
//   4. close for close_time; 5. lift by lift_height at lift_speed; hold for hold_time;
//   6. held = the object rose at least min_lift_fraction * lift_height since closing and
//      touches at least min_fingers fingers. (A hand that touches nothing of the object after
//      closing, or lets go of it while lifting, ends there as a failure:
//      GraspOptions::stop_when_released.)
#pragma once

#include <array>
#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "smoothbeta/sim/mjcf.hpp"
#include "smoothbeta/sim/world.hpp"

namespace smoothbeta::sim {

struct HandOptions {
  // Where the tool point rests at reset (metres, world): above the table, out of the way.
  Eigen::Vector3d home{0.0, 0.0, 0.5};
  // Distance between the finger pads when open (m). 11 cm: the widest objects the paper's hand
  // takes across (the mug's 82 mm body, tea box 2's 8 cm side) fit with about 1.5 cm to spare
  // on each side, three times the default positioning error, while the martini glass's bowl
  // (11.2 cm), the cereal bowl (16 cm) and the basket (15.8 x 22 cm) stay too wide.
  double opening = 0.11;
  double finger_length = 0.06;     // below the palm (m)
  double finger_thickness = 0.01;  // along the closing direction (m)
  double finger_width = 0.025;     // across it (m)
  double palm_height = 0.02;       // (m)
  double palm_mass = 0.3;          // kg
  double finger_mass = 0.05;       // kg each
  // N, each finger, when blocked by the object. 5 N is a weak hand like the paper's humanoid
  // hand; it decides two outcomes of Table 3 by physics: the full can (0.37 kg, friction 0.3:
  // 2 x 5 x 0.3 = 3 N of friction against 3.6 N of weight) slides out, and the 12 g plastic
  // cup, which a 15 N squeeze at its conical rim shot out of the fingers, is held.
  double grip_force = 5.0;
  double friction = 1.0;             // pad sliding friction (MuJoCo takes the pair's maximum)
  double torsional_friction = 0.01;  // m, resists the object turning between the pads
  // Servo of the palm's x, y, z joints: stiffness (N/m), damping (N s/m), force limit (N). The
  // hand's weight is compensated under standard gravity (9.81 m/s^2), so it does not sag.
  double arm_stiffness = 5000.0;
  double arm_damping = 150.0;
  double arm_force_limit = 100.0;
  // std::array rather than Eigen::Vector4d, whose alignment depends on -march: the options
  // must have one layout in the library and in a program built with other flags.
  std::array<double, 4> rgba{0.25, 0.35, 0.75, 1.0};

  void validate() const;  // std::invalid_argument naming the bad field
};

// The hand as an MJCF piece: body "hand" (palm) with fingers "hand_finger_left" and
// "hand_finger_right" (slide joints, coupled by the equality "hand_coupling" so that they
// close symmetrically like a real parallel gripper), actuators hand_x, hand_y, hand_z,
// hand_grip. Throws std::invalid_argument for bad options.
MjcfParts hand_mjcf(const HandOptions& options = {});

struct GraspOptions {
  // Standard deviation of the positioning error, metres, independently in x and y (the
  // descent finds the height by contact, so there is no error along z). Paper Sec. 5.1 and
  // Fig. 12: where the hand actually goes differs from where it was sent.
  double position_sigma = 0.005;
  // The hand is placed with its fingertips this far above the highest surface under it (found
  // by rays through the hand's footprint), then descends.
  double clearance = 0.02;     // m
  double descent_speed = 0.2;  // m/s
  double max_descent = 0.3;    // m; the descent stops here if nothing is touched
  double close_time = 0.3;     // s given to the fingers to close
  double lift_height = 0.1;    // m
  double lift_speed = 0.25;    // m/s
  double hold_time = 0.3;      // s held at the top before judging
  // Success: the object rose by at least this fraction of lift_height ...
  double min_lift_fraction = 0.5;
  // ... and touches at least this many fingers at the end.
  int min_fingers = 2;
  // End the trial as a failure (kNotLifted) once no hand geom has touched the object for
  // 50 ms after closing (or right after closing, if it touches nothing then): the hand started
  // above everything under it and only rises, so an object it let go of can only fall away,
  // and the full protocol would fail too. Saves the lift and hold of most trials of a
  // ground-truth grid (a third of the time per grid); false runs them anyway.
  bool stop_when_released = true;

  void validate() const;  // std::invalid_argument naming the bad field
};

enum class GraspOutcome {
  kHeld,         // success
  kNotLifted,    // the object did not rise with the hand (never grasped, or slipped out)
  kFingersLost,  // it rose but is not between enough fingers (resting on one, wedged)
  kUnstable,     // the simulation diverged (MuJoCo reset it); counted as a failure
};

const char* to_string(GraspOutcome outcome);

struct GraspResult {
  bool success = false;
  GraspOutcome outcome = GraspOutcome::kNotLifted;
  std::string reason;                                // one line saying what happened, with numbers
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // as asked
  Eigen::Vector3d commanded = Eigen::Vector3d::Zero();  // target plus the positioning error
  bool contact_reached = false;  // the descent ended on contact (not at max_descent)
  Eigen::Vector3d contact_position = Eigen::Vector3d::Zero();  // tool point when it stopped
  int steps = 0;                                               // physics steps of the whole trial
  double hand_lift = 0.0;      // m, the tool point's rise from closing to the end
  double object_lift = 0.0;    // m, the rise of the object's centre of mass, same interval
  int fingers_in_contact = 0;  // at the end
  Eigen::Vector3d final_hand_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d final_object_position = Eigen::Vector3d::Zero();
};

// The positioning error try_grasp adds for `seed` (x, y; z = 0): sigma times two standard
// normal draws from SplitMix64 streams and the Box-Muller transform, so it is the same on
// every platform and standard library.
Eigen::Vector3d positioning_error(double sigma, std::uint64_t seed);

// One trial at `target` (world, metres; usually View::point of the chosen pixel). Resets the
// world first, so every trial starts from the same state and the same (world, target, options,
// seed) gives the same result; leaves the world in its final state (render it to look). Throws
// std::invalid_argument for bad options, a non-finite target, or a world without an "object"
// body or without the hand's names.
GraspResult try_grasp(World& world, const Eigen::Vector3d& target, const GraspOptions& options,
                      std::uint64_t seed);

}  // namespace smoothbeta::sim
