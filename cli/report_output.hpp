#pragma once
/// `--report FILE` on plan, validate, simulate and execute, and the `report` verb itself: one way to write the HTML
/// report (docs/report.md) of trajectory files.
#include <filesystem>
#include <span>

#include "models/actuators.hpp"
#include "models/model.hpp"
#include "validate/report/report_html.hpp"

namespace aakd::cli {

/// Writes the report of `trajectory_files` (the first drawn solid, the others as ghosts) for the robot in `urdf`
/// (its link geometry for the replay) and says where it went on stderr (stdout may be carrying --json).
void write_report_of(std::span<const std::filesystem::path> trajectory_files, const std::filesystem::path& urdf,
                     const Model& model, const JointActuatorModel& actuators, const ReportOptions& options,
                     const std::filesystem::path& out);

}  // namespace aakd::cli
