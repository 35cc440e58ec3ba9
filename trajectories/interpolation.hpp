#pragma once
/// Sampling a trajectory between its samples.
///
///  - Positions with a rate channel use cubic Hermite interpolation with that rate: joint angles with q̇, base
///    position with R_WB v_B, CoM position with CoM velocity, v with vdot, centroidal momentum with its rate.
///    Without the rate channel they are linear.
///  - Base orientation: quaternion slerp along the shortest arc (never componentwise), result unit norm.
///  - Torques, contact positions and forces, vdot, extras: linear (forces jump at contact events; a cubic would
///    overshoot).
///  - Phase and contact flags: zero-order hold, the value of the sample at or before t.
/// At a sample time the result is that sample exactly.
#include "trajectories/trajectory.hpp"

namespace aakd {

/// Samples `traj` at time t (s), which must lie in [time(0), time(N−1)] (callers clamp explicitly).
/// `out` is resized only when its sizes differ, so a controller calling this every tick does not allocate.
void sample_at(const Trajectory& traj, double t, TrajectorySample& out);
TrajectorySample sample_at(const Trajectory& traj, double t);

/// Index k of the segment [time(k), time(k+1)) holding t; N−1 when t is the last sample time.
int segment_index(const Trajectory& traj, double t);

}  // namespace aakd
