#pragma once
/// The column layout of docs/trajectory-format.md: which channel block and index each named column holds.
/// Internal to trajectories/ (trajectory.cpp and trajectory_io.cpp share it); users go through Trajectory.
#include <string>
#include <vector>

#include "trajectories/trajectory.hpp"

namespace aakd::trajectory_detail {

enum class Block { Time, Phase, Q, Rpy, V, Vdot, Tau, ContactActive, ContactP, ContactF, ComP, ComV, H, Hdot, Extra };

struct Column {
  std::string name;
  std::string unit;
  Block block;
  int index;  ///< column inside the block's matrix
};

/// Columns of the blocks that `channels` selects, in file order (time, phase, q, derived rpy, v, ...).
std::vector<Column> columns_for(const TrajectoryMetadata& metadata, const ChannelSet& channels);

/// The matrix behind a double block; nullptr for Time, Phase, Rpy and ContactActive.
const SampleMatrix* double_block(const Trajectory& traj, Block block);
SampleMatrix* double_block(Trajectory& traj, Block block);

/// Whether `channels` selects `block` (Time, Phase, Q, Rpy: always).
bool selects(const ChannelSet& channels, Block block);
void select(ChannelSet& channels, Block block);

/// Short name of a block for messages ("q", "tau", "contact forces").
const char* block_label(Block block);

/// Derived roll, pitch, yaw (rad, Z-Y-X: R = Rz(yaw) Ry(pitch) Rx(roll)) of a (w, x, y, z) quaternion.
Eigen::Vector3d roll_pitch_yaw(double w, double x, double y, double z);

}  // namespace aakd::trajectory_detail
