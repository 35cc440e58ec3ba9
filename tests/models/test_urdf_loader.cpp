// The URDF + actuator loader: the shipped robots load as documented, and every kind of bad file gives an error that
// names the file and the element.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "models/dynamics.hpp"
#include "models/error.hpp"
#include "models/io.hpp"
#include "models/urdf_loader.hpp"

#include <unistd.h>

namespace aakd {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const std::filesystem::path kRobots = std::filesystem::path(AAKD_SOURCE_DIR) / "models/robots";

TEST(ShippedRobot, SixteenJointsAsInThePaper) {
  const Model m = load_model(kRobots / "mit_humanoid.urdf");
  EXPECT_EQ(m.n_joints, 16);
  EXPECT_EQ(m.nq, 23);
  EXPECT_EQ(m.nv, 22);
  const std::vector<std::string> expected = {
      "right_hip_yaw",       "right_hip_abad",      "right_hip_pitch",    "right_knee",        "right_ankle",
      "left_hip_yaw",        "left_hip_abad",       "left_hip_pitch",     "left_knee",         "left_ankle",
      "right_shoulder_pitch", "right_shoulder_abad", "right_elbow",       "left_shoulder_pitch", "left_shoulder_abad",
      "left_elbow"};
  EXPECT_EQ(m.joint_names, expected);
  for (const char* foot : {"right_toe", "right_heel", "left_toe", "left_heel"}) {
    const int c = m.contact_index(foot);
    ASSERT_GE(c, 0) << foot;
    EXPECT_EQ(m.contacts[c].role, ContactRole::Foot);
  }
  EXPECT_EQ(m.foot_contacts().size(), 4u);
  // Table I: knee 12:1 (U12 × belt 2), ankle and elbow 9.33:1, reflected knee inertia 0.02 · 4 = 0.08 kg·m².
  const JointDrive& knee = m.drive[m.joint_index("right_knee")];
  EXPECT_EQ(knee.module, "U12");
  EXPECT_NEAR(knee.gear_ratio, 12.0, 1e-12);
  EXPECT_NEAR(knee.rotor_inertia_spin * 144.0, 0.08, 1e-9);
  EXPECT_NEAR(m.drive[m.joint_index("left_ankle")].gear_ratio, 9.33, 0.01);
  EXPECT_NEAR(m.drive[m.joint_index("left_elbow")].gear_ratio, 9.33, 0.01);
  // Public "Apr 2023" masses (docs/robot-model.md): 24.89 kg, not the paper's ~21 kg.
  EXPECT_NEAR(m.total_mass(), 24.8885, 1e-3);
  EXPECT_EQ(m.hash.size(), 16u);
}

TEST(ShippedRobot, NeutralPoseStandsOnItsSoles) {
  const Model m = load_model(kRobots / "mit_humanoid.urdf");
  Data<double> data(m);
  const VecXd q = neutral_configuration(m);
  forward_kinematics(m, data, q);
  const int toe = m.contact_index("right_toe"), heel = m.contact_index("right_heel");
  const Vec3d p_toe = point_position(data, m.contacts[toe].body, m.contacts[toe].p_B);
  const Vec3d p_heel = point_position(data, m.contacts[heel].body, m.contacts[heel].p_B);
  EXPECT_GT(p_toe.x(), p_heel.x());          // toe ahead (+x is forward)
  EXPECT_NEAR(p_toe.z(), p_heel.z(), 1e-9);  // flat sole at q = 0
  EXPECT_LT(p_toe.z(), -0.6);                // legs hang below the torso
  const int head = m.contact_index("head_contact");
  ASSERT_GE(head, 0);
  EXPECT_GT(point_position(data, m.contacts[head].body, m.contacts[head].p_B).z(), 0.1);
}

TEST(ShippedRobot, EighteenJointVariantLoadsToo) {
  const Model m = load_model(kRobots / "mit_humanoid_18dof.urdf");
  EXPECT_EQ(m.n_joints, 18);
  EXPECT_GE(m.joint_index("left_shoulder_yaw"), 0);
  EXPECT_NE(m.hash, load_model(kRobots / "mit_humanoid.urdf").hash);
}

// ---- bad files ----

ActuatorSet one_joint_actuators() {
  ActuatorSet set;
  set.source = "test.actuators.yaml";
  ModuleSpec module;
  module.name = "U10";
  module.gear_ratio = 6;
  module.output_inertia = 0.0023;
  set.modules["U10"] = module;
  set.joints.push_back({"j1", "U10", 1.0});
  return set;
}

std::string urdf(const std::string& joint_limit, const std::string& inertial) {
  return R"(<robot name="r"><link name="base"><inertial><mass value="2"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
<link name="l1">)" + inertial + R"(</link>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>)" + joint_limit +
         R"(</joint></robot>)";
}
const std::string kGoodLimit = R"(<limit lower="-1" upper="1" effort="10" velocity="5"/>)";
const std::string kGoodInertial =
    R"(<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>)";

