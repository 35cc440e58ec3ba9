#include "trajectories/trajectory_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "models/error.hpp"
#include "models/io.hpp"
#include "models/model.hpp"
#include "trajectories/columns.hpp"

namespace aakd {

using trajectory_detail::Block;
using trajectory_detail::Column;
using Json = nlohmann::ordered_json;  // keys in the order written: format and version first

namespace {

constexpr const char* kFormatName = "aakd-trajectory";
constexpr const char* kDataExtension = ".csv";
constexpr const char* kMetadataSuffix = ".meta.json";
constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;  // FNV-1a 64-bit parameters
constexpr std::uint64_t kFnvPrime = 1099511628211ull;
constexpr int kJsonIndent = 2;
constexpr std::size_t kBytesPerCell = 24;  // reserve: a shortest round-trip double is at most 24 characters

std::uint64_t fnv1a(std::uint64_t hash, std::string_view bytes) {
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= kFnvPrime;
  }
  return hash;
}

std::string hex64(std::uint64_t value) {
  char buffer[17];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value, 16);
  (void)ec;
  const std::string digits(buffer, end);
  return std::string(16 - digits.size(), '0') + digits;
}

void require_csv_extension(const std::filesystem::path& csv_path) {
  if (csv_path.extension() != kDataExtension) {
    throw InputError(where(csv_path.string()) + "a trajectory data file must end in .csv (PlotJuggler loads only "
                     ".csv), got '" + csv_path.extension().string() + "'");
  }
}

/// Names become CSV header cells: no separators, quotes, line ends or surrounding spaces.
void check_name(const std::string& name, const char* what, const std::string& file) {
  const bool bad = name.empty() || name.find_first_of(",\"\r\n") != std::string::npos || name.front() == ' ' ||
                   name.back() == ' ' || name.front() == '#';
  if (bad) {
    throw InputError(where(file) + what + ": name '" + name + "' cannot be a CSV column (expected non-empty, no "
                     "',', '\"', line end, leading '#' or surrounding spaces)");
  }
}

