#include "trajectories/interpolation.hpp"

#include <algorithm>

#include <Eigen/Geometry>

#include "models/error.hpp"

namespace aakd {
namespace {

/// Cubic Hermite basis at s ∈ [0, 1] over a segment of length dt, position p and rate m at both ends.
struct Hermite {
  double h00, h10, h01, h11;
  Hermite(double s, double dt)
      : h00(2 * s * s * s - 3 * s * s + 1),
        h10((s * s * s - 2 * s * s + s) * dt),
        h01(-2 * s * s * s + 3 * s * s),
        h11((s * s * s - s * s) * dt) {}
};

template <class Out>
void lerp_rows(const SampleMatrix& m, int k, double s, Out&& out) {
  out = (1 - s) * m.row(k).transpose() + s * m.row(k + 1).transpose();
}

void lerp(const SampleMatrix& m, int k, double s, Eigen::VectorXd& out) {
  if (m.rows() == 0) {
    out.resize(0);
    return;
  }
  out.resize(m.cols());
  lerp_rows(m, k, s, out);
}

/// Columns [first, first + width) of `pos` with rates at columns [rate_first, ...) of `rate`; linear when no rate.
void hermite(const SampleMatrix& pos, int first, int width, const SampleMatrix& rate, int rate_first, int k,
             double s, double dt, Eigen::Ref<Eigen::VectorXd> out) {
  const auto p0 = pos.row(k).segment(first, width).transpose();
  const auto p1 = pos.row(k + 1).segment(first, width).transpose();
  if (rate.rows() == 0) {
    out = (1 - s) * p0 + s * p1;
    return;
  }
  const Hermite b(s, dt);
  out = b.h00 * p0 + b.h10 * rate.row(k).segment(rate_first, width).transpose() + b.h01 * p1 +
        b.h11 * rate.row(k + 1).segment(rate_first, width).transpose();
}

void hermite_all(const SampleMatrix& pos, const SampleMatrix& rate, int k, double s, double dt, Eigen::VectorXd& out) {
  if (pos.rows() == 0) {
    out.resize(0);
    return;
  }
  out.resize(pos.cols());
  hermite(pos, 0, static_cast<int>(pos.cols()), rate, 0, k, s, dt, out);
}

Eigen::Quaterniond base_quaternion_at(const SampleMatrix& q, int k) {
  return Eigen::Quaterniond(q(k, 3), q(k, 4), q(k, 5), q(k, 6)).normalized();
}

}  // namespace

int segment_index(const Trajectory& traj, double t) {
  const int n = traj.samples();
  AAKD_DEMAND(n > 0, "cannot sample an empty trajectory");
  AAKD_DEMAND(t >= traj.time[0] && t <= traj.time[n - 1],
              "sample time " + std::to_string(t) + " s outside the trajectory [" + std::to_string(traj.time[0]) +
                  ", " + std::to_string(traj.time[n - 1]) + "] s");
  const double* begin = traj.time.data();
  const double* after = std::upper_bound(begin, begin + n, t);  // first sample later than t
  return static_cast<int>(after - begin) - 1;
}

void sample_at(const Trajectory& traj, double t, TrajectorySample& out) {
  const int k = segment_index(traj, t);
  if (t == traj.time[k]) {
    get_sample(traj, k, out);  // exact at the samples
    return;
  }
  const double dt = traj.time[k + 1] - traj.time[k];
  const double s = (t - traj.time[k]) / dt;
  const int n = traj.n_joints();
  out.time = t;
  out.phase = traj.phase[k];
  if (traj.contact_active.rows() > 0) {
    out.contact_active = traj.contact_active.row(k).transpose();
  } else {
    out.contact_active.resize(0);
  }

  // Configuration: base position (Hermite with the world-frame base velocity), slerp, joints (Hermite with q̇).
  out.q.resize(traj.q.cols());
  const Eigen::Quaterniond quat0 = base_quaternion_at(traj.q, k), quat1 = base_quaternion_at(traj.q, k + 1);
  if (traj.v.rows() > 0) {
    // ṗ_W = R_WB v_B at both ends.
    const Eigen::Vector3d pdot0_W = quat0 * Eigen::Vector3d(traj.v.row(k).segment<3>(3).transpose());
    const Eigen::Vector3d pdot1_W = quat1 * Eigen::Vector3d(traj.v.row(k + 1).segment<3>(3).transpose());
    const Hermite b(s, dt);
    out.q.head<3>() = b.h00 * traj.q.row(k).head<3>().transpose() + b.h10 * pdot0_W +
                      b.h01 * traj.q.row(k + 1).head<3>().transpose() + b.h11 * pdot1_W;
    hermite(traj.q, 7, n, traj.v, 6, k, s, dt, out.q.tail(n));
  } else {
    out.q.head<3>() = (1 - s) * traj.q.row(k).head<3>().transpose() + s * traj.q.row(k + 1).head<3>().transpose();
    out.q.tail(n) = (1 - s) * traj.q.row(k).tail(n).transpose() + s * traj.q.row(k + 1).tail(n).transpose();
  }
  const Eigen::Quaterniond quat = quat0.slerp(s, quat1).normalized();  // Eigen's slerp takes the shortest arc
  out.q.segment<4>(3) << quat.w(), quat.x(), quat.y(), quat.z();

  hermite_all(traj.v, traj.vdot, k, s, dt, out.v);
  lerp(traj.vdot, k, s, out.vdot);
  lerp(traj.tau, k, s, out.tau);
  lerp(traj.contact_p_W, k, s, out.contact_p_W);
  lerp(traj.contact_f_W, k, s, out.contact_f_W);
  hermite_all(traj.com_p_W, traj.com_v_W, k, s, dt, out.com_p_W);
  lerp(traj.com_v_W, k, s, out.com_v_W);
  hermite_all(traj.h_G, traj.hdot_G, k, s, dt, out.h_G);
  lerp(traj.hdot_G, k, s, out.hdot_G);
  lerp(traj.extra, k, s, out.extra);
}

TrajectorySample sample_at(const Trajectory& traj, double t) {
  TrajectorySample out;
  sample_at(traj, t, out);
  return out;
}

}  // namespace aakd
