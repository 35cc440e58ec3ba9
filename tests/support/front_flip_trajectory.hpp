#pragma once
// A front-flip-like trajectory of the MIT Humanoid, built with the model's kinematics and dynamics, for the report
// tests and the docs screenshot until `aakd plan` ships a real front-flip plan. Not a solved plan: the crouch,
// extension, tucked 360° rotation about y and landing are scripted, the feet are kept planted by placing the base
// from the foot kinematics, the flight is ballistic, contact forces come from the CoM acceleration and torques from
// inverse dynamics minus the contact forces.
#include "models/actuators.hpp"
#include "models/model.hpp"
#include "trajectories/trajectory.hpp"

namespace aakd::test {

struct FrontFlipOptions {
  TrajectoryKind kind = TrajectoryKind::Plan;
  double dt_s = 0.01;             ///< sample spacing
  double time_lag_s = 0;          ///< an execution log's lag behind the plan
  double pitch_error_rad = 0;     ///< its over-rotation at landing
};

/// Phase boundaries (s): crouch [0, kTakeoff), takeoff [kTakeoff, kLiftoff), flight [kLiftoff, kTouchdown),
/// landing [kTouchdown, kEnd].
inline constexpr double kFlipTakeoff_s = 0.35;
inline constexpr double kFlipLiftoff_s = 0.6;
inline constexpr double kFlipTouchdown_s = 1.05;
inline constexpr double kFlipEnd_s = 1.5;

/// Every channel but vdot/hdot, plus the extra channel bus/voltage (from the actuator model's battery).
Trajectory make_front_flip(const Model& model, const JointActuatorModel& actuators, const FrontFlipOptions& options);

}  // namespace aakd::test
