// The report's data (what the page draws) for the scripted front flip, its envelope check, its errors on broken
// input, and the page's structure. The browser side is test_report_browser.cpp.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include "models/actuators.hpp"
#include "models/configuration.hpp"
#include "models/error.hpp"
#include "models/io.hpp"
#include "models/urdf_loader.hpp"
#include "tests/support/front_flip_trajectory.hpp"
#include "trajectories/trajectory_io.hpp"
#include "validate/report/report_assets.hpp"
#include "validate/report/report_html.hpp"

namespace aakd {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

const fs::path kUrdf = fs::path(AAKD_SOURCE_DIR) / "models" / "robots" / "mit_humanoid.urdf";

// The page's numbers are rounded (positions to 0.1 mm, quaternion components to 1e-4): compare within that.
constexpr double kPositionTolerance_m = 2e-4;

struct Fixture : ::testing::Test {
  static void SetUpTestSuite() {
    model_ = new Model(load_model(kUrdf));
    actuators_ = new JointActuatorModel(load_actuator_file(default_actuator_file(kUrdf)));
  }
  static void TearDownTestSuite() {
    delete actuators_;
    delete model_;
  }
  ReportRobot robot() const { return {*model_, actuators_, load_link_visuals(kUrdf, *model_)}; }
  Trajectory flip(test::FrontFlipOptions o = {}) const { return test::make_front_flip(*model_, *actuators_, o); }
  json data(std::vector<ReportTrajectory> t, const ReportOptions& options = {}) const {
    return json::parse(report_data_json(t, robot(), options));
  }
  fs::path temp_dir() const {
    const fs::path dir = fs::temp_directory_path() /
                         ("aakd_report_" + std::to_string(::getpid()) + "_" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir);
    return dir;
  }
  static Model* model_;
  static JointActuatorModel* actuators_;
};
Model* Fixture::model_ = nullptr;
JointActuatorModel* Fixture::actuators_ = nullptr;

TEST_F(Fixture, VisualsArePlacedInTheirBodyIncludingMergedFixedLinks) {
  const std::vector<LinkVisual> visuals = load_link_visuals(kUrdf, *model_);
  // Every <visual> of the shipped humanoid is a primitive on a link the model knows (40 in the file).
  EXPECT_EQ(visuals.size(), 40u);
  auto find = [&](const std::string& link) {
    for (const LinkVisual& v : visuals) {
      if (v.link == link) return v;
    }
    ADD_FAILURE() << "no visual for " << link;
    return LinkVisual{};
  };
  const LinkVisual torso = find("torso");
  EXPECT_EQ(torso.body, 0);
  EXPECT_EQ(torso.shape, LinkVisual::Shape::Box);
  EXPECT_TRUE(torso.size.isApprox(Vec3d(0.1616, 0.3524, 0.3636)));
  // The toe is a fixed link merged into the foot: its sphere sits at the toe joint's origin in foot coordinates.
  const LinkVisual toe = find("right_toe");
  EXPECT_EQ(toe.body, model_->body_index("right_foot"));
  EXPECT_EQ(toe.shape, LinkVisual::Shape::Sphere);
  EXPECT_TRUE(toe.p_BV.isApprox(Vec3d(0.085, 0, -0.04)));
  EXPECT_NEAR(toe.rgba[0], 0.9, 1e-6);  // the "contact" material, defined at robot level (urdfdom keeps floats)
}

TEST_F(Fixture, FramesHoldBodyPlacementsThatPutTheContactPointsWhereTheTrajectoryHasThem) {
  const Trajectory t = flip();
  const json d = data({{"plan", "flip.csv", t}});
  const json& frames = d["trajectories"][0]["frames"];
  ASSERT_EQ(frames["t"].size(), static_cast<size_t>(t.samples()));  // 151 samples < max_replay_frames
  const int nb = model_->n_bodies;
  for (int k : {0, t.samples() / 2, t.samples() - 1}) {
    const json& p = frames["bodies"][k];
    ASSERT_EQ(p.size(), static_cast<size_t>(7 * nb));
    // Base placement = q's base position and quaternion (x y z w in the page, w x y z in q; sign-free).
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i].get<double>(), t.q(k, i), kPositionTolerance_m);
    const Eigen::Vector4d q_page(p[6].get<double>(), p[3].get<double>(), p[4].get<double>(), p[5].get<double>());
    EXPECT_NEAR(std::abs(q_page.dot(t.q.row(k).segment<4>(3).transpose())), 1.0, 1e-3);
    // What the page does with a placement: p_W = p_WB + R_WB p_B. The contact points land where the trajectory
    // has them, which checks the quaternion order and direction end to end.
    for (int c = 0; c < t.n_contacts(); ++c) {
      const ContactPoint& cp = model_->contacts[model_->contact_index(t.metadata.contact_names[c])];
      const int b = cp.body;
      const Eigen::Quaterniond R(p[7 * b + 6].get<double>(), p[7 * b + 3].get<double>(), p[7 * b + 4].get<double>(),
                                 p[7 * b + 5].get<double>());
      const Vec3d p_WB(p[7 * b].get<double>(), p[7 * b + 1].get<double>(), p[7 * b + 2].get<double>());
      const Vec3d p_W = p_WB + R.normalized() * cp.p_B;
      EXPECT_LT((p_W - t.contact_p_W.block<1, 3>(k, 3 * c).transpose()).norm(), 1e-3) << "sample " << k << " contact " << c;
    }
  }
}

