// The SVG writer: well-formed output, ticks that cover the data, every series and legend entry present.
#include <gtest/gtest.h>

#include "models/svg_plot.hpp"

namespace aakd {
namespace {

size_t count(const std::string& s, const std::string& part) {
  size_t n = 0;
  for (size_t p = s.find(part); p != std::string::npos; p = s.find(part, p + 1)) ++n;
  return n;
}

TEST(SvgPlot, NiceTicksCoverTheRangeWithRoundSteps) {
  const std::vector<double> t = nice_ticks(-3.2, 47.9, 6);
  ASSERT_GE(t.size(), 2u);
  EXPECT_LE(t.front(), -3.2);
  EXPECT_GE(t.back(), 47.9);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 10);
  EXPECT_DOUBLE_EQ(nice_ticks(0, 0.9, 5)[1], 0.2);
}

TEST(SvgPlot, RendersPanelsSeriesAndLegend) {
  SvgPanel a{"A <title>", "x (s)", "y (m)", {}, {}, {}, {}, {}};
  a.series.push_back({"line", {0, 1, 2}, {0, 1, 4}, SeriesStyle::kLine, "", 1.5});
  a.series.push_back({"dots", {0.5, 1.5}, {1, 2}, SeriesStyle::kScatter, "red", 2});
  SvgPanel b{"B", "x", "y", {}, {}, {}, {}, {}};
  b.series.push_back({"", {0, 1}, {5, 5}, SeriesStyle::kLine, "", 1});  // constant: the range is widened, no NaN
  const std::string svg = render_svg({a, b});
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_EQ(count(svg, "<svg"), count(svg, "</svg>"));
  EXPECT_NE(svg.find("A &lt;title&gt;"), std::string::npos);  // text is escaped
  EXPECT_EQ(count(svg, "<path"), 2u);
  EXPECT_EQ(count(svg, "<circle"), 3u);                        // 2 dots + 1 legend marker
  EXPECT_NE(svg.find(">line</text>"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_NE(svg.find("height=\"840\""), std::string::npos);     // two panels of 420 px
}

}  // namespace
}  // namespace aakd
