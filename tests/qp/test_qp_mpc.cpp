// Landing-MPC QP: condensing against explicit block matrices, solutions against Ipopt on an independently built QP,
// friction and force limits, contact schedules, warm start, input errors.
#include <gtest/gtest.h>

#include <random>

#include "models/error.hpp"
#include "optimizer/qp_mpc.hpp"
#include "tests/qp/ipopt_qp_oracle.hpp"
#include "tests/qp/landing_mpc_model.hpp"
#include "tests/qp/qp_checks.hpp"

namespace aakd {
namespace {

using test::kkt_residual;
using test::landing_problem;

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Relative KKT residual of the condensed QP; H here has condition ~1e7 (R = 1e-4 against Q·B² terms), so round-off
/// of ~1e-16·cond plus margin.
constexpr double kKktTolerance = 1e-7;
/// Ipopt (tol 1e-12) against the active-set solution of the same QP, relative to the largest force (~10² N); an
/// interior point ends ~√μ·cond away from a degenerate vertex, and a wrong active set is off by newtons.
constexpr double kIpoptForceAgreement = 1e-4;

/// The condensed QP over all N·nu forces written out with explicit Φ and Γ block matrices (the textbook form
/// X = Φx₀ + ΓU + D), and friction rows for every contact-step with f_z ≤ 0 for contacts not in contact.
DenseQp explicit_condensed_qp(const MpcQpProblem& p) {
  const int nx = p.dims.state_size, nu = p.dims.force_size(), N = p.dims.horizon, nc = p.dims.contact_count;
  Eigen::MatrixXd Gamma = Eigen::MatrixXd::Zero(N * nx, N * nu);
  Eigen::VectorXd free = Eigen::VectorXd::Zero(N * nx);
  Eigen::VectorXd x = p.x0;
  for (int r = 0; r < N; ++r) {
    x = p.A[r] * x + p.d[r];
    free.segment(r * nx, nx) = x;
    for (int c = 0; c <= r; ++c) {
      Eigen::MatrixXd block = p.B[c];
      for (int j = c + 1; j <= r; ++j) block = p.A[j] * block;
      Gamma.block(r * nx, c * nu, nx, nu) = block;
    }
  }
  Eigen::MatrixXd Qbar = Eigen::MatrixXd::Zero(N * nx, N * nx);
  Eigen::MatrixXd Rbar = Eigen::MatrixXd::Zero(N * nu, N * nu);
  Eigen::VectorXd Xref(N * nx);
  for (int k = 0; k < N; ++k) {
    Qbar.block(k * nx, k * nx, nx, nx) = p.Q;
    Rbar.block(k * nu, k * nu, nu, nu) = p.R;
    Xref.segment(k * nx, nx) = p.x_ref.col(k);
  }
  DenseQp qp(N * nu, 0, N * nc * 5);
  qp.H = 2.0 * (Gamma.transpose() * Qbar * Gamma + Rbar);
  qp.g = 2.0 * Gamma.transpose() * Qbar * (free - Xref);
  const double mu = p.friction_coefficient;
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < nc; ++i) {
      const int row = (k * nc + i) * 5, fx = k * nu + 3 * i, fy = fx + 1, fz = fx + 2;
      qp.C(row + 0, fz) = mu, qp.C(row + 0, fx) = -1;
      qp.C(row + 1, fz) = mu, qp.C(row + 1, fx) = 1;
      qp.C(row + 2, fz) = mu, qp.C(row + 2, fy) = -1;
      qp.C(row + 3, fz) = mu, qp.C(row + 3, fy) = 1;
      qp.C(row + 4, fz) = 1;
      qp.l.segment(row, 5).setZero();
      qp.u(row + 4) = p.in_contact(i, k) ? p.max_normal_force_N : 0.0;
    }
  }
  return qp;
}

Eigen::VectorXd stacked(const Eigen::MatrixXd& forces) { return forces.reshaped(); }

void expect_matches_ipopt(const MpcQpProblem& p, const MpcQpSolution& ours) {
  ASSERT_EQ(ours.status, QpStatus::Solved) << to_string(ours.status);
  const DenseQp qp = explicit_condensed_qp(p);
  const test::IpoptQpResult ipopt = test::solve_with_ipopt(qp);
  ASSERT_TRUE(ipopt.solved);
  const Eigen::VectorXd u = stacked(ours.forces);
  const double force_scale = 1.0 + ipopt.x.lpNorm<Eigen::Infinity>();
  EXPECT_LE((u - ipopt.x).lpNorm<Eigen::Infinity>(), kIpoptForceAgreement * force_scale);
  // The cost of the trajectory equals the QP objective up to the constant term, which both share.
  const double ours_objective = 0.5 * u.dot(qp.H * u) + qp.g.dot(u);
  EXPECT_NEAR(ours_objective, ipopt.objective, 1e-7 * (1.0 + std::abs(ipopt.objective)));
}