TEST_F(Fixture, LongTrajectoriesAreDecimatedKeepingBothEnds) {
  test::FrontFlipOptions o;
  o.dt_s = 0.002;  // 751 samples
  ReportOptions options;
  options.max_replay_frames = 100;
  options.max_plot_points = 200;
  const json d = data({{"log", "log.csv", flip(o)}}, options);
  const json& tr = d["trajectories"][0];
  EXPECT_LE(tr["frames"]["t"].size(), 100u);
  EXPECT_GE(tr["frames"]["t"].size(), 90u);
  EXPECT_EQ(tr["frames"]["t"].front().get<double>(), 0.0);
  EXPECT_NEAR(tr["frames"]["t"].back().get<double>(), test::kFlipEnd_s, 1e-9);
  EXPECT_LE(tr["series"]["t"].size(), 200u);
  EXPECT_EQ(tr["series"]["tau"][0].size(), tr["series"]["t"].size());
  EXPECT_EQ(tr["samples"].get<int>(), 751);
}

TEST_F(Fixture, PhasesOrientationAndSummary) {
  const json d = data({{"plan", "flip.csv", flip()}});
  EXPECT_EQ(d["motion"], "front_flip");
  EXPECT_EQ(d["title"], "front_flip · mit_humanoid");
  const json& tr = d["trajectories"][0];
  const json& spans = tr["phase_spans"];
  ASSERT_EQ(spans.size(), 4u);
  EXPECT_EQ(spans[2]["name"], "flight");
  EXPECT_NEAR(spans[2]["t0"].get<double>(), test::kFlipLiftoff_s, 0.011);  // one 10 ms sample
  EXPECT_NEAR(spans[2]["t1"].get<double>(), test::kFlipTouchdown_s, 0.011);
  // A full forward turn reads 0 → 2π unwrapped; Z-Y-X pitch would fold back at 90°.
  const json& pitch = tr["series"]["orientation"]["pitch"];
  EXPECT_NEAR(pitch.front().get<double>(), 0, 1e-3);
  EXPECT_NEAR(pitch.back().get<double>(), 2 * std::numbers::pi, 1e-3);
  // The bus voltage is the trajectory's own channel; it sags below the 60 V open circuit while the legs push.
  EXPECT_EQ(tr["series"]["bus_voltage_source"], "logged");
  EXPECT_LT(tr["check"]["min_bus_voltage_V"].get<double>(), 60.0);
  EXPECT_EQ(tr["check"]["joints"].size(), 16u);
  EXPECT_EQ(tr["envelopes"].size(), 16u);
  EXPECT_EQ(d["robot"]["visuals"].size(), 40u);
  EXPECT_EQ(d["libraries"].size(), 3u);
}

