#include "models/dyno.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <optional>
#include <random>

#include "models/error.hpp"
#include "models/io.hpp"

namespace aakd {

namespace {

enum Column { kTime, kIq, kSpeed, kTorque, kBusV, kId, kTemperature, kBusA, kColumnCount };
constexpr std::array<const char*, kColumnCount> kColumnNames = {"time_s", "iq_A",  "speed_rad_s",   "torque_Nm",
                                                                 "bus_V",  "id_A", "temperature_C", "bus_A"};
constexpr int kRequiredColumns = kId;  ///< the first five are required
/// Prefix of a column name → the quantity, to catch the right quantity in the wrong units (bus_* is told apart by
/// its unit letter).
constexpr std::array<const char*, kColumnCount> kQuantityPrefixes = {"time_", "iq_",  "speed_",       "torque_",
                                                                      "",      "id_", "temperature_", ""};
/// Plausibility bounds that catch unit mistakes the header does not show (millivolts, kelvin).
constexpr double kMaxBusVoltage_V = 1000;
constexpr double kMinTemperature_C = -60;
constexpr double kMaxTemperature_C = 250;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return std::string(s.substr(b, e - b));
}

/// The quantity a header names in units we do not accept (speed_rpm, bus_mV), or -1.
int wrong_unit_quantity(const std::string& header) {
  const std::string h = lower(header);
  if (h.rfind("bus_", 0) == 0 && h.size() > 4) {
    if (h.back() == 'v') return kBusV;
    if (h.back() == 'a') return kBusA;
    return -1;
  }
  for (int c = 0; c < kColumnCount; ++c) {
    if (*kQuantityPrefixes[c] && h.rfind(kQuantityPrefixes[c], 0) == 0) return c;
  }
  return -1;
}

std::vector<double>* column_of(DynoLog& log, int c) {
  switch (c) {
    case kTime: return &log.time_s;
    case kIq: return &log.iq_A;
    case kSpeed: return &log.speed_rad_s;
    case kTorque: return &log.torque_Nm;
    case kBusV: return &log.bus_V;
    case kId: return &log.id_A;
    case kTemperature: return &log.temperature_C;
    case kBusA: return &log.bus_A;
  }
  return nullptr;
}

}  // namespace