Model build(const std::string& text, const ActuatorSet& set = one_joint_actuators()) {
  return build_model_from_urdf_text(text, "bad.urdf", set);
}

void expect_error(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    FAIL() << "no error";
  } catch (const InputError& e) {
    for (const auto& p : parts) EXPECT_THAT(e.what(), HasSubstr(p));
  }
}

TEST(BadUrdf, GoodMinimalModelBuilds) {
  const Model m = build(urdf(kGoodLimit, kGoodInertial));
  EXPECT_EQ(m.n_joints, 1);
  EXPECT_NEAR(m.total_mass(), 3.0, 1e-12);
}

TEST(BadUrdf, MissingLimitIsNamed) {
  expect_error([] { build(urdf("", kGoodInertial)); }, {"bad.urdf", "not a valid URDF"});
}

TEST(BadUrdf, InvertedLimitIsNamed) {
  expect_error([] { build(urdf(R"(<limit lower="1" upper="-1" effort="10" velocity="5"/>)", kGoodInertial)); },
               {"bad.urdf", "joint 'j1'", "lower < upper"});
}

TEST(BadUrdf, ZeroEffortIsNamed) {
  expect_error([] { build(urdf(R"(<limit lower="-1" upper="1" effort="0" velocity="5"/>)", kGoodInertial)); },
               {"joint 'j1'", "effort"});
}

TEST(BadUrdf, NegativeMassIsNamed) {
  expect_error(
      [] {
        build(urdf(kGoodLimit,
                   R"(<inertial><mass value="-1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>)"));
      },
      {"bad.urdf", "link 'l1'", "mass"});
}

TEST(BadUrdf, NonPositiveDefiniteInertiaIsNamed) {
  expect_error(
      [] {
        build(urdf(kGoodLimit,
                   R"(<inertial><mass value="1"/><inertia ixx="0.01" iyy="-0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>)"));
      },
      {"link 'l1'", "not positive definite"});
}

TEST(BadUrdf, PaddedInertiaNumberIsCaught) {
  // urdfdom zeroes the whole tensor when a number carries a space; the loader must not accept the result.
  expect_error(
      [] {
        build(urdf(kGoodLimit,
                   R"(<inertial><mass value="1"/><inertia ixx="0.01 " iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>)"));
      },
      {"link 'l1'", "not positive definite"});
}

TEST(BadUrdf, TriangleInequalityIsChecked) {
  expect_error(
      [] {
        build(urdf(kGoodLimit,
                   R"(<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial>)"));
      },
      {"link 'l1'", "triangle inequality"});
}

TEST(BadUrdf, ContinuousJointIsRejected) {
  std::string text = urdf(kGoodLimit, kGoodInertial);
  text.replace(text.find("revolute"), 8, "continuous");
  expect_error([&] { build(text); }, {"joint 'j1'", "continuous"});
}

TEST(BadActuators, ActuatorForUnknownJointIsNamed) {
  ActuatorSet set = one_joint_actuators();
  set.joints.push_back({"no_such_joint", "U10", 1.0});
  expect_error([&] { build(urdf(kGoodLimit, kGoodInertial), set); },
               {"test.actuators.yaml", "no_such_joint", "no such actuated joint"});
}

TEST(BadActuators, MissingJointEntryIsNamed) {
  ActuatorSet set = one_joint_actuators();
  set.joints.clear();
  expect_error([&] { build(urdf(kGoodLimit, kGoodInertial), set); }, {"test.actuators.yaml", "'j1'"});
}

class TempDir {
 public:
  TempDir() : path_(std::filesystem::temp_directory_path() / ("aakd_loader_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return path_ / name;
  }

 private:
  std::filesystem::path path_;
};

TEST(BadActuators, UnknownKeyInActuatorFileIsNamedWithLine) {
  TempDir dir;
  std::string text = read_text_file(kRobots / "mit_humanoid.actuators.yaml");
  text += "\nunexpected_section: 1\n";
  const auto path = dir.write("a.actuators.yaml", text);
  expect_error([&] { load_actuator_file(path); }, {"a.actuators.yaml:", "unknown field 'unexpected_section'"});
}

TEST(BadActuators, MissingFileIsNamed) {
  expect_error([] { load_model(kRobots / "mit_humanoid.urdf", "/nonexistent/x.actuators.yaml"); },
               {"/nonexistent/x.actuators.yaml", "no such file"});
}

}  // namespace
}  // namespace aakd
