// Trajectory files: round trip, the errors a damaged file must give, streaming logs, and that Python reads the
// files with no aakd code.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "models/error.hpp"
#include "models/io.hpp"
#include "test_model.hpp"
#include "trajectories/trajectory.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Json = nlohmann::json;

constexpr int kSamples = 50;

/// Per-process scratch folder, removed when the test program exits.
struct ScratchRoot {
  fs::path path = fs::temp_directory_path() / ("aakd_traj_test_" + std::to_string(::getpid()));
  ~ScratchRoot() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
const ScratchRoot kScratch;

fs::path temp_dir() {
  const fs::path dir = kScratch.path / ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

ChannelSet all_channels() {
  ChannelSet c;
  c.v = c.vdot = c.tau = c.contact_active = c.contact_p_W = c.contact_f_W = true;
  c.com_p_W = c.com_v_W = c.h_G = c.hdot_G = c.extra = true;
  return c;
}

TrajectoryMetadata plan_metadata() {
  TrajectoryMetadata m = metadata_for(test::small_biped(), TrajectoryKind::Plan);
  m.phase_names = {"standing", "takeoff", "flight", "landing"};
  m.extra_channels = {{"bus/voltage", "V", "battery bus voltage"}, {"cmd/kp/left_knee", "N*m/rad", "knee gain"}};
  m.producer = "test_trajectory_io";
  m.created_utc = "2026-12-13T19:30:00Z";
  m.motion_spec_yaml = "name: back_flip\n# a comment, \"quotes\", commas, and ünïcode\nduration: 1.2\n";
  m.solver_status = "Solve_Succeeded";
  m.solver_statistics = {{"iterations", 42}, {"solve_time_s", 0.123456789012345678}};
  m.notes = {{"git", "v0.1-3-gabc"}};
  return m;
}

/// Every double channel filled with random values plus awkward ones (−0, subnormal, 1/3, huge).
Trajectory random_plan(unsigned seed = 7) {
  Trajectory t = make_trajectory(plan_metadata(), kSamples, all_channels());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-3, 3);
  for (SampleMatrix* m : {&t.q, &t.v, &t.vdot, &t.tau, &t.contact_p_W, &t.contact_f_W, &t.com_p_W, &t.com_v_W,
                          &t.h_G, &t.hdot_G, &t.extra}) {
    for (int i = 0; i < m->size(); ++i) m->data()[i] = u(rng);
  }
  for (int k = 0; k < kSamples; ++k) {
    t.time[k] = 0.01 * k + 1.0 / 3.0;
    t.phase[k] = (k * 4) / kSamples;
    for (int c = 0; c < t.n_contacts(); ++c) t.contact_active(k, c) = (k + c) % 2;
    const Eigen::Vector4d quat = Eigen::Vector4d(t.q.row(k).segment<4>(3)).normalized();
    t.q.row(k).segment<4>(3) = quat.transpose();
  }
  t.tau(0, 0) = -0.0;
  t.tau(1, 0) = std::numeric_limits<double>::denorm_min();
  t.tau(2, 0) = 1.0 / 3.0;
  t.tau(3, 0) = 1e300;
  t.tau(4, 0) = std::nextafter(1.0, 2.0);
  return t;
}

bool bit_equal(const SampleMatrix& a, const SampleMatrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

std::string slurp(const fs::path& p) { return read_text_file(p); }
void spit(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

std::uint64_t fnv1a(const std::string& bytes) {  // the format's checksum, written independently here
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

/// Rewrites the data file and refreshes the sidecar's count and checksum, as a tool that edits files must.
void rewrite_data(const fs::path& csv, const std::string& text, int samples) {
  spit(csv, text);
  Json j = Json::parse(slurp(metadata_path(csv)));
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(text)));
  j["data_fnv1a64"] = hex;
  j["samples"] = samples;
  spit(metadata_path(csv), j.dump(2));
}

std::string read_error(const fs::path& csv) {
  try {
    read_trajectory(csv);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(TrajectoryIo, RoundTripIsBitExactForEveryChannelAndTheMetadata) {
  const fs::path csv = temp_dir() / "plan.csv";
  const Trajectory t = random_plan();
  write_trajectory(t, csv);
  const Trajectory r = read_trajectory(csv, test::small_biped());

  EXPECT_EQ(std::memcmp(t.time.data(), r.time.data(), sizeof(double) * kSamples), 0);
  EXPECT_EQ(t.phase, r.phase);
  EXPECT_EQ(t.contact_active, r.contact_active);
  for (auto member : {&Trajectory::q, &Trajectory::v, &Trajectory::vdot, &Trajectory::tau, &Trajectory::contact_p_W,
                      &Trajectory::contact_f_W, &Trajectory::com_p_W, &Trajectory::com_v_W, &Trajectory::h_G,
                      &Trajectory::hdot_G, &Trajectory::extra}) {
    EXPECT_TRUE(bit_equal(t.*member, r.*member));
  }
  EXPECT_TRUE(std::signbit(r.tau(0, 0)));  // −0 survives
  const TrajectoryMetadata& m = r.metadata;
  EXPECT_EQ(m.kind, TrajectoryKind::Plan);
  EXPECT_EQ(m.robot_name, "test_biped");
  EXPECT_EQ(m.robot_hash, "0123abcd");
  EXPECT_EQ(m.joint_names, t.metadata.joint_names);
  EXPECT_EQ(m.contact_names, (std::vector<std::string>{"left_toe", "left_heel", "right_toe", "right_heel"}));
  EXPECT_EQ(m.phase_names, t.metadata.phase_names);
  ASSERT_EQ(m.extra_channels.size(), 2u);
  EXPECT_EQ(m.extra_channels[1].name, "cmd/kp/left_knee");
  EXPECT_EQ(m.extra_channels[1].unit, "N*m/rad");
  EXPECT_EQ(m.extra_channels[1].description, "knee gain");
  EXPECT_EQ(m.motion_spec_yaml, t.metadata.motion_spec_yaml);
  EXPECT_EQ(m.solver_status, "Solve_Succeeded");
  EXPECT_EQ(m.solver_statistics, t.metadata.solver_statistics);  // exact: JSON doubles round-trip too
  EXPECT_EQ(m.notes, t.metadata.notes);
  EXPECT_EQ(m.producer, t.metadata.producer);
  EXPECT_EQ(m.created_utc, t.metadata.created_utc);
  EXPECT_TRUE(m.complete);
  EXPECT_EQ(r.phase_name(kSamples - 1), "landing");
}

TEST(TrajectoryIo, ColumnsAreNamedForPlottingAndReachableByName) {
  const Trajectory t = random_plan();
  const std::vector<std::string> names = t.column_names();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names[0], "time");
  EXPECT_EQ(names[1], "phase");
  for (const char* expected : {"base/p_W/z", "base/quat_WB/w", "base/rpy/pitch", "q/right_knee", "qd/right_knee",
                               "qdd/right_knee", "base/omega_B/x", "base/v_B/z", "base/domega_B/y", "tau/right_knee",
                               "contact/left_toe/active", "contact/left_toe/p_W/x", "contact/left_toe/f_W/z",
                               "com/p_W/z", "com/v_W/x", "centroidal/k_W/y", "centroidal/l_W/z",
                               "centroidal/dk_W/x", "centroidal/dl_W/z", "bus/voltage"}) {
    EXPECT_THAT(names, ::testing::Contains(std::string(expected)));
  }
  EXPECT_EQ(t.column("tau/right_knee"), t.tau.col(3));
  EXPECT_EQ(t.column("contact/right_toe/f_W/z"), t.contact_f_W.col(3 * 2 + 2));
  EXPECT_EQ(t.column("bus/voltage"), t.extra.col(0));
  EXPECT_EQ(t.column("phase"), t.phase.cast<double>());
  EXPECT_THROW(t.column("tau/nose"), InputError);
}

TEST(TrajectoryIo, DerivedRollPitchYawMatchTheQuaternion) {
  Trajectory t = make_trajectory(plan_metadata(), 1, {});
  const double roll = 0.3, pitch = -0.7, yaw = 2.0;
  const Eigen::Quaterniond quat = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  t.q.row(0).segment<4>(3) << quat.w(), quat.x(), quat.y(), quat.z();
  // 1e-12: a few roundings of atan2/asin on unit-norm inputs.
  EXPECT_NEAR(t.column("base/rpy/roll")[0], roll, 1e-12);
  EXPECT_NEAR(t.column("base/rpy/pitch")[0], pitch, 1e-12);
  EXPECT_NEAR(t.column("base/rpy/yaw")[0], yaw, 1e-12);
}

TEST(TrajectoryIo, OptionalChannelsMayBeAbsent) {
  const fs::path csv = temp_dir() / "minimal.csv";
  TrajectoryMetadata m = plan_metadata();
  m.extra_channels.clear();
  ChannelSet c;
  c.tau = true;
  Trajectory t = make_trajectory(m, 3, c);
  t.time << 0, 0.5, 1;
  write_trajectory(t, csv);
  const Trajectory r = read_trajectory(csv);
  EXPECT_EQ(r.v.size(), 0);
  EXPECT_EQ(r.contact_active.size(), 0);
  EXPECT_EQ(r.tau.rows(), 3);
  EXPECT_FALSE(r.channels().v);
  EXPECT_TRUE(r.channels().tau);
}

TEST(TrajectoryIo, TruncatedInsideARowNamesTheLine) {
  const fs::path csv = temp_dir() / "plan.csv";
  write_trajectory(random_plan(), csv);
  const std::string text = slurp(csv);
  spit(csv, text.substr(0, text.size() - 20));
  const std::string error = read_error(csv);
  EXPECT_THAT(error, HasSubstr("plan.csv:" + std::to_string(kSamples + 1) + ":"));
  EXPECT_THAT(error, HasSubstr("truncated"));
}

TEST(TrajectoryIo, TruncatedAtARowBoundaryIsCaughtByTheSampleCount) {
  const fs::path csv = temp_dir() / "plan.csv";
  write_trajectory(random_plan(), csv);
  std::string text = slurp(csv);
  text.erase(text.rfind('\n', text.size() - 2) + 1);  // drop the last whole row
  spit(csv, text);
  EXPECT_THAT(read_error(csv), HasSubstr("the metadata says 50 samples, the data file has 49 rows"));
}

TEST(TrajectoryIo, CorruptedCellGivesLineAndColumn) {
  const fs::path csv = temp_dir() / "plan.csv";
  write_trajectory(random_plan(), csv);
  std::string text = slurp(csv);
  // Line 5 (sample 3), column 10 = q/left_hip_pitch (time, phase, 3 position, 4 quaternion, then joints).
  std::size_t pos = 0;
  for (int line = 1; line < 5; ++line) pos = text.find('\n', pos) + 1;
  for (int col = 1; col < 10; ++col) pos = text.find(',', pos) + 1;
  text.insert(pos, "x");
  spit(csv, text);
  const std::string error = read_error(csv);
  EXPECT_THAT(error, HasSubstr("plan.csv:5: column 10 ('q/left_hip_pitch'): expected a number, got 'x"));
}

TEST(TrajectoryIo, SilentlyChangedDigitIsCaughtByTheChecksum) {
  const fs::path csv = temp_dir() / "plan.csv";
  write_trajectory(random_plan(), csv);
  std::string text = slurp(csv);
  const std::size_t last_row = text.rfind('\n', text.size() - 2) + 1;
  const std::size_t digit = text.find_first_of("123456789", text.find(',', last_row) + 1);
  text[digit] = text[digit] == '1' ? '2' : '1';
  spit(csv, text);
  EXPECT_THAT(read_error(csv), HasSubstr("does not match its metadata checksum"));
}

TEST(TrajectoryIo, WrongVersionSaysWhichVersions) {
  const fs::path csv = temp_dir() / "plan.csv";
  write_trajectory(random_plan(), csv);
  Json j = Json::parse(slurp(metadata_path(csv)));
  j["version"] = 2;
  spit(metadata_path(csv), j.dump(2));
  const std::string error = read_error(csv);
  EXPECT_THAT(error, HasSubstr("plan.meta.json: version: this aakd reads trajectory format version 1, the file is "
                               "version 2 (written by 'test_trajectory_io')"));
}

TEST(TrajectoryIo, NotATrajectorySidecarIsRejected) {
  const fs::path csv = temp_dir() / "plan.csv";
  write_trajectory(random_plan(), csv);
  spit(metadata_path(csv), "{\"format\": \"something-else\", \"version\": 1}");
  EXPECT_THAT(read_error(csv), HasSubstr("format: expected \"aakd-trajectory\""));
  spit(metadata_path(csv), "{\"format\": \"aakd-trajectory\", \"vers");
  EXPECT_THAT(read_error(csv), HasSubstr("not valid JSON"));
  fs::remove(metadata_path(csv));
  EXPECT_THAT(read_error(csv), HasSubstr("plan.meta.json: missing"));
}

TEST(TrajectoryIo, UnknownOrMistypedSidecarKeysAreRejected) {
  const fs::path csv = temp_dir() / "plan.csv";
  write_trajectory(random_plan(), csv);
  Json j = Json::parse(slurp(metadata_path(csv)));
  j["colour"] = "blue";
  spit(metadata_path(csv), j.dump(2));
  EXPECT_THAT(read_error(csv), HasSubstr("colour: unknown key"));
  j.erase("colour");
  j["robot"]["hash"] = 5;
  spit(metadata_path(csv), j.dump(2));
  EXPECT_THAT(read_error(csv), HasSubstr("robot.hash: expected a string, got number"));
}

TEST(TrajectoryIo, WrongRobotNamesBothRobots) {
  const fs::path csv = temp_dir() / "plan.csv";
  write_trajectory(random_plan(), csv);
  try {
    read_trajectory(csv, test::small_biped("mit_humanoid", "feedbeef"));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("made for robot 'test_biped' (hash 0123abcd), but the loaded model is "
                                    "'mit_humanoid' (hash feedbeef"));
  }
  EXPECT_THROW(read_trajectory(csv, test::small_biped("test_biped", "0123abce")), InputError);
}

TEST(TrajectoryIo, MissingColumnIsNamed) {
  const fs::path csv = temp_dir() / "plan.csv";
  write_trajectory(random_plan(), csv);
  // Drop column tau/left_knee from every line.
  const std::string text = slurp(csv);
  const std::string header = text.substr(0, text.find('\n'));
  int index = 0;
  for (std::size_t p = 0; p < header.find("tau/left_knee"); ++p) index += header[p] == ',';
  std::string out, line;
  std::istringstream in(text);
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) cells.push_back(cell);
    cells.erase(cells.begin() + index);
    for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
    out += '\n';
  }
  rewrite_data(csv, out, kSamples);
  EXPECT_THAT(read_error(csv), HasSubstr("plan.csv:1: missing column 'tau/left_knee' (the file has other columns "
                                         "of joint torques tau"));
}