/// States must follow the model exactly from the returned forces.
void expect_states_follow_model(const MpcQpProblem& p, const MpcQpSolution& s) {
  EXPECT_EQ((s.states.col(0) - p.x0).norm(), 0.0);
  for (int k = 0; k < p.dims.horizon; ++k) {
    const Eigen::VectorXd next = p.A[k] * s.states.col(k) + p.B[k] * s.forces.col(k) + p.d[k];
    EXPECT_LE((s.states.col(k + 1) - next).norm(), 1e-12 * (1.0 + next.norm()));
  }
}

TEST(MpcQp, RecursiveCondensingMatchesExplicitBlockMatrices) {
  MpcQpProblem p = landing_problem();
  // Make it LTV so that a mix-up of A_k indices shows.
  for (int k = 0; k < p.dims.horizon; ++k) p.A[k](0, 1) = 0.01 * k;
  MpcQpSolver solver(p.dims);
  (void)solver.solve(p);
  const DenseQp expected = explicit_condensed_qp(p);
  const DenseQpView ours = solver.condensed_qp(p);
  ASSERT_EQ(ours.H.rows(), expected.H.rows());
  const Eigen::MatrixXd H_lower = ours.H.triangularView<Eigen::Lower>();
  const Eigen::MatrixXd H_expected_lower = expected.H.triangularView<Eigen::Lower>();
  // Same sums in another order: agreement to round-off relative to the largest entry.
  EXPECT_LE((H_lower - H_expected_lower).lpNorm<Eigen::Infinity>(), 1e-12 * expected.H.lpNorm<Eigen::Infinity>());
  EXPECT_LE((ours.g - expected.g).lpNorm<Eigen::Infinity>(), 1e-12 * (1.0 + expected.g.lpNorm<Eigen::Infinity>()));
}

TEST(MpcQp, StandingStillMatchesTheUnconstrainedClosedForm) {
  // Standing at the reference: the unconstrained optimum U* = −H⁻¹g (closed form) pushes mostly up and lies strictly
  // inside every friction pyramid, so the constrained solution must equal it, with no active rows.
  MpcQpProblem p = landing_problem();
  const std::array<Eigen::Vector3d, 4> r_W = {Eigen::Vector3d(0.08, 0.1, -0.6), Eigen::Vector3d(-0.08, 0.1, -0.6),
                                              Eigen::Vector3d(0.08, -0.1, -0.6), Eigen::Vector3d(-0.08, -0.1, -0.6)};
  test::fill_landing_dynamics(test::LandingModel{}, Eigen::Matrix3d::Identity(), r_W, p);
  p.x0.setZero();
  p.x0(test::kPos + 2) = 0.6;
  for (int k = 0; k < p.dims.horizon; ++k) p.x_ref.col(k) = p.x0;
  MpcQpSolver solver(p.dims);
  const MpcQpSolution& s = solver.solve(p);
  ASSERT_TRUE(s.solved());
  const DenseQp qp = explicit_condensed_qp(p);
  const Eigen::VectorXd closed_form = -qp.H.ldlt().solve(qp.g);
  EXPECT_LE((stacked(s.forces) - closed_form).lpNorm<Eigen::Infinity>(), 1e-8 * closed_form.lpNorm<Eigen::Infinity>());
  EXPECT_EQ(solver.qp_result().active_sides().cwiseAbs().sum(), 0);
  // Physically: the four forces carry the weight during the first step (within the R-regularisation's pull to 0).
  const double weight_N = test::LandingModel{}.mass_kg * 9.81;
  double fz_sum = 0.0;
  for (int i = 0; i < 4; ++i) fz_sum += s.forces(3 * i + 2, 0);
  EXPECT_NEAR(fz_sum, weight_N, 0.05 * weight_N);
  expect_states_follow_model(p, s);
}

