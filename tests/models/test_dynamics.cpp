// Identities of the rigid-body algorithms with rotors, on random trees: CRBA vs RNEA, ABA vs RNEA, Jacobians and
// centroidal quantities vs finite differences on the manifold, momentum and energy conservation, autodiff.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "models/dynamics.hpp"
#include "tests/support/random_model.hpp"

namespace aakd {
namespace {

using testing::random_model;
using testing::random_vector;

// Central differences with step h have truncation error O(h²) ≈ 1e-10 and rounding error O(ε/h) ≈ 1e-10 for
// h = 1e-5 on O(1) quantities: 1e-7 absolute leaves a safety factor of about 1000.
constexpr double kFdStep = 1e-5;
constexpr double kFdTol = 1e-7;
// Algebraic identities hold to rounding: O(1e-15) per operation over O(n²) operations on O(10) values.
constexpr double kIdentityTol = 1e-9;

struct Case {
  Model model;
  VecXd q, v, a;
};

Case random_case(unsigned seed, bool rotors = true) {
  std::mt19937 rng(seed);
  Case c{random_model(9, seed, rotors), {}, {}, {}};
  c.q = random_configuration(c.model, rng);
  c.v = random_vector(c.model.nv, rng, 2.0);
  c.a = random_vector(c.model.nv, rng, 3.0);
  return c;
}

class Dynamics : public ::testing::TestWithParam<unsigned> {};

TEST_P(Dynamics, MassMatrixIsSymmetricPositiveDefinite) {
  Case c = random_case(GetParam());
  Data<double> data(c.model);
  const MatXd M = crba(c.model, data, c.q);
  EXPECT_LT((M - M.transpose()).norm(), kIdentityTol);
  Eigen::SelfAdjointEigenSolver<MatXd> eig(M);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
}

TEST_P(Dynamics, MassMatrixColumnsEqualRnea) {
  Case c = random_case(GetParam());
  Data<double> data(c.model);
  const MatXd M = crba(c.model, data, c.q);
  const VecXd zero = VecXd::Zero(c.model.nv);
  const VecXd g = rnea(c.model, data, c.q, zero, zero);
  for (int k = 0; k < c.model.nv; ++k) {
    const VecXd e = VecXd::Unit(c.model.nv, k);
    const VecXd col = rnea(c.model, data, c.q, zero, e) - g;
    EXPECT_LT((col - M.col(k)).norm(), kIdentityTol * (1 + M.col(k).norm())) << "column " << k;
  }
}

TEST_P(Dynamics, FusedMassMatrixAndBiasEqualCrbaAndRnea) {
  // One kinematics pass for both, the rotors through their rotational inertia alone: equal to rounding.
  constexpr double kRoundingTol = 1e-12;
  Case c = random_case(GetParam());
  Data<double> reference(c.model), fused(c.model);
  const MatXd M = crba(c.model, reference, c.q);
  const VecXd nle = nonlinear_effects(c.model, reference, c.q, c.v);
  crba_and_nonlinear_effects(c.model, fused, c.q, c.v);
  EXPECT_LE((fused.M - M).norm(), kRoundingTol * (1 + M.norm()));
  EXPECT_LE((fused.nle - nle).norm(), kRoundingTol * (1 + nle.norm()));
  // The placements and body velocities at (q, v) are left in data, as forward_kinematics(q, v) leaves them.
  for (int i = 0; i < c.model.n_bodies; ++i) {
    EXPECT_LE((fused.v[i] - reference.v[i]).norm(), kRoundingTol * (1 + reference.v[i].norm())) << "body " << i;
    // To rounding, not bit for bit: with FMA the compiler may contract the two passes' products differently.
    EXPECT_LE((fused.X_world[i].r - reference.X_world[i].r).norm(), kRoundingTol * (1 + reference.X_world[i].r.norm()))
        << "body " << i;
  }
}

TEST_P(Dynamics, RneaInvertsAba) {
  Case c = random_case(GetParam());
  Data<double> data(c.model);
  std::mt19937 rng(GetParam() + 100);
  const VecXd tau = random_vector(c.model.nv, rng, 20.0);
  const VecXd ddq = aba(c.model, data, c.q, c.v, tau);
  const VecXd tau_back = rnea(c.model, data, c.q, c.v, ddq);
  EXPECT_LT((tau_back - tau).norm(), kIdentityTol * (1 + tau.norm()));
}

TEST_P(Dynamics, AbaEqualsMassMatrixSolve) {
  Case c = random_case(GetParam());
  Data<double> data(c.model);
  std::mt19937 rng(GetParam() + 200);
  const VecXd tau = random_vector(c.model.nv, rng, 20.0);
  const VecXd nle = nonlinear_effects(c.model, data, c.q, c.v);
  const MatXd M = crba(c.model, data, c.q);
  const VecXd expected = M.ldlt().solve(tau - nle);
  const VecXd ddq = aba(c.model, data, c.q, c.v, tau);
  EXPECT_LT((ddq - expected).norm(), kIdentityTol * (1 + expected.norm()));
}

TEST_P(Dynamics, PointJacobianMatchesFiniteDifferences) {
  Case c = random_case(GetParam());
  Data<double> data(c.model);
  const int body = c.model.n_bodies - 1;
  const Vec3d p_B(0.1, -0.05, 0.2);
  forward_kinematics(c.model, data, c.q);
  Mat3X<double> J;
  point_jacobian(c.model, data, body, p_B, J);
  Mat6X<double> J6;
  frame_jacobian(c.model, data, body, p_B, J6);
  for (int k = 0; k < c.model.nv; ++k) {
    const VecXd dq = VecXd::Unit(c.model.nv, k) * kFdStep;
    forward_kinematics(c.model, data, integrate(c.model, c.q, dq));
    const Vec3d p_plus = point_position(data, body, p_B);
    const Mat3d R_plus = body_rotation(data, body);
    forward_kinematics(c.model, data, integrate(c.model, c.q, VecXd(-dq)));
    const Vec3d p_minus = point_position(data, body, p_B);
    const Mat3d R_minus = body_rotation(data, body);
    const Vec3d fd = (p_plus - p_minus) / (2 * kFdStep);
    const Vec3d w_fd = so3_log<double>(R_plus * R_minus.transpose()) / (2 * kFdStep);
    EXPECT_LT((fd - J.col(k)).norm(), kFdTol) << "column " << k;
    EXPECT_LT((fd - J6.col(k).tail<3>()).norm(), kFdTol) << "column " << k;
    EXPECT_LT((w_fd - J6.col(k).head<3>()).norm(), kFdTol) << "column " << k;
  }
}

// Along q(t) = q0 ⊕ t w the tangent velocity is v(t) = [ω, exp(−tω) w_lin, q̇] and v̇(0) = [0, −ω × w_lin, 0].
VecXd velocity_along(const VecXd& w, double t) {
  VecXd v = w;
  v.segment<3>(3) = so3_exp<double>(Vec3d(-t * w.head<3>())) * w.segment<3>(3);
  return v;
}

TEST_P(Dynamics, PointAccelerationBiasMatchesFiniteDifferences) {
  Case c = random_case(GetParam());
  Data<double> data(c.model);
  const int body = c.model.n_bodies - 1;
  const Vec3d p_B(-0.1, 0.2, 0.05);
  VecXd a0 = VecXd::Zero(c.model.nv);
  a0.segment<3>(3) = -c.v.head<3>().cross(c.v.segment<3>(3));
  forward_kinematics(c.model, data, c.q, c.v);
  Mat3X<double> J;
  point_jacobian(c.model, data, body, p_B, J);
  const Vec3d expected = point_acceleration_bias(data, body, p_B) + J * a0;
  auto velocity_at = [&](double t) {
    forward_kinematics(c.model, data, integrate(c.model, c.q, VecXd(t * c.v)), velocity_along(c.v, t));
    return point_velocity(data, body, p_B);
  };
  const Vec3d fd = (velocity_at(kFdStep) - velocity_at(-kFdStep)) / (2 * kFdStep);
  EXPECT_LT((fd - expected).norm(), 10 * kFdTol * (1 + expected.norm()));
}

TEST_P(Dynamics, CentroidalMomentumEqualsSummedBodyMomenta) {
  Case c = random_case(GetParam());
  Data<double> data(c.model);
  centroidal_dynamics(c.model, data, c.q, c.v);
  forward_kinematics(c.model, data, c.q, c.v);
  const Vec3d com = data.com;
  Vec6d h = Vec6d::Zero();
  auto add = [&](const Transform<double>& X_W, const Inertia<double>& I, const Vec6d& vel) {
    const Vec6d f_W = X_W.apply_transpose(Vec6d(I * vel));
    h += spatial<double>(Vec3d(f_W.head<3>()) - com.cross(Vec3d(f_W.tail<3>())), f_W.tail<3>());
  };
  for (int i = 0; i < c.model.n_bodies; ++i) {
    add(data.X_world[i], c.model.inertia[i], data.v[i]);
    if (i > 0) add(data.X_rotor[i] * data.X_world[c.model.parent[i]], c.model.rotor_inertia[i], data.v_rotor[i]);
  }
  EXPECT_LT((h - data.h_G).norm(), kIdentityTol * (1 + h.norm()));
  // Linear momentum is m ċ, and the CoM Jacobian matches finite differences.
  EXPECT_LT((h.tail<3>() - c.model.total_mass() * data.J_com * c.v).norm(), kIdentityTol * (1 + h.norm()));
  for (int k = 0; k < c.model.nv; ++k) {
    const VecXd dq = VecXd::Unit(c.model.nv, k) * kFdStep;
    const Vec3d plus = center_of_mass(c.model, data, integrate(c.model, c.q, dq));
    const Vec3d minus = center_of_mass(c.model, data, integrate(c.model, c.q, VecXd(-dq)));
    centroidal_momentum_matrix(c.model, data, c.q);
    EXPECT_LT(((plus - minus) / (2 * kFdStep) - data.J_com.col(k)).norm(), kFdTol) << "column " << k;
  }
}

TEST_P(Dynamics, CentroidalBiasMatchesFiniteDifferences) {
  Case c = random_case(GetParam());
  Data<double> data(c.model);
  VecXd a0 = VecXd::Zero(c.model.nv);
  a0.segment<3>(3) = -c.v.head<3>().cross(c.v.segment<3>(3));
  centroidal_dynamics(c.model, data, c.q, c.v);
  const Vec6d expected = data.A_G * a0 + data.dA_G_v;
  auto momentum_at = [&](double t) {
    centroidal_dynamics(c.model, data, integrate(c.model, c.q, VecXd(t * c.v)), velocity_along(c.v, t));
    return Vec6d(data.h_G);
  };
  const Vec6d fd = (momentum_at(kFdStep) - momentum_at(-kFdStep)) / (2 * kFdStep);
  EXPECT_LT((fd - expected).norm(), 10 * kFdTol * (1 + expected.norm()));
}

TEST_P(Dynamics, CentroidalInertiaIsLockedInertiaAtTheCom) {
  Case c = random_case(GetParam());
  Data<double> data(c.model);
  centroidal_momentum_matrix(c.model, data, c.q);
  // Locked robot moving with the base: v = [ω, v_B, 0]; its momentum is I_G times the twist expressed at G.
  VecXd v = VecXd::Zero(c.model.nv);
  v.head<6>() = c.v.head<6>();
  const Mat3d R = base_rotation<double>(c.q);
  const Vec3d w_W = R * v.head<3>();
  const Vec3d v_com = R * v.segment<3>(3) + w_W.cross(data.com - c.q.head<3>());
  const Vec6d twist_G = spatial<double>(w_W, v_com);
  EXPECT_LT((data.A_G * v - data.I_G * twist_G).norm(), kIdentityTol * (1 + twist_G.norm()));
  EXPECT_NEAR(data.I_G(3, 3), c.model.total_mass(), 1e-12);
  EXPECT_LT((data.I_G.topRightCorner<3, 3>().norm()), 1e-9);  // no first moment about the CoM
}

// Free flight without gravity and without joint torques: momentum and energy are conserved. RK4 at 0.2 ms over
// 0.2 s has local error O(h⁵) — measured drift is < 1e-9 relative; 1e-6 bounds it with margin.
TEST_P(Dynamics, FreeFlightConservesMomentumAndEnergy) {
  Case c = random_case(GetParam());
  c.model.gravity.setZero();
  Data<double> data(c.model);
  const VecXd tau = VecXd::Zero(c.model.nv);
  auto energy = [&](const VecXd& q, const VecXd& v) { return 0.5 * v.dot(crba(c.model, data, q) * v); };
  auto momentum_W = [&](const VecXd& q, const VecXd& v) {
    centroidal_dynamics(c.model, data, q, v);
    Vec6d h = data.h_G;  // about the CoM; the CoM moves uniformly, so compare k_G and p
    return h;
  };
  VecXd q = c.q, v = c.v;
  const double e0 = energy(q, v);
  const Vec6d h0 = momentum_W(q, v);
  const double dt = 2e-4;
  for (int step = 0; step < 1000; ++step) {
    auto f = [&](const VecXd& qq, const VecXd& vv) { return VecXd(aba(c.model, data, qq, vv, tau)); };
    const VecXd k1v = f(q, v);
    const VecXd q2 = integrate(c.model, q, VecXd(0.5 * dt * v));
    const VecXd v2 = v + 0.5 * dt * k1v;
    const VecXd k2v = f(q2, v2);
    const VecXd q3 = integrate(c.model, q, VecXd(0.5 * dt * v2));
    const VecXd v3 = v + 0.5 * dt * k2v;
    const VecXd k3v = f(q3, v3);
    const VecXd q4 = integrate(c.model, q, VecXd(dt * v3));
    const VecXd v4 = v + dt * k3v;
    const VecXd k4v = f(q4, v4);
    // Body-frame velocities: the base increments are composed in the tangent space (valid to O(dt²) per stage; the
    // exact Lie-group RK4 is not needed at these step sizes).
    q = integrate(c.model, q, VecXd(dt / 6 * (v + 2 * v2 + 2 * v3 + v4)));
    v = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  EXPECT_NEAR(energy(q, v), e0, 1e-6 * e0);
  EXPECT_LT((momentum_W(q, v) - h0).norm(), 1e-6 * (1 + h0.norm()));
}

TEST_P(Dynamics, IntegrateAndDifferenceAreInverse) {
  Case c = random_case(GetParam());
  std::mt19937 rng(GetParam() + 7);
  const VecXd q1 = random_configuration(c.model, rng);
  const VecXd d = difference(c.model, c.q, q1);
  const VecXd q1_back = integrate(c.model, c.q, d);
  EXPECT_LT((difference(c.model, q1, q1_back)).norm(), 1e-10);
  EXPECT_LT((difference(c.model, c.q, integrate(c.model, c.q, c.v)) - c.v).norm(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(RandomTrees, Dynamics, ::testing::Values(1u, 2u, 3u, 4u, 5u));

// A single geared joint on a base, derived by hand: the rotor (spin inertia J_r, ratio N) spins at ω_z + N q̇ about
// the joint's z axis, so M_qq = I_zz,link + N² J_r and the base-yaw coupling is I_zz,link + N J_r.
TEST(Rotor, SingleGearedJointByHand) {
  Model m = random_model(1, 42, true);
  m.X_tree[1] = Transform<double>();
  m.axis[1] = Vec3d::UnitZ();
  const double link_mass = 1.5, l = 0.3, Jr = 2e-4, N = 9.0;
  m.inertia[1] = Inertia<double>::from_com(link_mass, Vec3d(l, 0, 0), Mat3d::Identity() * 1e-3);
  m.drive[0].gear_ratio = N;
  m.rotor_inertia[1] = Inertia<double>::from_com(0.0, Vec3d::Zero(), Vec3d(0.5 * Jr, 0.5 * Jr, Jr).asDiagonal());
  Data<double> data(m);
  const VecXd q = neutral_configuration(m);
  const MatXd M = crba(m, data, q);
  const double Izz_link = 1e-3 + link_mass * l * l;
  EXPECT_NEAR(M(6, 6), Izz_link + N * N * Jr, 1e-12);
  EXPECT_NEAR(M(2, 6), Izz_link + N * Jr, 1e-12);
  // Gyroscopic torque: base rolling at ω_x while the rotor spins; the rotor's angular momentum N q̇ J_r e_z turns,
  // needing a base moment ω × L = −ω_x N q̇ J_r e_y on top of the link's own terms (checked against rotor-free).
  VecXd v = VecXd::Zero(m.nv);
  v[0] = 2.0;
  v[6] = 5.0;
  const VecXd zero = VecXd::Zero(m.nv);
  Model no_rotor = m;
  no_rotor.drive[0].gear_ratio = 1.0;
  no_rotor.rotor_inertia[1] = Inertia<double>();
  m.gravity.setZero();
  no_rotor.gravity.setZero();
  Data<double> d2(no_rotor);
  const double rotor_part = rnea(m, data, q, v, zero)[1] - rnea(no_rotor, d2, q, v, zero)[1];
  // Rotor momentum L = [0.5 Jr ω_x, 0, Jr (N q̇)] in base axes; ω × L has y component −ω_x Jr N q̇.
  EXPECT_NEAR(rotor_part, -v[0] * Jr * N * v[6], 1e-12);
}

// Forward-mode autodiff runs through the templated algorithms and agrees with finite differences.
TEST(Autodiff, JetThroughRneaMatchesFiniteDifferences) {
  using Jet = ceres::Jet<double, 1>;
  Case c = random_case(11);
  Data<Jet> data(c.model);
  Data<double> data_d(c.model);
  const int k = 8;  // differentiate with respect to joint velocity index k
  VecX<Jet> q = c.q.cast<Jet>(), v = c.v.cast<Jet>(), a = c.a.cast<Jet>();
  v[k].v[0] = 1.0;
  const VecX<Jet> tau = rnea(c.model, data, q, v, a);
  VecXd vp = c.v, vm = c.v;
  vp[k] += kFdStep;
  vm[k] -= kFdStep;
  const VecXd tau_plus = rnea(c.model, data_d, c.q, vp, c.a);
  const VecXd tau_minus = rnea(c.model, data_d, c.q, vm, c.a);
  const VecXd fd = (tau_plus - tau_minus) / (2 * kFdStep);
  for (int i = 0; i < c.model.nv; ++i) EXPECT_NEAR(tau[i].v[0], fd[i], kFdTol * (1 + std::abs(fd[i])));
}

}  // namespace
}  // namespace aakd
