// The report's data: per-frame body placements (forward kinematics in C++), plotted series, envelopes and the
// envelope check, as the JSON the page reads (schema: docs/report.md).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>

#include "models/actuators.hpp"
#include "models/configuration.hpp"
#include "models/dynamics.hpp"
#include "models/error.hpp"
#include "models/yaml.hpp"
#include "validate/report/report_assets.hpp"
#include "validate/report/report_html.hpp"

namespace aakd {
namespace {

using nlohmann::json;

// Rounding of the numbers written into the page: far below what a plot or the replay can show, and it keeps the
// file a few MB at most.
constexpr double kTimeQuantum_s = 1e-5;
constexpr double kPositionQuantum_m = 1e-4;
constexpr double kUnitQuantum = 1e-4;         ///< quaternion components, cone usage (dimensionless)
constexpr double kTorqueQuantum_Nm = 1e-3;
constexpr double kSpeedQuantum_rad_s = 1e-3;
constexpr double kForceQuantum_N = 1e-2;
constexpr double kVoltageQuantum_V = 1e-3;
constexpr double kAngleQuantum_rad = 1e-4;
constexpr double kMomentumQuantum = 1e-4;     ///< N·m·s

/// Below this normal force a contact carries no meaningful friction-cone usage (and counts as not loaded).
constexpr double kLoadedNormalForce_N = 1.0;
/// Points of the sampled torque-speed envelope drawn in each torque-speed plot.
constexpr int kEnvelopeSpeeds = 121;
/// A trajectory's lowest bus voltage gets its own envelope curve when it sags more than this below open circuit.
constexpr double kSagWorthDrawing = 0.01;
constexpr const char* kBusVoltageChannel = "bus/voltage";

double quantize(double x, double quantum) { return std::isfinite(x) ? std::round(x / quantum) * quantum : x; }

/// NaN and ±inf become JSON null (the page leaves a gap).
json number(double x, double quantum) {
  if (!std::isfinite(x)) return nullptr;
  return quantize(x, quantum);
}

/// `count` evenly spread sample indices over [0, n), first and last included.
std::vector<int> pick_samples(int n, int max_count) {
  const int count = std::min(n, std::max(max_count, 2));
  std::vector<int> picked;
  if (n == 1) return {0};
  for (int i = 0; i < count; ++i) {
    picked.push_back(static_cast<int>(std::lround(static_cast<double>(i) * (n - 1) / (count - 1))));
  }
  picked.erase(std::unique(picked.begin(), picked.end()), picked.end());
  return picked;
}

json series(const std::vector<double>& values, const std::vector<int>& picked, double quantum) {
  json out = json::array();
  for (int k : picked) out.push_back(number(values[k], quantum));
  return out;
}

/// Angle sequence made continuous (no 2π jumps), so a flip reads 0 → 2π.
void unwrap(std::vector<double>& angle) {
  for (size_t k = 1; k < angle.size(); ++k) {
    if (!std::isfinite(angle[k]) || !std::isfinite(angle[k - 1])) continue;
    angle[k] -= 2 * std::numbers::pi * std::round((angle[k] - angle[k - 1]) / (2 * std::numbers::pi));
  }
}

struct MotionSpecInfo {
  std::string name;
  std::optional<Terrain> terrain;
};

/// The motion name and terrain of a plan's recorded motion spec (other keys belong to the planner).
MotionSpecInfo read_motion_spec(const ReportTrajectory& rt) {
  MotionSpecInfo info;
  const std::string& text = rt.trajectory.metadata.motion_spec_yaml;
  if (text.empty()) return info;
  const YamlFile spec = parse_yaml_text(text, rt.file + " (its motion_spec_yaml)");
  if (!spec.root.IsMap()) return info;
  YamlMap root(spec.root, spec.path, "");
  if (root.has("name")) info.name = root.require<std::string>("name");
  if (root.has("terrain")) {
    YamlMap section = root.map("terrain");
    info.terrain = parse_terrain(section);
  }
  return info;
}

Vec3d row3(const SampleMatrix& m, int k, int col) { return m.block<1, 3>(k, col).transpose(); }

json vec3(const Vec3d& v, double quantum) {
  return json::array({number(v.x(), quantum), number(v.y(), quantum), number(v.z(), quantum)});
}

json robot_json(const ReportRobot& robot) {
  const Model& model = robot.model;
  json bodies = json::array();
  for (int b = 0; b < model.n_bodies; ++b) bodies.push_back({{"name", model.body_names[b]}, {"parent", model.parent[b]}});
  json visuals = json::array();
  for (const LinkVisual& v : robot.visuals) {
    static constexpr const char* kShapeNames[] = {"box", "sphere", "cylinder"};
    const Eigen::Vector4d q = rotation_to_quaternion(v.R_BV);  // w x y z
    visuals.push_back({{"link", v.link},
                       {"body", v.body},
                       {"shape", kShapeNames[static_cast<int>(v.shape)]},
                       {"size", vec3(v.size, kPositionQuantum_m)},
                       {"p", vec3(v.p_BV, kPositionQuantum_m)},
                       {"quat_xyzw", {q[1], q[2], q[3], q[0]}},
                       {"rgba", {v.rgba[0], v.rgba[1], v.rgba[2], v.rgba[3]}}});
  }
  return {{"name", model.name},
          {"hash", model.hash},
          {"source", model.source},
          {"mass_kg", model.total_mass()},
          {"joints", model.joint_names},
          {"bodies", bodies},
          {"visuals", visuals}};
}

json terrain_json(const Terrain& terrain) {
  json boxes = json::array();
  for (const TerrainBox& b : terrain.boxes) {
    boxes.push_back({{"center", vec3(b.center_W, kPositionQuantum_m)}, {"size", vec3(b.size, kPositionQuantum_m)},
                     {"yaw", b.yaw}});
  }
  return {{"ground_height", terrain.ground_height}, {"friction", terrain.friction}, {"boxes", boxes}};
}

/// Contiguous runs of one phase: [{name, t0, t1}], t1 being the next run's start (or the last sample).
json phase_spans(const Trajectory& traj) {
  json spans = json::array();
  const int n = traj.samples();
  int start = 0;
  for (int k = 1; k <= n; ++k) {
    if (k < n && traj.phase[k] == traj.phase[start]) continue;
    const double t1 = traj.time[std::min(k, n - 1)];
    spans.push_back({{"name", traj.phase_name(start)}, {"t0", traj.time[start]}, {"t1", t1}});
    start = k;
  }
  return spans;
}

/// Per-sample quantities of one trajectory, all samples (the check runs on all of them; plots on a subset).
struct SampleSeries {
  std::vector<double> bus_voltage;                  ///< V; empty when neither logged nor estimable
  std::string bus_voltage_source;                   ///< "logged" / "estimated"
  std::vector<std::vector<double>> tau_min, tau_max;  ///< per joint, N·m; empty without actuators or rates
  std::vector<double> roll, pitch, yaw;             ///< unwrapped, rad
  std::vector<std::array<double, 3>> k_G;           ///< N·m·s; empty when neither logged nor computable
  std::vector<std::vector<double>> normal_force, cone_usage;  ///< per contact; empty without forces
};

/// Indices of the model joints in the actuator model (its order is the actuator file's).
std::vector<size_t> actuator_indices(const Model& model, const JointActuatorModel& actuators) {
  std::vector<size_t> index;
  for (const std::string& joint : model.joint_names) index.push_back(actuators.index_of(joint));
  return index;
}

SampleSeries compute_series(const ReportTrajectory& rt, const ReportRobot& robot, const Terrain& terrain,
                            const ReportOptions& options, Data<double>& data) {
  const Trajectory& traj = rt.trajectory;
  const Model& model = robot.model;
  const ChannelSet ch = traj.channels();
  const int n = traj.samples();
  const int nj = traj.n_joints();
  SampleSeries s;

  // Bus voltage: logged, or estimated from the battery model with P = Σ q̇τ/η.
  const auto& extras = traj.metadata.extra_channels;
  const auto logged = std::find_if(extras.begin(), extras.end(),
                                   [](const ExtraChannel& c) { return c.name == kBusVoltageChannel; });
  std::vector<size_t> act;
  if (robot.actuators) act = actuator_indices(model, *robot.actuators);
  if (logged != extras.end()) {
    const Eigen::VectorXd v = traj.extra.col(logged - extras.begin());
    s.bus_voltage.assign(v.data(), v.data() + n);
    s.bus_voltage_source = "logged";
  } else if (robot.actuators && ch.v && ch.tau) {
    std::vector<double> qd(robot.actuators->size(), 0.0), tau(robot.actuators->size(), 0.0);
    for (int k = 0; k < n; ++k) {
      for (int j = 0; j < nj; ++j) {
        qd[act[j]] = traj.v(k, Model::v_index(j));
        tau[act[j]] = traj.tau(k, j);
      }
      s.bus_voltage.push_back(robot.actuators->bus_voltage(qd, tau, options.drivetrain_efficiency).voltage_V);
    }
    s.bus_voltage_source = "estimated";
  }

  // Envelope over time: the admissible torque at each sample's speed and bus voltage.
  if (robot.actuators && ch.v) {
    const double nominal = robot.actuators->battery().open_circuit_voltage_V;
    s.tau_min.assign(nj, std::vector<double>(n));
    s.tau_max.assign(nj, std::vector<double>(n));
    for (int k = 0; k < n; ++k) {
      const double bus = s.bus_voltage.empty() ? nominal : s.bus_voltage[k];
      for (int j = 0; j < nj; ++j) {
        const TorqueInterval limits = robot.actuators->torque_limits(act[j], traj.v(k, Model::v_index(j)), bus);
        s.tau_min[j][k] = limits.min;
        s.tau_max[j][k] = limits.max;
      }
    }
  }

  // Base orientation as the angle of one body axis in one world plane, unwrapped: exact for rotation about a single
  // world axis (flips, spins), and never singular, unlike Z-Y-X angles at pitch ±90°.
  for (int k = 0; k < n; ++k) {
    const Mat3d R_WB = quaternion_to_rotation<double>(traj.q(k, 3), traj.q(k, 4), traj.q(k, 5), traj.q(k, 6));
    s.roll.push_back(std::atan2(R_WB(2, 1), R_WB(2, 2)));
    s.pitch.push_back(std::atan2(-R_WB(2, 0), R_WB(0, 0)));
    s.yaw.push_back(std::atan2(R_WB(1, 0), R_WB(0, 0)));
  }
  unwrap(s.roll);
  unwrap(s.pitch);
  unwrap(s.yaw);

  // Centroidal angular momentum: logged or planned, else computed from q and v.
  if (ch.h_G) {
    for (int k = 0; k < n; ++k) s.k_G.push_back({traj.h_G(k, 0), traj.h_G(k, 1), traj.h_G(k, 2)});
  } else if (ch.v) {
    for (int k = 0; k < n; ++k) {
      centroidal_dynamics(model, data, Eigen::VectorXd(traj.q.row(k).transpose()),
                          Eigen::VectorXd(traj.v.row(k).transpose()));
      s.k_G.push_back({data.h_G[0], data.h_G[1], data.h_G[2]});
    }
  }

  // Contact forces: normal force and friction-cone usage |f_t| / (μ f_n) against the surface under the point.
  if (ch.contact_f_W && ch.contact_p_W) {
    const int nc = traj.n_contacts();
    s.normal_force.assign(nc, std::vector<double>(n));
    s.cone_usage.assign(nc, std::vector<double>(n));
    for (int c = 0; c < nc; ++c) {
      for (int k = 0; k < n; ++k) {
        const Vec3d p = row3(traj.contact_p_W, k, 3 * c);
        const Vec3d f = row3(traj.contact_f_W, k, 3 * c);
        const Vec3d normal = terrain.surface_normal_at(p.x(), p.y());
        const double fn = f.dot(normal);
        s.normal_force[c][k] = fn;
        s.cone_usage[c][k] = fn > kLoadedNormalForce_N ? (f - fn * normal).norm() / (terrain.friction * fn) : NAN;
      }
    }
  }
  return s;
}

/// Replay frames: body placements [x y z qx qy qz qw] per body, CoM, contact points and forces.
json frames_json(const ReportTrajectory& rt, const ReportRobot& robot, const ReportOptions& options,
                 Data<double>& data) {
  const Trajectory& traj = rt.trajectory;
  const Model& model = robot.model;
  const ChannelSet ch = traj.channels();
  std::vector<int> contact_model;
  for (const std::string& name : traj.metadata.contact_names) contact_model.push_back(model.contact_index(name));

  json t = json::array(), bodies = json::array(), com = json::array(), contacts = json::array(),
       forces = json::array(), active = json::array();
  for (int k : pick_samples(traj.samples(), options.max_replay_frames)) {
    const Eigen::VectorXd q = traj.q.row(k).transpose();
    forward_kinematics(model, data, q);
    t.push_back(quantize(traj.time[k], kTimeQuantum_s));
    json placements = json::array();
    for (int b = 0; b < model.n_bodies; ++b) {
      const Transform<double>& X = data.X_world[b];  // E = R_BW, r = p_WB
      const Eigen::Vector4d quat = rotation_to_quaternion(X.E.transpose());  // w x y z of R_WB
      for (int i = 0; i < 3; ++i) placements.push_back(quantize(X.r[i], kPositionQuantum_m));
      for (int i : {1, 2, 3, 0}) placements.push_back(quantize(quat[i], kUnitQuantum));
    }
    bodies.push_back(std::move(placements));
    com.push_back(vec3(ch.com_p_W ? row3(traj.com_p_W, k, 0) : Vec3d(center_of_mass(model, data, q)),
                       kPositionQuantum_m));
    json points = json::array(), f = json::array(), on = json::array();
    for (int c = 0; c < traj.n_contacts(); ++c) {
      Vec3d p = Vec3d::Constant(NAN);
      if (ch.contact_p_W) {
        p = row3(traj.contact_p_W, k, 3 * c);
      } else if (contact_model[c] >= 0) {
        const ContactPoint& cp = model.contacts[contact_model[c]];
        p = point_position(data, cp.body, cp.p_B);
      }
      points.push_back(vec3(p, kPositionQuantum_m));
      if (ch.contact_f_W) f.push_back(vec3(row3(traj.contact_f_W, k, 3 * c), kForceQuantum_N));
      if (ch.contact_active) on.push_back(traj.contact_active(k, c));
    }
    contacts.push_back(std::move(points));
    if (ch.contact_f_W) forces.push_back(std::move(f));
    if (ch.contact_active) active.push_back(std::move(on));
  }
  json out = {{"t", t}, {"bodies", bodies}, {"com", com}, {"contacts", contacts}};
  if (ch.contact_f_W) out["forces"] = forces;
  if (ch.contact_active) out["active"] = active;
  return out;
}

/// The report's own envelope check over every sample: per joint peak |τ|, smallest margin to the envelope and
/// samples outside it; lowest bus voltage; highest friction-cone usage.
json check_json(const Trajectory& traj, const SampleSeries& s) {
  json joints = json::array();
  int total_violations = 0;
  double worst_margin = INFINITY;
  std::string worst_joint;
  if (traj.channels().tau) {
    for (int j = 0; j < traj.n_joints(); ++j) {
      double peak = 0, margin = INFINITY, margin_time = traj.time[0];
      int violations = 0;
      for (int k = 0; k < traj.samples(); ++k) {
        const double tau = traj.tau(k, j);
        if (!std::isfinite(tau)) continue;
        peak = std::max(peak, std::abs(tau));
        if (s.tau_max.empty()) continue;
        const double m = std::min(s.tau_max[j][k] - tau, tau - s.tau_min[j][k]);
        if (m < 0) ++violations;
        if (m < margin) {
          margin = m;
          margin_time = traj.time[k];
        }
      }
      total_violations += violations;
      if (margin < worst_margin) {
        worst_margin = margin;
        worst_joint = traj.metadata.joint_names[j];
      }
      joints.push_back({{"joint", traj.metadata.joint_names[j]},
                        {"peak_abs_tau_Nm", number(peak, kTorqueQuantum_Nm)},
                        {"min_margin_Nm", number(margin, kTorqueQuantum_Nm)},
                        {"min_margin_time_s", margin_time},
                        {"samples_outside", violations}});
    }
  }
  json out = {{"joints", joints}};
  out["has_envelope"] = !s.tau_max.empty() && traj.channels().tau;
  out["samples_outside_envelope"] = total_violations;
  out["worst_margin_Nm"] = number(worst_margin, kTorqueQuantum_Nm);
  out["worst_joint"] = worst_joint;
  if (!s.bus_voltage.empty()) {
    out["min_bus_voltage_V"] = number(*std::min_element(s.bus_voltage.begin(), s.bus_voltage.end()), kVoltageQuantum_V);
  }
  double peak_cone = 0;
  for (const auto& usage : s.cone_usage) {
    for (double u : usage) {
      if (std::isfinite(u)) peak_cone = std::max(peak_cone, u);
    }
  }
  if (!s.cone_usage.empty()) out["peak_cone_usage"] = number(peak_cone, kUnitQuantum);
  return out;
}

/// The torque-speed envelope of each joint at the open-circuit voltage and at the trajectory's lowest bus voltage.
json envelopes_json(const ReportRobot& robot, const SampleSeries& s) {
  json out = json::array();
  if (!robot.actuators) return out;
  const JointActuatorModel& actuators = *robot.actuators;
  const double nominal = actuators.battery().open_circuit_voltage_V;
  std::vector<double> voltages = {nominal};
  if (!s.bus_voltage.empty()) {
    const double low = *std::min_element(s.bus_voltage.begin(), s.bus_voltage.end());
    if (std::isfinite(low) && low < nominal * (1 - kSagWorthDrawing)) voltages.push_back(low);
  }
  const std::vector<size_t> act = actuator_indices(robot.model, actuators);
  for (size_t j = 0; j < act.size(); ++j) {
    json curves = json::array();
    const double w_max = actuators.no_load_speed(act[j], nominal);
    std::vector<double> speeds(kEnvelopeSpeeds);
    for (int i = 0; i < kEnvelopeSpeeds; ++i) speeds[i] = w_max * (2.0 * i / (kEnvelopeSpeeds - 1) - 1);
    for (double bus : voltages) {
      const SampledEnvelope env = actuators.envelope(act[j], bus, speeds);
      json speed = json::array(), lo = json::array(), hi = json::array();
      for (size_t i = 0; i < env.speed.size(); ++i) {
        speed.push_back(quantize(env.speed[i], kSpeedQuantum_rad_s));
        lo.push_back(number(env.min_torque[i], kTorqueQuantum_Nm));
        hi.push_back(number(env.max_torque[i], kTorqueQuantum_Nm));
      }
      curves.push_back({{"bus_voltage_V", quantize(bus, kVoltageQuantum_V)}, {"speed", speed}, {"min", lo}, {"max", hi}});
    }
    out.push_back({{"joint", robot.model.joint_names[j]}, {"curves", curves}});
  }
  return out;
}

json series_json(const Trajectory& traj, const SampleSeries& s, const ReportOptions& options) {
  const ChannelSet ch = traj.channels();
  const std::vector<int> picked = pick_samples(traj.samples(), options.max_plot_points);
  auto column = [&](const auto& matrix, int col) {
    std::vector<double> v(traj.samples());
    for (int k = 0; k < traj.samples(); ++k) v[k] = matrix(k, col);
    return v;
  };
  json out;
  json t = json::array();
  for (int k : picked) t.push_back(quantize(traj.time[k], kTimeQuantum_s));
  out["t"] = t;
  if (ch.tau) {
    json tau = json::array();
    for (int j = 0; j < traj.n_joints(); ++j) tau.push_back(series(column(traj.tau, j), picked, kTorqueQuantum_Nm));
    out["tau"] = tau;
  }
  if (ch.v) {
    json qd = json::array();
    for (int j = 0; j < traj.n_joints(); ++j) {
      qd.push_back(series(column(traj.v, Model::v_index(j)), picked, kSpeedQuantum_rad_s));
    }
    out["qd"] = qd;
  }
  if (!s.tau_max.empty()) {
    json lo = json::array(), hi = json::array();
    for (size_t j = 0; j < s.tau_max.size(); ++j) {
      lo.push_back(series(s.tau_min[j], picked, kTorqueQuantum_Nm));
      hi.push_back(series(s.tau_max[j], picked, kTorqueQuantum_Nm));
    }
    out["tau_min"] = lo;
    out["tau_max"] = hi;
  }
  if (ch.com_p_W) {
    out["com"] = json::array();
    for (int i = 0; i < 3; ++i) out["com"].push_back(series(column(traj.com_p_W, i), picked, kPositionQuantum_m));
  }
  out["orientation"] = {{"roll", series(s.roll, picked, kAngleQuantum_rad)},
                        {"pitch", series(s.pitch, picked, kAngleQuantum_rad)},
                        {"yaw", series(s.yaw, picked, kAngleQuantum_rad)}};
  if (!s.k_G.empty()) {
    out["k_G"] = json::array();
    for (int i = 0; i < 3; ++i) {
      std::vector<double> v(traj.samples());
      for (int k = 0; k < traj.samples(); ++k) v[k] = s.k_G[k][i];
      out["k_G"].push_back(series(v, picked, kMomentumQuantum));
    }
  }
  if (!s.normal_force.empty()) {
    json fn = json::array(), cone = json::array();
    for (size_t c = 0; c < s.normal_force.size(); ++c) {
      fn.push_back(series(s.normal_force[c], picked, kForceQuantum_N));
      cone.push_back(series(s.cone_usage[c], picked, kUnitQuantum));
    }
    out["normal_force"] = fn;
    out["cone_usage"] = cone;
  }
  if (!s.bus_voltage.empty()) {
    out["bus_voltage"] = series(s.bus_voltage, picked, kVoltageQuantum_V);
    out["bus_voltage_source"] = s.bus_voltage_source;
  }
  return out;
}

json trajectory_json(const ReportTrajectory& rt, const std::string& motion, const ReportRobot& robot,
                     const Terrain& terrain, const ReportOptions& options, Data<double>& data) {
  const Trajectory& traj = rt.trajectory;
  const TrajectoryMetadata& m = traj.metadata;
  const SampleSeries s = compute_series(rt, robot, terrain, options, data);
  json statistics = json::object();
  for (const auto& [name, value] : m.solver_statistics) statistics[name] = value;
  return {{"label", rt.label},
          {"file", rt.file},
          {"kind", to_string(m.kind)},
          {"complete", m.complete},
          {"producer", m.producer},
          {"created_utc", m.created_utc},
          {"motion", motion},
          {"solver", {{"status", m.solver_status}, {"statistics", statistics}}},
          {"notes", m.notes},
          {"samples", traj.samples()},
          {"t0", traj.time[0]},
          {"t1", traj.time[traj.samples() - 1]},
          {"contacts", m.contact_names},
          {"phase_spans", phase_spans(traj)},
          {"frames", frames_json(rt, robot, options, data)},
          {"series", series_json(traj, s, options)},
          {"envelopes", envelopes_json(robot, s)},
          {"check", check_json(traj, s)}};
}

}  // namespace

std::string report_data_json(std::span<const ReportTrajectory> trajectories, const ReportRobot& robot,
                             const ReportOptions& options) {
  AAKD_DEMAND(!trajectories.empty(), "report_data_json: no trajectories");
  for (const ReportTrajectory& rt : trajectories) {
    if (rt.trajectory.samples() == 0) {
      throw InputError(rt.file + ": the trajectory has no samples: there is nothing to show");
    }
    check_consistent(rt.trajectory, rt.file);
    check_robot(rt.trajectory.metadata, robot.model, rt.file);
  }
  // The terrain: given, else the first motion spec that describes one, else the default flat floor.
  Terrain terrain;
  std::string motion;
  bool terrain_found = false;
  if (options.terrain) {
    terrain = *options.terrain;
    terrain_found = true;
  }
  std::vector<MotionSpecInfo> specs;
  for (const ReportTrajectory& rt : trajectories) {
    specs.push_back(read_motion_spec(rt));
    if (motion.empty()) motion = specs.back().name;
    if (!terrain_found && specs.back().terrain) {
      terrain = *specs.back().terrain;
      terrain_found = true;
    }
  }

  Data<double> data(robot.model);
  json traj = json::array();
  for (size_t i = 0; i < trajectories.size(); ++i) {
    traj.push_back(trajectory_json(trajectories[i], specs[i].name, robot, terrain, options, data));
  }

  json libraries = json::array();
  for (const report_assets::EmbeddedLibrary& lib : report_assets::libraries()) {
    libraries.push_back({{"name", lib.name}, {"package", lib.package}, {"version", lib.version},
                         {"license", lib.license}});
  }
  json validation = json::array();
  for (const auto& [name, value] : options.validation) validation.push_back({name, value});

  const std::string title =
      !options.title.empty() ? options.title : (motion.empty() ? "trajectory" : motion) + " · " + robot.model.name;
  const json out = {{"format", "aakd-report"},
                    {"version", 1},
                    {"title", title},
                    {"motion", motion},
                    {"generator", options.generator},
                    {"robot", robot_json(robot)},
                    {"terrain", terrain_json(terrain)},
                    {"validation", validation},
                    {"libraries", libraries},
                    {"trajectories", traj}};
  return out.dump();
}

}  // namespace aakd
