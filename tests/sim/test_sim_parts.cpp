// The simulator's parts on their own: terrain geometry and parsing, the PGS contact solver, the tree-sparse mass
// matrix factorisation, the config file, sensors (noise, bias, latency, seeding).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "executor/sim/contact_solver.hpp"
#include "executor/sim/sensors.hpp"
#include "executor/sim/sim_config.hpp"
#include "executor/sim/simulator.hpp"
#include "executor/sim/tree_cholesky.hpp"
#include "models/dynamics.hpp"
#include "models/terrain.hpp"
#include "models/yaml.hpp"
#include "sim_test_models.hpp"
#include "tests/support/random_model.hpp"

namespace aakd {
namespace {

using ::testing::HasSubstr;

// ---- terrain ----

Terrain table_terrain() {
  Terrain t;
  t.ground_height = 0.1;
  t.boxes.push_back({Vec3d(1.0, 0.0, 0.25), Vec3d(0.4, 0.2, 0.5), M_PI / 2});  // yawed 90°: footprint 0.2 × 0.4
  return t;
}

TEST(Terrain, HeightFollowsTheRotatedFootprint) {
  const Terrain t = table_terrain();
  EXPECT_DOUBLE_EQ(t.height_at(5, 5), 0.1);
  EXPECT_DOUBLE_EQ(t.height_at(1.0, 0.0), 0.5);
  EXPECT_DOUBLE_EQ(t.height_at(1.0, 0.19), 0.5);   // inside: the 0.4 side now runs along world y
  EXPECT_DOUBLE_EQ(t.height_at(1.15, 0.0), 0.1);   // outside: the 0.2 side now runs along world x
}

TEST(Terrain, SignedDistanceAndNormals) {
  const Terrain t = table_terrain();
  TerrainDistance d = t.signed_distance(Vec3d(5, 5, 0.3));
  EXPECT_NEAR(d.distance, 0.2, 1e-12);
  EXPECT_TRUE(d.normal_W.isApprox(Vec3d::UnitZ()));
  d = t.signed_distance(Vec3d(1.0, 0.0, 0.49));  // 1 cm under the box top
  EXPECT_NEAR(d.distance, -0.01, 1e-12);
  EXPECT_TRUE(d.normal_W.isApprox(Vec3d::UnitZ()));
  d = t.signed_distance(Vec3d(1.13, 0.0, 0.3));  // 3 cm beyond the +x face
  EXPECT_NEAR(d.distance, 0.03, 1e-12);
  EXPECT_NEAR(d.normal_W.x(), 1.0, 1e-12);
  d = t.signed_distance(Vec3d(1.13, 0.24, 0.54));  // beyond a corner: distance to the corner, normal from it
  EXPECT_NEAR(d.distance, Vec3d(0.03, 0.04, 0.04).norm(), 1e-12);
  EXPECT_TRUE(d.normal_W.isApprox(Vec3d(0.03, 0.04, 0.04).normalized(), 1e-12));
}

TEST(Terrain, ParsesTheSectionAndNamesBadFields) {
  const YamlFile file = parse_yaml_text(
      "terrain:\n  ground_height: -0.2\n  friction: 0.6\n  boxes:\n    - {center: [1, 2, 0.1], size: [1, 1, 0.2], "
      "yaw: 0.3}\n",
      "world.yaml");
  YamlMap root(file.root, file.path, "");
  YamlMap section = root.map("terrain");
  const Terrain t = parse_terrain(section);
  EXPECT_DOUBLE_EQ(t.ground_height, -0.2);
  EXPECT_DOUBLE_EQ(t.friction, 0.6);
  ASSERT_EQ(t.boxes.size(), 1u);
  EXPECT_DOUBLE_EQ(t.boxes[0].yaw, 0.3);
  EXPECT_TRUE(t.boxes[0].center_W.isApprox(Vec3d(1, 2, 0.1)));

  auto error_of = [](const std::string& text) {
    const YamlFile f = parse_yaml_text(text, "bad.yaml");
    YamlMap r(f.root, f.path, "");
    YamlMap s = r.map("terrain");
    try {
      parse_terrain(s);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error_of("terrain:\n  boxes:\n    - {size: [1, -1, 1]}\n"), HasSubstr("terrain.boxes[0].size"));
  EXPECT_THAT(error_of("terrain:\n  boxes:\n    - {center: [1, 2], size: [1, 1, 1]}\n"),
              HasSubstr("expected 3 numbers"));
  EXPECT_THAT(error_of("terrain:\n  frction: 0.5\n"), HasSubstr("unknown field 'terrain.frction'"));
  EXPECT_THAT(error_of("terrain:\n  friction: -1\n"), HasSubstr("bad.yaml:2"));
}

// ---- contact solver ----

TEST(ContactSolver, PointMassImpactStopsAndSlidesOnTheCone) {
  // A 2 kg point hits the floor at 1 m/s while sliding at 2 m/s along t1: G = I/m.
  const double mass = 2, mu = 0.5;
  ConstraintProblem p;
  p.resize(1, 0, 3);
  p.Y = Mat3d::Identity() / std::sqrt(mass);
  const MatXd G = p.Y.transpose() * p.Y;
  p.b << -1, 2, 0;
  p.mu << mu;
  VecXd lambda;
  PgsWorkspace work;
  const PgsResult r = solve_pgs(p, PgsSettings{}, lambda, work);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(lambda[0], mass * 1.0, 1e-9);        // stops the approach exactly (no restitution)
  EXPECT_NEAR(lambda[1], -mu * lambda[0], 1e-9);   // slides: friction on the cone, opposing the slip
  EXPECT_NEAR(lambda[2], 0, 1e-12);
  const Vec3d w = G * lambda + p.b;
  EXPECT_NEAR(w[0], 0, 1e-9);
  EXPECT_NEAR(w[1], 2 - mu * 1.0, 1e-9);
}

TEST(ContactSolver, RedundantContactsShareTheLoad) {
  // The same point twice (as toe + heel rows of a foot are partly redundant): G is singular; PGS still converges and
  // the total impulse is what one contact would take.
  ConstraintProblem p;
  MatXd J(6, 3);
  J << Mat3d::Identity(), Mat3d::Identity();
  p.resize(2, 0, 3);
  p.Y = J.transpose();  // unit mass: G = J Jᵀ
  const MatXd G = J * J.transpose();
  p.b << -1, 0.1, 0, -1, 0.1, 0;
  p.mu << 1, 1;
  VecXd lambda;
  PgsWorkspace work;
  const PgsResult r = solve_pgs(p, PgsSettings{1000, 1e-12}, lambda, work);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(lambda[0] + lambda[3], 1.0, 1e-9);
  EXPECT_NEAR(lambda[1] + lambda[4], -0.1, 1e-9);  // sticks: μ λ_n is far above what stopping the slip needs
  const VecXd w = G * lambda + p.b;
  EXPECT_LT(w.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((work.y_lambda - p.Y * lambda).norm(), 1e-12);
}

TEST(ContactSolver, AnisotropicBlockFrictionOpposesTheSlip) {
  // With an anisotropic tangential block, friction on the boundary must oppose the slip velocity (maximal
  // dissipation), which a radial projection of the sticking impulse does not give.
  ConstraintProblem p;
  p.resize(1, 0, 3);
  Mat3d G;
  G << 1, 0, 0, 0, 4, 1.5, 0, 1.5, 1;
  p.Y = G.llt().matrixU();  // UᵀU = G
  p.b << -1, 3, 2;
  p.mu << 0.3;
  VecXd lambda;
  PgsWorkspace work;
  solve_pgs(p, PgsSettings{500, 1e-13}, lambda, work);
  const Vec3d w = G * lambda + p.b;
  const Eigen::Vector2d lt(lambda[1], lambda[2]), wt(w[1], w[2]);
  EXPECT_NEAR(lt.norm(), 0.3 * lambda[0], 1e-9);
  EXPECT_NEAR(lt.normalized().dot(wt.normalized()), -1.0, 1e-7);
}

TEST(ContactSolver, SparseSupportsGiveTheDenseSolution) {
  // Columns of Y that are zero outside their segments (as on a tree's branches): telling the solver the segments
  // must not change λ beyond round-off. Two contacts and three scalar rows on a 9-row Y.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-1, 1);
  using Segment = ConstraintProblem::Segment;
  const std::vector<std::vector<Segment>> segments = {{{0, 4}}, {{0, 2}, {6, 9}}, {{0, 2}, {4, 6}}};
  const std::vector<int> row_segments = {0, 0, 0, 1, 1, 1, 2, 1, 0};
  ConstraintProblem p;
  p.resize(2, 3, 9);
  p.Y.setZero();
  p.support.resize(p.rows());
  for (int r = 0; r < p.rows(); ++r) {
    p.support[r] = segments[row_segments[r]];
    for (const Segment& s : p.support[r]) {
      for (int i = s.first; i < s.end; ++i) p.Y(i, r) = uniform(rng);
    }
  }
  for (int r = 0; r < p.rows(); ++r) p.b[r] = uniform(rng);
  p.b[0] = p.b[3] = -1;  // both contacts approach
  p.mu << 0.5, 0.8;
  p.lo << -0.1, -0.2, 0;
  p.hi << 0.1, 0.2, 1e9;
  ConstraintProblem dense = p;
  dense.support.clear();
  VecXd lambda_sparse, lambda_dense;
  PgsWorkspace work_sparse, work_dense;
  const PgsResult rs = solve_pgs(p, PgsSettings{1000, 1e-12}, lambda_sparse, work_sparse);
  const PgsResult rd = solve_pgs(dense, PgsSettings{1000, 1e-12}, lambda_dense, work_dense);
  EXPECT_TRUE(rs.converged);
  EXPECT_EQ(rs.iterations, rd.iterations);
  EXPECT_LT((lambda_sparse - lambda_dense).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((work_sparse.y_lambda - p.Y * lambda_sparse).cwiseAbs().maxCoeff(), 1e-12);
}

// ---- config ----

// ---- tree-sparse factorisation ----

/// M = LᵀL: L⁻¹L⁻ᵀ must be M⁻¹ (against a dense LDLᵀ), and the path solve must equal the dense one on vectors that
/// live on a leaf's path (a point Jacobian's row, a unit vector).
void expect_tree_cholesky_solves(const Model& model, unsigned seed) {
  // M's condition number here is below 1e6: solves agree to 1e-16 · 1e6 with a margin.
  constexpr double kSolveTol = 1e-9;
  std::mt19937 rng(seed);
  Data<double> data(model);
  const VecXd q = random_configuration(model, rng);
  const MatXd M = crba(model, data, q);
  TreeCholesky f = tree_cholesky(model);
  ASSERT_TRUE(factorize(f, M));
  const VecXd x = testing::random_vector(model.nv, rng);
  VecXd y = x;
  solve_Lt(f, y.data());
  EXPECT_NEAR(y.squaredNorm(), x.dot(M.ldlt().solve(x)), kSolveTol * x.squaredNorm() * M.inverse().norm());
  solve_L(f, y.data());
  const VecXd expected = M.ldlt().solve(x);
  EXPECT_LT((y - expected).norm(), kSolveTol * expected.norm());
  Mat3X<double> J(3, model.nv);
  const int leaf_body = model.n_bodies - 1;
  point_jacobian(model, data, leaf_body, Vec3d(0.1, -0.2, 0.3), J);
  for (int k = 0; k < model.nv; ++k) {
    const int leaf = k < TreeCholesky::kBase ? leaf_body + TreeCholesky::kBase - 1 : k;
    VecXd row = k < TreeCholesky::kBase ? VecXd(J.row(k % 3).transpose()) : VecXd::Unit(model.nv, k);
    VecXd dense = row;
    solve_Lt(f, dense.data());
    solve_Lt_path(f, row.data(), leaf);
    EXPECT_EQ(row, dense) << "leaf " << leaf;
  }
  // Three columns on one path at once (a contact's rows) equal three single solves.
  const int leaf = leaf_body + TreeCholesky::kBase - 1;
  MatXd columns = J.transpose();
  MatXd single = columns;
  solve_Lt_path3(f, columns.data(), model.nv, leaf);
  for (int c = 0; c < 3; ++c) solve_Lt_path(f, &single(0, c), leaf);
  EXPECT_LT((columns - single).cwiseAbs().maxCoeff(), kSolveTol * single.cwiseAbs().maxCoeff());
  // Not positive definite: refused.
  EXPECT_FALSE(factorize(f, -M));
}

TEST(TreeCholesky, SolvesEqualDenseOnTheHumanoidAndRandomTrees) {
  expect_tree_cholesky_solves(testing::humanoid(), 1);
  for (unsigned seed : {1u, 2u, 3u}) expect_tree_cholesky_solves(testing::random_model(9, seed), seed);
  expect_tree_cholesky_solves(testing::random_model(7, 4, true, true), 4);  // a chain: one run per dof
}

TEST(SimConfig, DefaultsAndStrictParsing) {
  const YamlFile file = parse_yaml_text(
      "time_step_s: 0.0005\ncontact: {slop_m: 0.0002, max_iterations: 50}\nactuators: {battery_droop: false, regen: "
      "dissipate}\nsensors: {imu_gyro: {noise_std: 0.01, latency_s: 0.002}}\n",
      "sim.yaml");
  YamlMap root(file.root, file.path, "");
  const SimConfig c = parse_sim_config(root);
  EXPECT_DOUBLE_EQ(c.time_step_s, 0.0005);
  EXPECT_DOUBLE_EQ(c.contact.slop_m, 0.0002);
  EXPECT_EQ(c.contact.max_iterations, 50);
  EXPECT_DOUBLE_EQ(c.contact.correction_rate, ContactSettings{}.correction_rate);
  EXPECT_FALSE(c.actuators.battery_droop);
  EXPECT_EQ(c.actuators.regen, RegenPolicy::kDissipate);
  EXPECT_DOUBLE_EQ(c.sensors.imu_gyro.noise_std, 0.01);
  EXPECT_DOUBLE_EQ(c.sensors.imu_gyro.latency_s, 0.002);

  auto error_of = [](const std::string& text) {
    const YamlFile f = parse_yaml_text(text, "bad.yaml");
    YamlMap r(f.root, f.path, "");
    try {
      parse_sim_config(r);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error_of("contact: {slopp_m: 1}\n"), HasSubstr("unknown field 'contact.slopp_m'"));
  EXPECT_THAT(error_of("time_step_s: 0\n"), HasSubstr("time_step_s: expected a number > 0"));
  EXPECT_THAT(error_of("actuators: {regen: maybe}\n"), HasSubstr("expected 'charge_battery' or 'dissipate'"));
  EXPECT_THAT(error_of("contact: {correction_rate: 2}\n"), HasSubstr("contact.correction_rate"));
}

// ---- sensors ----

SimConfig free_flight_config() {
  SimConfig c;
  c.terrain.ground_height = -1e3;
  c.actuators.position_limits = false;
  return c;
}

/// The humanoid in free flight with joint rates, so that every channel changes from step to step.
struct MovingHumanoid {
  Model model = testing::humanoid();
  Simulator sim;
  std::vector<JointCommand> idle;
  explicit MovingHumanoid(const SimConfig& config)
      : sim(model, testing::humanoid_actuators(), config), idle(model.n_joints) {
    VecXd v = VecXd::Zero(model.nv);
    v.head<3>() << 0.3, -0.2, 0.5;
    v.tail(model.n_joints).setConstant(1.0);
    sim.reset(neutral_configuration(model), v);
  }
};

TEST(Sensors, NoiseFreeReadingsAreTheTruthAndTheAccelerometerSeesGravity) {
  MovingHumanoid h(free_flight_config());
  SensorModel sensors(h.model, SensorSettings{}, h.sim.time_step(), 1);
  h.sim.step(h.idle);
  sensors.record(h.sim);
  SensorReadings r;
  sensors.read(r);
  EXPECT_TRUE(r.q_joint.isApprox(h.sim.q().tail(h.model.n_joints)));
  EXPECT_TRUE(r.qd_joint.isApprox(h.sim.v().tail(h.model.n_joints)));
  EXPECT_TRUE(r.imu.omega_B.isApprox(h.sim.v().head<3>()));
  EXPECT_EQ(r.foot_contact, std::vector<bool>(h.model.foot_contacts().size(), false));
}

TEST(Sensors, AccelerometerReadsSpecificForce) {
  // A block (IMU at its centre of mass): free fall reads 0, resting on the floor reads +g along its up axis.
  const Model block = testing::block_model(1.0, Vec3d(0.2, 0.2, 0.2));
  SimConfig config;
  Simulator sim(block, ActuatorSet{}, config);
  VecXd q = VecXd::Zero(7);
  q[2] = 0.5;
  q[3] = 1;
  sim.reset(q, VecXd::Zero(6));
  SensorModel sensors(block, SensorSettings{}, sim.time_step(), 1);
  SensorReadings r;
  sim.step({});
  sensors.record(sim);
  sensors.read(r);
  EXPECT_LT(r.imu.accel_B.norm(), 1e-9);
  for (int k = 0; k < 1500; ++k) sim.step({});  // falls 0.4 m, lands, settles
  sensors.record(sim);
  sensors.read(r);
  EXPECT_TRUE(r.imu.accel_B.isApprox(Vec3d(0, 0, 9.81), 1e-4)) << r.imu.accel_B.transpose();
}

TEST(Sensors, LatencyDelaysByWholeSteps) {
  SensorSettings settings;
  settings.encoder_position.latency_s = 0.005;  // 5 steps at 1 kHz
  MovingHumanoid h(free_flight_config());
  SensorModel sensors(h.model, settings, h.sim.time_step(), 1);
  std::vector<VecXd> truth;
  sensors.record(h.sim);
  truth.push_back(h.sim.q().tail(h.model.n_joints));
  SensorReadings r;
  for (int k = 1; k <= 20; ++k) {
    h.sim.step(h.idle);
    sensors.record(h.sim);
    truth.push_back(h.sim.q().tail(h.model.n_joints));
    sensors.read(r);
    const int delayed = std::max(0, k - 5);
    EXPECT_TRUE(r.q_joint.isApprox(truth[delayed], 1e-14)) << "step " << k;
    EXPECT_TRUE(r.qd_joint.isApprox(h.sim.v().tail(h.model.n_joints)));  // no latency on the rates
  }
}

TEST(Sensors, SeededNoiseIsReproducibleAndHasTheConfiguredStatistics) {
  SensorSettings settings;
  settings.encoder_position = {0.01, 0.002, 0};  // σ 0.01 rad, bias 0.002 rad
  settings.imu_gyro.noise_std = 0.05;
  MovingHumanoid h(free_flight_config());
  SensorModel a(h.model, settings, h.sim.time_step(), 42), b(h.model, settings, h.sim.time_step(), 42),
      c(h.model, settings, h.sim.time_step(), 43);
  a.record(h.sim);
  b.record(h.sim);
  c.record(h.sim);
  SensorReadings ra, rb, rc;
  const VecXd q_true = h.sim.q().tail(h.model.n_joints);
  double sum = 0, sum2 = 0;
  int count = 0;
  const int reads = 500;
  for (int k = 0; k < reads; ++k) {
    a.read(ra);
    b.read(rb);
    c.read(rc);
    ASSERT_EQ(ra.q_joint, rb.q_joint);
    ASSERT_EQ(ra.imu.omega_B, rb.imu.omega_B);
    ASSERT_NE(ra.q_joint, rc.q_joint);
    for (int j = 0; j < h.model.n_joints; ++j) {
      const double e = ra.q_joint[j] - q_true[j];
      sum += e;
      sum2 += e * e;
      ++count;
    }
  }
  const double mean = sum / count, stddev = std::sqrt(sum2 / count - mean * mean);
  // 8000 samples: the sample mean has σ/√8000 ≈ 1.1e-4 (test at 4σ), the sample σ about 0.8 % (test at 5 %).
  EXPECT_NEAR(mean, 0.002, 4.5e-4);
  EXPECT_NEAR(stddev, 0.01, 5e-4);
}

}  // namespace
}  // namespace aakd
