#pragma once
/// The files the HTML report inlines, embedded at build time (validate/report/assets.cmake → report_assets.cpp):
/// the drawing libraries from Debian's packages and the report's own page script and style (report.js, report.css).
#include <span>
#include <string_view>

namespace aakd::report_assets {

/// One JavaScript library; `chunks` hold its text (empty when the package was missing when aakd was built).
struct EmbeddedLibrary {
  std::string_view name;     ///< e.g. "three.js"
  std::string_view package;  ///< the Debian package it came from, e.g. "libjs-three"
  std::string_view version;  ///< the package version at build time
  std::string_view license;  ///< SPDX-style name and copyright line
  std::string_view path;     ///< the file it was read from; "" when missing at build time
  std::span<const std::string_view> chunks;
};

/// In load order: three.js, OrbitControls, Chart.js.
std::span<const EmbeddedLibrary> libraries();
std::span<const std::string_view> page_script();
std::span<const std::string_view> page_style();

}  // namespace aakd::report_assets