TEST_F(Fixture, EnvelopeCheckFindsATorqueOutsideTheEnvelope) {
  Trajectory t = flip();
  const int j = model_->joint_index("left_knee");
  const int k = 20;  // crouch, 0.2 s: the knee is well inside its envelope there
  const size_t a = actuators_->index_of("left_knee");
  const TorqueInterval limits = actuators_->torque_limits(a, t.v(k, Model::v_index(j)), t.extra(k, 0));
  ASSERT_LT(t.tau(k, j), limits.max);
  const json before = data({{"plan", "flip.csv", t}})["trajectories"][0]["check"]["joints"][j];
  t.tau(k, j) = limits.max + 5.0;  // 5 N·m over the admissible torque at that speed and voltage
  const json d = data({{"plan", "flip.csv", t}});
  const json& check = d["trajectories"][0]["check"];
  const json& knee = check["joints"][j];
  EXPECT_EQ(knee["joint"], "left_knee");
  EXPECT_EQ(knee["samples_outside"].get<int>(), before["samples_outside"].get<int>() + 1);
  EXPECT_LE(knee["min_margin_Nm"].get<double>(), -5.0 + 1e-3);  // page rounding: 1 mN·m
  EXPECT_GE(check["samples_outside_envelope"].get<int>(), 1);
  EXPECT_TRUE(check["has_envelope"].get<bool>());
}

TEST_F(Fixture, BusVoltageIsEstimatedWhenNotLoggedAndConeUsageMatchesTheForces) {
  Trajectory t = flip();
  const Eigen::VectorXd logged = t.extra.col(0);
  t.metadata.extra_channels.clear();
  t.extra.resize(0, 0);
  const json d = data({{"plan", "flip.csv", t}});
  const json& s = d["trajectories"][0]["series"];
  EXPECT_EQ(s["bus_voltage_source"], "estimated");
  // The same battery model and efficiency (0.9) as the generator: equal to the rounding of the page (1 mV).
  for (size_t i = 0; i < s["t"].size(); i += 10) EXPECT_NEAR(s["bus_voltage"][i].get<double>(), logged[i], 1e-3);
  // Friction-cone usage |f_t| / (μ f_n) on the flat floor (μ 0.8), and no usage in flight.
  const int k = 10;  // crouch, 0.1 s
  const Vec3d f = t.contact_f_W.block<1, 3>(k, 0).transpose();
  EXPECT_NEAR(s["cone_usage"][0][k].get<double>(), f.head<2>().norm() / (0.8 * f.z()), 1e-4);
  EXPECT_NEAR(s["normal_force"][0][k].get<double>(), f.z(), 1e-2);
  const int flight = static_cast<int>(0.8 / 0.01);
  EXPECT_TRUE(s["cone_usage"][0][flight].is_null());
}

TEST_F(Fixture, TerrainComesFromTheMotionSpecOrTheOptions) {
  Trajectory t = flip();
  t.metadata.motion_spec_yaml = "name: box_jump\nterrain:\n  friction: 0.6\n  boxes:\n"
                                "    - {center: [1.0, 0.0, 0.15], size: [0.6, 1.2, 0.3], yaw: 0.1}\n";
  json d = data({{"plan", "flip.csv", t}});
  EXPECT_EQ(d["terrain"]["friction"].get<double>(), 0.6);
  ASSERT_EQ(d["terrain"]["boxes"].size(), 1u);
  EXPECT_NEAR(d["terrain"]["boxes"][0]["size"][2].get<double>(), 0.3, 1e-9);
  ReportOptions options;
  options.terrain = Terrain{};
  d = data({{"plan", "flip.csv", t}}, options);
  EXPECT_TRUE(d["terrain"]["boxes"].empty());
}

TEST_F(Fixture, ErrorsNameTheFile) {
  // No samples.
  TrajectoryMetadata m = metadata_for(*model_, TrajectoryKind::Plan);
  m.phase_names = {"standing"};
  const Trajectory empty = make_trajectory(m, 0, {});
  EXPECT_THAT([&] { data({{"empty", "empty.csv", empty}}); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("empty.csv: the trajectory has no samples")));
  // Made for another robot.
  Trajectory other = flip();
  other.metadata.robot_hash = "feedbeef";
  EXPECT_THAT([&] { data({{"other", "other.csv", other}}); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("made for robot")));
  // A bad terrain in the recorded motion spec.
  Trajectory bad_spec = flip();
  bad_spec.metadata.motion_spec_yaml = "terrain:\n  friction: -1\n";
  EXPECT_THROW(data({{"plan", "spec.csv", bad_spec}}), InputError);
}