void check_names(const TrajectoryMetadata& m, const std::string& file) {
  for (const auto& j : m.joint_names) check_name(j, "joints", file);
  for (const auto& c : m.contact_names) check_name(c, "contacts", file);
  for (const auto& e : m.extra_channels) check_name(e.name, "extra_channels", file);
  ChannelSet all;
  all.v = all.vdot = all.tau = all.contact_active = all.contact_p_W = all.contact_f_W = true;
  all.com_p_W = all.com_v_W = all.h_G = all.hdot_G = all.extra = true;
  std::set<std::string> seen;
  for (const Column& col : trajectory_detail::columns_for(m, all)) {
    if (!seen.insert(col.name).second) {
      throw InputError(where(file) + "column '" + col.name + "' would appear twice (an extra channel named like a "
                       "standard column, or a repeated joint, contact or extra name)");
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Rows

void append_number(std::string& out, double value) {
  if (std::isnan(value)) {
    out += "nan";  // one spelling: to_chars may write "-nan"
    return;
  }
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest exact round trip
  out.append(buffer, result.ptr);
}

void append_integer(std::string& out, int value) {
  char buffer[16];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

void append_header(std::string& out, const std::vector<Column>& cols) {
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (i > 0) out += ',';
    out += cols[i].name;
  }
  out += '\n';
}

void append_row(std::string& out, const Trajectory& t, const std::vector<Column>& cols, int k) {
  const Eigen::Vector3d rpy = trajectory_detail::roll_pitch_yaw(t.q(k, 3), t.q(k, 4), t.q(k, 5), t.q(k, 6));
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (i > 0) out += ',';
    const Column& col = cols[i];
    switch (col.block) {
      case Block::Time: append_number(out, t.time[k]); break;
      case Block::Phase: append_integer(out, t.phase[k]); break;
      case Block::ContactActive: append_integer(out, t.contact_active(k, col.index)); break;
      case Block::Rpy: append_number(out, rpy[col.index]); break;
      default: append_number(out, (*trajectory_detail::double_block(t, col.block))(k, col.index)); break;
    }
  }
  out += '\n';
}

void check_plan_finite(const Trajectory& t, const std::vector<Column>& cols, const std::string& file) {
  for (const Column& col : cols) {
    const SampleMatrix* m = trajectory_detail::double_block(t, col.block);
    if (m == nullptr) continue;
    for (int k = 0; k < t.samples(); ++k) {
      if (!std::isfinite((*m)(k, col.index))) {
        throw InputError(where(file) + "column '" + col.name + "', sample " + std::to_string(k) + ": value " +
                         std::to_string((*m)(k, col.index)) + " is not finite; plans must be finite everywhere");
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Sidecar

struct SidecarState {
  bool complete = true;
  int samples = 0;
  std::uint64_t checksum = 0;
};

std::string sidecar_text(const TrajectoryMetadata& m, const std::vector<Column>& cols, const std::string& data_file,
                         const SidecarState& state) {
  Json j;
  j["format"] = kFormatName;
  j["version"] = kTrajectoryFormatVersion;
  j["kind"] = std::string(to_string(m.kind));
  j["data_file"] = data_file;
  j["robot"] = {{"name", m.robot_name}, {"hash", m.robot_hash}};
  j["joints"] = m.joint_names;
  j["contacts"] = m.contact_names;
  j["phases"] = m.phase_names;
  Json extras = Json::array();
  for (const auto& e : m.extra_channels) {
    extras.push_back({{"name", e.name}, {"unit", e.unit}, {"description", e.description}});
  }
  j["extra_channels"] = extras;
  j["producer"] = m.producer;
  j["created_utc"] = m.created_utc;
  j["motion_spec_yaml"] = m.motion_spec_yaml;
  j["solver"] = {{"status", m.solver_status}, {"statistics", Json(m.solver_statistics)}};
  j["notes"] = Json(m.notes);
  j["complete"] = state.complete;
  j["samples"] = state.complete ? Json(state.samples) : Json(nullptr);
  j["data_fnv1a64"] = state.complete ? Json(hex64(state.checksum)) : Json(nullptr);
  Json units = Json::object();
  for (const Column& col : cols) units[col.name] = col.unit;
  j["units"] = units;
  return j.dump(kJsonIndent) + "\n";
}

const char* json_type(const Json& v) { return v.type_name(); }

/// Strict reader of one JSON object: typed required fields, unknown keys rejected, messages name file and key.
class JsonFields {
 public:
  JsonFields(const Json& object, std::string file, std::string prefix)
      : object_(object), file_(std::move(file)), prefix_(std::move(prefix)) {
    if (!object_.is_object()) fail("", std::string("expected a JSON object, got ") + json_type(object_));
  }
  const Json& get(const std::string& key, Json::value_t type, const char* type_name) {
    used_.insert(key);
    const auto it = object_.find(key);
    if (it == object_.end()) fail(key, "missing (expected " + std::string(type_name) + ")");
    const bool number_ok = type == Json::value_t::number_float && it->is_number();
    const bool integer_ok = type == Json::value_t::number_integer && it->is_number_integer();
    if (it->type() != type && !number_ok && !integer_ok) {
      fail(key, "expected " + std::string(type_name) + ", got " + json_type(*it));
    }
    return *it;
  }
  std::string string(const std::string& key) { return get(key, Json::value_t::string, "a string").get<std::string>(); }
  bool boolean(const std::string& key) { return get(key, Json::value_t::boolean, "true or false").get<bool>(); }
  std::vector<std::string> strings(const std::string& key) {
    std::vector<std::string> out;
    for (const Json& v : get(key, Json::value_t::array, "a list of strings")) {
      if (!v.is_string()) fail(key, std::string("expected a list of strings, found an element of type ") + json_type(v));
      out.push_back(v.get<std::string>());
    }
    return out;
  }
  const Json& object(const std::string& key) { return get(key, Json::value_t::object, "an object"); }
  const Json& raw(const std::string& key) {
    used_.insert(key);
    const auto it = object_.find(key);
    if (it == object_.end()) fail(key, "missing");
    return *it;
  }
  void reject_unknown() const {
    for (const auto& item : object_.items()) {
      if (!used_.count(item.key())) fail(item.key(), "unknown key for trajectory format version " +
                                                         std::to_string(kTrajectoryFormatVersion));
    }
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(where(file_) + prefix_ + key + ": " + what);
  }

 private:
  const Json& object_;
  std::string file_, prefix_;
  std::set<std::string> used_;
};

struct Sidecar {
  TrajectoryMetadata metadata;
  SidecarState state;
  std::map<std::string, std::string> units;
};

Sidecar parse_sidecar(const std::string& text, const std::string& file) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw InputError(where(file) + "not valid JSON (" + e.what() + "); the sidecar is corrupted or truncated");
  }
  JsonFields f(j, file, "");
  if (f.string("format") != kFormatName) {
    f.fail("format", std::string("expected \"") + kFormatName + "\", got \"" + j["format"].get<std::string>() + "\"");
  }
  const Json& version = f.get("version", Json::value_t::number_integer, "an integer");
  if (version.get<long long>() != kTrajectoryFormatVersion) {
    const std::string producer = j.contains("producer") && j["producer"].is_string() ? j["producer"].get<std::string>() : "?";
    f.fail("version", "this aakd reads trajectory format version " + std::to_string(kTrajectoryFormatVersion) +
                          ", the file is version " + std::to_string(version.get<long long>()) + " (written by '" +
                          producer + "'); convert it or use a matching aakd");
  }
  Sidecar s;
  TrajectoryMetadata& m = s.metadata;
  const std::string kind = f.string("kind");
  if (kind == "plan") {
    m.kind = TrajectoryKind::Plan;
  } else if (kind == "log") {
    m.kind = TrajectoryKind::Log;
  } else {
    f.fail("kind", "expected \"plan\" or \"log\", got \"" + kind + "\"");
  }
  f.string("data_file");  // informative: the pair is found by name, see metadata_path
  JsonFields robot(f.object("robot"), file, "robot.");
  m.robot_name = robot.string("name");
  m.robot_hash = robot.string("hash");
  robot.reject_unknown();
  m.joint_names = f.strings("joints");
  m.contact_names = f.strings("contacts");
  m.phase_names = f.strings("phases");
  if (m.phase_names.empty()) f.fail("phases", "expected at least one phase name, got an empty list");
  for (const Json& e : f.get("extra_channels", Json::value_t::array, "a list of {name, unit, description}")) {
    JsonFields ef(e, file, "extra_channels[" + std::to_string(m.extra_channels.size()) + "].");
    m.extra_channels.push_back({ef.string("name"), ef.string("unit"), ef.string("description")});
    ef.reject_unknown();
  }
  m.producer = f.string("producer");
  m.created_utc = f.string("created_utc");
  m.motion_spec_yaml = f.string("motion_spec_yaml");
  JsonFields solver(f.object("solver"), file, "solver.");
  m.solver_status = solver.string("status");
  for (const auto& item : solver.object("statistics").items()) {
    if (!item.value().is_number()) solver.fail("statistics." + item.key(), "expected a number");
    m.solver_statistics[item.key()] = item.value().get<double>();
  }
  solver.reject_unknown();
  for (const auto& item : f.object("notes").items()) {
    if (!item.value().is_string()) f.fail("notes." + item.key(), "expected a string");
    m.notes[item.key()] = item.value().get<std::string>();
  }
  for (const auto& item : f.object("units").items()) {
    if (!item.value().is_string()) f.fail("units." + item.key(), "expected a string");
    s.units[item.key()] = item.value().get<std::string>();
  }
  m.complete = s.state.complete = f.boolean("complete");
  const Json& samples = f.raw("samples");
  const Json& checksum = f.raw("data_fnv1a64");
  if (s.state.complete) {
    if (!samples.is_number_integer() || samples.get<long long>() < 0) f.fail("samples", "expected a sample count");
    if (!checksum.is_string()) f.fail("data_fnv1a64", "expected a hex checksum string");
    s.state.samples = samples.get<int>();
    const std::string hex = checksum.get<std::string>();
    const auto result = std::from_chars(hex.data(), hex.data() + hex.size(), s.state.checksum, 16);
    if (result.ec != std::errc() || result.ptr != hex.data() + hex.size()) {
      f.fail("data_fnv1a64", "expected 16 hex digits, got \"" + hex + "\"");
    }
  }
  f.reject_unknown();
  check_names(m, file);
  return s;
}

// ---------------------------------------------------------------------------------------------------------------
// CSV parsing

/// Where a file column goes.
struct Target {
  Block block;
  int index;
  bool ignored;  ///< derived columns (base/rpy/*): recomputed from the quaternion, never read back
};

struct Lines {
  std::vector<std::string_view> lines;
  bool last_has_newline = true;
};

Lines split_lines(std::string_view text) {
  Lines out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) {
      out.lines.push_back(text.substr(start));
      out.last_has_newline = false;
      break;
    }
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);  // tolerate CRLF from spreadsheet edits
    out.lines.push_back(line);
    start = end + 1;
  }
  return out;
}

void split_cells(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      cells.push_back(line.substr(start));
      return;
    }
    cells.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

bool parse_double(std::string_view cell, double& value) {
  if (cell.empty()) return false;
  const auto result = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  return result.ec == std::errc() && result.ptr == cell.data() + cell.size();
}

struct Header {
  std::vector<Target> targets;  ///< dim = columns in the file
  std::vector<std::string> names;
  ChannelSet channels;
};

Header parse_header(std::string_view line, Sidecar& sidecar, const std::string& file) {
  Header h;
  std::vector<std::string_view> cells;
  split_cells(line, cells);
  TrajectoryMetadata& m = sidecar.metadata;
  ChannelSet standard;
  standard.v = standard.vdot = standard.tau = standard.contact_active = standard.contact_p_W = true;
  standard.contact_f_W = standard.com_p_W = standard.com_v_W = standard.h_G = standard.hdot_G = true;
  standard.extra = true;  // the declared extras
  const std::vector<Column> known = trajectory_detail::columns_for(m, standard);
  std::unordered_map<std::string, const Column*> by_name;
  for (const Column& col : known) by_name[col.name] = &col;

  std::set<std::string> seen;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const std::string name(cells[i]);
    const std::string at = where(file, 1) + "column " + std::to_string(i + 1) + ": ";
    if (name.empty()) throw InputError(at + "empty column name");
    if (!seen.insert(name).second) throw InputError(at + "'" + name + "' appears twice in the header");
    h.names.push_back(name);
    const auto it = by_name.find(name);
    if (it != by_name.end()) {
      h.targets.push_back({it->second->block, it->second->index, it->second->block == Block::Rpy});
      trajectory_detail::select(h.channels, it->second->block);
      continue;
    }
    // Not a standard or declared column: keep it as an extra channel (tools may add columns).
    double probe = 0;
    if (parse_double(name, probe)) {
      throw InputError(at + "expected a header line of column names, got the number '" + name +
                       "' (header missing or file truncated at the start)");
    }
    check_name(name, "extra column", file);
    const auto unit = sidecar.units.find(name);
    m.extra_channels.push_back({name, unit == sidecar.units.end() ? "" : unit->second, "not declared in the metadata"});
    h.targets.push_back({Block::Extra, static_cast<int>(m.extra_channels.size()) - 1, false});
    h.channels.extra = true;
  }
  // A channel is all of its columns or none (time, phase and q always).
  const std::vector<Column> expected = trajectory_detail::columns_for(m, h.channels);
  for (const Column& col : expected) {
    if (col.block == Block::Rpy || seen.count(col.name)) continue;
    const bool required = col.block == Block::Time || col.block == Block::Phase || col.block == Block::Q;
    throw InputError(where(file, 1) + "missing column '" + col.name + "' (" +
                     (required ? std::string("always required")
                               : std::string("the file has other columns of ") + trajectory_detail::block_label(col.block) +
                                     "; a channel has all its columns or none") +
                     ")");
  }
  return h;
}

