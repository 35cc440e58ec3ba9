#include "executor/landing/perturbation.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "models/error.hpp"
#include "models/yaml.hpp"

namespace aakd {

namespace {

constexpr double kEncoderPositionNoise_rad = 1e-4;
constexpr double kEncoderVelocityNoise_radps = 0.02;
constexpr double kImuOrientationNoise_rad = 2e-3;
constexpr double kImuGyroNoise_radps = 0.01;
constexpr double kImuAccelNoise_mps2 = 0.1;

double read_non_negative(YamlMap& map, const std::string& key, double fallback) {
  const double value = map.get<double>(key, fallback);
  if (!(value >= 0) || !std::isfinite(value)) {
    throw InputError(map.where(key) + "expected a finite number >= 0, got " + std::to_string(value));
  }
  return value;
}

}  // namespace

PerturbationSpec default_campaign_perturbation() {
  PerturbationSpec s;
  s.link_mass_fraction = 0.05;
  s.com_offset_m = 0.01;
  s.friction_min = 0.6;
  s.friction_max = 1.0;
  s.sensor_noise = true;
  s.touchdown_shift_s = 0.02;
  s.push_Ns = 5;
  return s;
}

PerturbationSpec load_perturbation(const std::filesystem::path& path) {
  const YamlFile file = load_yaml_file(path);
  YamlMap root(file.root, file.path, "");
  PerturbationSpec s;
  const std::string format = root.get<std::string>("format", "aakd-perturbation/1");
  if (format != "aakd-perturbation/1") {
    throw InputError(root.where("format") + "expected 'aakd-perturbation/1', got '" + format + "'");
  }
  s.link_mass_fraction = read_non_negative(root, "link_mass_fraction", 0);
  if (s.link_mass_fraction >= 1) {
    throw InputError(root.where("link_mass_fraction") + "expected a fraction < 1, got " +
                     std::to_string(s.link_mass_fraction));
  }
  s.com_offset_m = read_non_negative(root, "com_offset_m", 0);
  if (const auto mu = root.optional<std::vector<double>>("friction")) {
    if (mu->size() != 2 || !((*mu)[0] > 0) || !((*mu)[1] >= (*mu)[0])) {
      throw InputError(root.where("friction") + "expected [min, max] with 0 < min <= max");
    }
    s.friction_min = (*mu)[0];
    s.friction_max = (*mu)[1];
  }
  s.sensor_noise = root.get<bool>("sensor_noise", false);
  s.touchdown_shift_s = read_non_negative(root, "touchdown_shift_s", 0);
  s.push_Ns = read_non_negative(root, "push_Ns", 0);
  root.finish();
  return s;
}

Perturbation draw_perturbation(const PerturbationSpec& spec, const Model& model, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Perturbation p;
  for (int b = 0; b < model.n_bodies; ++b) {
    p.mass_scale.push_back(1 + spec.link_mass_fraction * unit(rng));
    p.com_offset_B.push_back(spec.com_offset_m * Vec3d(unit(rng), unit(rng), unit(rng)));
  }
  if (spec.friction_min > 0) {
    p.friction = spec.friction_min + 0.5 * (unit(rng) + 1) * (spec.friction_max - spec.friction_min);
  }
  p.sensor_noise = spec.sensor_noise;
  p.touchdown_shift_s = spec.touchdown_shift_s * unit(rng);
  const double heading = std::numbers::pi * unit(rng);
  p.push_Ns_W = spec.push_Ns * Vec3d(std::cos(heading), std::sin(heading), 0);
  return p;
}

Model perturbed_model(const Model& model, const Perturbation& p) {
  Model out = model;
  for (int b = 0; b < model.n_bodies; ++b) {
    const Inertia<double>& I = model.inertia[b];
    if (!(I.mass > 0)) continue;
    const Vec3d com = I.h / I.mass;
    const Mat3d cx = skew<double>(com);
    const Mat3d I_com = I.I_O - I.mass * cx * cx.transpose();
    const double s = p.mass_scale[b];
    out.inertia[b] = Inertia<double>::from_com(s * I.mass, com + p.com_offset_B[b], s * I_com);
  }
  return out;
}

void apply_to_config(const Perturbation& p, double touchdown_speed_mps, SimConfig& config) {
  if (p.friction > 0) config.terrain.friction = p.friction;
  if (p.sensor_noise) config.sensors = noisy_sensors(config.sensors);
  // Later touchdown: the floor is lower by the distance the feet fall in that time.
  config.terrain.ground_height -= touchdown_speed_mps * p.touchdown_shift_s;
}

SensorSettings noisy_sensors(SensorSettings s) {
  s.encoder_position.noise_std = kEncoderPositionNoise_rad;
  s.encoder_velocity.noise_std = kEncoderVelocityNoise_radps;
  s.imu_orientation.noise_std = kImuOrientationNoise_rad;
  s.imu_gyro.noise_std = kImuGyroNoise_radps;
  s.imu_accel.noise_std = kImuAccelNoise_mps2;
  return s;
}

}  // namespace aakd
