#include "render/run_plots.h"

namespace capsim::render {
namespace {

constexpr double kMillimetresPerMetre = 1000.0;
constexpr double kDegreesPerRadian = 57.295779513082320876;

const Color kDesiredColor{0.10f, 0.55f, 0.15f};
const Color kActualColor{0.80f, 0.15f, 0.10f};
const Color kZeroColor{0.45f, 0.45f, 0.45f};

PlotSeries PathSeries(const std::string& label, const std::vector<Eigen::Vector2d>& points_W,
                      Color color, bool dashed) {
  PlotSeries s;
  s.label = label;
  s.color = color;
  s.dashed = dashed;
  for (const Eigen::Vector2d& p : points_W) {
    s.x.push_back(kMillimetresPerMetre * p.x());
    s.y.push_back(kMillimetresPerMetre * p.y());
  }
  return s;
}

// A signal over time, scaled for display, with the zero line for reference.
PlotSpec TimePlot(const std::string& title, const std::string& y_label, const std::string& label,
                  const std::vector<double>& t, const std::vector<double>& values, double scale) {
  PlotSpec spec;
  spec.title = title;
  spec.x_label = "time (s)";
  spec.y_label = y_label;
  PlotSeries s;
  s.label = label;
  s.color = kActualColor;
  s.x = t;
  for (double v : values) s.y.push_back(scale * v);
  if (!t.empty()) {
    PlotSeries zero;
    zero.label = "zero";
    zero.color = kZeroColor;
    zero.thickness = 1;
    zero.dashed = true;
    zero.x = {t.front(), t.back()};
    zero.y = {0.0, 0.0};
    spec.series.push_back(zero);
  }
  spec.series.push_back(s);
  return spec;
}

}  // namespace

PlotSpec MakePathPlot(const std::vector<Eigen::Vector2d>& desired_W,
                      const std::vector<Eigen::Vector2d>& actual_W) {
  PlotSpec spec;
  spec.title = "Capsule path in the plane";
  spec.x_label = "x (mm)";
  spec.y_label = "y (mm)";
  spec.equal_axes = true;
  spec.series.push_back(PathSeries("desired", desired_W, kDesiredColor, true));
  spec.series.push_back(PathSeries("actual", actual_W, kActualColor, false));
  return spec;
}

PlotSpec MakeLateralDeviationPlot(const std::vector<double>& t,
                                  const std::vector<double>& lateral) {
  return TimePlot("Lateral deviation", "deviation (mm)", "lateral", t, lateral,
                  kMillimetresPerMetre);
}

PlotSpec MakeHeadingErrorPlot(const std::vector<double>& t,
                              const std::vector<double>& heading_error) {
  return TimePlot("Heading error", "error (deg)", "heading", t, heading_error, kDegreesPerRadian);
}

}  // namespace capsim::render