TEST(TrajectoryIo, DuplicateColumnAndNumericHeaderAreRejected) {
  const fs::path csv = temp_dir() / "plan.csv";
  write_trajectory(random_plan(), csv);
  const std::string text = slurp(csv);
  rewrite_data(csv, "time,time" + text.substr(text.find(',', 5)), kSamples);
  EXPECT_THAT(read_error(csv), HasSubstr("plan.csv:1: column 2: 'time' appears twice"));
  rewrite_data(csv, text.substr(text.find('\n') + 1), kSamples - 1);
  EXPECT_THAT(read_error(csv), HasSubstr("expected a header line of column names"));
}

TEST(TrajectoryIo, UnknownExtraColumnsAreKept) {
  const fs::path csv = temp_dir() / "plan.csv";
  write_trajectory(random_plan(), csv);
  std::string out, line;
  std::istringstream in(slurp(csv));
  for (int k = -1; std::getline(in, line); ++k) {
    out += line + "," + (k < 0 ? std::string("tool/score") : std::to_string(k) + ".5") + "\n";
  }
  rewrite_data(csv, out, kSamples);
  Json j = Json::parse(slurp(metadata_path(csv)));
  j["units"]["tool/score"] = "J";
  spit(metadata_path(csv), j.dump(2));
  const Trajectory r = read_trajectory(csv);
  ASSERT_EQ(r.n_extra(), 3);
  EXPECT_EQ(r.metadata.extra_channels[2].name, "tool/score");
  EXPECT_EQ(r.metadata.extra_channels[2].unit, "J");
  EXPECT_EQ(r.column("tool/score")[7], 7.5);
  // And it survives the next write.
  const fs::path again = csv.parent_path() / "again.csv";
  write_trajectory(r, again);
  EXPECT_EQ(read_trajectory(again).column("tool/score")[7], 7.5);
}

