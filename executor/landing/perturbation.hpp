#pragma once
/// Perturbations of a simulated execution, for the robustness campaign: the simulated robot and world differ from
/// the controller's model. A PerturbationSpec gives the ranges (YAML file, every field optional):
///
///   format: aakd-perturbation/1
///   link_mass_fraction: 0.05      # each link's mass × (1 + U(−a, a)), its inertia scaled alike
///   com_offset_m: 0.01            # each link's CoM moved by U(−a, a) per axis (body frame)
///   friction: [0.6, 1.0]          # floor μ drawn uniformly
///   sensor_noise: true            # encoder, IMU noise at the levels of SensorNoiseLevels
///   touchdown_shift_s: 0.02       # the floor moved so touchdown comes up to this much earlier or later
///   push_Ns: 5                    # a horizontal impulse at the CoM in a random direction, at mid-flight
///
/// draw_perturbation() samples one trial from a seed; apply_* put it into the simulated model and config.
#include <filesystem>
#include <random>

#include "executor/sim/sim_config.hpp"
#include "models/model.hpp"

namespace aakd {

struct PerturbationSpec {
  double link_mass_fraction = 0;
  double com_offset_m = 0;
  double friction_min = -1, friction_max = -1;  ///< < 0: the config's friction
  bool sensor_noise = false;
  double touchdown_shift_s = 0;
  double push_Ns = 0;
};

/// The campaign ranges: masses ±5 %, CoM ±1 cm, μ in [0.6, 1.0], sensor noise, touchdown ±20 ms, 5 N·s push.
PerturbationSpec default_campaign_perturbation();
/// Reads a perturbation file; InputError naming file, line and field on bad or unknown fields.
PerturbationSpec load_perturbation(const std::filesystem::path& path);

/// One drawn trial.
struct Perturbation {
  std::vector<double> mass_scale;     ///< per body
  std::vector<Vec3d> com_offset_B;    ///< per body, m
  double friction = -1;               ///< < 0: unchanged
  bool sensor_noise = false;
  double touchdown_shift_s = 0;       ///< > 0: later
  Vec3d push_Ns_W = Vec3d::Zero();    ///< horizontal impulse, world
};

Perturbation draw_perturbation(const PerturbationSpec& spec, const Model& model, unsigned seed);

/// The simulated robot: link masses and CoMs perturbed (rotors untouched).
Model perturbed_model(const Model& model, const Perturbation& p);
/// Friction, sensor noise and the floor shift (`touchdown_speed_mps`: the expected downward speed of the feet at
/// touchdown, > 0; the floor moves by speed × shift).
void apply_to_config(const Perturbation& p, double touchdown_speed_mps, SimConfig& config);

/// Sensor noise levels used when sensor_noise is on: a good encoder and a tactical-grade IMU.
SensorSettings noisy_sensors(SensorSettings base);

}  // namespace aakd
