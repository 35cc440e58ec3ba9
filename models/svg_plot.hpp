#pragma once
/// A small SVG plot writer for reports: one or more stacked panels, each with axes, "nice" ticks, labels, a legend
/// and any number of line or scatter series. No dependencies; the output is a self-contained SVG document.
///
///   SvgPanel p{.title = "U10 at 60 V", .x_label = "speed (rad/s)", .y_label = "torque (N·m)"};
///   p.series.push_back({.label = "envelope", .x = w, .y = tau_max, .style = SeriesStyle::kLine});
///   write_file_atomically("u10.svg", render_svg({p}));
#include <optional>
#include <string>
#include <vector>

namespace aakd {

enum class SeriesStyle { kLine, kScatter };

struct SvgSeries {
  std::string label;         ///< shown in the legend; empty: not listed
  std::vector<double> x, y;  ///< same length; non-finite points are skipped (and break a line)
  SeriesStyle style = SeriesStyle::kLine;
  std::string color;         ///< CSS colour; empty: the next colour of the palette
  double width = 1.5;        ///< line width or dot radius, px
};

struct SvgPanel {
  std::string title, x_label, y_label;
  std::vector<SvgSeries> series;
  std::optional<double> x_min, x_max, y_min, y_max;  ///< axis range; unset: from the data, rounded to ticks
};

struct SvgLayout {
  int width_px = 800;
  int panel_height_px = 420;
};

/// The SVG text of the panels, stacked top to bottom.
std::string render_svg(const std::vector<SvgPanel>& panels, const SvgLayout& layout = {});

/// "Nice" tick positions (1, 2, 5 × 10^k steps) covering [lo, hi] with about `target` ticks.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

}  // namespace aakd