TEST(TrajectoryIo, NanPolicyPlansFiniteLogsMayHoldNan) {
  const fs::path dir = temp_dir();
  Trajectory plan = random_plan();
  plan.v(3, 2) = std::numeric_limits<double>::quiet_NaN();
  try {
    write_trajectory(plan, dir / "plan.csv");
    FAIL() << "a plan with NaN must not be written";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("column 'base/omega_B/z', sample 3"));
  }
  EXPECT_FALSE(fs::exists(dir / "plan.csv"));

  Trajectory log = plan;
  log.metadata.kind = TrajectoryKind::Log;
  log.v(4, 2) = -std::numeric_limits<double>::quiet_NaN();
  log.v(5, 2) = -std::numeric_limits<double>::infinity();
  write_trajectory(log, dir / "log.csv");
  const Trajectory r = read_trajectory(dir / "log.csv");
  EXPECT_TRUE(std::isnan(r.v(3, 2)));
  EXPECT_TRUE(std::isnan(r.v(4, 2)));
  EXPECT_EQ(r.v(5, 2), -std::numeric_limits<double>::infinity());
  EXPECT_THAT(slurp(dir / "log.csv"), ::testing::Not(HasSubstr("-nan")));  // one spelling for every reader

  // A plan edited to hold nan: the cell is named.
  write_trajectory(random_plan(), dir / "edited.csv");
  std::string text = slurp(dir / "edited.csv");
  const std::size_t row3 = [&] { std::size_t p = 0; for (int l = 1; l < 5; ++l) p = text.find('\n', p) + 1; return p; }();
  const std::size_t cell = text.find(',', text.find(',', row3) + 1) + 1;  // column 3: base/p_W/x
  text.replace(cell, text.find(',', cell) - cell, "nan");
  spit(dir / "edited.csv", text);
  EXPECT_THAT(read_error(dir / "edited.csv"), HasSubstr("edited.csv:5: column 3 ('base/p_W/x'): non-finite"));
}

