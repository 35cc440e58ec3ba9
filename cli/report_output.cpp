#include "cli/report_output.hpp"

#include <fmt/format.h>

#include <iostream>

namespace aakd::cli {

void write_report_of(std::span<const std::filesystem::path> trajectory_files, const std::filesystem::path& urdf,
                     const Model& model, const JointActuatorModel& actuators, const ReportOptions& options,
                     const std::filesystem::path& out) {
  const ReportRobot robot{.model = model, .actuators = &actuators, .visuals = load_link_visuals(urdf, model)};
  write_report(trajectory_files, robot, options, out);
  constexpr double kBytesPerMB = 1 << 20;
  std::cerr << fmt::format("report: {} ({} trajector{}, {:.1f} MB): open it in a browser\n", out.string(),
                           trajectory_files.size(), trajectory_files.size() == 1 ? "y" : "ies",
                           static_cast<double>(std::filesystem::file_size(out)) / kBytesPerMB);
}

}  // namespace aakd::cli
