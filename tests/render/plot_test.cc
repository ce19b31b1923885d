#include "render/plot.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "render/png_writer.h"
#include "render/render_error.h"
#include "test_util.h"

namespace capsim::render {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

constexpr Rgb kRed{255, 0, 0};
constexpr Rgb kBlue{0, 0, 255};

PlotSeries Line(const std::string& label, std::vector<double> x, std::vector<double> y, Color c) {
  PlotSeries s;
  s.label = label;
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = c;
  return s;
}

std::string ErrorOf(const PlotSpec& spec) {
  try {
    DrawPlot(spec);
  } catch (const RenderError& e) {
    return e.what();
  }
  return "";
}

TEST(Plot, NiceTicksAreOneTwoFiveMultiplesInsideTheRange) {
  for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{
           {0, 1}, {-3.7, 12.2}, {0.0012, 0.0049}, {-250, -20}, {1e5, 1.0e6}, {-1, 1}}) {
    const double step = NiceTickStep(lo, hi);
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-12));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                std::abs(mantissa - 5) < 1e-9)
        << lo << " " << hi << " step " << step;
    const std::vector<double> ticks = NiceTicks(lo, hi);
    EXPECT_GE(ticks.size(), 3u);
    EXPECT_LE(ticks.size(), 12u);
    for (double t : ticks) {
      EXPECT_GE(t, lo - 1e-9 * step);
      EXPECT_LE(t, hi + 1e-9 * step);
      EXPECT_NEAR(t / step, std::round(t / step), 1e-9);
    }
    // no gap of more than one step at either end
    EXPECT_LT(ticks.front() - lo, step);
    EXPECT_LT(hi - ticks.back(), step);
  }
  EXPECT_TRUE(NiceTicks(1, 1).empty());
}

TEST(Plot, TickLabelsHaveJustEnoughDecimals) {
  EXPECT_EQ(FormatTick(0.25, 0.05), "0.25");
  EXPECT_EQ(FormatTick(-3, 1), "-3");
  EXPECT_EQ(FormatTick(400, 200), "400");
  EXPECT_EQ(FormatTick(0.002, 0.001), "0.002");
  EXPECT_EQ(FormatTick(0.0, 0.1), "0.0");
  EXPECT_EQ(FormatTick(-0.0, 2), "0");
}

TEST(Plot, LayoutMapsRangeCornersToPlotAreaCorners) {
  PlotSpec spec;
  spec.series = {Line("a", {0, 10}, {-1, 1}, {})};
  spec.x_min = 0;
  spec.x_max = 10;
  spec.y_min = -1;
  spec.y_max = 1;
  const PlotLayout l = CalcPlotLayout(spec);
  EXPECT_EQ(l.ToPixel(0, -1), Eigen::Vector2d(l.left, l.bottom + 1));
  EXPECT_EQ(l.ToPixel(10, 1), Eigen::Vector2d(l.right + 1, l.top));
  EXPECT_GT(l.left, 0);
  EXPECT_LT(l.right, spec.width - 1);
}

// Every pixel of the red series lies within its half-thickness (+1 px of rasterization) of the
// ideal line y = 2x - 1 mapped to pixels, and the line reaches both ends of the data.
TEST(Plot, SeriesPixelsLieOnTheMappedLine) {
  PlotSpec spec;
  spec.width = 400;
  spec.height = 300;
  spec.series = {Line("", {0.0, 1.0, 2.0}, {-1.0, 1.0, 3.0}, {1, 0, 0})};
  spec.series[0].thickness = 3;
  const PlotLayout l = CalcPlotLayout(spec);
  const Image image = DrawPlot(spec);
  const Eigen::Vector2d a = l.ToPixel(0.0, -1.0);
  const Eigen::Vector2d b = l.ToPixel(2.0, 3.0);
  const Eigen::Vector2d dir = (b - a).normalized();
  int red = 0;
  bool near_a = false;
  bool near_b = false;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      if (image.at(x, y) != kRed) continue;
      ++red;
      const Eigen::Vector2d p(x + 0.5, y + 0.5);
      const Eigen::Vector2d ap = p - a;
      const double distance = std::abs(ap.x() * dir.y() - ap.y() * dir.x());
      EXPECT_LE(distance, 1.5 * std::sqrt(2.0) + 1.0) << x << "," << y;  // brush half-diagonal + 1
      near_a |= (p - a).norm() < 3.0;
      near_b |= (p - b).norm() < 3.0;
    }
  }
  EXPECT_GT(red, static_cast<int>(3 * (b - a).norm() * 0.7));
  EXPECT_TRUE(near_a);
  EXPECT_TRUE(near_b);
}

// With equal axes a circle stays round: its pixel extents in u and v agree to 2 px.
TEST(Plot, EqualAxesKeepCirclesRound) {
  PlotSpec spec;
  spec.width = 640;
  spec.height = 360;
  spec.equal_axes = true;
  PlotSeries circle = Line("", {}, {}, {0, 0, 1});  // unlabelled: no blue legend swatch
  for (int k = 0; k <= 400; ++k) {
    circle.x.push_back(0.05 + 0.02 * std::cos(2 * M_PI * k / 400));
    circle.y.push_back(0.02 * std::sin(2 * M_PI * k / 400));
  }
  spec.series = {circle};
  const Image image = DrawPlot(spec);
  const PlotLayout l = CalcPlotLayout(spec);
  int u0 = image.width(), u1 = -1, v0 = image.height(), v1 = -1;
  for (int y = l.top + 1; y < l.bottom; ++y) {
    for (int x = l.left + 1; x < l.right; ++x) {
      if (image.at(x, y) != kBlue) continue;
      u0 = std::min(u0, x);
      u1 = std::max(u1, x);
      v0 = std::min(v0, y);
      v1 = std::max(v1, y);
    }
  }
  ASSERT_GT(u1, u0);
  EXPECT_NEAR(u1 - u0, v1 - v0, 2);
  // and the radius matches the layout's scale
  EXPECT_NEAR(u1 - u0, (l.ToPixel(0.04, 0) - l.ToPixel(0.0, 0)).x(), 3);
}

