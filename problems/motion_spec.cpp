#include "problems/motion_spec.hpp"

#include <cmath>

#include "models/error.hpp"
#include "models/io.hpp"
#include "models/yaml.hpp"

namespace aakd {

namespace {

constexpr const char* kMotionFormat = "aakd-motion/1";
constexpr double kDegToRad = M_PI / 180.0;
/// Knot spacing accepted (s): below 5 ms the NLP grows without benefit, above 0.1 s a flip is not resolved.
constexpr double kMinKnotDt_s = 0.005;
constexpr double kMaxKnotDt_s = 0.1;
constexpr double kAxisTolerance = 1e-9;  ///< a unit axis this close to the y axis counts as on it

double positive(YamlMap& m, const std::string& key, double fallback) {
  const double value = m.get(key, fallback);
  if (!(value > 0)) throw InputError(m.where(key) + "expected a positive number, got " + std::to_string(value));
  return value;
}

template <int N>
Eigen::Matrix<double, N, 1> fixed_vector(YamlMap& m, const std::string& key, const Eigen::Matrix<double, N, 1>& d) {
  if (!m.has(key)) return d;
  const std::vector<double> values = m.get<std::vector<double>>(key, {});
  if (static_cast<int>(values.size()) != N) {
    throw InputError(m.where(key) + "expected " + std::to_string(N) + " numbers, got " +
                     std::to_string(values.size()));
  }
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = values[i];
  return out;
}

std::map<std::string, double> posture(YamlMap& parent, const std::string& key) {
  std::map<std::string, double> out;
  if (!parent.has(key)) return out;
  YamlMap m = parent.map(key);
  for (const std::string& joint : m.keys()) out[joint] = m.require<double>(joint);
  m.finish();
  return out;
}

}  // namespace

const char* to_string(PlannerKind kind) { return kind == PlannerKind::KD ? "kd" : "aakd"; }

double MotionSpec::total_duration() const {
  double t = 0;
  for (const auto& p : phases) t += p.duration_s;
  return t;
}

int MotionSpec::num_knots() const { return static_cast<int>(std::lround(total_duration() / knot_dt_s)) + 1; }

MotionSpec parse_motion_spec(const std::string& text, const std::string& name, const std::filesystem::path& base) {
  const YamlFile file = parse_yaml_text(text, name);
  YamlMap root(file.root, name, "");
  MotionSpec spec;
  spec.file = name;
  spec.text = text;
  const std::string format = root.require<std::string>("format");
  if (format != kMotionFormat) {
    throw InputError(root.where("format") + "expected '" + kMotionFormat + "', got '" + format + "'");
  }
  spec.name = root.require<std::string>("name");
  const std::filesystem::path robot = root.require<std::string>("robot");
  spec.robot = robot.is_absolute() ? robot : base / robot;
  const std::string planner = root.get<std::string>("planner", "aakd");
  if (planner == "kd") spec.planner = PlannerKind::KD;
  else if (planner == "aakd") spec.planner = PlannerKind::AAKD;
  else throw InputError(root.where("planner") + "expected 'kd' or 'aakd', got '" + planner + "'");
  spec.sagittal_base = root.get("sagittal_base", spec.sagittal_base);
  // What a base held in the x-z plane can reach.
  const std::string sagittal_needs = "sagittal_base: true needs ";
  spec.actuator_inertia = root.get("actuator_inertia", spec.actuator_inertia);
  spec.interval_start_torques = root.get("interval_start_torques", spec.interval_start_torques);
  spec.foot_pressure_share = root.get("foot_pressure_share", spec.foot_pressure_share);
  spec.min_normal_force_N = root.get("min_normal_force_N", spec.min_normal_force_N);
  if (!(spec.min_normal_force_N >= 0)) {
    throw InputError(root.where("min_normal_force_N") + "expected a force >= 0 N, got " +
                     std::to_string(spec.min_normal_force_N));
  }
  // A foot has a toe and a heel: each can keep at most half of its load.
  if (!(spec.foot_pressure_share >= 0 && spec.foot_pressure_share < 0.5)) {
    throw InputError(root.where("foot_pressure_share") + "expected a share in [0, 0.5), got " +
                     std::to_string(spec.foot_pressure_share));
  }
  spec.knot_dt_s = positive(root, "knot_dt_s", spec.knot_dt_s);
  if (spec.knot_dt_s < kMinKnotDt_s || spec.knot_dt_s > kMaxKnotDt_s) {
    throw InputError(root.where("knot_dt_s") + "expected a knot spacing in [0.005, 0.1] s");
  }

  const YAML::Node phases = root.node("phases");
  if (!phases.IsSequence() || phases.size() == 0) {
    throw InputError(where(name, yaml_line(phases)) + "phases: expected a non-empty list of phases");
  }
  for (std::size_t i = 0; i < phases.size(); ++i) {
    YamlMap p(phases[i], name, "phases[" + std::to_string(i) + "]");
    PhaseSpec phase;
    phase.name = p.require<std::string>("name");
    phase.duration_s = positive(p, "duration_s", 0);
    const double knots = phase.duration_s / spec.knot_dt_s;
    if (std::abs(knots - std::round(knots)) > 1e-6) {
      throw InputError(p.where("duration_s") + "expected a multiple of knot_dt_s (" +
                       std::to_string(spec.knot_dt_s) + " s)");
    }
    phase.contacts = p.get<std::vector<std::string>>("contacts", {});
    p.finish();
    spec.phases.push_back(phase);
  }
  if (spec.phases.front().contacts.empty()) {
    throw InputError(where(name, yaml_line(phases)) + "phases: the first phase must be a stance phase (the robot "
                                                      "starts standing)");
  }
  if (!spec.phases.back().contacts.empty()) {
    throw InputError(where(name, yaml_line(phases)) + "phases: the last phase must be a flight phase (the plan "
                                                      "ends at touchdown; landing is the controller's job)");
  }

  YamlMap initial = root.map("initial");
  spec.initial_base_xy = fixed_vector<2>(initial, "base_xy", spec.initial_base_xy);
  spec.initial_base_yaw = initial.get("base_yaw_deg", 0.0) * kDegToRad;
  if (spec.sagittal_base && spec.initial_base_yaw != 0) {
    throw InputError(initial.where("base_yaw_deg") + sagittal_needs + "an initial yaw of 0 (the plane is world x-z)");
  }
  spec.initial_posture = posture(initial, "posture");
  initial.finish();

  YamlMap terminal = root.map("terminal");
  if (terminal.has("rotation")) {
    YamlMap rot = terminal.map("rotation");
    const Vec3d axis = fixed_vector<3>(rot, "axis", Vec3d::UnitY());
    if (!(axis.norm() > 1e-9)) throw InputError(rot.where("axis") + "expected a non-zero axis");
    spec.rotation_axis_W = axis.normalized();
    spec.rotation_angle = rot.require<double>("angle_deg") * kDegToRad;
    spec.orientation_tolerance = positive(rot, "tolerance_deg", 5.0) * kDegToRad;
    if (spec.sagittal_base && spec.rotation_angle != 0 &&
        (std::abs(spec.rotation_axis_W.x()) > kAxisTolerance || std::abs(spec.rotation_axis_W.z()) > kAxisTolerance)) {
      throw InputError(rot.where("axis") + sagittal_needs + "a rotation about the world y axis ([0, 1, 0] or [0, -1, 0])");
    }
    rot.finish();
  }
  if (terminal.has("displacement")) {
    YamlMap d = terminal.map("displacement");
    spec.displacement_xy = fixed_vector<2>(d, "xy", spec.displacement_xy);
    spec.displacement_tolerance = positive(d, "tolerance_m", spec.displacement_tolerance);
    if (spec.sagittal_base && spec.displacement_xy.y() != 0) {
      throw InputError(d.where("xy") + sagittal_needs + "a displacement along x (y = 0)");
    }
    d.finish();
  }
  spec.landing_posture = posture(terminal, "posture");
  spec.posture_tolerance = positive(terminal, "posture_tolerance_rad", spec.posture_tolerance);
  if (terminal.has("touchdown")) {
    YamlMap td = terminal.map("touchdown");
    if (td.has("pivot_momentum_Nms")) {
      spec.touchdown_pivot_Nms = fixed_vector<2>(td, "pivot_momentum_Nms", spec.touchdown_pivot_Nms);
      if (!spec.has_touchdown_pivot()) {
        throw InputError(td.where("pivot_momentum_Nms") + "expected [lower, upper] with lower <= upper");
      }
    }
    if (td.has("foot_speed_mps")) spec.touchdown_foot_speed_mps = positive(td, "foot_speed_mps", 0.0);
    td.finish();
  }
  terminal.finish();

  if (root.has("terrain")) {
    YamlMap t = root.map("terrain");
    spec.terrain = parse_terrain(t);
  }
  spec.planning_bus_voltage_V = root.get("planning_bus_voltage_V", 0.0);
  if (spec.planning_bus_voltage_V < 0) throw InputError(root.where("planning_bus_voltage_V") + "expected >= 0");
  spec.planning_torque_fraction = root.get("planning_torque_fraction", 1.0);
  if (!(spec.planning_torque_fraction > 0 && spec.planning_torque_fraction <= 1)) {
    throw InputError(root.where("planning_torque_fraction") + "expected a fraction in (0, 1], got " +
                     std::to_string(spec.planning_torque_fraction));
  }

  if (root.has("weights")) {
    YamlMap w = root.map("weights");
    TrackingWeights& tw = spec.weights;
    for (auto [key, field] : std::initializer_list<std::pair<const char*, double*>>{
             {"base_position", &tw.base_position},
             {"base_orientation", &tw.base_orientation},
             {"joint_position", &tw.joint_position},
             {"base_velocity", &tw.base_velocity},
             {"joint_velocity", &tw.joint_velocity},
             {"com_position", &tw.com_position},
             {"com_velocity", &tw.com_velocity},
             {"com_acceleration", &tw.com_acceleration},
             {"angular_momentum", &tw.angular_momentum},
             {"angular_momentum_rate", &tw.angular_momentum_rate},
             {"contact_position", &tw.contact_position},
             {"contact_force", &tw.contact_force}}) {
      *field = w.get(key, *field);
      if (*field < 0) throw InputError(w.where(key) + "expected a weight >= 0");
    }
    w.finish();
  }
  if (root.has("solver")) {
    YamlMap s = root.map("solver");
    PlannerSolverOptions& so = spec.solver;
    so.max_iterations = s.get("max_iterations", so.max_iterations);
    if (so.max_iterations <= 0) throw InputError(s.where("max_iterations") + "expected a positive integer");
    so.tolerance = positive(s, "tolerance", so.tolerance);
    so.constraint_tolerance = positive(s, "constraint_tolerance", so.constraint_tolerance);
    so.max_wall_time_s = positive(s, "max_wall_time_s", so.max_wall_time_s);
    so.stall_iterations = s.get("stall_iterations", so.stall_iterations);
    if (so.stall_iterations < 0) throw InputError(s.where("stall_iterations") + "expected an integer >= 0 (0: off)");
    so.stall_objective_change = positive(s, "stall_objective_change", so.stall_objective_change);
    so.exact_hessian = s.get("exact_hessian", so.exact_hessian);
    so.torque_refinements = s.get("torque_refinements", so.torque_refinements);
    if (so.torque_refinements < 0) {
      throw InputError(s.where("torque_refinements") + "expected an integer >= 0 (0: off)");
    }
    so.torque_model_tolerance_Nm = positive(s, "torque_model_tolerance_Nm", so.torque_model_tolerance_Nm);
    so.limited_memory_history = s.get("limited_memory_history", so.limited_memory_history);
    if (so.limited_memory_history <= 0) {
      throw InputError(s.where("limited_memory_history") + "expected a positive integer");
    }
    const std::string barrier = s.get<std::string>("barrier", so.adaptive_barrier ? "adaptive" : "monotone");
    if (barrier != "adaptive" && barrier != "monotone") {
      throw InputError(s.where("barrier") + "expected 'adaptive' or 'monotone', got '" + barrier + "'");
    }
    so.adaptive_barrier = barrier == "adaptive";
    so.threads = s.get("threads", so.threads);
    if (so.threads < 0) throw InputError(s.where("threads") + "expected an integer >= 0 (0: one per core)");
    s.finish();
  }
  root.finish();
  return spec;
}

MotionSpec load_motion_spec(const std::filesystem::path& path) {
  const std::string text = read_text_file(path);
  MotionSpec spec = parse_motion_spec(text, path.string(), path.has_parent_path() ? path.parent_path() : ".");
  spec.file = path;
  return spec;
}

}  // namespace aakd
