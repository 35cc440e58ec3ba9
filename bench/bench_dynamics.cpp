// Rigid-body algorithms on the shipped humanoid (models/robots/mit_humanoid.urdf, 16 joints, nv = 22), ours against
// MuJoCo 2.2.2's closest equivalents on the same URDF in the same binary. Results: docs/benchmarks.md, "Dynamics".
//
// Ours runs the shipped model with rotors (gear ratios and rotor inertias from the actuator file), so it does the
// rotor terms' extra work; MuJoCo runs the same links without rotors (it has no equivalent). Every call starts from
// the configuration (and velocity), recomputing the kinematics it needs, as a caller with a new state would.
#include <benchmark/benchmark.h>

#include <random>

#include "models/dynamics.hpp"
#include "models/urdf_loader.hpp"

#ifdef AAKD_BENCH_WITH_MUJOCO
#include <mujoco/mujoco.h>

#include "tests/support/mujoco_model.hpp"
#endif

namespace aakd {
namespace {

constexpr unsigned kStateSeed = 42;
/// Spread of the random velocities (rad/s, m/s), accelerations and torques: a state in the middle of a flip.
constexpr double kVelocitySpread = 3.0;
constexpr double kAccelerationSpread = 10.0;
constexpr double kTorqueSpread = 30.0;

const std::string& urdf_path() {
  static const std::string path = std::string(AAKD_SOURCE_DIR) + "/models/robots/mit_humanoid.urdf";
  return path;
}

VecXd random_vector(int n, std::mt19937& rng, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread);
  VecXd x(n);
  for (int i = 0; i < n; ++i) x[i] = u(rng);
  return x;
}

/// The model and one random state, built once.
struct Setup {
  Model model = load_model(urdf_path());
  VecXd q, v, a, tau;
  std::vector<int> feet = model.foot_contacts();
  Setup() {
    std::mt19937 rng(kStateSeed);
    q = random_configuration(model, rng);
    v = random_vector(model.nv, rng, kVelocitySpread);
    a = random_vector(model.nv, rng, kAccelerationSpread);
    tau = random_vector(model.nv, rng, kTorqueSpread);
  }
};

const Setup& setup() {
  static const Setup s;
  return s;
}

// ---- ours ----

void Ours_FkFootJacobians(benchmark::State& state) {
  const Setup& s = setup();
  Data<double> data(s.model);
  std::vector<Mat6X<double>> J(s.feet.size(), Mat6X<double>(6, s.model.nv));
  for (auto _ : state) {
    forward_kinematics(s.model, data, s.q);
    for (std::size_t k = 0; k < s.feet.size(); ++k) {
      const ContactPoint& c = s.model.contacts[s.feet[k]];
      frame_jacobian(s.model, data, c.body, c.p_B, J[k]);
    }
    benchmark::DoNotOptimize(J.back().data());
  }
}
BENCHMARK(Ours_FkFootJacobians);

void Ours_Rnea(benchmark::State& state) {
  const Setup& s = setup();
  Data<double> data(s.model);
  for (auto _ : state) benchmark::DoNotOptimize(rnea(s.model, data, s.q, s.v, s.a).data());
}
BENCHMARK(Ours_Rnea);

void Ours_NonlinearEffects(benchmark::State& state) {
  const Setup& s = setup();
  Data<double> data(s.model);
  for (auto _ : state) benchmark::DoNotOptimize(nonlinear_effects(s.model, data, s.q, s.v).data());
}
BENCHMARK(Ours_NonlinearEffects);

void Ours_Crba(benchmark::State& state) {
  const Setup& s = setup();
  Data<double> data(s.model);
  for (auto _ : state) benchmark::DoNotOptimize(crba(s.model, data, s.q).data());
}
BENCHMARK(Ours_Crba);

void Ours_Aba(benchmark::State& state) {
  const Setup& s = setup();
  Data<double> data(s.model);
  for (auto _ : state) benchmark::DoNotOptimize(aba(s.model, data, s.q, s.v, s.tau).data());
}
BENCHMARK(Ours_Aba);

void Ours_CentroidalMomentumMatrix(benchmark::State& state) {
  const Setup& s = setup();
  Data<double> data(s.model);
  for (auto _ : state) {
    centroidal_momentum_matrix(s.model, data, s.q);  // A_G, I_G, com and J_com
    benchmark::DoNotOptimize(data.A_G.data());
  }
}
BENCHMARK(Ours_CentroidalMomentumMatrix);

#ifdef AAKD_BENCH_WITH_MUJOCO
// ---- MuJoCo 2.2.2 (constraints and passive forces disabled, no contacts: pure rigid-body dynamics) ----

/// MuJoCo on the same URDF at the same state (rotors off: MuJoCo has none).
struct MujocoSetup {
  testing::MujocoModel mujoco{testing::without_rotors(setup().model), urdf_path()};
  mjModel* m = mujoco.mj_model();
  mjData* d = mujoco.mj_data();
  std::vector<int> foot_bodies;
  MujocoSetup() {
    const Setup& s = setup();
    for (int k : s.feet) foot_bodies.push_back(mujoco.body_id(s.model.contacts[k].name));
  }
  /// Puts our state (and acceleration as qacc) into mjData.
  void load_state() {
    const Setup& s = setup();
    mujoco.set_state(s.q, s.v);
    mj_forward(m, d);
  }
};

MujocoSetup& mujoco_setup() {
  static MujocoSetup s;
  return s;
}

/// mj_kinematics + mj_comPos (mj_jac needs cdof and subtree_com) + mj_jac (translation and rotation) at each foot
/// contact point: the same four 6 × nv Jacobians.
void Mujoco_FkFootJacobians(benchmark::State& state) {
  MujocoSetup& s = mujoco_setup();
  s.load_state();
  std::vector<mjtNum> jacp(3 * s.m->nv), jacr(3 * s.m->nv);
  for (auto _ : state) {
    mj_kinematics(s.m, s.d);
    mj_comPos(s.m, s.d);
    for (int body : s.foot_bodies) mj_jac(s.m, s.d, jacp.data(), jacr.data(), s.d->xpos + 3 * body, body);
    benchmark::DoNotOptimize(jacp.data());
  }
}
BENCHMARK(Mujoco_FkFootJacobians);

/// Inverse dynamics from (qpos, qvel, qacc): mj_kinematics + mj_comPos + mj_comVel + mj_rne(flg_acc = 1): the RNEA
/// pipeline without the mass matrix.
void Mujoco_Rnea(benchmark::State& state) {
  MujocoSetup& s = mujoco_setup();
  s.load_state();
  std::vector<mjtNum> result(s.m->nv);
  for (auto _ : state) {
    mj_kinematics(s.m, s.d);
    mj_comPos(s.m, s.d);
    mj_comVel(s.m, s.d);
    mj_rne(s.m, s.d, 1, result.data());
    benchmark::DoNotOptimize(result.data());
  }
}
BENCHMARK(Mujoco_Rnea);

/// mj_inverse: the full inverse pipeline (position stage including mj_crb and mj_factorM, velocity stage, mj_rne,
/// passive and constraint stages disabled). Listed for reference; Mujoco_Rnea is the like-for-like one.
void Mujoco_Inverse(benchmark::State& state) {
  MujocoSetup& s = mujoco_setup();
  s.load_state();
  for (auto _ : state) {
    mj_inverse(s.m, s.d);
    benchmark::DoNotOptimize(s.d->qfrc_inverse);
  }
}
BENCHMARK(Mujoco_Inverse);

/// Bias forces from (qpos, qvel): mj_kinematics + mj_comPos + mj_comVel + mj_rne(flg_acc = 0).
void Mujoco_NonlinearEffects(benchmark::State& state) {
  MujocoSetup& s = mujoco_setup();
  s.load_state();
  std::vector<mjtNum> result(s.m->nv);
  for (auto _ : state) {
    mj_kinematics(s.m, s.d);
    mj_comPos(s.m, s.d);
    mj_comVel(s.m, s.d);
    mj_rne(s.m, s.d, 0, result.data());
    benchmark::DoNotOptimize(result.data());
  }
}
BENCHMARK(Mujoco_NonlinearEffects);

/// Mass matrix from qpos: mj_kinematics + mj_comPos + mj_crb (MuJoCo's sparse qM, lower triangle along the tree).
void Mujoco_Crb(benchmark::State& state) {
  MujocoSetup& s = mujoco_setup();
  s.load_state();
  for (auto _ : state) {
    mj_kinematics(s.m, s.d);
    mj_comPos(s.m, s.d);
    mj_crb(s.m, s.d);
    benchmark::DoNotOptimize(s.d->qM);
  }
}
BENCHMARK(Mujoco_Crb);

/// The same plus mj_fullM: the dense symmetric nv × nv matrix ours produces.
void Mujoco_CrbFullM(benchmark::State& state) {
  MujocoSetup& s = mujoco_setup();
  s.load_state();
  std::vector<mjtNum> M(s.m->nv * s.m->nv);
  for (auto _ : state) {
    mj_kinematics(s.m, s.d);
    mj_comPos(s.m, s.d);
    mj_crb(s.m, s.d);
    mj_fullM(s.m, M.data(), s.d->qM);
    benchmark::DoNotOptimize(M.data());
  }
}
BENCHMARK(Mujoco_CrbFullM);

/// Forward dynamics: mj_forward with constraints and passive forces disabled (position and velocity stages, mj_crb,
/// mj_factorM, mj_rne, actuation (none), and the solve for qacc; no collision geometry exists).
void Mujoco_Forward(benchmark::State& state) {
  MujocoSetup& s = mujoco_setup();
  s.load_state();
  const Setup& ours = setup();
  const MatXd T = s.mujoco.velocity_map(ours.q);
  Eigen::Map<VecXd>(s.d->qfrc_applied, s.m->nv) = T.transpose().partialPivLu().solve(ours.tau);
  for (auto _ : state) {
    mj_forward(s.m, s.d);
    benchmark::DoNotOptimize(s.d->qacc);
  }
  Eigen::Map<VecXd>(s.d->qfrc_applied, s.m->nv).setZero();
}
BENCHMARK(Mujoco_Forward);

/// Centroidal momentum matrix: MuJoCo has none; the closest is mj_kinematics + mj_comPos + mj_crb + mj_fullM, then
/// the free joint's rows of M moved to the CoM (6 × nv; tests/support/mujoco_model.cpp; checked equal to ours in
/// tests/oracle). Ours also fills I_G and J_com.
void Mujoco_CentroidalMomentumMatrix(benchmark::State& state) {
  MujocoSetup& s = mujoco_setup();
  s.load_state();
  Mat6X<double> A_G(6, s.m->nv);
  for (auto _ : state) {
    s.mujoco.centroidal_momentum_matrix(A_G);
    benchmark::DoNotOptimize(A_G.data());
  }
}
BENCHMARK(Mujoco_CentroidalMomentumMatrix);

/// CoM Jacobian alone: mj_kinematics + mj_comPos + mj_jacSubtreeCom of the base body.
void Mujoco_ComJacobian(benchmark::State& state) {
  MujocoSetup& s = mujoco_setup();
  s.load_state();
  std::vector<mjtNum> jacp(3 * s.m->nv);
  const int base = s.mujoco.body_id(setup().model.body_names[0]);
  for (auto _ : state) {
    mj_kinematics(s.m, s.d);
    mj_comPos(s.m, s.d);
    mj_jacSubtreeCom(s.m, s.d, jacp.data(), base);
    benchmark::DoNotOptimize(jacp.data());
  }
}
BENCHMARK(Mujoco_ComJacobian);
#endif

}  // namespace
}  // namespace aakd

BENCHMARK_MAIN();