[[noreturn]] void cell_error(const std::string& file, int line, std::size_t column, const std::string& name,
                             const std::string& what) {
  throw InputError(where(file, line) + "column " + std::to_string(column + 1) + " ('" + name + "'): " + what);
}

Trajectory parse_trajectory(std::string_view csv, Sidecar sidecar, const std::string& file) {
  const Lines lines = split_lines(csv);
  if (lines.lines.empty()) throw InputError(where(file) + "empty file: expected a header line and samples");
  Header header = parse_header(lines.lines[0], sidecar, file);
  const bool complete = sidecar.state.complete;
  std::size_t n_rows = lines.lines.size() - 1;
  if (!lines.last_has_newline) {
    if (complete) {
      throw InputError(where(file, static_cast<int>(lines.lines.size())) +
                       "truncated: the last row has no line end (the metadata says the file is complete)");
    }
    if (n_rows > 0) --n_rows;  // an unfinished log: the writer stopped inside this row
  }
  if (complete && n_rows != static_cast<std::size_t>(sidecar.state.samples)) {
    throw InputError(where(file) + "truncated or extended: the metadata says " + std::to_string(sidecar.state.samples) +
                     " samples, the data file has " + std::to_string(n_rows) + " rows");
  }
  const bool plan = sidecar.metadata.kind == TrajectoryKind::Plan;
  const int n_phases = static_cast<int>(sidecar.metadata.phase_names.size());
  Trajectory t = make_trajectory(std::move(sidecar.metadata), static_cast<int>(n_rows), header.channels);
  t.metadata.complete = complete;

  std::vector<SampleMatrix*> matrices;
  for (const Target& target : header.targets) matrices.push_back(trajectory_detail::double_block(t, target.block));
  std::vector<std::string_view> cells;
  for (std::size_t r = 0; r < n_rows; ++r) {
    const int line = static_cast<int>(r) + 2;
    const int k = static_cast<int>(r);
    split_cells(lines.lines[r + 1], cells);
    if (cells.size() != header.targets.size()) {
      throw InputError(where(file, line) + "expected " + std::to_string(header.targets.size()) + " cells, found " +
                       std::to_string(cells.size()) + " (row truncated or corrupted)");
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const Target& target = header.targets[c];
      if (target.ignored) continue;
      double value = 0;
      if (!parse_double(cells[c], value)) {
        cell_error(file, line, c, header.names[c], "expected a number, got '" + std::string(cells[c]) + "'");
      }
      switch (target.block) {
        case Block::Time:
          if (!std::isfinite(value)) cell_error(file, line, c, header.names[c], "time must be finite");
          if (k > 0 && !(value > t.time[k - 1])) {
            cell_error(file, line, c, header.names[c], "time must increase strictly, got " + std::string(cells[c]) +
                                                           " after " + std::to_string(t.time[k - 1]));
          }
          t.time[k] = value;
          break;
        case Block::Phase:
          if (!(value >= 0 && value < n_phases && value == std::floor(value))) {
            cell_error(file, line, c, header.names[c], "expected a phase code 0.." + std::to_string(n_phases - 1) +
                                                           " (see 'phases' in the metadata), got " + std::string(cells[c]));
          }
          t.phase[k] = static_cast<int>(value);
          break;
        case Block::ContactActive:
          if (value != 0 && value != 1) cell_error(file, line, c, header.names[c], "expected 0 or 1, got " + std::string(cells[c]));
          t.contact_active(k, target.index) = static_cast<int>(value);
          break;
        default:
          if (plan && !std::isfinite(value)) {
            cell_error(file, line, c, header.names[c], "non-finite value '" + std::string(cells[c]) +
                                                           "' (plans must be finite; only logs may hold nan)");
          }
          (*matrices[c])(k, target.index) = value;
      }
    }
  }
  if (complete) {
    const std::uint64_t checksum = fnv1a(kFnvOffset, csv);
    if (checksum != sidecar.state.checksum) {
      throw InputError(where(file) + "the data does not match its metadata checksum (data_fnv1a64 " +
                       hex64(sidecar.state.checksum) + ", file " + hex64(checksum) +
                       "): the file was edited or corrupted, or is paired with another run's .meta.json");
    }
  }
  check_consistent(t, where(file));
  return t;
}

}  // namespace