TEST(TrajectoryIo, InvalidTimePhaseAndFlagsAreRejected) {
  const fs::path dir = temp_dir();
  Trajectory t = random_plan();
  t.time[10] = t.time[9];
  EXPECT_THROW(write_trajectory(t, dir / "a.csv"), InputError);
  t = random_plan();
  t.phase[4] = 9;
  EXPECT_THROW(write_trajectory(t, dir / "a.csv"), InputError);
  t = random_plan();
  t.contact_active(2, 1) = 2;
  EXPECT_THROW(write_trajectory(t, dir / "a.csv"), InputError);
  EXPECT_THROW(write_trajectory(random_plan(), dir / "a.traj"), InputError);  // PlotJuggler needs .csv
}

TrajectorySample log_sample(const Trajectory& shape, int k) {
  TrajectorySample s;
  get_sample(shape, 0, s);
  s.time = 0.001 * k;
  s.phase = k % 3;
  s.q[7] = std::sin(0.001 * k);
  s.extra[0] = 48.0 - 1e-3 * k;
  return s;
}

TEST(TrajectoryLog, StreamedLogIsReadableBeforeFinishAndCompleteAfter) {
  const fs::path csv = temp_dir() / "run.csv";
  TrajectoryMetadata m = plan_metadata();
  m.kind = TrajectoryKind::Log;
  ChannelSet c;
  c.v = c.tau = c.contact_active = c.extra = true;
  const Trajectory shape = make_trajectory(m, 1, c);
  {
    TrajectoryLogWriter log(csv, m, c);
    for (int k = 0; k < 1000; ++k) log.append(log_sample(shape, k));
    // Read while the writer is still open (a crash now would leave exactly this).
    const Trajectory partial = read_trajectory(csv);
    EXPECT_FALSE(partial.metadata.complete);
    EXPECT_EQ(partial.samples(), 1000);
    EXPECT_EQ(partial.q(999, 7), std::sin(0.999));
    log.sync();
    log.finish({{"end", "fault: left knee over temperature"}});
    EXPECT_EQ(log.samples_written(), 1000);
  }
  const Trajectory r = read_trajectory(csv, test::small_biped());
  EXPECT_TRUE(r.metadata.complete);
  EXPECT_EQ(r.samples(), 1000);
  EXPECT_EQ(r.metadata.notes.at("end"), "fault: left knee over temperature");
  EXPECT_EQ(r.metadata.notes.at("git"), "v0.1-3-gabc");
  EXPECT_EQ(r.column("bus/voltage")[500], 48.0 - 1e-3 * 500);
  EXPECT_EQ(r.phase[5], 2);
  EXPECT_THROW(TrajectoryLogWriter(csv, m, c), InputError);  // never overwrites a log
}

