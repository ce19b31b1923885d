#pragma once
// Simple 2-D line plots drawn by our own rasterizer into an RGB Image (no OpenGL, no plotting
// library): axes with "nice" 1-2-5 ticks, tick labels and axis labels in the bitmap font, a title,
// light grid lines, several series (solid or dashed, any thickness) and a legend. Enough for the
// paper's Fig. 6/7-style figures: desired vs actual path in the plane (equal axes), lateral
// deviation and heading error over time. Same spec, same bytes.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "render/image.h"
#include "render/render_frame.h"

namespace capsim::render {

struct PlotSeries {
  std::string label;      // legend text; empty: not in the legend
  std::vector<double> x;  // data units; a NaN in x or y breaks the line there
  std::vector<double> y;  // same size as x
  Color color{0.1f, 0.3f, 0.8f};
  int thickness = 2;    // line width, pixels, 1 .. 16
  bool dashed = false;  // 8 px on, 5 px off
};

struct PlotSpec {
  int width = 800;   // pixels
  int height = 600;  // pixels
  std::string title;
  std::string x_label;  // e.g. "x (mm)"
  std::string y_label;  // drawn vertically beside the y axis
  std::vector<PlotSeries> series;
  bool equal_axes = false;  // same data units per pixel in x and y (paths in the plane)
  // Fixed axis ranges in data units; NaN: fitted to the data with a 4 % margin.
  double x_min = std::numeric_limits<double>::quiet_NaN();
  double x_max = std::numeric_limits<double>::quiet_NaN();
  double y_min = std::numeric_limits<double>::quiet_NaN();
  double y_max = std::numeric_limits<double>::quiet_NaN();
  int text_scale = 2;  // font pixel size of all text, 1 .. 8
};

// Tick positions for the range [lo, hi] (lo < hi): multiples of a step 1, 2 or 5 x 10^k chosen to
// give about `target` ticks, all within [lo, hi].
std::vector<double> NiceTicks(double lo, double hi, int target = 6);
// Step of NiceTicks.
double NiceTickStep(double lo, double hi, int target = 6);
// Tick label with just enough decimals for `step` ("0.25", "-3", "1e-05" style never used: fixed).
std::string FormatTick(double value, double step);

// Where the data go: the plot area in pixels and the axis ranges after fitting and equal_axes.
struct PlotLayout {
  int left, top, right, bottom;       // plot area, pixels (inclusive edges, y down)
  double x_min, x_max, y_min, y_max;  // data range shown
  // Pixel coordinates (u right, v down; pixel centres at +0.5) of data point (x, y).
  Eigen::Vector2d ToPixel(double x, double y) const;
};

// Throws RenderError "plot '<title>': ..." for: resolution out of range or too small for the
// margins, no series, a series with x and y of different sizes or no finite point (naming it),
// thickness or text_scale out of range, a fixed range that is not finite with min < max.
PlotLayout CalcPlotLayout(const PlotSpec& spec);
Image DrawPlot(const PlotSpec& spec);
// DrawPlot then WritePng (same errors).
void WritePlotPng(const PlotSpec& spec, const std::string& path);

}  // namespace capsim::render
