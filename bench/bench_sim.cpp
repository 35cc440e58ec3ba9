// Simulator throughput on the shipped humanoid (models/robots/mit_humanoid.urdf, 16 joints, rotors on) at 1 kHz:
// standing (joint PD holding the neutral pose, the 4 foot contacts loaded), standing on 8 foot contacts (the same
// robot with two more points per foot, as the benchmark asks) and flying (no contact), with every actuator
// effect on (envelope, droop, friction, stops). Beside it, MuJoCo 2.2.2's mj_step on the same URDF in the same
// binary: flying with constraints off, standing on a plane with a sphere at each of our contact points, elliptic
// friction cones, the same 1 ms step and the same PD law applied as qfrc_applied. Results in docs/simulator.md and
// docs/benchmarks.md. Counter "x_realtime" is simulated seconds per wall second.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <regex>

#include "executor/sim/simulator.hpp"
#include "models/dynamics.hpp"
#include "models/io.hpp"
#include "models/urdf_loader.hpp"

#ifdef AAKD_BENCH_WITH_MUJOCO
#include <mujoco/mujoco.h>
#include <unistd.h>

#include "tests/support/mujoco_model.hpp"
#endif

namespace aakd {
namespace {

constexpr double kTimeStep_s = 1e-3;
constexpr double kHoldKp = 200;   ///< N·m/rad: the PD that holds the standing pose
constexpr double kHoldKd = 4;     ///< N·m·s/rad
constexpr int kSettleSteps = 1000;  ///< 1 s to land and settle before timing
constexpr double kFootClearance_m = 0.002;
constexpr double kFlightHeight_m = 100;
/// Flights restart from the top every so many steps (untimed), so that the robot never reaches the floor.
constexpr int kResetSteps = 500;
/// MuJoCo's standing robot restarts from its settled state (with its solver warm start) this often: its soft
/// contacts let the PD-held neutral pose tip over in pitch within a second or two (ours stays upright indefinitely).
constexpr int kMujocoStandingResetSteps = 200;
/// The 8-contact feet: two extra points per foot halfway between toe and heel, this far to either side of the sole's
/// centre line (foot y axis), at the sole's height.
constexpr double kSoleHalfWidth_m = 0.03;

const std::string& urdf_path() {
  static const std::string path = std::string(AAKD_SOURCE_DIR) + "/models/robots/mit_humanoid.urdf";
  return path;
}

/// The model with two more foot points per foot (kSoleHalfWidth_m), after the existing foot contacts.
Model with_eight_foot_contacts(Model model) {
  std::vector<ContactPoint> sides;
  for (int toe : model.foot_contacts()) {
    for (int heel : model.foot_contacts()) {
      const ContactPoint& a = model.contacts[toe];
      const ContactPoint& b = model.contacts[heel];
      if (a.foot != b.foot || a.p_B.x() <= b.p_B.x()) continue;  // one (toe, heel) pair per foot
      for (const double side : {-1.0, 1.0}) {
        ContactPoint c = a;
        c.name = a.foot + (side > 0 ? "_sole_left" : "_sole_right");
        c.p_B = 0.5 * (a.p_B + b.p_B) + Vec3d(0, side * kSoleHalfWidth_m, 0);
        sides.push_back(c);
      }
    }
  }
  const auto first_collision = std::find_if(model.contacts.begin(), model.contacts.end(),
                                            [](const ContactPoint& c) { return c.role != ContactRole::Foot; });
  model.contacts.insert(first_collision, sides.begin(), sides.end());
  return model;
}

struct Setup {
  Model model = load_model(urdf_path());
  Model model8 = with_eight_foot_contacts(model);
  ActuatorSet actuators = load_actuator_file(default_actuator_file(urdf_path()));
  VecXd q_standing;
  std::vector<JointCommand> hold;
  Setup() {
    Data<double> data(model);
    q_standing = neutral_configuration(model);
    forward_kinematics(model, data, q_standing);
    double lowest = 1e9;
    for (int c : model.foot_contacts()) {
      lowest = std::min(lowest, point_position(data, model.contacts[c].body, model.contacts[c].p_B).z());
    }
    q_standing[2] = -lowest + kFootClearance_m;
    hold.resize(model.n_joints);
    for (int j = 0; j < model.n_joints; ++j) hold[j] = {0, q_standing[Model::q_index(j)], 0, kHoldKp, kHoldKd};
  }
};

const Setup& setup() {
  static const Setup s;
  return s;
}

void report_rate(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations());
  state.counters["x_realtime"] = benchmark::Counter(static_cast<double>(state.iterations()) * kTimeStep_s,
                                                    benchmark::Counter::kIsRate);
}

void run_ours(benchmark::State& state, bool flying, const Model& model) {
  const Setup& s = setup();
  SimConfig config;
  config.time_step_s = kTimeStep_s;
  Simulator sim(model, s.actuators, config);
  VecXd q = s.q_standing;
  if (flying) q[2] += kFlightHeight_m;
  const VecXd v0 = VecXd::Zero(model.nv);
  sim.reset(q, v0);
  for (int k = 0; k < kSettleSteps && !flying; ++k) sim.step(s.hold);
  const VecXd q_start = sim.q(), v_start = sim.v();
  long long steps = 0, sweeps = 0;
  for (auto _ : state) {
    if (flying && steps % kResetSteps == 0) {
      state.PauseTiming();
      sim.reset(q_start, v_start);
      state.ResumeTiming();
    }
    sim.step(s.hold);
    sweeps += sim.report().solver.iterations;
    ++steps;
    benchmark::DoNotOptimize(sim.q().data());
  }
  state.counters["active_contacts"] = sim.report().active_contacts;
  state.counters["rows"] = sim.report().constraint_rows;
  state.counters["pgs_sweeps"] = static_cast<double>(sweeps) / std::max(1LL, steps);
  report_rate(state);
}

void BM_OursStanding(benchmark::State& state) { run_ours(state, false, setup().model); }
void BM_OursStanding8(benchmark::State& state) { run_ours(state, false, setup().model8); }
void BM_OursFlying(benchmark::State& state) { run_ours(state, true, setup().model); }
BENCHMARK(BM_OursStanding);
BENCHMARK(BM_OursStanding8);
BENCHMARK(BM_OursFlying);

#ifdef AAKD_BENCH_WITH_MUJOCO

/// Adds a floor plane and a sphere at each of our contact points to the MJCF MuJoCo saved from the URDF: in the
/// point's own (URDF link) body, or for a point that is no link (the extra sole points) in its body at p_B.
std::string with_floor_and_contact_spheres(std::string xml, const Model& model) {
  const std::string floor =
      "<geom name=\"floor\" type=\"plane\" size=\"0 0 1\" contype=\"1\" conaffinity=\"0\" friction=\"0.8 0 0\"/>";
  xml.insert(xml.find('>', xml.find("<worldbody")) + 1, floor);
  auto sphere = [](const Vec3d& p) {
    return "<geom type=\"sphere\" size=\"0.005\" pos=\"" + std::to_string(p.x()) + " " + std::to_string(p.y()) + " " +
           std::to_string(p.z()) + "\" mass=\"0\" contype=\"0\" conaffinity=\"1\"/>";
  };
  auto add_to_body = [&](const std::string& name, const std::string& geom) {
    const std::regex body("<body name=\"" + name + "\"([^>]*?)(/?)>");
    std::smatch m;
    if (!std::regex_search(xml, m, body)) return false;
    const std::string replacement = "<body name=\"" + name + "\"" + m[1].str() + ">" + geom +
                                    (m[2].str() == "/" ? "</body>" : "");
    xml.replace(m.position(0), m.length(0), replacement);
    return true;
  };
  for (const ContactPoint& c : model.contacts) {
    if (!add_to_body(c.name, sphere(Vec3d::Zero()))) add_to_body(model.body_names[c.body], sphere(c.p_B));
  }
  return xml;
}

struct MujocoSim {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int base_q = 0;
  std::vector<int> qpos, dof;
  std::vector<double> q_hold;
  ~MujocoSim() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
  void pd() {
    for (std::size_t j = 0; j < qpos.size(); ++j) {
      d->qfrc_applied[dof[j]] = kHoldKp * (q_hold[j] - d->qpos[qpos[j]]) - kHoldKd * d->qvel[dof[j]];
    }
  }
};

/// `contacts`: a floor and a sphere at each contact point of `contact_model`, constraints on; otherwise the oracle's
/// model (constraints off).
void load_mujoco(MujocoSim& sim, bool contacts, const Model& contact_model, std::string& error) {
  const Setup& s = setup();
  const Model model = testing::without_rotors(s.model);
  testing::MujocoModel base(model, urdf_path());
  const std::string dir = std::filesystem::temp_directory_path().string() + "/aakd_bench_sim_" +
                          std::to_string(::getpid());
  char message[1000] = "";
  if (!mj_saveLastXML((dir + "_saved.xml").c_str(), base.mj_model(), message, sizeof message)) {
    error = std::string("mj_saveLastXML: ") + message;
    return;
  }
  std::string xml = read_text_file(dir + "_saved.xml");
  std::filesystem::remove(dir + "_saved.xml");
  if (contacts) xml = with_floor_and_contact_spheres(xml, contact_model);
  write_file_atomically(dir + ".xml", xml);
  sim.m = mj_loadXML((dir + ".xml").c_str(), nullptr, message, sizeof message);
  std::filesystem::remove(dir + ".xml");
  if (!sim.m) {
    error = std::string("mj_loadXML: ") + message;
    return;
  }
  sim.m->opt.timestep = kTimeStep_s;
  sim.m->opt.integrator = mjINT_EULER;
  sim.m->opt.cone = mjCONE_ELLIPTIC;
  sim.m->opt.disableflags = contacts ? 0 : (mjDSBL_CONSTRAINT | mjDSBL_PASSIVE);
  sim.d = mj_makeData(sim.m);
  const int free_joint = mj_name2id(sim.m, mjOBJ_JOINT, "aakd_floating_base");
  if (free_joint < 0) {
    error = "MuJoCo model lost the floating joint";
    return;
  }
  const int base_q = sim.base_q = sim.m->jnt_qposadr[free_joint];
  for (int i = 0; i < 7; ++i) sim.d->qpos[base_q + i] = s.q_standing[i];
  for (int j = 0; j < s.model.n_joints; ++j) {
    const int id = mj_name2id(sim.m, mjOBJ_JOINT, s.model.joint_names[j].c_str());
    if (id < 0) {
      error = "MuJoCo model has no joint " + s.model.joint_names[j];
      return;
    }
    sim.qpos.push_back(sim.m->jnt_qposadr[id]);
    sim.dof.push_back(sim.m->jnt_dofadr[id]);
    // MuJoCo's nearest rotor model: the reflected rotor inertia N² I_rotor as armature (no gyroscopic coupling).
    const JointDrive& drive = s.model.drive[j];
    sim.m->dof_armature[sim.dof.back()] = drive.gear_ratio * drive.gear_ratio * drive.rotor_inertia_spin;
    sim.q_hold.push_back(s.q_standing[Model::q_index(j)]);
    sim.d->qpos[sim.qpos.back()] = sim.q_hold.back();
  }
  if (!contacts) sim.d->qpos[base_q + 2] += kFlightHeight_m;
}

void run_mujoco(benchmark::State& state, bool contacts, const Model& contact_model) {
  MujocoSim sim;
  std::string error;
  load_mujoco(sim, contacts, contact_model, error);
  if (!error.empty()) {
    state.SkipWithError(error.c_str());
    return;
  }
  for (int k = 0; k < kSettleSteps && contacts; ++k) {
    sim.pd();
    mj_step(sim.m, sim.d);
  }
  const std::vector<double> qpos_start(sim.d->qpos, sim.d->qpos + sim.m->nq);
  const std::vector<double> qvel_start(sim.d->qvel, sim.d->qvel + sim.m->nv);
  const std::vector<double> warm_start(sim.d->qacc_warmstart, sim.d->qacc_warmstart + sim.m->nv);
  const int reset_every = contacts ? kMujocoStandingResetSteps : kResetSteps;
  long long steps = 0, contacts_seen = 0;
  for (auto _ : state) {
    if (steps % reset_every == 0) {
      state.PauseTiming();
      mj_resetData(sim.m, sim.d);
      std::copy(qpos_start.begin(), qpos_start.end(), sim.d->qpos);
      std::copy(qvel_start.begin(), qvel_start.end(), sim.d->qvel);
      std::copy(warm_start.begin(), warm_start.end(), sim.d->qacc_warmstart);
      state.ResumeTiming();
    }
    sim.pd();
    mj_step(sim.m, sim.d);
    contacts_seen += sim.d->ncon;
    ++steps;
  }
  state.counters["active_contacts"] = static_cast<double>(contacts_seen) / std::max(1LL, steps);
  state.counters["base_z"] = sim.d->qpos[sim.base_q + 2];
  report_rate(state);
}

void BM_MujocoStanding(benchmark::State& state) { run_mujoco(state, true, setup().model); }
void BM_MujocoStanding8(benchmark::State& state) { run_mujoco(state, true, setup().model8); }
void BM_MujocoFlying(benchmark::State& state) { run_mujoco(state, false, setup().model); }
BENCHMARK(BM_MujocoStanding);
BENCHMARK(BM_MujocoStanding8);
BENCHMARK(BM_MujocoFlying);

#endif

}  // namespace
}  // namespace aakd

BENCHMARK_MAIN();