std::filesystem::path metadata_path(const std::filesystem::path& csv_path) {
  std::filesystem::path out = csv_path;
  out.replace_extension(kMetadataSuffix);
  return out;
}

void write_trajectory(const Trajectory& traj, const std::filesystem::path& csv_path) {
  const std::string file = csv_path.string();
  require_csv_extension(csv_path);
  check_names(traj.metadata, file);
  check_consistent(traj, where(file));
  const std::vector<Column> cols = trajectory_detail::columns_for(traj.metadata, traj.channels());
  if (traj.metadata.kind == TrajectoryKind::Plan) check_plan_finite(traj, cols, file);

  std::string csv;
  csv.reserve(cols.size() * kBytesPerCell * (static_cast<std::size_t>(traj.samples()) + 1));
  append_header(csv, cols);
  for (int k = 0; k < traj.samples(); ++k) append_row(csv, traj, cols, k);
  const SidecarState state{true, traj.samples(), fnv1a(kFnvOffset, csv)};
  // Data first: a crash between the two renames leaves a checksum mismatch, never a silently wrong pair.
  write_file_atomically(csv_path, csv);
  write_file_atomically(metadata_path(csv_path),
                        sidecar_text(traj.metadata, cols, csv_path.filename().string(), state));
}

Trajectory read_trajectory(const std::filesystem::path& csv_path) {
  const std::string file = csv_path.string();
  require_csv_extension(csv_path);
  const std::filesystem::path meta = metadata_path(csv_path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(meta, ec)) {
    throw InputError(where(meta.string()) + "missing: a trajectory is NAME.csv plus its metadata NAME.meta.json "
                     "(docs/trajectory-format.md)");
  }
  Sidecar sidecar = parse_sidecar(read_text_file(meta), meta.string());
  return parse_trajectory(read_text_file(csv_path), std::move(sidecar), file);
}

