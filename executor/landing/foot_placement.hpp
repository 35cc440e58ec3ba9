#pragma once
/// Flight-phase foot placement: leg joint angles that put the feet where the robot can stop after touchdown.
///
/// A robot landing with horizontal CoM velocity v can only come to rest over its feet if its capture point
/// c + v/ω₀ (linear inverted pendulum, ω₀ = √(g/h), h the standing CoM height above the feet) lies inside the support
/// polygon: the ground can push the CoM back only as far as the centre of pressure reaches. Landing in a fixed
/// posture ignores v: the lateral jump's plan ends with the feet 0.12–0.32 m beside the CoM while its capture
/// point is 0.13 m beside it, so the legs push the CoM back (its lateral velocity reversed to −0.7 m/s) and the
/// robot falls; a 0.4 m/s sideways drop onto feet under the hips has its capture point 2 cm outside the outer foot
/// and falls the other way. Here every foot point i is placed at
///
///   p_i = c + v_xy/(ω₀ + k|v_z|/h) + R_z(ψ) r_i   (horizontal; height: standing in the landing posture)
///
/// r_i being the point's offset from the CoM when standing in the landing posture (yaw 0) and ψ the torso yaw, so
/// that at touchdown the capture point is where the CoM is when standing, the centre of the feet. The |v_z|/h term
/// is the impact: the ground force, through the CoM when no rotation is wanted, has a horizontal part ∝ offset/h
/// while it kills the vertical speed v_z, so an offset d removes d·|v_z|/h of horizontal speed at once and the
/// pendulum only has to remove the rest (lateral jump: without it the feet landed 0.145 m beside the CoM, the impact
/// alone reversed the lateral velocity 0.42 → −0.17 m/s in 0.2 s, and the robot fell back the way it came).
/// The legs are found by damped least squares on the toe and heel targets of each foot (6 rows, 5 joints: the foot
/// cannot roll about its toe–heel line), with the base held at its estimate, a few iterations per tick
/// warm-started from the last.
#include <vector>

#include "models/dynamics.hpp"

namespace aakd {

struct FootPlacementSettings {
  int iterations_per_tick = 3;     ///< Gauss–Newton steps per controller tick (warm-started: converges over ticks)
  double damping = 1e-3;           ///< λ of (JᵀJ + λ²I), m: keeps steps bounded near a straight knee
  double max_step_rad = 0.2;       ///< largest joint change per iteration
  /// k in v_xy/(ω₀ + k|v_z|/h). The landing's vertical impulse is more than m|v_z|: the legs also carry the weight
  /// while they brake, so an offset brakes more than |v_z|/h of horizontal speed. Measured on the campaign (50
  /// trials, seeds 0–49 / 100–149): k = 1 → 1.5 takes the lateral jump from 84 / 82 % to 98 / 94 % and leaves the
  /// forward jump at 74–80 / 68–72 % (k 0.5, 0.75, 1.25, 1.75, 2, 3, 4: lateral 54, 68, 90, 98, 98, 92, 80 %, forward
  /// 54, 64, 82, 76, 70, 32, 22 %).
  double impact_braking_gain = 1.5;
};

class FootPlacement {
 public:
  /// `posture`: the landing posture (dim n) standing with the torso at `roll_rad`, `pitch_rad`.
  FootPlacement(const Model& model, const VecXd& posture, double roll_rad, double pitch_rad,
                FootPlacementSettings settings = {});

  /// Leg joint angles for the state q (dim nq) with CoM velocity `comdot_W`: `joints` (dim n) holds the current
  /// targets on entry (their leg entries warm-start the search) and the placed legs on return; other joints untouched.
  void place(const VecXd& q, const Vec3d& comdot_W, VecXd& joints);

  /// Where foot point i (model.foot_contacts() order) is placed for CoM `com_W`, velocity `comdot_W`, yaw `yaw_rad`.
  Vec3d target(int i, const Vec3d& com_W, const Vec3d& comdot_W, double yaw_rad) const;
  /// Whether joint j is a leg joint (one that place() sets).
  bool places(int joint) const { return is_leg_[static_cast<size_t>(joint)]; }
  /// √(g/h) of the standing posture (1/s).
  double pendulum_rate() const { return omega0_; }
  /// h: the CoM's height above the lowest foot point standing in the landing posture (m).
  double standing_com_height() const { return height_; }

 private:
  const Model& model_;
  FootPlacementSettings settings_;
  /// The joints between the base and a foot body, and the foot points (indices into points_) on it.
  struct Leg {
    std::vector<int> joints, points;
    MatXd J;   ///< 3·points × joints
    VecXd e;   ///< 3·points
  };
  std::vector<int> points_;            ///< model.foot_contacts()
  std::vector<Vec3d> offset_;          ///< per point: r_i, position relative to the CoM when standing (yaw 0)
  std::vector<Leg> legs_;
  std::vector<bool> is_leg_;           ///< per joint
  double height_ = 0;  ///< h, m
  double omega0_ = 0;
  Data<double> data_;
  VecXd q_;
  Mat3X<double> J_point_;
  MatXd H_;
  Eigen::LDLT<MatXd> ldlt_;  ///< of H_, sized at construction: a tick allocates nothing
  VecXd rhs_, step_;
};

}  // namespace aakd
