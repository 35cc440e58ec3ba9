#pragma once
/// Reading and writing trajectory files (docs/trajectory-format.md, version kTrajectoryFormatVersion).
///
/// A trajectory on disk is two files: `NAME.csv` (one header line of column names, then one line per sample,
/// numbers only: PlotJuggler and pandas load it as is) and its sidecar `NAME.meta.json` (format, version, robot,
/// joint/contact/phase names, units, producer, solver statistics, motion spec, sample count and data checksum).
///  - Plans: write_trajectory writes both atomically (temp file + rename).
///  - Logs: TrajectoryLogWriter streams rows as they happen, so a run that faults or crashes keeps every row up to
///    there; finish() marks the log complete.
#include <cstdint>
#include <filesystem>
#include <string>

#include "trajectories/trajectory.hpp"

namespace aakd {
namespace trajectory_detail {
struct Column;
}

/// NAME.csv → NAME.meta.json.
std::filesystem::path metadata_path(const std::filesystem::path& csv_path);

/// Writes `traj` to `csv_path` (must end in .csv) and its sidecar, each atomically; marks it complete.
/// Throws InputError when the trajectory is inconsistent (check_consistent), a plan holds a non-finite value,
/// or a file cannot be written.
void write_trajectory(const Trajectory& traj, const std::filesystem::path& csv_path);

/// Reads a trajectory; throws InputError naming file, line and column on a missing sidecar, wrong format version,
/// truncated or corrupted data, missing or duplicated columns, or values that break the format's rules.
Trajectory read_trajectory(const std::filesystem::path& csv_path);
/// As above, then check_robot against `model`.
Trajectory read_trajectory(const std::filesystem::path& csv_path, const Model& model);

/// Streams a log to disk, one CSV row per append.
///
/// Each append() hands its row to the kernel (one write(2)), so a crash or abort of this process loses nothing
/// appended; sync() also forces it to the disk (use it at a fault, and periodically if power loss matters).
/// Until finish(), the sidecar says `"complete": false` and readers accept every whole row.
class TrajectoryLogWriter {
 public:
  /// Creates `csv_path` (must end in .csv and must not exist: logs are never overwritten) and its sidecar.
  TrajectoryLogWriter(const std::filesystem::path& csv_path, TrajectoryMetadata metadata, const ChannelSet& channels);
  ~TrajectoryLogWriter();  ///< closes without finishing when finish() was not called: the log stays incomplete
  TrajectoryLogWriter(const TrajectoryLogWriter&) = delete;
  TrajectoryLogWriter& operator=(const TrajectoryLogWriter&) = delete;

  /// Appends one sample; its channel sizes must match the channels given at construction, and its time must be
  /// later than the previous sample's. Throws InputError when the write fails.
  void append(const TrajectorySample& sample);
  void sync();
  /// Syncs, closes the data file and rewrites the sidecar with complete = true, the sample count and checksum.
  /// `notes` are merged into the metadata notes (e.g. {"end", "fault: knee over temperature"}).
  void finish(const std::map<std::string, std::string>& notes = {});

  int samples_written() const { return samples_; }

 private:
  void write_all(std::string_view bytes);

  std::filesystem::path csv_path_;
  Trajectory row_;          ///< one-sample trajectory: the row being formatted (preallocated)
  std::vector<trajectory_detail::Column> columns_;
  std::string line_;        ///< formatting buffer
  int fd_ = -1;
  int samples_ = 0;
  double last_time_ = 0;
  std::uint64_t checksum_;  ///< running FNV-1a of every byte written to the data file
};

}  // namespace aakd