TEST_F(Fixture, BrokenFilesGiveAClearErrorAndNoPage) {
  const fs::path dir = temp_dir();
  const fs::path csv = dir / "flip.csv";
  write_trajectory(flip(), csv);
  // Cut the data file inside its last line: the reader reports it truncated, naming the file.
  std::string text = read_text_file(csv);
  text.resize(text.size() - 7);
  std::ofstream(csv, std::ios::binary | std::ios::trunc) << text;
  const fs::path out = dir / "report.html";
  const std::vector<fs::path> files = {csv};
  try {
    write_report(files, robot(), {}, out);
    ADD_FAILURE() << "a truncated trajectory must be refused";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(csv.string()));
  }
  EXPECT_FALSE(fs::exists(out));
  // A missing sidecar.
  fs::remove(metadata_path(csv));
  EXPECT_THAT([&] { write_report(files, robot(), {}, out); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(csv.stem().string())));
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST_F(Fixture, AnUnfinishedLogIsShownAndMarkedIncomplete) {
  const fs::path dir = temp_dir();
  const Trajectory t = flip({TrajectoryKind::Log, 0.01, 0, 0});
  const fs::path csv = dir / "log.csv";
  {
    TrajectoryLogWriter writer(csv, t.metadata, t.channels());
    TrajectorySample s;
    for (int k = 0; k < 70; ++k) {  // the writer "dies" in flight
      get_sample(t, k, s);
      writer.append(s);
    }
  }
  const std::vector<fs::path> files = {csv};
  const fs::path out = dir / "report.html";
  write_report(files, robot(), {}, out);
  const std::string html = read_text_file(out);
  const size_t begin = html.find("id=\"aakd-data\">");
  ASSERT_NE(begin, std::string::npos);
  const size_t start = begin + std::string("id=\"aakd-data\">").size();
  const json d = json::parse(html.substr(start, html.find("</script>", start) - start));
  EXPECT_FALSE(d["trajectories"][0]["complete"].get<bool>());
  EXPECT_EQ(d["trajectories"][0]["samples"].get<int>(), 70);
  fs::remove_all(dir);
}

TEST_F(Fixture, PageInlinesTheLibrariesAndTextCannotCloseTheDataElement) {
  Trajectory t = flip();
  t.metadata.motion_spec_yaml = "name: \"flip</script><b>x\"\n";
  ReportOptions options;
  options.generator = "aakd report test";
  const std::string html = render_report_html(std::vector<ReportTrajectory>{{"plan", "flip.csv", t}}, robot(), options);
  const std::string open = "<script type=\"application/json\" id=\"aakd-data\">";
  const size_t start = html.find(open);
  ASSERT_NE(start, std::string::npos);
  const size_t data_begin = start + open.size();
  const size_t data_end = html.find("</script>", data_begin);
  const json d = json::parse(html.substr(data_begin, data_end - data_begin));
  EXPECT_EQ(d["motion"], "flip</script><b>x");
  EXPECT_THAT(html, HasSubstr("three.js from Debian libjs-three"));
  EXPECT_THAT(html, HasSubstr("Chart.js v3.9"));  // Chart.js's own banner, inlined
  EXPECT_THAT(html, HasSubstr("THREE.OrbitControls"));
  EXPECT_THAT(html, HasSubstr("id=\"status\""));
  // Nothing is fetched: no external script or stylesheet reference.
  EXPECT_THAT(html, ::testing::Not(HasSubstr("<script src")));
  EXPECT_THAT(html, ::testing::Not(HasSubstr("<link ")));
}

TEST(ReportAssets, EmbeddedLibrariesAreByteExactCopiesOfTheInstalledFiles) {
  ASSERT_EQ(report_assets::libraries().size(), 3u);
  for (const report_assets::EmbeddedLibrary& lib : report_assets::libraries()) {
    ASSERT_FALSE(lib.path.empty()) << lib.name << " was missing when aakd was built";
    EXPECT_FALSE(lib.version.empty()) << lib.name;
    std::string text;
    for (std::string_view chunk : lib.chunks) text += chunk;
    if (fs::exists(std::string(lib.path))) {
      EXPECT_EQ(text, read_text_file(std::string(lib.path))) << lib.name;
    }
  }
}

}  // namespace
}  // namespace aakd
