#pragma once
/// The trajectory data type shared by plans (`aakd plan`) and execution logs (`aakd simulate` / `execute`).
///
/// Samples are time-major: row k of every channel matrix is sample k (RowMajor, so one sample is contiguous).
/// A channel is either present (rows == samples()) or absent (0 × 0). time, phase and q are always present.
/// The file format (docs/trajectory-format.md) maps every channel to named CSV columns.
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

namespace aakd {

struct Model;

/// Version of docs/trajectory-format.md that this code reads and writes.
inline constexpr int kTrajectoryFormatVersion = 1;

using SampleMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using FlagMatrix = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

enum class TrajectoryKind { Plan, Log };

/// A producer-defined per-sample channel (commands, bus voltage, sensor readings, timing...), always double.
struct ExtraChannel {
  std::string name;         ///< column name, e.g. "cmd/tau_ff/right_knee"
  std::string unit;         ///< SI unit, e.g. "N*m"; "" for dimensionless
  std::string description;  ///< one line for the engineer reading the file
};

struct TrajectoryMetadata {
  TrajectoryKind kind = TrajectoryKind::Plan;
  std::string robot_name;                   ///< Model::name of the robot it was made for
  std::string robot_hash;                   ///< Model::hash of that robot
  std::vector<std::string> joint_names;     ///< dim n, order of the joint columns (the model's order)
  std::vector<std::string> contact_names;   ///< dim n_c, contacts that have contact channels
  std::vector<std::string> phase_names;     ///< phase code i means phase_names[i]; at least one entry
  std::vector<ExtraChannel> extra_channels; ///< dim n_extra, columns of Trajectory::extra
  std::string producer;                     ///< what wrote it, e.g. "aakd plan 0.1.0"
  std::string created_utc;                  ///< ISO 8601, filled by the producer
  std::string motion_spec_yaml;             ///< plans: the motion spec YAML text it was solved from
  std::string solver_status;                ///< plans: e.g. "Solve_Succeeded"
  std::map<std::string, double> solver_statistics;  ///< plans: iterations, solve_time_s, objective, ...
  std::map<std::string, std::string> notes;         ///< free-form (fault reason, git describe, ...)
  /// False for a log whose writer never finished (crash or fault): every whole row up to there is kept.
  bool complete = true;
};

/// Which optional channels a trajectory carries.
struct ChannelSet {
  bool v = false;               ///< base twist + joint rates
  bool vdot = false;            ///< dv/dt
  bool tau = false;             ///< joint torques
  bool contact_active = false;  ///< contact flags
  bool contact_p_W = false;     ///< contact point positions
  bool contact_f_W = false;     ///< contact forces
  bool com_p_W = false;
  bool com_v_W = false;
  bool h_G = false;             ///< centroidal momentum
  bool hdot_G = false;
  bool extra = false;           ///< the metadata's extra channels
};

struct Trajectory {
  TrajectoryMetadata metadata;
  Eigen::VectorXd time;        ///< s, dim N, strictly increasing
  Eigen::VectorXi phase;       ///< dim N, index into metadata.phase_names
  SampleMatrix q;              ///< N × nq: [p_WB (m, world), quat_WB (w x y z), joint angles (rad)]
  SampleMatrix v;              ///< N × nv: [ω_B (rad/s), v_B (m/s) in base coordinates, q̇ (rad/s)]
  SampleMatrix vdot;           ///< N × nv: dv/dt componentwise (rad/s², m/s²)
  SampleMatrix tau;            ///< N × n: joint torques (N·m); plans: the AAKD-predicted torques
  FlagMatrix contact_active;   ///< N × n_c: 1 in contact, 0 not
  SampleMatrix contact_p_W;    ///< N × 3 n_c: contact positions, world (m), [x y z] per contact
  SampleMatrix contact_f_W;    ///< N × 3 n_c: force on the robot at the contact, world (N)
  SampleMatrix com_p_W;        ///< N × 3: centre of mass, world (m)
  SampleMatrix com_v_W;        ///< N × 3: CoM velocity, world (m/s)
  SampleMatrix h_G;            ///< N × 6: centroidal momentum [k (N·m·s); l (kg·m/s)] about the CoM, world axes
  SampleMatrix hdot_G;         ///< N × 6: its rate [N·m; N]
  SampleMatrix extra;          ///< N × n_extra, column i is metadata.extra_channels[i]

  int samples() const { return static_cast<int>(time.size()); }
  int n_joints() const { return static_cast<int>(metadata.joint_names.size()); }
  int n_contacts() const { return static_cast<int>(metadata.contact_names.size()); }
  int n_extra() const { return static_cast<int>(metadata.extra_channels.size()); }
  ChannelSet channels() const;

  /// Every column's name in file order (docs/trajectory-format.md), derived base/rpy/* included.
  std::vector<std::string> column_names() const;
  /// One column by its file name ("tau/right_knee", "contact/left_toe/f_W/z", an extra channel, ...), dim N.
  /// Throws InputError naming the column when the trajectory has no such column.
  Eigen::VectorXd column(std::string_view name) const;
  /// The phase name of sample k.
  const std::string& phase_name(int k) const;
};

/// One sample of every channel; absent channels are empty vectors. Also the result of interpolation.
struct TrajectorySample {
  double time = 0;
  int phase = 0;
  Eigen::VectorXd q, v, vdot, tau;
  Eigen::VectorXi contact_active;
  Eigen::VectorXd contact_p_W, contact_f_W, com_p_W, com_v_W, h_G, hdot_G, extra;
};

/// A trajectory of `samples` zeroed samples with the given channels, sized from the metadata
/// (phase 0, identity base quaternions).
Trajectory make_trajectory(TrajectoryMetadata metadata, int samples, const ChannelSet& channels);

/// Copies sample k out (resizing `out` only when its sizes differ) / in (sizes must match the trajectory).
void get_sample(const Trajectory& traj, int k, TrajectorySample& out);
void set_sample(Trajectory& traj, int k, const TrajectorySample& sample);

/// Internal consistency: every present channel has N rows and the width the metadata implies, phase codes and
/// contact flags in range, time strictly increasing and finite. Throws InputError starting with `context`.
void check_consistent(const Trajectory& traj, const std::string& context);

/// Metadata (name, hash, joint and contact names) against a loaded model. Throws InputError naming `file`:
/// "made for robot X (hash H), but the loaded model is Y (hash H2)".
void check_robot(const TrajectoryMetadata& metadata, const Model& model, const std::string& file);

/// Metadata for a trajectory of `model`: robot name and hash, joint names, foot contact names.
TrajectoryMetadata metadata_for(const Model& model, TrajectoryKind kind);

std::string_view to_string(TrajectoryKind kind);

}  // namespace aakd
