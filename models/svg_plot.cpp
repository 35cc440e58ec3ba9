#include "models/svg_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace aakd {

namespace {

constexpr std::array<const char*, 8> kPalette = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                                 "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
constexpr double kMarginLeft = 70, kMarginRight = 20, kMarginTop = 34, kMarginBottom = 50;
constexpr double kFontSize = 12, kTitleSize = 14, kLegendRow = 16, kTickLength = 5;

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string tick_label(double v, double step) {
  if (std::abs(v) < 1e-12 * step) v = 0;
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  return fmt::format("{:.{}f}", v, decimals);
}

void render_panel(std::string& svg, const SvgPanel& p, double top, const SvgLayout& layout) {
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (const auto& s : p.series) {
    for (size_t k = 0; k < std::min(s.x.size(), s.y.size()); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
      xlo = std::min(xlo, s.x[k]); xhi = std::max(xhi, s.x[k]);
      ylo = std::min(ylo, s.y[k]); yhi = std::max(yhi, s.y[k]);
    }
  }
  if (!std::isfinite(xlo)) { xlo = 0; xhi = 1; ylo = 0; yhi = 1; }
  auto widen = [](double& lo, double& hi) {
    if (hi - lo <= 0) { const double pad = std::max(1.0, std::abs(lo)) * 0.5; lo -= pad; hi += pad; }
  };
  widen(xlo, xhi);
  widen(ylo, yhi);
  std::vector<double> xt = nice_ticks(xlo, xhi), yt = nice_ticks(ylo, yhi);
  xlo = p.x_min.value_or(std::min(xlo, xt.front())); xhi = p.x_max.value_or(std::max(xhi, xt.back()));
  ylo = p.y_min.value_or(std::min(ylo, yt.front())); yhi = p.y_max.value_or(std::max(yhi, yt.back()));
  xt = nice_ticks(xlo, xhi);
  yt = nice_ticks(ylo, yhi);

  const double left = kMarginLeft, right = layout.width_px - kMarginRight;
  const double ptop = top + kMarginTop, pbottom = top + layout.panel_height_px - kMarginBottom;
  auto X = [&](double x) { return left + (x - xlo) / (xhi - xlo) * (right - left); };
  auto Y = [&](double y) { return pbottom - (y - ylo) / (yhi - ylo) * (pbottom - ptop); };

  svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{}\" text-anchor=\"middle\" font-weight=\"bold\">{}</text>\n",
                     (left + right) / 2, top + kMarginTop - 12, kTitleSize, escape(p.title));
  svg += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" stroke=\"black\"/>\n",
                     left, ptop, right - left, pbottom - ptop);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double t : xt) {
    if (t < xlo - 1e-12 || t > xhi + 1e-12) continue;
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#ddd\"/>\n", X(t), ptop, pbottom);
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"black\"/>\n", X(t), pbottom, pbottom + kTickLength);
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{}\" text-anchor=\"middle\">{}</text>\n", X(t),
                       pbottom + kTickLength + kFontSize + 2, kFontSize, tick_label(t, xstep));
  }
  for (double t : yt) {
    if (t < ylo - 1e-12 || t > yhi + 1e-12) continue;
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"#ddd\"/>\n", left, Y(t), right);
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"black\"/>\n", left - kTickLength, Y(t), left);
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{}\" text-anchor=\"end\">{}</text>\n",
                       left - kTickLength - 2, Y(t) + kFontSize / 3, kFontSize, tick_label(t, ystep));
  }
  svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{}\" text-anchor=\"middle\">{}</text>\n",
                     (left + right) / 2, pbottom + kMarginBottom - 8, kFontSize, escape(p.x_label));
  svg += fmt::format("<text transform=\"translate({:.1f},{:.1f}) rotate(-90)\" font-size=\"{}\" text-anchor=\"middle\">{}</text>\n",
                     left - kMarginLeft + 16, (ptop + pbottom) / 2, kFontSize, escape(p.y_label));

  svg += fmt::format("<svg x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" viewBox=\"{:.1f} {:.1f} {:.1f} {:.1f}\">\n",
                     left, ptop, right - left, pbottom - ptop, left, ptop, right - left, pbottom - ptop);
  size_t palette = 0, legend_rows = 0;
  std::vector<std::pair<std::string, std::pair<std::string, SeriesStyle>>> legend;
  for (const auto& s : p.series) {
    const std::string color = s.color.empty() ? kPalette[palette++ % kPalette.size()] : s.color;
    const size_t m = std::min(s.x.size(), s.y.size());
    if (s.style == SeriesStyle::kScatter) {
      svg += fmt::format("<g fill=\"{}\" fill-opacity=\"0.6\">\n", color);
      for (size_t k = 0; k < m; ++k) {
        if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
        svg += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{:.1f}\"/>\n", X(s.x[k]), Y(s.y[k]), s.width);
      }
      svg += "</g>\n";
    } else {
      std::string path;
      bool pen_down = false;
      for (size_t k = 0; k < m; ++k) {
        if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) { pen_down = false; continue; }
        path += fmt::format("{}{:.1f},{:.1f} ", pen_down ? "L" : "M", X(s.x[k]), Y(s.y[k]));
        pen_down = true;
      }
      svg += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{:.1f}\"/>\n", path, color, s.width);
    }
    if (!s.label.empty()) legend.push_back({s.label, {color, s.style}});
  }
  svg += "</svg>\n";
  for (const auto& [label, look] : legend) {
    const double y = ptop + 14 + kLegendRow * static_cast<double>(legend_rows++);
    const double x = right - 170;
    if (look.second == SeriesStyle::kScatter) {
      svg += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3\" fill=\"{}\"/>\n", x + 10, y - 4, look.first);
    } else {
      svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" stroke-width=\"2\"/>\n",
                         x, y - 4, x + 20, y - 4, look.first);
    }
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{}\">{}</text>\n", x + 26, y, kFontSize, escape(label));
  }
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double t = std::floor(lo / step) * step; t <= std::ceil(hi / step) * step + step * 1e-9; t += step) {
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  }
  return ticks;
}

std::string render_svg(const std::vector<SvgPanel>& panels, const SvgLayout& layout) {
  const int height = layout.panel_height_px * static_cast<int>(std::max<size_t>(panels.size(), 1));
  std::string svg = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" "
      "height=\"{1}\" viewBox=\"0 0 {0} {1}\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" "
      "fill=\"white\"/>\n",
      layout.width_px, height);
  for (size_t i = 0; i < panels.size(); ++i) {
    render_panel(svg, panels[i], static_cast<double>(i) * layout.panel_height_px, layout);
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace aakd
