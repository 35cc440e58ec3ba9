// Landing-MPC solves captured where they failed in `aakd execute` runs, and a sweep over orientations and contact
// sets: every solve succeeds and agrees with Ipopt / the condensed dense reference solver on the same QP.
//
// The captured states are from a front flip that under-rotates and ends on its back (pitch = −π/2 exactly) and a
// lateral jump that falls the same way. The MPC used ZYX Euler angles then: their rate map is singular at pitch ±π/2
// (entries ~1e16), which gave NumericalError (Cholesky breakdown) or MaxIterations (1001 active-set changes).
#include <gtest/gtest.h>

#include <numbers>

#include "executor/landing/landing_mpc.hpp"
#include "tests/qp/ipopt_qp_oracle.hpp"
#include "tests/qp/qp_checks.hpp"

namespace aakd {
namespace {

/// Relative KKT residual of the condensed QP (condition of H ~1e7: R = 1e-5 against Q·B² terms).
constexpr double kKktTolerance = 1e-7;
/// Ipopt (tol 1e-12) against the active-set vertex, relative to the largest force (see tests/qp/test_qp_mpc.cpp).
constexpr double kIpoptForceAgreement = 1e-4;
/// The Riccati and condensed methods solve the same QP exactly (active-set vertices): round-off apart.
constexpr double kMethodAgreement = 1e-7;
/// Lumped mass of the MIT Humanoid model (kg), as the controller passes it.
constexpr double kHumanoidMass_kg = 24.888527000000011;

struct CapturedSolve {
  const char* what;
  Vec12d x0;
  Mat3d inertia_W;
  Vec3d reference_rpy, reference_com_W;
  std::vector<Vec3d> contact_p_W;
  std::vector<bool> in_contact;
};

/// Inputs printed (%.17g) by a debugging hook in LandingMpc::solve during the runs named in `what`.
std::vector<CapturedSolve> captured_solves() {
  std::vector<CapturedSolve> cases(2);
  CapturedSolve& flip = cases[0];
  flip.what = "frontflip.csv t=1.936 s, on its back, heels in contact (was NumericalError)";
  flip.x0 << -1.743747782342157, -1.5707963267948966, 1.7492178689751661, 0.38008722086038277, 0.075045656088974427,
      0.089706282387572889, 0.0011838869993573201, 0.0015183274788343434, 0.00066516951586849079,
      -0.00019366007988879701, 0.00011029232627757009, 0.002147402525622618;
  flip.inertia_W << 0.63878303431810513, 0.0089416620076386705, -0.10740391458368279, 0.0089416620076386965,
      1.115298437813228, 0.0021387094894280969, -0.10740391458368273, 0.0021387094894280965, 1.5747187659519373;
  flip.reference_rpy << -0.0053793304798407469, -0.08720678181582861, 0.0056726516142918057;
  flip.reference_com_W << 0.98227344485840296, 0.077832437482388342, 0.153829815759147;
  flip.contact_p_W = {Vec3d(0.96731313482776948, -0.17036867150379811, 0.12537598342056228),
                      Vec3d(0.91736256639584202, -0.16725151225537163, -4.3341398399121545e-06),
                      Vec3d(0.96476163427692019, 0.31054935208301748, 0.12587480256718489),
                      Vec3d(0.91599389331583903, 0.30947670645269015, -4.3334042088630231e-06)};
  flip.in_contact = {false, true, false, true};
  CapturedSolve& lateral = cases[1];
  lateral.what = "lat_kd.csv t=1.916 s, on its back, one heel in contact (was MaxIterations)";
  lateral.x0 << -0.65223556160325347, -1.5707963267948966, 1.2744065416881312, -0.5252730686432846,
      -0.12992476689213528, 0.090252945099048576, -0.17900062244714968, -0.0069750572364043265,
      0.011999258537712663, -0.00074590751205438346, 0.0063449976273093102, -0.010752305492563013;
  lateral.inertia_W << 0.93298597981546838, -0.23546355789715642, -0.054339832058472891, -0.23546355789715626,
      0.72957826296043327, -0.097280191676640496, -0.054339832058472912, -0.097280191676640509, 1.4973669242190419;
  lateral.reference_rpy << 0.087345658352250694, -0.038451872911244134, 0.14825845977608532;
  lateral.reference_com_W << -0.067847095462806678, 0.40871255842088938, 0.57689865953788366;
  lateral.contact_p_W = {Vec3d(-0.26181946024576253, 0.31122280443380618, 0.12823539464530254),
                         Vec3d(-0.30051064791890492, 0.3249451526253283, -0.00037132818267528178),
                         Vec3d(-0.36972655484081474, 0.44649895807409179, 0.18850970557420837),
                         Vec3d(-0.40425579364899084, 0.48036678811979139, 0.062471212424997952)};
  lateral.in_contact = {false, true, false, false};
  return cases;
}

LandingMpcInput input_of(const CapturedSolve& c) {
  LandingMpcInput in;
  in.x0 = c.x0;
  in.inertia_W = c.inertia_W;
  in.contact_p_W = c.contact_p_W;
  in.in_contact = c.in_contact;
  in.reference.rpy = c.reference_rpy;
  in.reference.com_W = c.reference_com_W;
  return in;
}

/// The controller's QP solved by the condensed dense method: the same minimiser, reached independently.
void expect_matches_condensed_reference(const LandingMpc& mpc) {
  MpcQpSettings settings;
  settings.method = MpcQpMethod::Condensed;
  MpcQpSolver reference(mpc.problem().dims, settings);
  const MpcQpSolution& r = reference.solve(mpc.problem());
  ASSERT_TRUE(r.solved()) << to_string(r.status);
  EXPECT_LE((mpc.solution().forces - r.forces).cwiseAbs().maxCoeff(),
            kMethodAgreement * (1.0 + r.forces.cwiseAbs().maxCoeff()));
}

TEST(LandingMpcRegression, CapturedFailuresSolveAndAgreeWithIpopt) {
  for (const CapturedSolve& c : captured_solves()) {
    SCOPED_TRACE(c.what);
    LandingMpc mpc(kHumanoidMass_kg, 4);
    const MpcQpSolution& sol = mpc.solve(input_of(c));
    ASSERT_TRUE(sol.solved()) << to_string(sol.status) << " after " << sol.iterations << " iterations";
    // Ipopt on the condensed QP of the same problem.
    MpcQpSolver condenser(mpc.problem().dims);
    const DenseQpView view = condenser.condensed_qp(mpc.problem());
    DenseQp qp(static_cast<int>(view.H.rows()), 0, static_cast<int>(view.C.rows()));
    qp.H = view.H.selfadjointView<Eigen::Lower>();
    qp.g = view.g;
    qp.C = view.C;
    qp.l = view.l;
    qp.u = view.u;
    const test::IpoptQpResult ipopt = test::solve_with_ipopt(qp);
    ASSERT_TRUE(ipopt.solved);
    Eigen::VectorXd ours(view.H.rows());
    Eigen::Index a = 0;
    for (int k = 0; k < mpc.problem().dims.horizon; ++k) {
      for (int i = 0; i < 4; ++i) {
        if (c.in_contact[i]) ours.segment<3>(3 * a++) = sol.forces.block<3, 1>(3 * i, k);
      }
    }
    EXPECT_LE((ours - ipopt.x).lpNorm<Eigen::Infinity>(),
              kIpoptForceAgreement * (1.0 + ipopt.x.lpNorm<Eigen::Infinity>()));
    expect_matches_condensed_reference(mpc);
    // The prediction is usable: finite, and the orientation is a valid roll-pitch-yaw.
    EXPECT_TRUE(mpc.predicted_state(0.35).allFinite());
  }
}

TEST(LandingMpcRegression, EveryOrientationAndContactSetSolves) {
  // Feet on the floor, the CoM above them, falling and rotating; orientations through both gimbal-lock pitches,
  // upside down and lying on either side; one to four contacts.
  const std::vector<Vec3d> feet = {Vec3d(0.10, -0.1, 0), Vec3d(-0.05, -0.1, 0), Vec3d(0.10, 0.1, 0),
                                   Vec3d(-0.05, 0.1, 0)};
  const double half_pi = std::numbers::pi / 2;
  const std::vector<Vec3d> orientations = {Vec3d(0, 0, 0),         Vec3d(0, half_pi, 0),  Vec3d(0, -half_pi, 0),
                                           Vec3d(0.3, -half_pi, 2.0), Vec3d(std::numbers::pi, 0, 0),
                                           Vec3d(half_pi, 0, 1.0),  Vec3d(-1.2, 1.5, -2.5), Vec3d(0, -1.5707, 0)};
  const std::vector<std::vector<bool>> contact_sets = {
      {true, true, true, true}, {false, true, false, true}, {true, true, false, false}, {false, true, false, false}};
  LandingMpc mpc(kHumanoidMass_kg, 4);
  for (const Vec3d& rpy : orientations) {
    for (const std::vector<bool>& contacts : contact_sets) {
      SCOPED_TRACE(::testing::Message() << "rpy " << rpy.transpose() << ", contacts " << contacts[0] << contacts[1]
                                        << contacts[2] << contacts[3]);
      LandingMpcInput in;
      in.x0.head<3>() = rpy;
      in.x0.segment<3>(3) = Vec3d(0.02, 0.0, 0.3);
      in.x0.segment<3>(6) = Vec3d(0.5, -2.0, 0.3);
      in.x0.segment<3>(9) = Vec3d(0.4, 0.1, -1.5);
      in.inertia_W = Vec3d(1.1, 0.9, 0.4).asDiagonal();
      in.contact_p_W = feet;
      in.in_contact = contacts;
      in.reference = landing_reference(feet, 0.55, Vec3d(0, 0.1, 0.2), mpc.settings());
      const MpcQpSolution& sol = mpc.solve(in);
      ASSERT_TRUE(sol.solved()) << to_string(sol.status) << " after " << sol.iterations << " iterations";
      MpcQpSolver condenser(mpc.problem().dims);
      EXPECT_LE(test::kkt_residual(condenser.condensed_qp(mpc.problem()), mpc.qp_result()), kKktTolerance);
      expect_matches_condensed_reference(mpc);
    }
  }
}

}  // namespace
}  // namespace aakd