TEST(MpcQp, LandingAgreesWithIpoptWithFrictionActive) {
  MpcQpProblem p = landing_problem();
  p.friction_coefficient = 0.2;  // slippery: braking the forward drift saturates the pyramid
  p.x0(test::kVel) = 1.5;
  MpcQpSolver solver(p.dims);
  const MpcQpSolution& s = solver.solve(p);
  expect_matches_ipopt(p, s);
  EXPECT_LE(kkt_residual(solver.condensed_qp(p), solver.qp_result()), kKktTolerance);
  expect_states_follow_model(p, s);
  // Friction rows (4 of every 5) are active somewhere, and no force leaves its pyramid.
  const auto sides = solver.qp_result().active_sides();
  int active_friction = 0;
  for (Eigen::Index r = 0; r < sides.size(); ++r) active_friction += (r % 5 != 4 && sides(r) != 0) ? 1 : 0;
  EXPECT_GT(active_friction, 0);
  const double tol_N = 1e-7 * (1.0 + s.forces.cwiseAbs().maxCoeff());
  for (int k = 0; k < p.dims.horizon; ++k) {
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d f = s.forces.col(k).segment<3>(3 * i);
      EXPECT_LE(std::abs(f.x()), p.friction_coefficient * f.z() + tol_N);
      EXPECT_LE(std::abs(f.y()), p.friction_coefficient * f.z() + tol_N);
      EXPECT_GE(f.z(), -tol_N);
      EXPECT_LE(f.z(), p.max_normal_force_N + tol_N);
    }
  }
}

TEST(MpcQp, ForceLimitActiveAgreesWithIpopt) {
  MpcQpProblem p = landing_problem();
  p.max_normal_force_N = 80.0;  // below what stopping the fall wants
  MpcQpSolver solver(p.dims);
  const MpcQpSolution& s = solver.solve(p);
  expect_matches_ipopt(p, s);
  EXPECT_LE(kkt_residual(solver.condensed_qp(p), solver.qp_result()), kKktTolerance);
  EXPECT_NEAR(s.forces.row(2).maxCoeff(), 80.0, 1e-9 * 80.0);
}

TEST(MpcQp, ContactsSwitchedOffCarryNoForce) {
  MpcQpProblem p = landing_problem();
  p.in_contact.block(2, 0, 2, 5).setConstant(false);  // right foot lands 0.5 s late
  p.in_contact(0, 12) = p.in_contact(0, 13) = p.in_contact(0, 14) = false;
  MpcQpSolver solver(p.dims);
  const MpcQpSolution& s = solver.solve(p);
  ASSERT_TRUE(s.solved());
  EXPECT_EQ(solver.condensed_qp(p).H.rows(), 3 * (4 * 15 - 10 - 3));
  for (int k = 0; k < 15; ++k) {
    for (int i = 0; i < 4; ++i) {
      if (!p.in_contact(i, k)) {
        EXPECT_EQ(s.forces.col(k).segment<3>(3 * i).norm(), 0.0) << k << " " << i;
      }
    }
  }
  expect_matches_ipopt(p, s);
  expect_states_follow_model(p, s);
}

TEST(MpcQp, FlightHasNoForcesAndFollowsTheBallisticPath) {
  MpcQpProblem p = landing_problem();
  p.in_contact.setConstant(false);
  MpcQpSolver solver(p.dims);
  const MpcQpSolution& s = solver.solve(p);
  ASSERT_TRUE(s.solved());
  EXPECT_EQ(s.forces.norm(), 0.0);
  expect_states_follow_model(p, s);
  // Free fall: ż drops by g·dt per step.
  EXPECT_NEAR(s.states(test::kVel + 2, 15), p.x0(test::kVel + 2) - 15 * 9.81 * 0.1, 1e-12);
}

TEST(MpcQp, WarmStartGivesTheSameSolution) {
  MpcQpProblem p = landing_problem();
  p.friction_coefficient = 0.25;
  MpcQpSolver warm(p.dims);
  ASSERT_TRUE(warm.solve(p).solved());
  const int first_iterations = warm.solution().iterations;
  // Next replanning instant: slightly different state.
  p.x0(test::kVel + 2) += 0.05;
  p.x0(test::kTheta + 1) -= 0.02;
  MpcQpSettings cold_settings;
  cold_settings.warm_start = false;
  MpcQpSolver cold(p.dims, cold_settings);
  const MpcQpSolution& c = cold.solve(p);
  const MpcQpSolution& w = warm.solve(p);
  ASSERT_TRUE(c.solved());
  ASSERT_TRUE(w.solved());
  // Both are the unique minimiser of the same strictly convex QP, reached along different active-set paths.
  EXPECT_LE((w.forces - c.forces).lpNorm<Eigen::Infinity>(), 1e-8 * (1.0 + c.forces.cwiseAbs().maxCoeff()));
  EXPECT_LE(w.iterations, c.iterations);
  EXPECT_GT(first_iterations, 0);
  EXPECT_LE(kkt_residual(warm.condensed_qp(p), warm.qp_result()), kKktTolerance);
}

