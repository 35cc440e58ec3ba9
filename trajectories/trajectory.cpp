#include "trajectories/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "models/error.hpp"
#include "models/model.hpp"
#include "trajectories/columns.hpp"

namespace aakd {
namespace trajectory_detail {
namespace {

constexpr const char* kXyz[3] = {"x", "y", "z"};

void add_xyz(std::vector<Column>& out, const std::string& prefix, const char* unit, Block block, int first) {
  for (int i = 0; i < 3; ++i) out.push_back({prefix + kXyz[i], unit, block, first + i});
}

/// Base twist (or its rate) and joint rates: [ω_B, v_B, q̇].
void add_tangent(std::vector<Column>& out, const TrajectoryMetadata& m, Block block, const char* rate_prefix,
                 const char* joint_prefix, const char* angular_unit, const char* linear_unit) {
  add_xyz(out, std::string("base/") + rate_prefix + "omega_B/", angular_unit, block, 0);
  add_xyz(out, std::string("base/") + rate_prefix + "v_B/", linear_unit, block, 3);
  for (std::size_t j = 0; j < m.joint_names.size(); ++j) {
    out.push_back({joint_prefix + m.joint_names[j], angular_unit, block, 6 + static_cast<int>(j)});
  }
}

}  // namespace

std::vector<Column> columns_for(const TrajectoryMetadata& m, const ChannelSet& c) {
  std::vector<Column> out;
  out.push_back({"time", "s", Block::Time, 0});
  out.push_back({"phase", "", Block::Phase, 0});
  add_xyz(out, "base/p_W/", "m", Block::Q, 0);
  const char* quat[4] = {"w", "x", "y", "z"};
  for (int i = 0; i < 4; ++i) out.push_back({std::string("base/quat_WB/") + quat[i], "", Block::Q, 3 + i});
  for (std::size_t j = 0; j < m.joint_names.size(); ++j) {
    out.push_back({"q/" + m.joint_names[j], "rad", Block::Q, 7 + static_cast<int>(j)});
  }
  const char* rpy[3] = {"roll", "pitch", "yaw"};
  for (int i = 0; i < 3; ++i) out.push_back({std::string("base/rpy/") + rpy[i], "rad", Block::Rpy, i});
  if (c.v) add_tangent(out, m, Block::V, "", "qd/", "rad/s", "m/s");
  if (c.vdot) add_tangent(out, m, Block::Vdot, "d", "qdd/", "rad/s^2", "m/s^2");
  if (c.tau) {
    for (std::size_t j = 0; j < m.joint_names.size(); ++j) {
      out.push_back({"tau/" + m.joint_names[j], "N*m", Block::Tau, static_cast<int>(j)});
    }
  }
  const int nc = static_cast<int>(m.contact_names.size());
  if (c.contact_active) {
    for (int i = 0; i < nc; ++i) out.push_back({"contact/" + m.contact_names[i] + "/active", "", Block::ContactActive, i});
  }
  if (c.contact_p_W) {
    for (int i = 0; i < nc; ++i) add_xyz(out, "contact/" + m.contact_names[i] + "/p_W/", "m", Block::ContactP, 3 * i);
  }
  if (c.contact_f_W) {
    for (int i = 0; i < nc; ++i) add_xyz(out, "contact/" + m.contact_names[i] + "/f_W/", "N", Block::ContactF, 3 * i);
  }
  if (c.com_p_W) add_xyz(out, "com/p_W/", "m", Block::ComP, 0);
  if (c.com_v_W) add_xyz(out, "com/v_W/", "m/s", Block::ComV, 0);
  if (c.h_G) {
    add_xyz(out, "centroidal/k_W/", "N*m*s", Block::H, 0);
    add_xyz(out, "centroidal/l_W/", "kg*m/s", Block::H, 3);
  }
  if (c.hdot_G) {
    add_xyz(out, "centroidal/dk_W/", "N*m", Block::Hdot, 0);
    add_xyz(out, "centroidal/dl_W/", "N", Block::Hdot, 3);
  }
  if (c.extra) {
    for (std::size_t i = 0; i < m.extra_channels.size(); ++i) {
      out.push_back({m.extra_channels[i].name, m.extra_channels[i].unit, Block::Extra, static_cast<int>(i)});
    }
  }
  return out;
}

const SampleMatrix* double_block(const Trajectory& t, Block block) {
  return double_block(const_cast<Trajectory&>(t), block);
}

SampleMatrix* double_block(Trajectory& t, Block block) {
  switch (block) {
    case Block::Q: return &t.q;
    case Block::V: return &t.v;
    case Block::Vdot: return &t.vdot;
    case Block::Tau: return &t.tau;
    case Block::ContactP: return &t.contact_p_W;
    case Block::ContactF: return &t.contact_f_W;
    case Block::ComP: return &t.com_p_W;
    case Block::ComV: return &t.com_v_W;
    case Block::H: return &t.h_G;
    case Block::Hdot: return &t.hdot_G;
    case Block::Extra: return &t.extra;
    case Block::Time:
    case Block::Phase:
    case Block::Rpy:
    case Block::ContactActive: return nullptr;
  }
  return nullptr;
}

namespace {
bool* flag_of(ChannelSet& c, Block block) {
  switch (block) {
    case Block::V: return &c.v;
    case Block::Vdot: return &c.vdot;
    case Block::Tau: return &c.tau;
    case Block::ContactActive: return &c.contact_active;
    case Block::ContactP: return &c.contact_p_W;
    case Block::ContactF: return &c.contact_f_W;
    case Block::ComP: return &c.com_p_W;
    case Block::ComV: return &c.com_v_W;
    case Block::H: return &c.h_G;
    case Block::Hdot: return &c.hdot_G;
    case Block::Extra: return &c.extra;
    case Block::Time:
    case Block::Phase:
    case Block::Q:
    case Block::Rpy: return nullptr;
  }
  return nullptr;
}
}  // namespace

bool selects(const ChannelSet& channels, Block block) {
  const bool* flag = flag_of(const_cast<ChannelSet&>(channels), block);
  return flag == nullptr || *flag;
}

void select(ChannelSet& channels, Block block) {
  if (bool* flag = flag_of(channels, block)) *flag = true;
}

const char* block_label(Block block) {
  switch (block) {
    case Block::Time: return "time";
    case Block::Phase: return "phase";
    case Block::Q: return "configuration q";
    case Block::Rpy: return "derived roll/pitch/yaw";
    case Block::V: return "velocity v";
    case Block::Vdot: return "acceleration vdot";
    case Block::Tau: return "joint torques tau";
    case Block::ContactActive: return "contact flags";
    case Block::ContactP: return "contact positions";
    case Block::ContactF: return "contact forces";
    case Block::ComP: return "CoM position";
    case Block::ComV: return "CoM velocity";
    case Block::H: return "centroidal momentum";
    case Block::Hdot: return "centroidal momentum rate";
    case Block::Extra: return "extra channels";
  }
  return "?";
}

Eigen::Vector3d roll_pitch_yaw(double w, double x, double y, double z) {
  const double norm = std::sqrt(w * w + x * x + y * y + z * z);
  w /= norm, x /= norm, y /= norm, z /= norm;
  const double roll = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
  const double pitch = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
  const double yaw = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
  return {roll, pitch, yaw};
}

}  // namespace trajectory_detail

using trajectory_detail::Block;

namespace {

struct BlockShape {
  Block block;
  int width;
};

std::vector<BlockShape> double_blocks(const TrajectoryMetadata& m) {
  const int n = static_cast<int>(m.joint_names.size());
  const int nc = static_cast<int>(m.contact_names.size());
  return {{Block::Q, 7 + n},           {Block::V, 6 + n},        {Block::Vdot, 6 + n}, {Block::Tau, n},
          {Block::ContactP, 3 * nc},   {Block::ContactF, 3 * nc}, {Block::ComP, 3},     {Block::ComV, 3},
          {Block::H, 6},               {Block::Hdot, 6},          {Block::Extra, static_cast<int>(m.extra_channels.size())}};
}

/// Copies row k of `m` into `out` (empty when the channel is absent).
void copy_row(const SampleMatrix& m, int k, Eigen::VectorXd& out) {
  if (m.rows() == 0) {
    out.resize(0);
    return;
  }
  out = m.row(k).transpose();
}

}  // namespace

ChannelSet Trajectory::channels() const {
  ChannelSet c;
  for (const BlockShape& b : double_blocks(metadata)) {
    if (b.block != Block::Q && trajectory_detail::double_block(*this, b.block)->rows() > 0) {
      trajectory_detail::select(c, b.block);
    }
  }
  c.contact_active = contact_active.rows() > 0;
  return c;
}

std::vector<std::string> Trajectory::column_names() const {
  std::vector<std::string> names;
  for (const auto& col : trajectory_detail::columns_for(metadata, channels())) names.push_back(col.name);
  return names;
}

Eigen::VectorXd Trajectory::column(std::string_view name) const {
  for (const auto& col : trajectory_detail::columns_for(metadata, channels())) {
    if (col.name != name) continue;
    switch (col.block) {
      case Block::Time: return time;
      case Block::Phase: return phase.cast<double>();
      case Block::ContactActive: return contact_active.col(col.index).cast<double>();
      case Block::Rpy: {
        Eigen::VectorXd out(samples());
        for (int k = 0; k < samples(); ++k) {
          out[k] = trajectory_detail::roll_pitch_yaw(q(k, 3), q(k, 4), q(k, 5), q(k, 6))[col.index];
        }
        return out;
      }
      default: return trajectory_detail::double_block(*this, col.block)->col(col.index);
    }
  }
  throw InputError("trajectory has no column '" + std::string(name) + "' (names are listed in "
                   "docs/trajectory-format.md; the robot is '" + metadata.robot_name + "')");
}

const std::string& Trajectory::phase_name(int k) const {
  AAKD_DEMAND(k >= 0 && k < samples(), "sample index out of range");
  const int code = phase[k];
  AAKD_DEMAND(code >= 0 && code < static_cast<int>(metadata.phase_names.size()), "phase code out of range");
  return metadata.phase_names[code];
}

Trajectory make_trajectory(TrajectoryMetadata metadata, int samples, const ChannelSet& channels) {
  AAKD_DEMAND(samples >= 0, "negative sample count");
  Trajectory t;
  t.metadata = std::move(metadata);
  t.time = Eigen::VectorXd::Zero(samples);
  t.phase = Eigen::VectorXi::Zero(samples);
  for (const BlockShape& b : double_blocks(t.metadata)) {
    if (trajectory_detail::selects(channels, b.block)) {
      *trajectory_detail::double_block(t, b.block) = SampleMatrix::Zero(samples, b.width);
    }
  }
  t.q.col(3).setOnes();  // identity quaternion (w = 1)
  if (channels.contact_active) t.contact_active = FlagMatrix::Zero(samples, t.n_contacts());
  return t;
}

void get_sample(const Trajectory& t, int k, TrajectorySample& out) {
  AAKD_DEMAND(k >= 0 && k < t.samples(), "sample index out of range");
  out.time = t.time[k];
  out.phase = t.phase[k];
  copy_row(t.q, k, out.q);
  copy_row(t.v, k, out.v);
  copy_row(t.vdot, k, out.vdot);
  copy_row(t.tau, k, out.tau);
  if (t.contact_active.rows() > 0) {
    out.contact_active = t.contact_active.row(k).transpose();
  } else {
    out.contact_active.resize(0);
  }
  copy_row(t.contact_p_W, k, out.contact_p_W);
  copy_row(t.contact_f_W, k, out.contact_f_W);
  copy_row(t.com_p_W, k, out.com_p_W);
  copy_row(t.com_v_W, k, out.com_v_W);
  copy_row(t.h_G, k, out.h_G);
  copy_row(t.hdot_G, k, out.hdot_G);
  copy_row(t.extra, k, out.extra);
}

namespace {
void put_row(SampleMatrix& m, int k, const Eigen::VectorXd& value, const char* name) {
  AAKD_DEMAND(value.size() == m.cols() || (m.rows() == 0 && value.size() == 0),
              std::string("sample channel ") + name + " has size " + std::to_string(value.size()) +
                  ", the trajectory expects " + std::to_string(m.cols()));
  if (m.rows() > 0) m.row(k) = value.transpose();
}
}  // namespace

void set_sample(Trajectory& t, int k, const TrajectorySample& s) {
  AAKD_DEMAND(k >= 0 && k < t.samples(), "sample index out of range");
  t.time[k] = s.time;
  t.phase[k] = s.phase;
  put_row(t.q, k, s.q, "q");
  put_row(t.v, k, s.v, "v");
  put_row(t.vdot, k, s.vdot, "vdot");
  put_row(t.tau, k, s.tau, "tau");
  AAKD_DEMAND(s.contact_active.size() == t.contact_active.cols() ||
                  (t.contact_active.rows() == 0 && s.contact_active.size() == 0),
              "sample channel contact_active has the wrong size");
  if (t.contact_active.rows() > 0) t.contact_active.row(k) = s.contact_active.transpose();
  put_row(t.contact_p_W, k, s.contact_p_W, "contact_p_W");
  put_row(t.contact_f_W, k, s.contact_f_W, "contact_f_W");
  put_row(t.com_p_W, k, s.com_p_W, "com_p_W");
  put_row(t.com_v_W, k, s.com_v_W, "com_v_W");
  put_row(t.h_G, k, s.h_G, "h_G");
  put_row(t.hdot_G, k, s.hdot_G, "hdot_G");
  put_row(t.extra, k, s.extra, "extra");
}

void check_consistent(const Trajectory& t, const std::string& context) {
  const int n = t.samples();
  const auto fail = [&](const std::string& what) { throw InputError(context + what); };
  if (t.metadata.phase_names.empty()) fail("metadata: phase_names is empty; a trajectory needs at least one phase");
  if (t.phase.size() != n) fail("phase has " + std::to_string(t.phase.size()) + " samples, time has " + std::to_string(n));
  for (const BlockShape& b : double_blocks(t.metadata)) {
    const SampleMatrix& m = *trajectory_detail::double_block(t, b.block);
    const bool required = b.block == Block::Q;
    if (!required && m.size() == 0 && m.rows() == 0) continue;
    if (m.rows() != n || m.cols() != b.width) {
      fail(std::string(trajectory_detail::block_label(b.block)) + ": expected " + std::to_string(n) + " x " +
           std::to_string(b.width) + " (samples x width from the metadata), got " + std::to_string(m.rows()) + " x " +
           std::to_string(m.cols()));
    }
  }
  if (t.contact_active.rows() > 0 && (t.contact_active.rows() != n || t.contact_active.cols() != t.n_contacts())) {
    fail("contact flags: expected " + std::to_string(n) + " x " + std::to_string(t.n_contacts()));
  }
  const int n_phases = static_cast<int>(t.metadata.phase_names.size());
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(t.time[k])) fail("time: sample " + std::to_string(k) + " is not finite");
    if (k > 0 && !(t.time[k] > t.time[k - 1])) {
      fail("time: must increase strictly; sample " + std::to_string(k) + " is at " + std::to_string(t.time[k]) +
           " s after " + std::to_string(t.time[k - 1]) + " s");
    }
    if (t.phase[k] < 0 || t.phase[k] >= n_phases) {
      fail("phase: sample " + std::to_string(k) + " has code " + std::to_string(t.phase[k]) + ", expected 0.." +
           std::to_string(n_phases - 1));
    }
  }
  if (t.contact_active.size() > 0 && ((t.contact_active.array() != 0) && (t.contact_active.array() != 1)).any()) {
    fail("contact flags: expected only 0 and 1");
  }
}

