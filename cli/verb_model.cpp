// `aakd model inspect MODEL [--actuators FILE] [--json]`: what the loader built, at the neutral pose.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/verbs.hpp"
#include "models/dynamics.hpp"
#include "models/urdf_loader.hpp"

namespace aakd::cli {

namespace {

struct InspectOptions {
  std::string urdf;
  std::string actuators;
  bool json = false;
};

nlohmann::json vec_json(const Vec3d& v) { return {v.x(), v.y(), v.z()}; }

int run_inspect(const InspectOptions& options) {
  const Model model = options.actuators.empty() ? load_model(options.urdf) : load_model(options.urdf, options.actuators);
  Data<double> data(model);
  const VecXd q = neutral_configuration(model);
  centroidal_momentum_matrix(model, data, q);
  const Vec3d com = data.com;
  const Mat3d I_G = data.I_G.topLeftCorner<3, 3>();

  nlohmann::json out;
  out["name"] = model.name;
  out["source"] = model.source;
  out["hash"] = model.hash;
  out["n_joints"] = model.n_joints;
  out["nq"] = model.nq;
  out["nv"] = model.nv;
  out["total_mass"] = model.total_mass();
  out["com"] = vec_json(com);
  out["centroidal_inertia"] = {vec_json(I_G.row(0)), vec_json(I_G.row(1)), vec_json(I_G.row(2))};
  for (int j = 0; j < model.n_joints; ++j) {
    const JointLimits& lim = model.limits[j];
    const JointDrive& d = model.drive[j];
    out["joints"].push_back({{"name", model.joint_names[j]},
                             {"lower", lim.lower},
                             {"upper", lim.upper},
                             {"velocity", lim.velocity},
                             {"effort", lim.effort},
                             {"module", d.module},
                             {"gear_ratio", d.gear_ratio},
                             {"reflected_inertia", d.rotor_inertia_spin * d.gear_ratio * d.gear_ratio}});
  }
  for (int b = 0; b < model.n_bodies; ++b) {
    out["bodies"].push_back({{"name", model.body_names[b]}, {"mass", model.inertia[b].mass}});
  }
  forward_kinematics(model, data, q);
  for (const ContactPoint& c : model.contacts) {
    out["contacts"].push_back({{"name", c.name},
                               {"role", c.role == ContactRole::Foot ? "foot" : "collision"},
                               {"body", model.body_names[c.body]},
                               {"position_world", vec_json(point_position(data, c.body, c.p_B))}});
  }
  if (options.json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::cout << fmt::format("robot {} ({} actuated joints, nq {}, nv {}), hash {}\n  from {}\n", model.name,
                           model.n_joints, model.nq, model.nv, model.hash, model.source);
  std::cout << fmt::format("total mass {:.4f} kg; CoM at neutral ({:+.4f}, {:+.4f}, {:+.4f}) m\n",
                           model.total_mass(), com.x(), com.y(), com.z());
  std::cout << "centroidal rotational inertia (kg m^2, world axes at the CoM):\n";
  for (int r = 0; r < 3; ++r) std::cout << fmt::format("  {:+.5f} {:+.5f} {:+.5f}\n", I_G(r, 0), I_G(r, 1), I_G(r, 2));
  std::cout << fmt::format("\n{:<22} {:>8} {:>8} {:>8} {:>8} {:>6} {:>7} {:>10}\n", "joint", "lower", "upper",
                           "vel", "effort", "module", "ratio", "refl.inert");
  for (const auto& j : out["joints"]) {
    std::cout << fmt::format("{:<22} {:>8.3f} {:>8.3f} {:>8.2f} {:>8.2f} {:>6} {:>7.3f} {:>10.5f}\n",
                             j["name"].get<std::string>(), j["lower"].get<double>(), j["upper"].get<double>(),
                             j["velocity"].get<double>(), j["effort"].get<double>(), j["module"].get<std::string>(),
                             j["gear_ratio"].get<double>(), j["reflected_inertia"].get<double>());
  }
  std::cout << "\nbodies (merged fixed links included):\n";
  for (const auto& b : out["bodies"]) {
    std::cout << fmt::format("  {:<24} {:>8.4f} kg\n", b["name"].get<std::string>(), b["mass"].get<double>());
  }
  std::cout << "\ncontact points at neutral (world):\n";
  for (const auto& c : out["contacts"]) {
    const auto& p = c["position_world"];
    std::cout << fmt::format("  {:<22} {:<9} on {:<20} ({:+.4f}, {:+.4f}, {:+.4f})\n", c["name"].get<std::string>(),
                             c["role"].get<std::string>(), c["body"].get<std::string>(), p[0].get<double>(),
                             p[1].get<double>(), p[2].get<double>());
  }
  return 0;
}

}  // namespace

void add_model_verb(CLI::App& app, ExitCode& exit_code) {
  CLI::App* model = app.add_subcommand("model", "Inspect robot models (URDF + actuator YAML)");
  model->require_subcommand(1);
  auto options = std::make_shared<InspectOptions>();
  CLI::App* inspect = model->add_subcommand(
      "inspect", "DoF, joints with limits and actuators, masses, CoM and centroidal inertia at the neutral pose");
  inspect->add_option("MODEL", options->urdf, "robot URDF (its actuator file is MODEL with .actuators.yaml)")
      ->required();
  inspect->add_option("--actuators", options->actuators, "actuator YAML (default: beside the URDF)");
  inspect->add_flag("--json", options->json, "print JSON (total_mass in kg, com in m, world frame)");
  inspect->callback([options, &exit_code] { exit_code.value = run_inspect(*options); });
}

}  // namespace aakd::cli
