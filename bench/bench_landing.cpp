// WBIC tick and landing-MPC solve on the MIT Humanoid at a touchdown-like state (targets: WBIC ≤ 100 µs median,
// MPC ≤ 1 ms median; DESIGN.md). Run: build-bench/bench/bench_landing --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <random>

#include "executor/landing/landing_mpc.hpp"
#include "executor/landing/wbic.hpp"
#include "models/urdf_loader.hpp"

namespace aakd {
namespace {

const Model& humanoid() {
  static const Model model = load_model(std::string(AAKD_SOURCE_DIR) + "/models/robots/mit_humanoid.urdf");
  return model;
}

/// The landing posture on the ground, moving (touchdown: falling, pitching, joints flexing).
void touchdown_state(const Model& model, VecXd& q, VecXd& v) {
  q = neutral_configuration(model);
  for (const char* side : {"right", "left"}) {
    const std::string s(side);
    q[Model::q_index(model.joint_index(s + "_hip_pitch"))] = -0.5;
    q[Model::q_index(model.joint_index(s + "_knee"))] = 1.0;
    q[Model::q_index(model.joint_index(s + "_ankle"))] = -0.5;
  }
  Data<double> data(model);
  forward_kinematics(model, data, q);
  double lowest = 1e9;
  for (int c : model.foot_contacts()) {
    lowest = std::min(lowest, point_position(data, model.contacts[c].body, model.contacts[c].p_B).z());
  }
  q[2] = -lowest;
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 0.5);
  v = VecXd::Zero(model.nv);
  for (int i = 0; i < model.nv; ++i) v[i] = n(rng);
  v[5] = -1.5;
}

void BM_WbicTick(benchmark::State& state) {
  const Model& model = humanoid();
  VecXd q, v;
  touchdown_state(model, q, v);
  Wbic wbic(model);
  WbicCommand cmd;
  cmd.contacts = model.foot_contacts();
  cmd.f_des_W = Mat3X<double>::Zero(3, static_cast<int>(cmd.contacts.size()));
  cmd.f_des_W.row(2).setConstant(150);
  cmd.f_des_W.row(0).setConstant(20);
  cmd.R_WB_des = so3_exp<double>(Vec3d(0, 0.1, 0));
  cmd.omega_W_des = Vec3d(0, 0.5, 0);
  cmd.track_centroidal = true;
  cmd.centroidal_omega_W_des = Vec3d(0, 0.3, 0);
  cmd.q_joint_des = q.tail(model.n_joints);
  // Argument 1: the legs' torques bounded in the QP (the landing controller's default), at the rated torques.
  if (state.range(0) == 1) {
    cmd.tau_max.resize(model.n_joints);
    for (int j = 0; j < model.n_joints; ++j) cmd.tau_max[j] = model.limits[j].effort;
    cmd.tau_min = -cmd.tau_max;
  }
  int failures = 0, bounded = 0;
  for (auto _ : state) {
    const WbicOutput& out = wbic.compute(q, v, cmd);
    failures += out.solved() ? 0 : 1;
    bounded += out.torque_bounded ? 1 : 0;
    benchmark::DoNotOptimize(out.tau_ff.data());
  }
  state.counters["qp_failures"] = failures;
  state.counters["torque_bounded"] = benchmark::Counter(bounded, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_WbicTick)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_LandingMpcSolve(benchmark::State& state) {
  const Model& model = humanoid();
  VecXd q, v;
  touchdown_state(model, q, v);
  Data<double> data(model);
  centroidal_dynamics(model, data, q, v);
  forward_kinematics(model, data, q);
  LandingMpc mpc(model.total_mass(), static_cast<int>(model.foot_contacts().size()));
  LandingMpcInput in;
  in.inertia_W = data.I_G.topLeftCorner<3, 3>();
  for (int c : model.foot_contacts()) in.contact_p_W.push_back(point_position(data, model.contacts[c].body, model.contacts[c].p_B));
  in.in_contact.assign(in.contact_p_W.size(), true);
  in.x0.segment<3>(3) = data.com;
  in.x0.segment<3>(6) = Vec3d(0.2, 1.5, 0.1);     // still rotating from the flip
  in.x0.segment<3>(9) = Vec3d(0.4, 0.0, -2.0);    // falling
  in.reference = landing_reference(in.contact_p_W, data.com.z(), Vec3d(0, 0.3, 0), mpc.settings());
  int failures = 0;
  for (auto _ : state) {
    const MpcQpSolution& sol = mpc.solve(in);
    failures += sol.solved() ? 0 : 1;
    benchmark::DoNotOptimize(sol.forces.data());
  }
  state.counters["qp_failures"] = failures;
  state.counters["qp_iterations"] = mpc.solution().iterations;
}
BENCHMARK(BM_LandingMpcSolve)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace aakd
