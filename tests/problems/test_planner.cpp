// The KD/AAKD formulation: every term's derivatives against finite differences, spec validation, and (e2e) that a
// solved plan satisfies the centroidal dynamics and contact constraints when re-evaluated with the dynamics library
// directly, independently of the NLP.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "models/contact_dynamics.hpp"
#include "models/dynamics.hpp"
#include "models/error.hpp"
#include "models/io.hpp"
#include "models/urdf_loader.hpp"
#include "optimizer/derivative_check.hpp"
#include "problems/kd_problem.hpp"
#include "problems/model_branches.hpp"

namespace aakd {
namespace {

using ::testing::HasSubstr;

const std::filesystem::path kSource(AAKD_SOURCE_DIR);
const std::filesystem::path kMotions = kSource / "problems/motions";
const std::filesystem::path kRobot = kSource / "models/robots/mit_humanoid.urdf";

/// A short flip (3 stance + 2 flight knot intervals) keeps the finite-difference check to a few seconds.
/// "aakd+" is AAKD with the optional terms on: interval-start torques, the feet's pressure margin and the touchdown's
/// pivot momentum and foot speed.
MotionSpec short_spec(const std::string& variant) {
  const bool extras = variant == "aakd+";
  const std::string planner = extras ? "aakd" : variant;
  std::string text = read_text_file(kMotions / "frontflip.yaml");
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace("duration_s: 0.35", "duration_s: 0.075");
  replace("duration_s: 0.45", "duration_s: 0.05");
  replace("planner: aakd", "planner: " + planner);
  if (extras) {
    replace("knot_dt_s:", "interval_start_torques: true\nfoot_pressure_share: 0.2\nknot_dt_s:");
    replace("posture_tolerance_rad: 0.4",
            "posture_tolerance_rad: 0.4\n  touchdown: {pivot_momentum_Nms: [0, 2], foot_speed_mps: 1.5}");
  }
  return parse_motion_spec(text, "short_flip.yaml", kMotions);
}

/// The short flip's AAKD problem with the optional terms on ("aakd+"), with what it is built from.
struct ShortAakdProblem {
  const Model model = load_model(kRobot);
  const ActuatorSet set = load_actuator_file(default_actuator_file(kRobot));
  const JointActuatorModel actuators{set};
  const MotionSpec spec = short_spec("aakd+");
  KdProblem problem{model, spec, &actuators, set.battery.open_circuit_voltage_V};
};

class Formulation : public ::testing::TestWithParam<std::string> {};

TEST_P(Formulation, EveryTermMatchesFiniteDifferences) {
  const Model model = load_model(kRobot);
  const ActuatorSet set = load_actuator_file(default_actuator_file(kRobot));
  const JointActuatorModel actuators(set);
  const MotionSpec spec = short_spec(GetParam());
  KdProblem problem(model, spec, spec.planner == PlannerKind::AAKD ? &actuators : nullptr,
                    set.battery.open_circuit_voltage_V);
  if (GetParam() == "aakd+") {
    const auto& pairs = problem.torque_pairs();
    ASSERT_TRUE(std::any_of(pairs.begin(), pairs.end(), [](const TorquePair& p) { return p.configuration_knot != p.knot; }));
    const auto& terms = problem.nlp().constraints();
    for (const std::string name : {"foot_pressure_margin", "touchdown_pivot", "touchdown_foot_speed"}) {
      ASSERT_TRUE(std::any_of(terms.begin(), terms.end(), [&](const auto& c) { return c->name() == name; })) << name;
    }
  }
  // A random point near the reference: derivatives must hold everywhere, not only at the initial guess.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.05);
  VecXd x = problem.nlp().initial_point();
  for (int i = 0; i < x.size(); ++i) x[i] += noise(rng) * (1 + 0.01 * std::abs(x[i]));
  const auto reports = check_derivatives(problem.nlp(), x);
  EXPECT_GE(reports.size(), GetParam() == "kd" ? 6u : GetParam() == "aakd" ? 7u : 8u);
  int hessians_checked = 0;
  for (const DerivativeReport& r : reports) {
    EXPECT_TRUE(r.passed()) << r.summary();
    if (r.derivative == "hessian" && r.entries_checked > 0) ++hessians_checked;
  }
  // Exact Hessians: centroidal dynamics, kinematic agreement, integration, the cost (and AAKD's actuator limits).
  EXPECT_GE(hessians_checked, GetParam() == "kd" ? 4 : 5);
}

INSTANTIATE_TEST_SUITE_P(Planners, Formulation, ::testing::Values("kd", "aakd", "aakd+"),
                         [](const auto& info) { return info.param == "aakd+" ? std::string("aakd_extras") : info.param; });

TEST(Formulation, EvaluationsOnSeveralThreadsEqualOneThreadsToTheBit) {
  // Every term on its own thread, then the Hessian summed in one fixed order: the same numbers whatever the count,
  // so the iterates do not depend on the machine. Several points: which thread takes which term varies.
  ShortAakdProblem one, three;
  three.problem.nlp().set_threads(3);
  ASSERT_EQ(three.problem.nlp().threads(), 3);
  const int terms = static_cast<int>(one.problem.nlp().constraints().size() + one.problem.nlp().costs().size());
  one.problem.nlp().set_threads(1000);
  EXPECT_EQ(one.problem.nlp().threads(), terms);  // no more threads than terms
  one.problem.nlp().set_threads(1);
  EXPECT_EQ(one.problem.nlp().threads(), 1);
  Problem& a = one.problem.nlp();
  Problem& b = three.problem.nlp();
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.05);
  for (int round = 0; round < 3; ++round) {
    VecXd x = a.initial_point();
    for (int i = 0; i < x.size(); ++i) x[i] += noise(rng);
    VecXd lambda(a.num_constraints());
    for (int i = 0; i < lambda.size(); ++i) lambda[i] = noise(rng);
    VecXd g_a(a.num_constraints()), g_b(b.num_constraints());
    a.constraint_values(x.data(), g_a);
    b.constraint_values(x.data(), g_b);
    EXPECT_EQ(g_a, g_b);
    VecXd J_a(static_cast<Eigen::Index>(a.jacobian_rows().size())), J_b(J_a.size());
    a.jacobian_values(x.data(), J_a);
    b.jacobian_values(x.data(), J_b);
    EXPECT_EQ(J_a, J_b);
    VecXd H_a(static_cast<Eigen::Index>(a.hessian_rows().size())), H_b(H_a.size());
    a.hessian_values(x.data(), 0.7, lambda.data(), H_a);
    b.hessian_values(x.data(), 0.7, lambda.data(), H_b);
    EXPECT_EQ(H_a, H_b);
    EXPECT_GT(H_a.cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(Formulation, IntervalStartTorquesAreTheExactTorquesAtTheKnotBefore) {
  // Backward Euler applies knot k's force and v̇ over (t_{k−1}, t_k]: the interval-start rows carry the torques of that
  // force and v̇ at knot k − 1's configuration and velocity. At the linearisation point (the reference) the AAKD model
  // is exact, so they equal the exact inverse dynamics there, joint by joint.
  ShortAakdProblem p;
  const Model& model = p.model;
  KdProblem& problem = p.problem;
  const VecXd x = problem.nlp().initial_point();  // τ̃ at the torque model's value (start_from)
  const Trajectory t = problem.to_trajectory(x, metadata_for(model, TrajectoryKind::Plan));
  const VecXd tau = x.segment(problem.nlp().variable_offset(problem.ids().tau), problem.ids().tau.size);
  Data<double> data(model);
  int checked = 0;
  for (std::size_t p = 0; p < problem.torque_pairs().size(); ++p) {
    const auto [k, j, c] = problem.torque_pairs()[p];
    if (c == k) continue;
    ASSERT_EQ(c, k - 1);
    const VecXd exact = inverse_dynamics_with_contacts(model, data, t.q.row(c).transpose(), t.v.row(c).transpose(),
                                                       t.vdot.row(k).transpose(), problem.knots().contacts,
                                                       t.contact_f_W.row(k).transpose());
    EXPECT_NEAR(tau[static_cast<long>(p)] * problem.torque_scale()[j], exact[6 + j], 1e-8)
        << model.joint_names[j] << " at knot " << k;
    ++checked;
  }
  int stance_knots = 0;  // after knot 0, which has no interval
  for (int k = 1; k < problem.knots().num_knots; ++k) {
    const auto& s = problem.knots().stance[static_cast<std::size_t>(k)];
    stance_knots += std::any_of(s.begin(), s.end(), [](char c) { return c != 0; });
  }
  EXPECT_GT(stance_knots, 0);
  EXPECT_EQ(checked, stance_knots * model.n_joints);
}

TEST(Formulation, FootPressureMarginKeepsEachPointsShareOfItsFoot) {
  // f_z,i − α Σ_foot f_z ≥ 0: a foot standing on its heel alone violates its toe's row by α × the load; an even split
  // clears both rows by (½ − α) × the load.
  ShortAakdProblem p;
  const Model& model = p.model;
  KdProblem& problem = p.problem;
  const Problem& nlp = problem.nlp();
  const auto& terms = nlp.constraints();
  const auto it = std::find_if(terms.begin(), terms.end(), [](const auto& c) { return c->name() == "foot_pressure_margin"; });
  ASSERT_NE(it, terms.end());
  const ConstraintSet& margin = **it;
  const int nc = static_cast<int>(problem.knots().contacts.size());
  const int f0 = nlp.variable_offset(problem.ids().contact_f);
  const auto rows_with = [&](double heel_N, double toe_N) {
    VecXd x = nlp.initial_point();
    for (int k = 0; k < problem.knots().num_knots; ++k) {
      for (int i = 0; i < nc; ++i) {
        const std::string& name = model.contacts[problem.knots().contacts[i]].name;
        x[f0 + 3 * (nc * k + i) + 2] = name.find("heel") != std::string::npos ? heel_N : toe_N;
      }
    }
    VecXd g(margin.num_rows());
    margin.values(nlp.view(x.data()), g);
    return g;
  };
  constexpr double kShare = 0.2, kLoad_N = 300;
  ASSERT_GT(margin.num_rows(), 0);
  EXPECT_EQ(margin.num_rows() % 2, 0);                      // two rows (toe, heel) per planted foot and knot
  const VecXd heel_only = rows_with(kLoad_N, 0);
  EXPECT_NEAR(heel_only.minCoeff(), -kShare * kLoad_N, 1e-9);  // the toe's rows
  EXPECT_NEAR(heel_only.maxCoeff(), (1 - kShare) * kLoad_N, 1e-9);
  const VecXd even = rows_with(kLoad_N / 2, kLoad_N / 2);
  EXPECT_NEAR(even.minCoeff(), (0.5 - kShare) * kLoad_N, 1e-9);
}

/// The constraint set of `problem` called `name`.
const ConstraintSet& constraint_named(const KdProblem& problem, const std::string& name) {
  const auto& terms = problem.nlp().constraints();
  const auto it = std::find_if(terms.begin(), terms.end(), [&](const auto& c) { return c->name() == name; });
  if (it == terms.end()) throw std::runtime_error("no constraint " + name);
  return **it;
}

TEST(Formulation, TouchdownPivotIsTheAngularMomentumAboutTheFeet) {
  // Front-flip-like touchdown: k_y 11 N·m·s, the CoM 0.5 m above and 0.2 m behind the feet's centre, falling at
  // 2.4 m/s while moving forward at 0.2 m/s. About the feet: k_y + m ((r − c̄)_z v_x − (r − c̄)_x v_z)
  // = 11 + m (0.5 · 0.2 − 0.2 · 2.4).
  ShortAakdProblem p;
  const KdProblem& problem = p.problem;
  const Problem& nlp = problem.nlp();
  const ConstraintSet& pivot = constraint_named(problem, "touchdown_pivot");
  ASSERT_EQ(pivot.num_rows(), 1);
  const int last = problem.knots().num_knots - 1, nc = static_cast<int>(problem.knots().contacts.size());
  const Vec3d feet_centre(0.3, 0.05, 0.0), arm(-0.2, 0.0, 0.5), k(0.4, 11.0, -0.3), v(0.2, 0.1, -2.4);
  VecXd x = nlp.initial_point();
  const int c0 = nlp.variable_offset(problem.ids().contact_p) + 3 * nc * last;
  for (int i = 0; i < nc; ++i) {  // spread the points about their centre
    const double side = i % 2 == 0 ? 1 : -1, end = i < 2 ? 1 : -1;
    x.segment<3>(c0 + 3 * i) = feet_centre + Vec3d(0.1 * end, 0.1 * side, 0.0);
  }
  x.segment<3>(nlp.variable_offset(problem.ids().com) + 3 * last) = feet_centre + arm;
  x.segment<3>(nlp.variable_offset(problem.ids().com_vel) + 3 * last) = v;
  x.segment<3>(nlp.variable_offset(problem.ids().h) + 3 * last) = k;
  VecXd g(1);
  pivot.values(nlp.view(x.data()), g);
  const double m = p.model.total_mass();
  EXPECT_NEAR(g[0], 11.0 + m * (0.5 * 0.2 - 0.2 * 2.4), 1e-9);
  VecXd lower(1), upper(1);
  pivot.bounds(lower, upper);
  EXPECT_EQ(lower[0], 0);
  EXPECT_EQ(upper[0], 2);
}

TEST(Formulation, TouchdownFootSpeedBoundsEachPointsLastStep) {
  // Rows: each point's horizontal step over the last knot, bounded by the speed times the knot spacing.
  ShortAakdProblem p;
  const KdProblem& problem = p.problem;
  const Problem& nlp = problem.nlp();
  const ConstraintSet& speed = constraint_named(problem, "touchdown_foot_speed");
  const int last = problem.knots().num_knots - 1, nc = static_cast<int>(problem.knots().contacts.size());
  ASSERT_EQ(speed.num_rows(), 2 * nc);
  VecXd x = nlp.initial_point();
  const int c0 = nlp.variable_offset(problem.ids().contact_p);
  const Vec3d step(0.05, -0.02, -0.3);  // the vertical step is free
  for (int i = 0; i < nc; ++i) {
    x.segment<3>(c0 + 3 * (nc * last + i)) = x.segment<3>(c0 + 3 * (nc * (last - 1) + i)) + step;
  }
  VecXd g(2 * nc), lower(2 * nc), upper(2 * nc);
  speed.values(nlp.view(x.data()), g);
  speed.bounds(lower, upper);
  const double max_step_m = 1.5 * problem.knots().dt;
  for (int i = 0; i < nc; ++i) {
    EXPECT_NEAR(g[2 * i], step.x(), 1e-12);
    EXPECT_NEAR(g[2 * i + 1], step.y(), 1e-12);
  }
  EXPECT_NEAR(upper.maxCoeff(), max_step_m, 1e-12);
  EXPECT_NEAR(lower.minCoeff(), -max_step_m, 1e-12);
}

TEST(Formulation, SagittalBaseHoldsRollYawAndLateralPosition) {
  // sagittal_base bounds the base's roll and yaw chart coordinates to 0 and its y to the start's at every knot; the
  // joints stay free. Without it, those coordinates are free after the first knot.
  const Model model = load_model(kRobot);
  for (const bool sagittal : {false, true}) {
    std::string text = read_text_file(kMotions / "frontflip.yaml");
    if (sagittal) text += "sagittal_base: true\n";
    const MotionSpec spec = parse_motion_spec(text, "flip.yaml", kMotions);
    const KdProblem problem(model, spec, nullptr, 0);
    const Problem& nlp = problem.nlp();
    VecXd lower(nlp.num_variables()), upper(nlp.num_variables());
    nlp.variable_bounds(lower, upper);
    const int q0 = nlp.variable_offset(problem.ids().q), nv = model.nv;
    for (int k = 1; k < problem.knots().num_knots; ++k) {
      for (int a : {0, 2, 4}) {  // roll, yaw (chart) and lateral position
        const int i = q0 + nv * k + a;
        if (sagittal) {
          EXPECT_EQ(lower[i], 0) << "knot " << k << " coordinate " << a;
          EXPECT_EQ(upper[i], 0) << "knot " << k << " coordinate " << a;
        } else if (k < problem.knots().num_knots - 1) {
          EXPECT_LT(lower[i], upper[i]) << "knot " << k << " coordinate " << a;
        }
      }
      for (int j = 0; j < model.n_joints; ++j) EXPECT_LT(lower[q0 + nv * k + 6 + j], upper[q0 + nv * k + 6 + j]);
    }
  }
}

TEST(Formulation, LinearisedTorquesEqualExactContactTorquesAtTheReference) {
  // At the linearisation point the paper's approximation is exactly −Jᵀf of the leg joints.
  const Model model = load_model(kRobot);
  const MotionSpec spec = short_spec("kd");
  KdProblem problem(model, spec, nullptr, 60);
  const int k = 1;
  const KnotPlan& plan = problem.knots();
  VecXd x_q(model.nv);
  x_q << Vec3d::Zero(), plan.q_ref[k].head<3>(), plan.q_ref[k].tail(model.n_joints);
  const VecXd f = plan.contact_f_ref[k];
  const VecXd tau = problem.approximate_torques(k, x_q, f);
  Data<double> data(model);
  const VecXd q = problem.configuration(k, x_q);
  forward_kinematics(model, data, q);
  VecXd expected = VecXd::Zero(model.nv);
  for (std::size_t i = 0; i < plan.contacts.size(); ++i) {
    const ContactPoint& c = model.contacts[plan.contacts[i]];
    Mat3X<double> J;
    point_jacobian(model, data, c.body, c.p_B, J);
    expected -= J.transpose() * f.segment<3>(3 * static_cast<long>(i));
  }
  for (const LegChain& leg : problem.legs()) {
    for (int j : leg.joints) EXPECT_NEAR(tau[j], expected[6 + j], 1e-9) << model.joint_names[j];
  }
}

TEST(Formulation, FlightTorquesAreTheExactInverseDynamics) {
  // At flight knots the AAKD rows carry M(q) v̇ + h(q, v) exactly, wherever the point is (not only at the
  // linearisation point): the plan's tau there is what the validator computes, so the refinement has nothing to fix.
  const Model model = load_model(kRobot);
  const ActuatorSet set = load_actuator_file(default_actuator_file(kRobot));
  const JointActuatorModel actuators(set);
  const MotionSpec spec = short_spec("aakd");
  KdProblem problem(model, spec, &actuators, set.battery.open_circuit_voltage_V);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.1);
  VecXd x = problem.nlp().initial_point();
  for (int i = 0; i < x.size(); ++i) x[i] += noise(rng);
  const Trajectory t = problem.to_trajectory(x, metadata_for(model, TrajectoryKind::Plan));
  const KnotPlan& plan = problem.knots();
  Data<double> data(model);
  int flight_knots = 0;
  for (int k = 1; k < plan.num_knots; ++k) {
    if (std::count(plan.stance[k].begin(), plan.stance[k].end(), 1) > 0) continue;
    ++flight_knots;
    const VecXd exact = inverse_dynamics_with_contacts(model, data, t.q.row(k).transpose(), t.v.row(k).transpose(),
                                                       t.vdot.row(k).transpose(), plan.contacts,
                                                       VecXd::Zero(t.contact_f_W.cols()));  // bounded to 0 in flight
    for (int j = 0; j < model.n_joints; ++j) EXPECT_NEAR(t.tau(k, j), exact[6 + j], 1e-9) << "knot " << k;
  }
  EXPECT_GE(flight_knots, 2);
}

TEST(ModelBranches, EachBranchIsTheFullModelOnItsJoints) {
  // The branch-by-branch Hessians rest on this: a branch's model gives its joints the full model's torques, and the
  // branches' bodies (the base counted once) are the robot's.
  const Model model = load_model(kRobot);
  const std::vector<ModelBranch> branches = model_branches(model);
  ASSERT_EQ(branches.size(), 4u);  // two legs, two arms
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 2);
  const VecXd q = random_configuration(model, rng);
  VecXd v(model.nv), a(model.nv);
  for (int i = 0; i < model.nv; ++i) {
    v[i] = noise(rng);
    a[i] = noise(rng);
  }
  Data<double> data(model);
  const VecXd tau = rnea(model, data, q, v, a);
  std::vector<int> covered;
  double mass = 0;
  for (const ModelBranch& br : branches) {
    Data<double> branch_data(br.model);
    const VecXd tau_b =
        rnea(br.model, branch_data, br.restrict_configuration(q), br.restrict_tangent(v), br.restrict_tangent(a));
    for (int l = 0; l < br.model.n_joints; ++l) {
      const int j = br.joints[static_cast<std::size_t>(l)];
      EXPECT_NEAR(tau_b[6 + l], tau[6 + j], 1e-9 * (1 + std::abs(tau[6 + j]))) << model.joint_names[j];
      covered.push_back(j);
    }
    mass += br.model.total_mass();
  }
  std::sort(covered.begin(), covered.end());
  EXPECT_EQ(covered.size(), static_cast<std::size_t>(model.n_joints));
  EXPECT_TRUE(std::adjacent_find(covered.begin(), covered.end()) == covered.end());
  EXPECT_NEAR(mass, model.total_mass(), 1e-12);
}

TEST(Formulation, TorqueFractionScalesTheEnvelopeRows) {
  // planning_torque_fraction s turns a τ + b q̇ ≤ c into a τ + s b q̇ ≤ s c: the torque limit at every speed times s.
  const Model model = load_model(kRobot);
  const ActuatorSet set = load_actuator_file(default_actuator_file(kRobot));
  const JointActuatorModel actuators(set);
  MotionSpec full = short_spec("aakd");
  MotionSpec reduced = full;
  constexpr double kFraction = 0.9;
  reduced.planning_torque_fraction = kFraction;
  KdProblem a(model, full, &actuators, set.battery.open_circuit_voltage_V);
  KdProblem b(model, reduced, &actuators, set.battery.open_circuit_voltage_V);
  auto actuator_rows = [](const KdProblem& p, const VecXd& x) {
    for (const auto& c : p.nlp().constraints()) {
      if (c->name() != "actuator_limits") continue;
      VecXd lower(c->num_rows()), upper(c->num_rows()), g(c->num_rows());
      c->bounds(lower, upper);
      c->values(p.nlp().view(x.data()), g);
      return std::pair{upper, g};
    }
    ADD_FAILURE() << "no actuator_limits";
    return std::pair{VecXd(), VecXd()};
  };
  // At rest (v = 0, so q̇ = 0 and v̇ = 0) the rows read a τ alike; only the bounds scale.
  VecXd x = a.nlp().initial_point();
  x.segment(a.nlp().variable_offset(a.ids().v), a.ids().v.size).setZero();
  const auto [upper_a, g_a] = actuator_rows(a, x);
  const auto [upper_b, g_b] = actuator_rows(b, x);
  ASSERT_EQ(upper_a.size(), upper_b.size());
  EXPECT_LT((upper_b - kFraction * upper_a).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((g_b - g_a).cwiseAbs().maxCoeff(), 1e-9);
  // Moving, the difference is the speed term's: (1 − s) b q̇, linear in the speeds (twice the speeds, twice the gap).
  VecXd x1 = a.nlp().initial_point(), x2 = x1;
  const int v0 = a.nlp().variable_offset(a.ids().v);
  x2.segment(v0, a.ids().v.size) *= 2;
  const VecXd gap1 = actuator_rows(a, x1).second - actuator_rows(b, x1).second;
  const VecXd gap2 = actuator_rows(a, x2).second - actuator_rows(b, x2).second;
  EXPECT_GT(gap1.cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((gap2 - 2 * gap1).cwiseAbs().maxCoeff(), 1e-9 * (1 + gap1.cwiseAbs().maxCoeff()));
  // The rows without speed term are the torque variables' bounds: they scale by s too.
  const auto torque_bounds = [](const KdProblem& p) {
    const int n = p.nlp().num_variables();
    VecXd lower(n), upper(n);
    p.nlp().variable_bounds(lower, upper);
    const int t0 = p.nlp().variable_offset(p.ids().tau);
    return std::pair{VecXd(lower.segment(t0, p.ids().tau.size)), VecXd(upper.segment(t0, p.ids().tau.size))};
  };
  const auto [lower_a, cap_a] = torque_bounds(a);
  const auto [lower_b, cap_b] = torque_bounds(b);
  ASSERT_GT(cap_a.size(), 0);
  EXPECT_LT((cap_b - kFraction * cap_a).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((lower_b - kFraction * lower_a).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((lower_a + cap_a).cwiseAbs().maxCoeff(), 1e-12);  // point-symmetric envelope
}

TEST(Formulation, TorqueVariablesStartAtTheTorqueModel) {
  // The solve (and every refinement round) starts with τ̃ at the model's value, as if the envelope read the model
  // directly: the torque-model rows hold there, wherever the point is.
  const Model model = load_model(kRobot);
  const ActuatorSet set = load_actuator_file(default_actuator_file(kRobot));
  const JointActuatorModel actuators(set);
  const MotionSpec spec = short_spec("aakd");
  KdProblem problem(model, spec, &actuators, set.battery.open_circuit_voltage_V);
  const auto model_rows = [&] {
    const Problem& nlp = problem.nlp();
    const VecXd x = nlp.initial_point();
    for (const auto& c : nlp.constraints()) {
      if (c->name() != "torque_model") continue;
      VecXd g(c->num_rows());
      c->values(nlp.view(x.data()), g);
      return g;
    }
    ADD_FAILURE() << "no torque_model";
    return VecXd();
  };
  EXPECT_LT(model_rows().cwiseAbs().maxCoeff(), 1e-12);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 0.05);
  VecXd x = problem.nlp().initial_point();
  for (int i = 0; i < x.size(); ++i) x[i] += noise(rng);
  problem.start_from(x);
  EXPECT_LT(model_rows().cwiseAbs().maxCoeff(), 1e-12);
  const int t0 = problem.nlp().variable_offset(problem.ids().tau);
  const VecXd start = problem.nlp().initial_point();
  EXPECT_EQ((start.head(t0) - x.head(t0)).cwiseAbs().maxCoeff(), 0.0);  // only τ̃ moved (the last set)
  EXPECT_GT((start.tail(problem.ids().tau.size) - x.tail(problem.ids().tau.size)).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(MotionSpecFile, ShippedMotionsLoad) {
  for (const char* name : {"frontflip", "backflip", "spin180", "forward_jump", "lateral_jump"}) {
    const MotionSpec spec = load_motion_spec(kMotions / (std::string(name) + ".yaml"));
    EXPECT_EQ(spec.name, name);
    EXPECT_EQ(spec.planner, PlannerKind::AAKD);
    EXPECT_GT(spec.num_knots(), 10);
  }
}

void expect_spec_error(const std::string& from, const std::string& to, const std::vector<std::string>& parts) {
  std::string text = read_text_file(kMotions / "frontflip.yaml");
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), to);
  try {
    const Model model = load_model(kRobot);
    make_knot_plan(model, parse_motion_spec(text, "bad.yaml", kMotions));
    FAIL() << "no error for " << to;
  } catch (const InputError& e) {
    for (const auto& p : parts) EXPECT_THAT(e.what(), HasSubstr(p));
  }
}

TEST(MotionSpecFile, BadSpecsNameTheFieldAndLine) {
  expect_spec_error("knot_dt_s: 0.025", "knot_dt_s: 0.025\nspeed: 3", {"bad.yaml:", "unknown field 'speed'"});
  expect_spec_error("planner: aakd", "planner: fast", {"bad.yaml:", "planner", "'kd' or 'aakd'"});
  expect_spec_error("duration_s: 0.35", "duration_s: 0.34", {"phases[0].duration_s", "multiple of knot_dt_s"});
  expect_spec_error("right_knee: 1.0", "right_knees: 1.0", {"initial.posture.right_knees", "no such joint"});
  expect_spec_error("right_knee: 1.0", "right_knee: 3.5", {"right_knee", "outside the joint range"});
  expect_spec_error("contacts: [right_toe,", "contacts: [right_thumb,", {"'right_thumb' is not a foot contact"});
  expect_spec_error("angle_deg: 360", "angle_deg: full", {"bad.yaml:", "angle_deg", "expected a number"});
  expect_spec_error("solver: {", "solver: {torque_refinements: -1, ", {"torque_refinements", "integer >= 0"});
  expect_spec_error("solver: {", "solver: {torque_model_tolerance_Nm: 0, ", {"torque_model_tolerance_Nm", "positive"});
  expect_spec_error("solver: {", "solver: {limited_memory_history: 0, ", {"limited_memory_history", "positive"});
  expect_spec_error("solver: {", "solver: {threads: -2, ", {"threads", "integer >= 0"});
  expect_spec_error("friction: 0.8", "friction: 0.8\nplanning_torque_fraction: 1.2",
                    {"bad.yaml:", "planning_torque_fraction", "fraction in (0, 1]"});
  expect_spec_error("friction: 0.8", "friction: 0.8\nfoot_pressure_share: 0.5",
                    {"bad.yaml:", "foot_pressure_share", "share in [0, 0.5)"});
  expect_spec_error("friction: 0.8", "friction: 0.8\nsagittal_base: planar", {"bad.yaml:", "sagittal_base"});
  expect_spec_error("posture_tolerance_rad: 0.4", "posture_tolerance_rad: 0.4\n  touchdown: {pivot_momentum_Nms: [2, 0]}",
                    {"bad.yaml:", "pivot_momentum_Nms", "lower <= upper"});
  expect_spec_error("posture_tolerance_rad: 0.4", "posture_tolerance_rad: 0.4\n  touchdown: {foot_speed_mps: -1}",
                    {"bad.yaml:", "foot_speed_mps"});
  expect_spec_error("posture_tolerance_rad: 0.4", "posture_tolerance_rad: 0.4\n  touchdown: {pivot: 1}",
                    {"bad.yaml:18", "unknown field 'terminal.touchdown.pivot'"});
}

TEST(MotionSpecFile, SagittalBaseNeedsATaskInThePlane) {
  auto expect_sagittal_error = [](const std::string& from, const std::string& to, const std::string& field) {
    std::string text = read_text_file(kMotions / "frontflip.yaml") + "sagittal_base: true\n";
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    try {
      parse_motion_spec(text, "bad.yaml", kMotions);
      FAIL() << "no error for " << to;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("bad.yaml:"));
      EXPECT_THAT(e.what(), HasSubstr(field));
      EXPECT_THAT(e.what(), HasSubstr("sagittal_base: true needs"));
    }
  };
  expect_sagittal_error("axis: [0, 1, 0]", "axis: [1, 0, 0]", "axis");
  expect_sagittal_error("xy: [0.3, 0.0]", "xy: [0.3, 0.1]", "xy");
  expect_sagittal_error("base_xy: [0.0, 0.0]", "base_xy: [0.0, 0.0]\n  base_yaw_deg: 10", "base_yaw_deg");
  std::string text = read_text_file(kMotions / "frontflip.yaml") + "sagittal_base: true\n";
  EXPECT_TRUE(parse_motion_spec(text, "ok.yaml", kMotions).sagittal_base);
}

}  // namespace
}  // namespace aakd
