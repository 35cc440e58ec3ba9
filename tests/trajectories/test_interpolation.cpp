// Interpolation between samples: exact at the samples, exact for cubics with their rates, slerp on the base
// orientation, zero-order hold on discrete channels.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "models/error.hpp"
#include "test_model.hpp"
#include "trajectories/interpolation.hpp"
#include "trajectories/trajectory.hpp"

namespace aakd {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Interpolating a polynomial the scheme reproduces exactly: only rounding of O(10) operations on O(1) values.
constexpr double kExactTol = 1e-12;

TrajectoryMetadata metadata() {
  TrajectoryMetadata m = metadata_for(test::small_biped(), TrajectoryKind::Plan);
  m.phase_names = {"standing", "takeoff", "flight"};
  return m;
}

Eigen::Vector4d wxyz(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

/// Knots at uneven times; joint 1 follows a cubic, the base yaws at a constant rate while moving along a cubic.
struct CubicCase {
  static double joint(double t) { return 0.3 - 1.2 * t + 0.7 * t * t + 2.5 * t * t * t; }
  static double joint_rate(double t) { return -1.2 + 1.4 * t + 7.5 * t * t; }
  static Eigen::Vector3d p_W(double t) { return {t * t * t, 0.5 * t - t * t, 0.8}; }
  static Eigen::Vector3d pdot_W(double t) { return {3 * t * t, 0.5 - 2 * t, 0}; }
  static constexpr double kYawRate = 0.9;  // rad/s
  static Eigen::Quaterniond R_WB(double t) { return Eigen::Quaterniond(Eigen::AngleAxisd(kYawRate * t, Eigen::Vector3d::UnitZ())); }

  Trajectory traj;
  CubicCase() {
    ChannelSet c;
    c.v = c.tau = c.contact_active = c.com_p_W = c.com_v_W = true;
    const double times[] = {0.0, 0.1, 0.25, 0.3, 0.6};
    traj = make_trajectory(metadata(), 5, c);
    for (int k = 0; k < 5; ++k) {
      const double t = times[k];
      traj.time[k] = t;
      traj.phase[k] = k % 3;
      traj.q.row(k).head<3>() = p_W(t).transpose();
      traj.q.row(k).segment<4>(3) = wxyz(R_WB(t)).transpose();
      traj.q(k, 8) = joint(t);
      traj.v(k, 2) = kYawRate;                                              // ω_B
      traj.v.row(k).segment<3>(3) = (R_WB(t).inverse() * pdot_W(t)).transpose();  // v_B = R_BW ṗ_W
      traj.v(k, 7) = joint_rate(t);
      traj.q(k, 7) = 2.0 * t;  // joint 0: linear, its rate says 2 as well
      traj.v(k, 6) = 2.0;
      traj.tau(k, 0) = 10.0 * k;
      traj.contact_active(k, 0) = k % 2;
      traj.com_p_W.row(k) = p_W(t).transpose();
      traj.com_v_W.row(k) = pdot_W(t).transpose();
    }
  }
};

TEST(Interpolation, AtTheSamplesEqualsTheSamplesExactly) {
  const CubicCase c;
  for (int k = 0; k < c.traj.samples(); ++k) {
    const TrajectorySample s = sample_at(c.traj, c.traj.time[k]);
    TrajectorySample expected;
    get_sample(c.traj, k, expected);
    EXPECT_EQ(s.q, expected.q);
    EXPECT_EQ(s.v, expected.v);
    EXPECT_EQ(s.tau, expected.tau);
    EXPECT_EQ(s.contact_active, expected.contact_active);
    EXPECT_EQ(s.phase, expected.phase);
    EXPECT_EQ(s.com_p_W, expected.com_p_W);
  }
}

TEST(Interpolation, HermiteReproducesCubicsGivenTheirRates) {
  const CubicCase c;
  for (double t : {0.03, 0.099, 0.17, 0.29, 0.45, 0.599}) {
    const TrajectorySample s = sample_at(c.traj, t);
    EXPECT_NEAR(s.q[8], CubicCase::joint(t), kExactTol) << t;
    EXPECT_NEAR(s.q[7], 2.0 * t, kExactTol) << t;
    EXPECT_LT((s.q.head<3>() - CubicCase::p_W(t)).norm(), kExactTol) << t;  // uses ṗ_W = R_WB v_B
    EXPECT_LT((s.com_p_W - CubicCase::p_W(t)).norm(), kExactTol) << t;
  }
}

TEST(Interpolation, WithoutRatesPositionsAreLinear) {
  CubicCase c;
  Trajectory t = c.traj;
  t.v.resize(0, 0);
  t.com_v_W.resize(0, 0);
  const double mid = 0.5 * (t.time[1] + t.time[2]);
  const TrajectorySample s = sample_at(t, mid);
  EXPECT_NEAR(s.q[8], 0.5 * (t.q(1, 8) + t.q(2, 8)), kExactTol);
  EXPECT_NEAR(s.com_p_W[0], 0.5 * (t.com_p_W(1, 0) + t.com_p_W(2, 0)), kExactTol);
  EXPECT_EQ(s.v.size(), 0);
  EXPECT_NEAR(s.tau[0], 15.0, kExactTol);  // torques are linear
}

TEST(Interpolation, OrientationIsSlerpAlongTheShortestArc) {
  const CubicCase c;
  for (double t : {0.05, 0.2, 0.42}) {
    const TrajectorySample s = sample_at(c.traj, t);
    const Eigen::Quaterniond got(s.q[3], s.q[4], s.q[5], s.q[6]);
    EXPECT_NEAR(got.norm(), 1.0, kExactTol);
    // Constant-rate yaw: slerp is exact (the angle is linear in time).
    EXPECT_LT(got.angularDistance(CubicCase::R_WB(t)), kExactTol) << t;
  }
  // A flip: pitch through ±90° and beyond, second knot stored with the opposite sign (same rotation).
  ChannelSet none;
  Trajectory flip = make_trajectory(metadata(), 2, none);
  flip.time << 0, 1;
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(0.2 + 0.8 * kPi, Eigen::Vector3d::UnitY()));
  flip.q.row(0).segment<4>(3) = wxyz(q0).transpose();
  flip.q.row(1).segment<4>(3) = (-wxyz(q1)).transpose();
  const TrajectorySample s = sample_at(flip, 0.5);
  const Eigen::Quaterniond mid(s.q[3], s.q[4], s.q[5], s.q[6]);
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(0.2 + 0.4 * kPi, Eigen::Vector3d::UnitY()));
  EXPECT_LT(mid.angularDistance(expected), kExactTol);
}

