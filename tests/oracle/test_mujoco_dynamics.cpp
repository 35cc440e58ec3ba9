// Our rigid-body algorithms against MuJoCo 2.2.2 (an independent implementation) on the shipped URDFs, rotors off on
// our side (MuJoCo has no equivalent of a geared rotor carried by its parent: build-notes.md). Mass matrix, bias
// forces, inverse and forward dynamics, CoM, CoM Jacobian, centroidal momentum, contact-point placements and
// Jacobians at 120 random states per model, and free-flight trajectories over 0.5 s.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "models/dynamics.hpp"
#include "models/urdf_loader.hpp"
#include "tests/support/mujoco_model.hpp"
#include "tests/support/random_model.hpp"

namespace aakd {
namespace {

using testing::MujocoModel;
using testing::random_vector;
using testing::without_rotors;

/// Random states per model (the issue asks for 100+).
constexpr int kStates = 120;
/// Both sides compute the same quantities in double precision by different recursions (MuJoCo: com-based
/// cdof/cinert, ours: body-frame Featherstone), with O(nv) operations per entry on O(1–10) values: the rounding
/// difference is O(1e-14) relative (measured: 1e-16 to 2e-14). 1e-9 relative is the bar and leaves five
/// orders of margin, while a convention or modelling error (a wrong sign, a dropped ω × v term, a misplaced inertia)
/// shows at O(1e-3) or more. It is tight enough to see MuJoCo's own iterative diagonalisation of the URDF inertias
/// (4e-8 relative on the torso, up to 1.2e-9 in inverse dynamics) until the helper handed it principal axes.
constexpr double kRelTol = 1e-9;
/// Spread of the random velocities (rad/s and m/s) and accelerations (rad/s², m/s²).
constexpr double kVelocitySpread = 3.0;
constexpr double kAccelerationSpread = 10.0;
/// Spread of the random generalized forces (N·m, N) for forward dynamics.
constexpr double kTorqueSpread = 30.0;

double relative_error(const MatXd& ours, const MatXd& theirs) {
  return (ours - theirs).norm() / std::max(theirs.norm(), 1.0);
}

struct RobotCase {
  const char* file;
};

class AgainstMujoco : public ::testing::TestWithParam<RobotCase> {
 protected:
  void SetUp() override {
    urdf_ = std::string(AAKD_SOURCE_DIR) + "/models/robots/" + GetParam().file;
    model_ = without_rotors(load_model(urdf_));
    mujoco_ = std::make_unique<MujocoModel>(model_, urdf_);
  }

  struct State {
    VecXd q, v, a;
  };
  State random_state(std::mt19937& rng) const {
    State s;
    s.q = random_configuration(model_, rng);
    s.v = random_vector(model_.nv, rng, kVelocitySpread);
    s.a = random_vector(model_.nv, rng, kAccelerationSpread);
    return s;
  }