void check_robot(const TrajectoryMetadata& m, const Model& model, const std::string& file) {
  if (m.robot_name != model.name || m.robot_hash != model.hash) {
    throw InputError(where(file) + "robot: this trajectory was made for robot '" + m.robot_name + "' (hash " +
                     m.robot_hash + "), but the loaded model is '" + model.name + "' (hash " + model.hash + ", from " +
                     model.source + ")");
  }
  if (m.joint_names != model.joint_names) {
    throw InputError(where(file) + "joints: the file's joint list differs from model '" + model.name +
                     "' although the hash matches (" + std::to_string(m.joint_names.size()) + " vs " +
                     std::to_string(model.joint_names.size()) + " joints)");
  }
  for (const std::string& c : m.contact_names) {
    const auto named_c = [&](const ContactPoint& p) { return p.name == c; };
    if (std::none_of(model.contacts.begin(), model.contacts.end(), named_c)) {
      throw InputError(where(file) + "contacts: contact '" + c + "' is not a contact of model '" + model.name + "'");
    }
  }
}

TrajectoryMetadata metadata_for(const Model& model, TrajectoryKind kind) {
  TrajectoryMetadata m;
  m.kind = kind;
  m.robot_name = model.name;
  m.robot_hash = model.hash;
  m.joint_names = model.joint_names;
  for (const ContactPoint& c : model.contacts) {
    if (c.role == ContactRole::Foot) m.contact_names.push_back(c.name);
  }
  return m;
}

std::string_view to_string(TrajectoryKind kind) { return kind == TrajectoryKind::Plan ? "plan" : "log"; }

}  // namespace aakd