TEST(Interpolation, PhaseAndContactFlagsHoldUntilTheNextSample) {
  const CubicCase c;
  const double just_before = std::nextafter(c.traj.time[2], 0.0);
  const TrajectorySample before = sample_at(c.traj, just_before);
  EXPECT_EQ(before.phase, c.traj.phase[1]);
  EXPECT_EQ(before.contact_active[0], c.traj.contact_active(1, 0));
  const TrajectorySample at = sample_at(c.traj, c.traj.time[2]);
  EXPECT_EQ(at.phase, c.traj.phase[2]);
  EXPECT_EQ(at.contact_active[0], c.traj.contact_active(2, 0));
  EXPECT_EQ(segment_index(c.traj, c.traj.time[4]), 4);
}

TEST(Interpolation, OutsideTheTrajectoryIsAnError) {
  const CubicCase c;
  EXPECT_THROW(sample_at(c.traj, -1e-9), InternalError);
  EXPECT_THROW(sample_at(c.traj, 0.6 + 1e-9), InternalError);
}

TEST(Interpolation, ReusedOutputKeepsItsStorage) {
  const CubicCase c;
  TrajectorySample s;
  sample_at(c.traj, 0.2, s);
  const double* storage = s.q.data();
  sample_at(c.traj, 0.21, s);
  EXPECT_EQ(s.q.data(), storage);  // no allocation per tick for controllers
}

}  // namespace
}  // namespace aakd