Trajectory read_trajectory(const std::filesystem::path& csv_path, const Model& model) {
  Trajectory t = read_trajectory(csv_path);
  check_robot(t.metadata, model, metadata_path(csv_path).string());
  return t;
}

// ---------------------------------------------------------------------------------------------------------------
// Streaming log writer

TrajectoryLogWriter::TrajectoryLogWriter(const std::filesystem::path& csv_path, TrajectoryMetadata metadata,
                                         const ChannelSet& channels)
    : csv_path_(csv_path), checksum_(kFnvOffset) {
  const std::string file = csv_path.string();
  require_csv_extension(csv_path);
  AAKD_DEMAND(metadata.kind == TrajectoryKind::Log, "TrajectoryLogWriter writes logs; plans use write_trajectory");
  check_names(metadata, file);
  metadata.complete = false;
  row_ = make_trajectory(std::move(metadata), 1, channels);
  check_consistent(row_, where(file));
  fd_ = ::open(csv_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    const bool exists = errno == EEXIST;
    throw InputError(where(file) + (exists ? std::string("already exists; logs are never overwritten (choose "
                                                         "another name or remove it)")
                                           : std::string("cannot create: ") + std::strerror(errno)));
  }
  columns_ = trajectory_detail::columns_for(row_.metadata, channels);
  try {
    write_file_atomically(metadata_path(csv_path), sidecar_text(row_.metadata, columns_, csv_path.filename().string(),
                                                                SidecarState{false, 0, 0}));
    line_.reserve(columns_.size() * kBytesPerCell);
    append_header(line_, columns_);
    write_all(line_);
  } catch (...) {  // the destructor does not run for a failed constructor: leave no empty log behind
    ::close(fd_);
    ::unlink(csv_path.c_str());
    throw;
  }
}

