#include "render/run_plots.h"

#include <gtest/gtest.h>

#include <cmath>

#include "render/png_writer.h"
#include "test_util.h"

namespace capsim::render {
namespace {

// A sine path like the paper's experiment: 20 mm amplitude over 200 mm, the actual one lagging.
void SinePaths(std::vector<Eigen::Vector2d>* desired, std::vector<Eigen::Vector2d>* actual,
               std::vector<double>* t, std::vector<double>* lateral, std::vector<double>* heading) {
  for (int k = 0; k <= 300; ++k) {
    const double x = 0.2 * k / 300.0;
    desired->emplace_back(x, 0.02 * std::sin(2 * M_PI * x / 0.1));
    actual->emplace_back(x, 0.02 * std::sin(2 * M_PI * (x - 0.004) / 0.1) + 0.001);
    t->push_back(0.1 * k);
    lateral->push_back(actual->back().y() - desired->back().y());
    heading->push_back(0.05 * std::sin(0.3 * t->back()));
  }
}

TEST(RunPlots, ConvertToPaperUnitsAndDraw) {
  std::vector<Eigen::Vector2d> desired, actual;
  std::vector<double> t, lateral, heading;
  SinePaths(&desired, &actual, &t, &lateral, &heading);
  const PlotSpec path = MakePathPlot(desired, actual);
  ASSERT_EQ(path.series.size(), 2u);
  EXPECT_TRUE(path.equal_axes);
  EXPECT_DOUBLE_EQ(path.series[0].x.back(), 200.0);  // 0.2 m -> 200 mm
  EXPECT_DOUBLE_EQ(path.series[1].y[0], 1000.0 * actual[0].y());
  const PlotSpec lat = MakeLateralDeviationPlot(t, lateral);
  EXPECT_DOUBLE_EQ(lat.series.back().y[10], 1000.0 * lateral[10]);
  const PlotSpec head = MakeHeadingErrorPlot(t, heading);
  EXPECT_NEAR(head.series.back().y[5], heading[5] * 180.0 / M_PI, 1e-12);
  const std::string dir = testing::MakeTempDir("run_plots");
  for (const auto& [name, spec] :
       {std::pair<std::string, PlotSpec>{"path", path}, {"lateral", lat}, {"heading", head}}) {
    WritePlotPng(spec, dir + "/" + name + ".png");
    const Image image = ReadPng(dir + "/" + name + ".png");
    EXPECT_EQ(image.width(), spec.width);
  }
}

}  // namespace
}  // namespace capsim::render
