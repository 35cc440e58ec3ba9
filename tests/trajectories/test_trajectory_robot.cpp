// Trajectory files against the shipped robots loaded by the URDF loader: names and hash come from the model, and a
// file made for one robot is refused for another.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include <unistd.h>

#include "models/error.hpp"
#include "models/urdf_loader.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd {
namespace {

namespace fs = std::filesystem;
const fs::path kRobots = fs::path(AAKD_SOURCE_DIR) / "models" / "robots";

TEST(TrajectoryRobot, ShippedHumanoidRoundTripsAndOtherRobotIsRefused) {
  const Model humanoid = load_model(kRobots / "mit_humanoid.urdf");
  const Model humanoid_18 = load_model(kRobots / "mit_humanoid_18dof.urdf");
  ASSERT_NE(humanoid.hash, humanoid_18.hash);

  TrajectoryMetadata m = metadata_for(humanoid, TrajectoryKind::Plan);
  m.phase_names = {"standing"};
  ChannelSet c;
  c.v = c.tau = c.contact_active = c.contact_f_W = true;
  Trajectory t = make_trajectory(m, 2, c);
  t.time << 0, 0.01;
  EXPECT_EQ(t.q.cols(), humanoid.nq);
  EXPECT_EQ(t.v.cols(), humanoid.nv);

  const fs::path dir = fs::temp_directory_path() / ("aakd_traj_robot_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  write_trajectory(t, dir / "plan.csv");
  const Trajectory r = read_trajectory(dir / "plan.csv", humanoid);
  EXPECT_EQ(r.metadata.joint_names, humanoid.joint_names);
  EXPECT_FALSE(r.metadata.contact_names.empty());  // the feet's toe and heel points
  try {
    read_trajectory(dir / "plan.csv", humanoid_18);
    ADD_FAILURE() << "a file for one robot must be refused for another";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("made for robot '" + humanoid.name + "' (hash " + humanoid.hash + ")"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr(humanoid_18.hash));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace aakd