/// The Riccati method against the condensed dense solver and Ipopt on random LTV problems with random contact
/// schedules, friction and force limits (many rows active, contacts off, stages with no contact at all).
TEST(MpcQp, RiccatiMethodAgreesWithCondensedAndIpoptOnRandomProblems) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  MpcQpSettings condensed_settings;
  condensed_settings.method = MpcQpMethod::Condensed;
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE(trial);
    MpcQpProblem p = landing_problem();
    for (int k = 0; k < p.dims.horizon; ++k) {
      p.A[k](0, 1) = 0.05 * unit(rng);
      p.B[k] += 0.002 * Eigen::MatrixXd::NullaryExpr(12, 12, [&] { return unit(rng); });
      for (int i = 0; i < 4; ++i) p.in_contact(i, k) = unit(rng) > -0.6;
    }
    p.in_contact.col(trial).setConstant(false);  // one step in flight
    p.x0.segment<3>(test::kVel) += Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    p.x0.segment<3>(test::kOmega) += 2.0 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    p.friction_coefficient = 0.2 + 0.3 * (1.0 + unit(rng));
    p.max_normal_force_N = 120.0 + 100.0 * (1.0 + unit(rng));
    MpcQpSolver riccati(p.dims);
    MpcQpSolver condensed(p.dims, condensed_settings);
    const MpcQpSolution& r = riccati.solve(p);
    const MpcQpSolution& c = condensed.solve(p);
    ASSERT_TRUE(r.solved()) << to_string(r.status);
    ASSERT_TRUE(c.solved()) << to_string(c.status);
    EXPECT_LE((r.forces - c.forces).lpNorm<Eigen::Infinity>(), 1e-7 * (1.0 + c.forces.cwiseAbs().maxCoeff()));
    EXPECT_LE(kkt_residual(riccati.condensed_qp(p), riccati.qp_result()), kKktTolerance);
    EXPECT_NEAR(riccati.qp_result().objective, condensed.qp_result().objective,
                1e-8 * (1.0 + std::abs(condensed.qp_result().objective)));
    expect_matches_ipopt(p, r);
    expect_states_follow_model(p, r);
  }
}

/// Degenerate rows: μ = 0 makes each pair of friction rows opposite (f_x = f_y = 0 exactly), f_z,max = 0 puts every
/// force at the pyramid's apex where all five rows meet in three variables.
TEST(MpcQp, DependentRowsAtTheApexAndZeroFriction) {
  MpcQpProblem p = landing_problem();
  p.friction_coefficient = 0.0;
  MpcQpSolver solver(p.dims);
  const MpcQpSolution& s = solver.solve(p);
  expect_matches_ipopt(p, s);
  EXPECT_LE(kkt_residual(solver.condensed_qp(p), solver.qp_result()), kKktTolerance);
  EXPECT_LE(s.forces.row(0).cwiseAbs().maxCoeff(), 1e-9);
  p = landing_problem();
  p.max_normal_force_N = 0.0;
  const MpcQpSolution& zero = solver.solve(p);
  ASSERT_TRUE(zero.solved()) << to_string(zero.status);
  EXPECT_LE(zero.forces.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LE(kkt_residual(solver.condensed_qp(p), solver.qp_result()), kKktTolerance);
}

/// Failures are reported, not returned as forces: the iteration limit, and non-finite data.
TEST(MpcQp, RiccatiMethodReportsFailures) {
  MpcQpProblem p = landing_problem();
  p.friction_coefficient = 0.2;
  MpcQpSettings settings;
  settings.qp.max_iterations = 1;
  MpcQpSolver limited(p.dims, settings);
  EXPECT_EQ(limited.solve(p).status, QpStatus::MaxIterations);
  MpcQpSolver solver(p.dims);
  p.B[4](9, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.solve(p).status, QpStatus::NumericalError);
  p = landing_problem();
  p.R = -p.R;  // not positive definite: the stage Hessians are not either
  EXPECT_EQ(solver.solve(p).status, QpStatus::NumericalError);
}

TEST(MpcQp, WrongShapesAndParametersThrowNamingTheField) {
  MpcQpProblem p = landing_problem();
  MpcQpSolver solver(p.dims);
  p.B[3].resize(12, 11);
  try {
    (void)solver.solve(p);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("B[3]: expected 12x12, got 12x11"), std::string::npos) << e.what();
  }
  p = landing_problem();
  p.friction_coefficient = -0.1;
  EXPECT_THROW((void)solver.solve(p), InputError);
}

}  // namespace
}  // namespace aakd
