#pragma once
/// The HTML report of one or more trajectories (plans and execution logs of the same robot): one self-contained
/// file that opens from disk with no server and no network. It holds a 3D replay (links, contact points and forces,
/// CoM and its ground projection, terrain) and plots (torques against the actuator envelope, the torque-speed plane,
/// CoM and base orientation, centroidal angular momentum, contact forces and friction-cone usage, bus voltage,
/// phase bands), under a header with the motion, robot, solver and envelope-check summary. docs/report.md.
///
/// All kinematics is done here, in C++: each replay frame carries every body's world placement, so the page only
/// draws transforms. The page's libraries (three.js, Chart.js) are inlined from Debian's packages at build time.
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "models/spatial.hpp"
#include "models/terrain.hpp"
#include "trajectories/trajectory.hpp"

namespace aakd {

struct Model;
class JointActuatorModel;

/// One primitive of a URDF link's <visual>, placed in the coordinates of the body the link belongs to.
struct LinkVisual {
  enum class Shape { Box, Sphere, Cylinder };
  std::string link;                  ///< URDF link name
  int body = 0;                      ///< model body index
  Shape shape = Shape::Box;
  Vec3d size = Vec3d::Ones();        ///< m; box: full side lengths; sphere: (r, r, r); cylinder: (r, r, length along z)
  Vec3d p_BV = Vec3d::Zero();        ///< origin of the visual in body coordinates
  Mat3d R_BV = Mat3d::Identity();    ///< visual axes → body coordinates
  Eigen::Vector4d rgba{0.7, 0.7, 0.7, 1};  ///< material colour (grey when the URDF names none)
};

/// The <visual> primitives (box, sphere, cylinder) of every link of `urdf` that the model has as a frame; meshes are
/// skipped (the page has no mesh loader). Throws InputError when the file cannot be read or parsed.
std::vector<LinkVisual> load_link_visuals(const std::filesystem::path& urdf, const Model& model);

/// The robot the trajectories were made for.
struct ReportRobot {
  const Model& model;
  /// Envelopes, the envelope check and the bus-voltage estimate; nullptr: torques are plotted without envelopes.
  const JointActuatorModel* actuators = nullptr;
  /// Drawn in the replay; empty: the page draws a stick figure through the body origins.
  std::vector<LinkVisual> visuals;
};

struct ReportOptions {
  std::string title;                 ///< "" → "<motion> · <robot>"
  std::string generator = "aakd";    ///< shown in the footer, e.g. "aakd report 0.1.0"
  int max_replay_frames = 500;       ///< replay frames per trajectory; longer trajectories are decimated evenly
  int max_plot_points = 1500;        ///< points per plotted series; longer series are decimated evenly
  /// η of P = Σ q̇τ/η for the bus-voltage estimate of a trajectory that has no `bus/voltage` channel.
  double drivetrain_efficiency = 0.9;
  std::optional<Terrain> terrain;    ///< overrides the terrain of the first plan's motion spec (default: flat floor)
  /// Summary lines (name, value) from `aakd validate`, shown in the header beside the report's own envelope check.
  std::vector<std::pair<std::string, std::string>> validation;
};

/// A trajectory to show, with its legend label ("plan", "simulation log") and the file it came from.
struct ReportTrajectory {
  std::string label;
  std::string file;
  Trajectory trajectory;
};

/// Everything the page draws, as JSON text (schema: docs/report.md). Throws InputError naming the file when a
/// trajectory has no samples or does not match the robot.
std::string report_data_json(std::span<const ReportTrajectory> trajectories, const ReportRobot& robot,
                             const ReportOptions& options);

/// The whole page. Throws InputError as report_data_json, and when aakd was built without the drawing libraries.
std::string render_report_html(std::span<const ReportTrajectory> trajectories, const ReportRobot& robot,
                               const ReportOptions& options);

/// Reads each trajectory file (read_trajectory with the robot check; a broken or truncated file is an InputError
/// naming it), renders the page and writes it atomically to `out`. Labels are the file names.
void write_report(std::span<const std::filesystem::path> trajectory_files, const ReportRobot& robot,
                  const ReportOptions& options, const std::filesystem::path& out);
/// The same for trajectories in memory (a plan just solved, a log just recorded).
void write_report(std::span<const ReportTrajectory> trajectories, const ReportRobot& robot,
                  const ReportOptions& options, const std::filesystem::path& out);

}  // namespace aakd