TEST(TrajectoryLog, CrashMidRowKeepsEveryWholeRow) {
  const fs::path csv = temp_dir() / "crash.csv";
  TrajectoryMetadata m = plan_metadata();
  m.kind = TrajectoryKind::Log;
  m.extra_channels.clear();
  ChannelSet c;
  c.v = true;
  const Trajectory shape = make_trajectory(m, 1, c);
  {
    TrajectoryLogWriter log(csv, m, c);
    TrajectorySample s;
    get_sample(shape, 0, s);
    for (int k = 0; k < 20; ++k) {
      s.time = 0.002 * k;
      log.append(s);
    }
  }  // destroyed without finish(): the process "died"
  std::ofstream(csv, std::ios::app) << "0.04,0,0.1,0.2";  // half a row, as a kill inside write(2) leaves
  const Trajectory r = read_trajectory(csv);
  EXPECT_FALSE(r.metadata.complete);
  EXPECT_EQ(r.samples(), 20);
  EXPECT_EQ(r.time[19], 0.002 * 19);
}

TEST(TrajectoryIo, LargeLogWritesAndReadsBack) {
  // Sanity check of size only (speed is measured in benchmarks): 10 s at 1 kHz of the full channel set.
  const fs::path csv = temp_dir() / "big.csv";
  constexpr int kBig = 10000;
  Trajectory t = make_trajectory(plan_metadata(), kBig, all_channels());
  t.metadata.kind = TrajectoryKind::Log;
  for (int k = 0; k < kBig; ++k) t.time[k] = 1e-3 * k;
  t.tau.col(1).setLinSpaced(kBig, -30, 30);
  const auto start = std::chrono::steady_clock::now();
  write_trajectory(t, csv);
  const Trajectory r = read_trajectory(csv);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ::testing::Test::RecordProperty("write_read_10k_rows_s", std::to_string(seconds));
  EXPECT_EQ(r.samples(), kBig);
  EXPECT_TRUE(bit_equal(r.tau, t.tau));
}