DynoLog parse_dyno_csv(const std::string& text, const std::string& name) {
  auto at = [&](long line) { return where(name, static_cast<int>(line)); };
  size_t pos = 0;
  long line_no = 0;
  auto next_line = [&](std::string_view* out) {
    while (pos < text.size()) {
      const size_t end = std::min(text.find('\n', pos), text.size());
      *out = std::string_view(text).substr(pos, end - pos);
      pos = end + 1;
      ++line_no;
      if (!trim(*out).empty()) return true;  // blank lines are skipped (a trailing newline is common)
    }
    return false;
  };
  std::string_view line;
  if (!next_line(&line)) {
    throw InputError(at(0) + "empty file: expected a header row with columns time_s, iq_A, speed_rad_s, torque_Nm, "
                             "bus_V");
  }
  // Header: map each file column to one of ours (or -1 = ignored).
  std::vector<int> role;
  std::vector<std::string> header;
  std::array<int, kColumnCount> file_column;
  file_column.fill(-1);
  DynoLog log;
  {
    size_t start = 0;
    while (true) {
      const size_t comma = line.find(',', start);
      header.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    for (size_t i = 0; i < header.size(); ++i) {
      const std::string& h = header[i];
      int r = -1;
      for (int c = 0; c < kColumnCount; ++c) {
        if (h == kColumnNames[c]) r = c;
      }
      if (r >= 0 && file_column[r] >= 0) {
        throw InputError(at(line_no) + fmt::format("column {} '{}': duplicate of column {}", i + 1, h, file_column[r] + 1));
      }
      if (r < 0) {
        const int q = wrong_unit_quantity(h);
        if (q >= 0) {
          throw InputError(at(line_no) + fmt::format("column {} '{}': wrong units: expected '{}' (SI units)", i + 1, h,
                                                     kColumnNames[q]));
        }
        log.ignored_columns.push_back(h);
      } else {
        file_column[r] = static_cast<int>(i);
      }
      role.push_back(r);
    }
    for (int c = 0; c < kRequiredColumns; ++c) {
      if (file_column[c] < 0) {
        throw InputError(at(line_no) + fmt::format("header: missing required column '{}' (header has: {})",
                                                   kColumnNames[c], fmt::join(header, ", ")));
      }
    }
  }
  const size_t reserve = std::count(text.begin(), text.end(), '\n');
  for (int c = 0; c < kColumnCount; ++c) {
    if (file_column[c] >= 0) column_of(log, c)->reserve(reserve);
  }
  while (next_line(&line)) {
    size_t start = 0;
    for (size_t i = 0; i < header.size(); ++i) {
      const size_t comma = line.find(',', start);
      if (comma == std::string_view::npos && i + 1 < header.size()) {
        throw InputError(at(line_no) + fmt::format("expected {} cells (as in the header), got {}", header.size(), i + 1));
      }
      const std::string_view cell = line.substr(start, comma == std::string_view::npos ? line.size() - start : comma - start);
      start = comma + 1;
      if (i + 1 == header.size() && comma != std::string_view::npos) {
        throw InputError(at(line_no) + fmt::format("expected {} cells (as in the header), got more", header.size()));
      }
      if (role[i] < 0) continue;
      const std::string cell_text = trim(cell);
      double value = 0;
      const char* b = cell_text.data();
      const char* e = b + cell_text.size();
      auto [ptr, ec] = std::from_chars(b, e, value);
      auto bad = [&](const std::string& what) {
        return InputError(at(line_no) + fmt::format("column {} '{}': expected {}, got '{}'", i + 1, header[i], what,
                                                    cell_text));
      };
      if (ec != std::errc() || ptr != e || cell_text.empty()) throw bad("a number");
      if (!std::isfinite(value)) throw bad("a finite number");
      std::vector<double>& col = *column_of(log, role[i]);
      if (role[i] == kTime && !col.empty() && value < col.back()) {
        throw bad(fmt::format("a time >= the previous row's {} (time goes backwards)", col.back()));
      }
      if (role[i] == kBusV && !(value > 0 && value < kMaxBusVoltage_V)) {
        throw bad(fmt::format("a bus voltage in volts, in (0, {})", kMaxBusVoltage_V));
      }
      if (role[i] == kTemperature && !(value > kMinTemperature_C && value < kMaxTemperature_C)) {
        throw bad(fmt::format("a temperature in degrees Celsius, in ({}, {})", kMinTemperature_C, kMaxTemperature_C));
      }
      col.push_back(value);
    }
  }
  if (log.time_s.empty()) throw InputError(at(line_no) + "no data rows after the header");
  return log;
}

DynoLog read_dyno_csv(const std::filesystem::path& path) { return parse_dyno_csv(read_text_file(path), path.string()); }

std::string format_dyno_csv(const DynoLog& log) {
  DynoLog& l = const_cast<DynoLog&>(log);  // column_of is shared with the reader; nothing is modified here
  std::vector<const std::vector<double>*> cols;
  std::vector<std::string> names;
  for (int c = 0; c < kColumnCount; ++c) {
    const std::vector<double>* col = column_of(l, c);
    if (c < kRequiredColumns || !col->empty()) {
      AAKD_DEMAND(col->size() == log.size(), fmt::format("dyno column {} has the wrong length", kColumnNames[c]));
      cols.push_back(col);
      names.push_back(kColumnNames[c]);
    }
  }
  std::string out = fmt::format("{}\n", fmt::join(names, ","));
  out.reserve(log.size() * 12 * cols.size());
  for (size_t k = 0; k < log.size(); ++k) {
    for (size_t c = 0; c < cols.size(); ++c) {
      if (c) out += ',';
      fmt::format_to(std::back_inserter(out), "{:.9g}", (*cols[c])[k]);
    }
    out += '\n';
  }
  return out;
}

namespace {

/// One commanded operating point of the dyno before measurement noise.
struct Operating {
  double iq, speed, v_oc;
};

}  // namespace

DynoLog synthesize_dyno_log(const MotorModule& truth, const DynoSynthOptions& o) {
  AAKD_DEMAND(o.samples > 10 && o.sample_rate_Hz > 0, "dyno synth: need samples > 10 and a positive sample rate");
  AAKD_DEMAND(!o.sweep_voltages_V.empty(), "dyno synth: need at least one sweep voltage");
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0, 1);
  std::uniform_real_distribution<double> uni(0, 1);
  constexpr double kPause_s = 1.0;           // between experiments: the fit's segment boundary
  constexpr double kSpikeMin = 0.2, kSpikeMax = 0.6;  // outlier size, × full scale
  constexpr double kSweepPeriod_s = 2.0;     // current-sweep triangle period

  const double i_max = truth.motor.max_phase_current_A;
  const double w_nom = no_load_speed(truth, o.current_sweep_voltage_V);
  BatteryParams battery;
  battery.internal_resistance_ohm = o.battery_resistance_ohm;

  // Commanded points: the current sweep, then one torque-speed sweep per voltage.
  std::vector<Operating> points;
  std::vector<double> times;
  points.reserve(o.samples);
  const double dt = 1.0 / o.sample_rate_Hz;
  double t = 0;
  const long n_current = static_cast<long>(o.current_sweep_share * o.samples);
  for (long k = 0; k < n_current; ++k, t += dt) {
    const double phase = std::fmod(k * dt / kSweepPeriod_s, 1.0);  // triangle −I..I..−I
    const double iq = i_max * (phase < 0.5 ? 4 * phase - 1 : 3 - 4 * phase);
    const double speed = (k < n_current / 2 ? 1 : -1) * o.current_sweep_speed_fraction * w_nom;
    points.push_back({iq, speed, o.current_sweep_voltage_V});
    times.push_back(t);
  }
  const long per_voltage = (o.samples - n_current) / static_cast<long>(o.sweep_voltages_V.size());
  for (size_t v = 0; v < o.sweep_voltages_V.size(); ++v) {
    t += kPause_s;
    const double v_oc = o.sweep_voltages_V[v];
    const double w0 = no_load_speed(truth, v_oc);
    const long n = v + 1 == o.sweep_voltages_V.size() ? o.samples - static_cast<long>(points.size()) : per_voltage;
    for (long k = 0; k < n; ++k, t += dt) {
      // Speed ramps slowly across ±no-load; at each speed the drive sweeps its whole admissible current range.
      const double speed = w0 * (-1 + 2.0 * k / std::max<long>(n - 1, 1));
      points.push_back({uni(rng), speed, v_oc});  // iq holds the fraction of the range for now
      times.push_back(t);
    }
  }

  DynoLog log;
  const size_t n = points.size();
  for (auto* col : {&log.time_s, &log.iq_A, &log.speed_rad_s, &log.torque_Nm, &log.bus_V, &log.id_A,
                    &log.temperature_C, &log.bus_A}) {
    col->resize(n);
  }
  std::vector<double> bus_current(n);
  double max_torque = 0, max_current = 0, max_speed = 0;
  for (size_t k = 0; k < n; ++k) {
    Operating p = points[k];
    battery.open_circuit_voltage_V = p.v_oc;
    const bool sweep = static_cast<long>(k) >= n_current;
    const double fraction = p.iq;
    double v_bus = p.v_oc, iq = p.iq;
    // The drive's current range depends on the loaded bus voltage, which depends on the current: two passes.
    for (int pass = 0; pass < 2; ++pass) {
      if (sweep) {
        const CurrentInterval range = admissible_q_current(truth.motor, 0, p.speed * truth.gearbox.ratio, v_bus,
                                                           VoltageModel::kExactDq);
        iq = range.empty() ? 0 : range.lo + fraction * (range.hi - range.lo);
      }
      const double power = electrical_power(truth.motor, iq, 0, p.speed * truth.gearbox.ratio);
      const BusVoltage bus = bus_voltage(battery, power);
      v_bus = bus.voltage_V;
      bus_current[k] = bus.current_A;
    }
    log.time_s[k] = times[k];
    log.iq_A[k] = iq;
    log.id_A[k] = 0;
    log.speed_rad_s[k] = p.speed;
    log.torque_Nm[k] = module_output_torque(truth, iq, 0, p.speed);
    log.bus_V[k] = v_bus;
    log.bus_A[k] = bus_current[k];
    log.temperature_C[k] = o.temperature_C;
    max_torque = std::max(max_torque, std::abs(log.torque_Nm[k]));
    max_current = std::max(max_current, std::abs(bus_current[k]));
    max_speed = std::max(max_speed, std::abs(p.speed));
  }
  // Measurement noise (σ = fraction × full scale, or × the reading) and spikes.
  const double max_voltage = *std::max_element(log.bus_V.begin(), log.bus_V.end());
  const bool of_reading = o.noise_scale == NoiseScale::kReading;
  auto add_noise = [&](double& value, double full_scale) {
    value += o.noise_fraction * (of_reading ? std::abs(value) : full_scale) * gauss(rng);
  };
  for (size_t k = 0; k < n; ++k) {
    add_noise(log.iq_A[k], i_max);
    add_noise(log.id_A[k], i_max);
    add_noise(log.speed_rad_s[k], max_speed);
    add_noise(log.torque_Nm[k], max_torque);
    add_noise(log.bus_V[k], max_voltage);
    add_noise(log.bus_A[k], max_current);
    auto spike = [&](double full_scale) {
      const double size = kSpikeMin + (kSpikeMax - kSpikeMin) * uni(rng);
      return (uni(rng) < 0.5 ? -1 : 1) * size * full_scale;
    };
    if (uni(rng) < o.outlier_fraction) log.torque_Nm[k] += spike(max_torque);
    if (uni(rng) < o.outlier_fraction) log.bus_A[k] += spike(max_current);
  }
  return log;
}

}  // namespace aakd