  std::string urdf_;
  Model model_;
  std::unique_ptr<MujocoModel> mujoco_;
};

TEST_P(AgainstMujoco, SameTreeAndMass) {
  const VecXd q = neutral_configuration(model_);
  const MatXd M = mujoco_->mass_matrix(q);
  ASSERT_EQ(M.rows(), model_.nv);
  // The base block's linear part is the total mass times the identity.
  EXPECT_NEAR(M(3, 3), model_.total_mass(), kRelTol * model_.total_mass());
}

TEST_P(AgainstMujoco, MassMatrix) {
  std::mt19937 rng(1);
  Data<double> data(model_);
  for (int k = 0; k < kStates; ++k) {
    const State s = random_state(rng);
    const MatXd& M = crba(model_, data, s.q);
    EXPECT_LT(relative_error(M, mujoco_->mass_matrix(s.q)), kRelTol) << "state " << k;
  }
}

TEST_P(AgainstMujoco, BiasForces) {
  std::mt19937 rng(2);
  Data<double> data(model_);
  for (int k = 0; k < kStates; ++k) {
    const State s = random_state(rng);
    const VecXd& nle = nonlinear_effects(model_, data, s.q, s.v);
    EXPECT_LT(relative_error(nle, mujoco_->bias_forces(s.q, s.v)), kRelTol) << "state " << k;
  }
}

TEST_P(AgainstMujoco, InverseDynamics) {
  std::mt19937 rng(3);
  Data<double> data(model_);
  for (int k = 0; k < kStates; ++k) {
    const State s = random_state(rng);
    const VecXd& tau = rnea(model_, data, s.q, s.v, s.a);
    EXPECT_LT(relative_error(tau, mujoco_->inverse_dynamics(s.q, s.v, s.a)), kRelTol) << "state " << k;
  }
}

TEST_P(AgainstMujoco, ForwardDynamics) {
  std::mt19937 rng(4);
  Data<double> data(model_);
  for (int k = 0; k < kStates; ++k) {
    const State s = random_state(rng);
    const VecXd tau = random_vector(model_.nv, rng, kTorqueSpread);
    const VecXd& ddq = aba(model_, data, s.q, s.v, tau);
    EXPECT_LT(relative_error(ddq, mujoco_->forward_dynamics(s.q, s.v, tau)), kRelTol) << "state " << k;
  }
}

TEST_P(AgainstMujoco, CenterOfMassJacobianAndCentroidalMomentum) {
  std::mt19937 rng(5);
  Data<double> data(model_);
  for (int k = 0; k < kStates; ++k) {
    const State s = random_state(rng);
    EXPECT_LT(relative_error(center_of_mass(model_, data, s.q), mujoco_->center_of_mass(s.q)), kRelTol);
    centroidal_momentum_matrix(model_, data, s.q);
    EXPECT_LT(relative_error(data.com, mujoco_->center_of_mass(s.q)), kRelTol) << "state " << k;
    EXPECT_LT(relative_error(data.J_com, mujoco_->com_jacobian(s.q)), kRelTol) << "state " << k;
    const Vec6d h_G = data.A_G * s.v;
    EXPECT_LT(relative_error(h_G, mujoco_->centroidal_momentum(s.q, s.v)), kRelTol) << "state " << k;
    // The matrix itself, built from MuJoCo's mass matrix as the benchmark does.
    Mat6X<double> A_G(6, model_.nv);
    mujoco_->set_state(s.q, s.v);
    mujoco_->centroidal_momentum_matrix(A_G);
    EXPECT_LT(relative_error(data.A_G, A_G), kRelTol) << "state " << k;
  }
}

TEST_P(AgainstMujoco, ContactPointsAndJacobians) {
  std::mt19937 rng(6);
  Data<double> data(model_);
  Mat6X<double> J(6, model_.nv);
  ASSERT_FALSE(model_.contacts.empty());
  for (int k = 0; k < kStates; ++k) {
    const State s = random_state(rng);
    forward_kinematics(model_, data, s.q);
    for (const ContactPoint& c : model_.contacts) {
      const Vec3d p_W = point_position(data, c.body, c.p_B);
      EXPECT_LT(relative_error(p_W, mujoco_->link_position(s.q, c.name)), kRelTol) << c.name << " state " << k;
      frame_jacobian(model_, data, c.body, c.p_B, J);
      EXPECT_LT(relative_error(J, mujoco_->link_jacobian(s.q, c.name)), kRelTol) << c.name << " state " << k;
    }
  }
}

// ---- free flight ----

/// dq/dt as a vector in R^nq: ṗ_W = R_WB v_B, quaternion rate ½ quat ⊗ (0, ω_B), joint rates. The flow keeps the
/// quaternion's norm, so classical RK4 on (q, v) is fourth order; renormalising after each step keeps it on S³.
VecXd configuration_rate(const Model& model, const VecXd& q, const VecXd& v) {
  VecXd dq(model.nq);
  const Eigen::Quaterniond quat(q[3], q[4], q[5], q[6]);
  dq.head<3>() = quat.normalized().toRotationMatrix() * v.segment<3>(3);
  const Eigen::Quaterniond omega(0, v[0], v[1], v[2]);
  const Eigen::Quaterniond rate = quat * omega;
  dq.segment<4>(3) << 0.5 * rate.w(), 0.5 * rate.x(), 0.5 * rate.y(), 0.5 * rate.z();
  dq.tail(model.n_joints) = v.tail(model.n_joints);
  return dq;
}

/// One classical RK4 step of unforced free flight (ABA, zero torque).
void rk4_step(const Model& model, Data<double>& data, VecXd& q, VecXd& v, double dt) {
  const VecXd zero = VecXd::Zero(model.nv);
  auto normalized = [&](const VecXd& x) {
    VecXd y = x;
    normalize_configuration(model, y);
    return y;
  };
  const VecXd k1q = configuration_rate(model, q, v);
  const VecXd k1v = aba(model, data, q, v, zero);
  const VecXd q2 = q + 0.5 * dt * k1q, v2 = v + 0.5 * dt * k1v;
  const VecXd k2q = configuration_rate(model, q2, v2);
  const VecXd k2v = aba(model, data, normalized(q2), v2, zero);
  const VecXd q3 = q + 0.5 * dt * k2q, v3 = v + 0.5 * dt * k2v;
  const VecXd k3q = configuration_rate(model, q3, v3);
  const VecXd k3v = aba(model, data, normalized(q3), v3, zero);
  const VecXd q4 = q + dt * k3q, v4 = v + dt * k3v;
  const VecXd k4q = configuration_rate(model, q4, v4);
  const VecXd k4v = aba(model, data, normalized(q4), v4, zero);
  q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
  v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  normalize_configuration(model, q);
}

/// Free flight lasts kFlight_s; trajectories are compared at every kSample_s.
constexpr double kFlight_s = 0.5;
constexpr double kSample_s = 0.01;
/// The simulator's time step.
constexpr double kDt_s = 1e-3;

struct Sample {
  VecXd q, v;
};
using Trajectory = std::vector<Sample>;

Trajectory our_free_flight(const Model& model, const VecXd& q0, const VecXd& v0, double dt) {
  Data<double> data(model);
  VecXd q = q0, v = v0;
  Trajectory out;
  const int steps = static_cast<int>(std::lround(kFlight_s / dt));
  const int per_sample = static_cast<int>(std::lround(kSample_s / dt));
  for (int k = 1; k <= steps; ++k) {
    rk4_step(model, data, q, v, dt);
    if (k % per_sample == 0) out.push_back({q, v});
  }
  return out;
}

Trajectory mujoco_free_flight(MujocoModel& mujoco, const VecXd& q0, const VecXd& v0, double dt) {
  mujoco.set_state(q0, v0);
  Trajectory out;
  const int samples = static_cast<int>(std::lround(kFlight_s / kSample_s));
  const int per_sample = static_cast<int>(std::lround(kSample_s / dt));
  for (int k = 0; k < samples; ++k) {
    mujoco.step_rk4(dt, per_sample);
    out.push_back({mujoco.configuration(), mujoco.velocity()});
  }
  return out;
}

/// Largest state gap between two trajectories: configuration on the manifold (difference), velocity in R^nv.
double max_gap(const Model& model, const Trajectory& a, const Trajectory& b) {
  double gap = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    gap = std::max({gap, difference<double>(model, a[k].q, b[k].q).norm(), (a[k].v - b[k].v).norm()});
  }
  return gap;
}

// Errors are measured against our RK4 at dt/8 (its own error is (1/8)⁴ ≈ 2.4e-4 of ours at dt). Our RK4 is fourth
// order: halving dt divides its error by 16. MuJoCo's RK4 measures second order on this model (halving dt divides
// its error by 4.000 ± 0.001 in every trial): its stage positions are qpos0 ⊕ h Σ aᵢⱼ qvelⱼ, which composes body-frame
// angular velocities of different stages as if they commuted, an O(h³) error per step on the base orientation.
// So the gap at the simulator's 1 ms step is MuJoCo's O(dt²) integration error, measured at 0.25–5e-6 over 0.5 s
// from these random states; kFreeFlightTol = 2e-5 gives a 4x margin. A modelling mismatch would not shrink with dt
// and fails the ratio checks (it pulls the ratio towards 1).
constexpr double kFreeFlightTol = 2e-5;
constexpr double kFourthOrderMinRatio = 12;   // ideal 16
constexpr double kSecondOrderMinRatio = 3.5;  // ideal 4
constexpr double kSecondOrderMaxRatio = 4.5;

TEST_P(AgainstMujoco, FreeFlightTrajectories) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    const State s = random_state(rng);
    const Trajectory reference = our_free_flight(model_, s.q, s.v, kDt_s / 8);
    const Trajectory ours = our_free_flight(model_, s.q, s.v, kDt_s);
    const Trajectory ours_half = our_free_flight(model_, s.q, s.v, kDt_s / 2);
    const Trajectory mujoco = mujoco_free_flight(*mujoco_, s.q, s.v, kDt_s);
    const Trajectory mujoco_half = mujoco_free_flight(*mujoco_, s.q, s.v, kDt_s / 2);

    const double gap = max_gap(model_, ours, mujoco);
    EXPECT_LT(gap, kFreeFlightTol) << "trial " << trial;
    const double our_ratio = max_gap(model_, ours, reference) / max_gap(model_, ours_half, reference);
    EXPECT_GT(our_ratio, kFourthOrderMinRatio) << "trial " << trial;
    const double mujoco_ratio = max_gap(model_, mujoco, reference) / max_gap(model_, mujoco_half, reference);
    EXPECT_GT(mujoco_ratio, kSecondOrderMinRatio) << "trial " << trial;
    EXPECT_LT(mujoco_ratio, kSecondOrderMaxRatio) << "trial " << trial;
    // The gap itself shrinks as MuJoCo's error does.
    const double gap_ratio = gap / max_gap(model_, ours_half, mujoco_half);
    EXPECT_GT(gap_ratio, kSecondOrderMinRatio) << "trial " << trial;
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, AgainstMujoco,
                         ::testing::Values(RobotCase{"mit_humanoid.urdf"}, RobotCase{"mit_humanoid_18dof.urdf"}),
                         [](const auto& info) {
                           std::string name = info.param.file;
                           return name.substr(0, name.find('.'));
                         });

}  // namespace
}  // namespace aakd