TEST(Plot, LegendShowsEachLabelledSeriesColour) {
  PlotSpec spec;
  spec.title = "Lateral deviation";
  spec.x_label = "t (s)";
  spec.y_label = "deviation (mm)";
  spec.series = {Line("desired", {0, 1}, {0, 0}, {1, 0, 0}),
                 Line("actual", {0, 1}, {0.5, 0.2}, {0, 0, 1})};
  spec.series[1].dashed = true;
  const Image image = DrawPlot(spec);
  const PlotLayout l = CalcPlotLayout(spec);
  // the legend sits in the top-right quarter of the plot area, above both data lines
  auto count_in_legend_area = [&](Rgb c) {
    int n = 0;
    for (int y = l.top + 1; y < l.top + 80; ++y) {
      for (int x = (l.left + l.right) / 2; x < l.right; ++x) n += image.at(x, y) == c;
    }
    return n;
  };
  EXPECT_GT(count_in_legend_area(kRed), 10);
  EXPECT_GT(count_in_legend_area(kBlue), 5);
  // the same spec always gives the same bytes
  EXPECT_EQ(DrawPlot(spec).bytes(), image.bytes());
  const std::string dir = testing::MakeTempDir("plot");
  WritePlotPng(spec, dir + "/lateral.png");
  EXPECT_EQ(ReadPng(dir + "/lateral.png").bytes(), image.bytes());
}

// Data in the top-right corner (a diagonal from bottom-left to top-right): the legend moves to the
// first free corner (top-left) instead of hiding it.
TEST(Plot, LegendAvoidsTheCornerWithData) {
  PlotSpec spec;
  spec.series = {Line("rising", {0, 1}, {0, 1}, {1, 0, 0})};
  const Image image = DrawPlot(spec);
  const PlotLayout l = CalcPlotLayout(spec);
  const Rgb frame{160, 160, 160};  // the legend's frame colour (plot.cc)
  auto count = [&](Rgb c, int x_from, int x_to) {
    int n = 0;
    for (int y = l.top + 1; y < l.top + 60; ++y)
      for (int x = x_from; x < x_to; ++x) n += image.at(x, y) == c;
    return n;
  };
  const int mid = (l.left + l.right) / 2;
  EXPECT_GT(count(frame, l.left + 1, mid), 20);    // legend top-left
  EXPECT_EQ(count(frame, mid, l.right), 0);        // not top-right
  EXPECT_GT(count(Rgb{255, 0, 0}, mid, l.right), 20);  // where the line is drawn, unhidden
}

TEST(Plot, NanBreaksTheLineAndOutliersAreClipped) {
  PlotSpec spec;
  spec.width = 300;
  spec.height = 200;
  spec.series = {Line("", {0, 1, 2, 3, 4}, {0, 1, std::nan(""), 1, 0}, {1, 0, 0})};
  spec.y_min = -0.5;
  spec.y_max = 0.8;  // the points at y = 1 lie outside: drawn clipped at the frame
  const Image image = DrawPlot(spec);
  const PlotLayout l = CalcPlotLayout(spec);
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      if (image.at(x, y) != kRed) continue;
      EXPECT_GE(x, l.left);
      EXPECT_LE(x, l.right);
      EXPECT_GE(y, l.top);
      EXPECT_LE(y, l.bottom);
    }
  }
  // nothing red around x = 2 where the NaN is (the segments 1-2 and 2-3 are not drawn)
  const int u = static_cast<int>(l.ToPixel(2, 0).x());
  for (int y = l.top; y <= l.bottom; ++y) EXPECT_NE(image.at(u, y), kRed) << y;
}

TEST(Plot, RejectsBadSpecsNamingTheSeries) {
  PlotSpec spec;
  spec.title = "path";
  EXPECT_THAT(ErrorOf(spec), MatchesRegex("plot 'path': expected at least one series"));
  spec.series = {Line("actual", {0, 1, 2}, {0, 1}, {})};
  EXPECT_THAT(ErrorOf(spec), MatchesRegex("plot 'path': series\\[0\\] 'actual': expected x and y "
                                          "of the same size, got 3 and 2"));
  spec.series = {Line("actual", {std::nan("")}, {1}, {})};
  EXPECT_THAT(ErrorOf(spec), HasSubstr("expected at least one finite point"));
  spec.series = {Line("actual", {0, 1}, {0, 1}, {})};
  spec.width = 0;
  EXPECT_THAT(ErrorOf(spec), HasSubstr("resolution"));
  spec.width = 40;
  spec.height = 30;
  EXPECT_THAT(ErrorOf(spec), HasSubstr("leaves no room"));
  spec.width = 800;
  spec.height = 600;
  spec.x_min = 2;
  spec.x_max = 1;
  EXPECT_THAT(ErrorOf(spec), HasSubstr("x range: expected finite min < max"));
  spec.x_min = spec.x_max = std::nan("");
  spec.series[0].thickness = 0;
  EXPECT_THAT(ErrorOf(spec), HasSubstr("thickness"));
  spec.series[0].thickness = 2;
  EXPECT_EQ(ErrorOf(spec), "");
}

}  // namespace
}  // namespace capsim::render
