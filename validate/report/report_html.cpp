// The report page: the data JSON, the inlined libraries and the page's own script and style in one HTML file.
#include "validate/report/report_html.hpp"

#include "models/error.hpp"
#include "models/io.hpp"
#include "trajectories/trajectory_io.hpp"
#include "validate/report/report_assets.hpp"

namespace aakd {
namespace {

/// HTML-escapes text for an element body or attribute.
std::string escape_html(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

/// Appends embedded text inside a <script> or <style> element, which must not contain its closing tag.
void append_element_text(std::string& html, std::span<const std::string_view> chunks, std::string_view what) {
  const size_t begin = html.size();
  for (std::string_view chunk : chunks) html += chunk;
  AAKD_DEMAND(html.find("</script", begin) == std::string::npos && html.find("</style", begin) == std::string::npos,
              std::string(what) + " contains a closing </script> or </style> tag and cannot be inlined");
}

}  // namespace

std::string render_report_html(std::span<const ReportTrajectory> trajectories, const ReportRobot& robot,
                               const ReportOptions& options) {
  for (const report_assets::EmbeddedLibrary& lib : report_assets::libraries()) {
    if (lib.path.empty()) {
      throw InputError("aakd was built without " + std::string(lib.name) + " (Debian package " +
                       std::string(lib.package) + "): install it (scripts/setup.sh), re-run cmake and rebuild");
    }
  }
  std::string data = report_data_json(trajectories, robot, options);
  // "</" can only occur inside JSON strings, where "<\/" means the same: the data cannot close its element.
  for (size_t at = data.find("</"); at != std::string::npos; at = data.find("</", at + 3)) data.replace(at, 2, "<\\/");

  std::string title = options.title;
  if (title.empty()) title = "aakd report";
  size_t inlined = data.size();
  for (const report_assets::EmbeddedLibrary& lib : report_assets::libraries()) {
    for (std::string_view chunk : lib.chunks) inlined += chunk.size();
  }
  std::string html;
  html.reserve(inlined + (inlined >> 4));  // + the page script, style and markup
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"generator\" content=\"" + escape_html(options.generator) + "\">\n";
  html += "<title>" + escape_html(title) + "</title>\n";
  html += "<!-- Inlined libraries:";
  for (const report_assets::EmbeddedLibrary& lib : report_assets::libraries()) {
    html += "\n  " + std::string(lib.name) + " from Debian " + std::string(lib.package) + " " +
            std::string(lib.version) + ", " + std::string(lib.license);
  }
  html += "\n-->\n<style>\n";
  append_element_text(html, report_assets::page_style(), "report.css");
  html += "\n</style>\n</head>\n<body>\n";
  html += "<div id=\"status\" data-state=\"loading\">loading the report…</div>\n";
  html += "<noscript><p class=\"fatal\">This report needs JavaScript.</p></noscript>\n";
  html += "<script type=\"application/json\" id=\"aakd-data\">" + data + "</script>\n";
  for (const report_assets::EmbeddedLibrary& lib : report_assets::libraries()) {
    html += "<script>\n";
    append_element_text(html, lib.chunks, lib.name);
    html += "\n</script>\n";
  }
  html += "<script>\n";
  append_element_text(html, report_assets::page_script(), "report.js");
  html += "\n</script>\n</body>\n</html>\n";
  return html;
}

void write_report(std::span<const std::filesystem::path> trajectory_files, const ReportRobot& robot,
                  const ReportOptions& options, const std::filesystem::path& out) {
  if (trajectory_files.empty()) throw InputError("report: no trajectory files given");
  std::vector<ReportTrajectory> trajectories;
  for (const std::filesystem::path& file : trajectory_files) {
    trajectories.push_back({file.filename().string(), file.string(), read_trajectory(file, robot.model)});
  }
  write_report(trajectories, robot, options, out);
}

void write_report(std::span<const ReportTrajectory> trajectories, const ReportRobot& robot,
                  const ReportOptions& options, const std::filesystem::path& out) {
  write_file_atomically(out, render_report_html(trajectories, robot, options));
}

}  // namespace aakd
