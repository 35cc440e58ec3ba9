#pragma once
/// The constraint and cost classes of the KD/AAKD NLP (kd_problem.hpp). Each owns its rows, bounds and fixed Jacobian
/// pattern; nonlinear maps are differentiated by forward-mode autodiff through the templated dynamics.
#include <memory>

#include "models/actuator_model.hpp"
#include "models/configuration.hpp"
#include "models/dynamics.hpp"
#include "problems/kd_problem.hpp"

namespace aakd {

/// What every KD term reads: the model, the knot plan, the variable handles and where the AAKD torque model is
/// linearised.
struct KdContext {
  const Model* model = nullptr;
  const KnotPlan* plan = nullptr;
  KdVariables vars;
  const TorqueLinearisation* linearisation = nullptr;
  int n_contacts() const { return static_cast<int>(plan->contacts.size()); }
};

/// Configuration from chart coordinates x_q = [δθ, p_WB, joints] around the reference configuration q_ref.
template <class T>
VecX<T> chart_configuration(const Model& model, const VecXd& q_ref, const VecX<T>& x_q) {
  const VecX<T> base = q_ref.cast<T>();
  VecX<T> increment = VecX<T>::Zero(model.nv);
  increment.template head<3>() = x_q.template head<3>();
  VecX<T> q = integrate<T>(model, base, increment);
  q.template head<3>() = x_q.template segment<3>(3);
  q.tail(model.n_joints) = x_q.tail(model.n_joints);
  return q;
}

/// Base rotation R_WB = R_ref · exp(δθ).
template <class T>
Mat3<T> chart_rotation(const VecXd& q_ref, const Vec3<T>& delta) {
  return base_rotation<double>(q_ref).cast<T>() * so3_exp<T>(delta);
}

std::unique_ptr<ConstraintSet> make_centroidal_dynamics(const KdContext& ctx);
std::unique_ptr<ConstraintSet> make_kinematic_agreement(const KdContext& ctx);
std::unique_ptr<ConstraintSet> make_integration(const KdContext& ctx);
std::unique_ptr<ConstraintSet> make_stationary_contacts(const KdContext& ctx);
std::unique_ptr<ConstraintSet> make_friction_pyramid(const KdContext& ctx, double mu);
/// Terminal: the angular momentum about the centre of the contact points along axis_W (unit, world) within
/// [lower, upper] N·m·s at touchdown.
std::unique_ptr<ConstraintSet> make_touchdown_pivot(const KdContext& ctx, const Vec3d& axis_W, double lower_Nms,
                                                    double upper_Nms);
/// Terminal: every contact point's horizontal speed over the last knot at most max_speed_mps per world axis.
std::unique_ptr<ConstraintSet> make_touchdown_foot_speed(const KdContext& ctx, double max_speed_mps);
/// Per planted foot (all its points in stance) and knot: each point carries at least `share` of the foot's normal
/// load, which keeps the centre of pressure off the foot's edges.
std::unique_ptr<ConstraintSet> make_foot_pressure_margin(const KdContext& ctx, const std::vector<LegChain>& legs,
                                                         double share);
/// The inertial and bias part of the AAKD torque model at one knot, evaluated at the knot's linearisation point:
/// [M(q̄) v̇ + h(q̄, v̄)] on the joint rows.
struct ReferenceInertia {
  MatXd mass_rows;  ///< n × nv: the joint rows of M(q̄)
  VecXd bias;       ///< n: the joint rows of h(q̄, v̄)
  VecXd torques(const VecXd& vdot) const { return mass_rows * vdot + bias; }
};
/// Per knot, for every knot of the linearisation.
std::vector<ReferenceInertia> reference_inertia(const Model& model, const TorqueLinearisation& at);

/// AAKD: the (knot, joint) pairs that carry an approximate torque, one torque variable each, knot-major. With
/// inertia every joint at every knot; the paper's form (with_inertia = false): the leg joints at stance knots. With
/// interval_starts, every stance knot k > 0 has a second pair per joint at the interval's start (configuration knot
/// k − 1), after its own.
std::vector<TorquePair> torque_pairs(const Model& model, const KnotPlan& plan, const std::vector<LegChain>& legs,
                                     bool with_inertia, bool interval_starts);
/// AAKD: the torque variables τ̃ (in units of torque_scale, dim n, N·m) equal the approximate torque model, one
/// equality row per pair. The paper's form (with_inertia = false): −Sⱼ Σ J_cᵀ f on the leg joints at stance
/// knots. With inertia: plus M(q̄) v̇ + h(q̄, v̄) on every joint at every stance knot, and the exact flight_torques at
/// flight knots, so that push-off accelerations and the limbs' swing in flight are bounded too.
std::unique_ptr<ConstraintSet> make_torque_model(const KdContext& ctx, const std::vector<LegChain>& legs,
                                                 const std::vector<TorquePair>& pairs, const VecXd& torque_scale,
                                                 bool with_inertia);
/// AAKD: the envelope rows with a speed term on the torque variables. `envelopes[k][j]`: joint j's linear envelope
/// at knot k.
std::unique_ptr<ConstraintSet> make_actuator_limits(const KdContext& ctx, const std::vector<TorquePair>& pairs,
                                                     const std::vector<std::vector<LinearEnvelope>>& envelopes,
                                                     const VecXd& torque_scale);
/// The envelope rows without a speed term, as bounds on the torque variables (tau: dim pairs.size()).
void torque_variable_bounds(const std::vector<TorquePair>& pairs,
                            const std::vector<std::vector<LinearEnvelope>>& envelopes, const VecXd& torque_scale,
                            VariableSet& tau);
std::unique_ptr<Cost> make_tracking_cost(const KdContext& ctx, const TrackingWeights& weights);

/// The linearised leg torques (dim n; zero off the legs) at knot k, templated for autodiff.
/// forces: dim 3 n_c (world); the linearised joints are expanded about ctx.linearisation.
/// `data`: a workspace for the model (overwritten).
template <class T>
VecX<T> leg_torques(const KdContext& ctx, const std::vector<LegChain>& legs, int k, const VecX<T>& x_q,
                    const VecX<T>& forces, Data<T>& data);

/// The exact joint torques of a flight knot, [M(q) v̇ + h(q, v)] on the joint rows (dim n), with q from the chart
/// coordinates x_q (dim nv) about q_ref and v̇ = (v − v_before)/dt, the scheme's backward difference: what
/// `aakd validate` computes where no contact carries force. Templated for autodiff; `data` is overwritten.
template <class T>
VecX<T> flight_torques(const Model& model, const VecXd& q_ref, const VecX<T>& x_q, const VecX<T>& v,
                       const VecX<T>& v_before, double dt, Data<T>& data);

}  // namespace aakd
