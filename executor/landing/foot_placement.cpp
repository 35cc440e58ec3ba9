#include "executor/landing/foot_placement.hpp"

#include <algorithm>
#include <cmath>

#include "executor/landing/landing_mpc.hpp"
#include "models/configuration.hpp"
#include "models/error.hpp"

namespace aakd {

FootPlacement::FootPlacement(const Model& model, const VecXd& posture, double roll_rad, double pitch_rad,
                             FootPlacementSettings settings)
    : model_(model), settings_(settings), points_(model.foot_contacts()), data_(model) {
  AAKD_DEMAND(posture.size() == model.n_joints, "FootPlacement: posture size differs from the joint count");
  VecXd q = neutral_configuration(model);
  q.segment<4>(3) = rotation_to_quaternion(rotation_of_roll_pitch_yaw(Vec3d(roll_rad, pitch_rad, 0)));
  q.tail(model.n_joints) = posture;
  const Vec3d com = center_of_mass(model, data_, q);
  double lowest = com.z();
  is_leg_.assign(static_cast<size_t>(model.n_joints), false);
  for (size_t i = 0; i < points_.size(); ++i) {
    const ContactPoint& p = model.contacts[points_[i]];
    offset_.push_back(point_position(data_, p.body, p.p_B) - com);
    lowest = std::min(lowest, offset_.back().z());
    std::vector<int> joints;
    for (int b = p.body; b > 0; b = model.parent[b]) joints.push_back(b - 1);
    auto leg = std::find_if(legs_.begin(), legs_.end(), [&](const Leg& l) { return l.joints == joints; });
    if (leg == legs_.end()) leg = legs_.insert(legs_.end(), Leg{joints, {}, MatXd(), VecXd()});
    leg->points.push_back(static_cast<int>(i));
    for (int j : joints) is_leg_[static_cast<size_t>(j)] = true;
  }
  for (Leg& leg : legs_) {
    leg.J.resize(3 * static_cast<int>(leg.points.size()), static_cast<int>(leg.joints.size()));
    leg.e.resize(leg.J.rows());
  }
  // The legs' solver workspaces, sized once (every leg has as many joints as the first: checked).
  AAKD_DEMAND(!legs_.empty(), "FootPlacement: the model has no foot contacts");
  const int leg_joints = static_cast<int>(legs_.front().joints.size());
  for (const Leg& leg : legs_) {
    AAKD_DEMAND(static_cast<int>(leg.joints.size()) == leg_joints, "FootPlacement: legs of different joint counts");
  }
  q_.resize(model.nq);
  H_.resize(leg_joints, leg_joints);
  rhs_.resize(leg_joints);
  step_.resize(leg_joints);
  ldlt_ = Eigen::LDLT<MatXd>(leg_joints);
  AAKD_DEMAND(lowest < 0, "FootPlacement: the feet are not below the CoM in the landing posture");
  height_ = -lowest;
  omega0_ = std::sqrt(-model.gravity.z() / height_);
  J_point_.resize(3, model.nv);
}

Vec3d FootPlacement::target(int i, const Vec3d& com_W, const Vec3d& comdot_W, double yaw_rad) const {
  const Vec3d r = Eigen::AngleAxisd(yaw_rad, Vec3d::UnitZ()) * offset_[static_cast<size_t>(i)];
  Vec3d p = com_W + r;
  // The touchdown impulse (ground force ∝ offset, as for the pendulum) kills |v_z|/h per metre of offset on top.
  p.head<2>() += comdot_W.head<2>() / (omega0_ + settings_.impact_braking_gain * std::max(-comdot_W.z(), 0.0) / height_);
  return p;
}

void FootPlacement::place(const VecXd& q, const Vec3d& comdot_W, VecXd& joints) {
  const int n = model_.n_joints;
  AAKD_DEMAND(q.size() == model_.nq && joints.size() == n, "FootPlacement::place: state or joint sizes disagree");
  q_ = q;
  q_.tail(n) = joints;
  // Not the roll-pitch-yaw yaw: past vertical in a flip it turns the standing offsets round (front flip: the toes
  // placed behind the heels, the feet 0.2 m behind the CoM at touchdown).
  const double yaw = heading_of(base_rotation<double>(q));
  const double lambda2 = settings_.damping * settings_.damping;
  for (int it = 0; it < settings_.iterations_per_tick; ++it) {
    const Vec3d com = center_of_mass(model_, data_, q_);  // also the forward kinematics of q_
    for (Leg& leg : legs_) {  // one damped least-squares step per leg on all of its points
      const int k = static_cast<int>(leg.joints.size());
      for (size_t r = 0; r < leg.points.size(); ++r) {
        const int row = 3 * static_cast<int>(r);
        const ContactPoint& p = model_.contacts[points_[static_cast<size_t>(leg.points[r])]];
        point_jacobian(model_, data_, p.body, p.p_B, J_point_);
        for (int c = 0; c < k; ++c) leg.J.block<3, 1>(row, c) = J_point_.col(Model::v_index(leg.joints[c]));
        leg.e.segment<3>(row) = target(leg.points[r], com, comdot_W, yaw) - point_position(data_, p.body, p.p_B);
      }
      H_.noalias() = leg.J.transpose() * leg.J;
      H_.diagonal().array() += lambda2;
      rhs_.noalias() = leg.J.transpose() * leg.e;
      step_ = ldlt_.compute(H_).solve(rhs_);
      const double largest = step_.cwiseAbs().maxCoeff();
      const double scale = largest > settings_.max_step_rad ? settings_.max_step_rad / largest : 1.0;
      for (int c = 0; c < k; ++c) {
        const int j = leg.joints[c];
        double& qj = q_[Model::q_index(j)];
        qj = std::clamp(qj + scale * step_[c], model_.limits[j].lower, model_.limits[j].upper);
      }
    }
  }
  for (int j = 0; j < n; ++j) {
    if (is_leg_[static_cast<size_t>(j)]) joints[j] = q_[Model::q_index(j)];
  }
}

}  // namespace aakd