TrajectoryLogWriter::~TrajectoryLogWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void TrajectoryLogWriter::write_all(std::string_view bytes) {
  AAKD_DEMAND(fd_ >= 0, "TrajectoryLogWriter used after finish()");
  checksum_ = fnv1a(checksum_, bytes);
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(where(csv_path_.string()) + "log write failed after " + std::to_string(samples_) +
                       " samples: " + std::strerror(errno));
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

void TrajectoryLogWriter::append(const TrajectorySample& sample) {
  AAKD_DEMAND(std::isfinite(sample.time) && (samples_ == 0 || sample.time > last_time_),
              "log sample times must be finite and increase strictly");
  AAKD_DEMAND(sample.phase >= 0 && sample.phase < static_cast<int>(row_.metadata.phase_names.size()),
              "log sample phase code out of range of metadata.phase_names");
  AAKD_DEMAND(((sample.contact_active.array() == 0) || (sample.contact_active.array() == 1)).all(),
              "contact flags must be 0 or 1");
  set_sample(row_, 0, sample);
  line_.clear();
  append_row(line_, row_, columns_, 0);
  write_all(line_);
  last_time_ = sample.time;
  ++samples_;
}

void TrajectoryLogWriter::sync() {
  AAKD_DEMAND(fd_ >= 0, "TrajectoryLogWriter used after finish()");
  if (::fdatasync(fd_) != 0) {
    throw InputError(where(csv_path_.string()) + "cannot sync the log to disk: " + std::strerror(errno));
  }
}

void TrajectoryLogWriter::finish(const std::map<std::string, std::string>& notes) {
  sync();
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw InputError(where(csv_path_.string()) + "closing the log failed: " + std::strerror(errno));
  for (const auto& [key, value] : notes) row_.metadata.notes[key] = value;
  row_.metadata.complete = true;
  write_file_atomically(metadata_path(csv_path_), sidecar_text(row_.metadata, columns_, csv_path_.filename().string(),
                                                               SidecarState{true, samples_, checksum_}));
}

}  // namespace aakd