TEST(TrajectoryIo, DebianPythonReadsTheFilesWithNoAakdCode) {
  const char* python = "/usr/bin/python3";
  if (!fs::exists(python)) GTEST_SKIP() << "no " << python;
  const fs::path dir = temp_dir();
  const fs::path csv = dir / "plan.csv";
  const Trajectory t = random_plan();
  write_trajectory(t, csv);
  const fs::path out = dir / "python.json";
  const std::string command = std::string(python) + " " + AAKD_SOURCE_DIR +
                              "/tests/trajectories/read_like_pandas.py " + csv.string() + " > " + out.string();
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const Json j = Json::parse(slurp(out));
  EXPECT_EQ(j["rows"].get<int>(), kSamples);
  EXPECT_EQ(j["columns"].get<std::vector<std::string>>(), t.column_names());
  EXPECT_EQ(j["robot"].get<std::string>(), "test_biped");
  // Python's float() and pandas' round_trip parser read the shortest round-trip text back to the same double.
  EXPECT_EQ(j["tau_right_knee_last"].get<double>(), t.tau(kSamples - 1, 3));
  EXPECT_EQ(j["phase_last"].get<std::string>(), "landing");
  std::cerr << "python reader: " << j["reader"].get<std::string>() << "\n";
}

}  // namespace
}  // namespace aakd
