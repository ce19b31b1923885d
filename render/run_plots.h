#pragma once
// The paper's Fig. 6/7-style figures as PlotSpecs (render/plot.h), from plain arrays a run's log
// provides. Inputs are SI (m, rad, s); axes show mm and degrees, the units the paper plots in.
#include <Eigen/Core>
#include <vector>

#include "render/plot.h"

namespace capsim::render {

// Desired and actual capsule path in the horizontal plane, x and y in mm, equal axes (Fig. 6).
//   desired_W, actual_W  (x, y) of the path in world, m
PlotSpec MakePathPlot(const std::vector<Eigen::Vector2d>& desired_W,
                      const std::vector<Eigen::Vector2d>& actual_W);

// Lateral deviation from the desired path over time, mm (Fig. 7, top).
//   t  s;  lateral  signed distance from the path, m (same size as t)
PlotSpec MakeLateralDeviationPlot(const std::vector<double>& t, const std::vector<double>& lateral);

// Heading error over time, degrees (Fig. 7, bottom).
//   t  s;  heading_error  capsule heading minus path tangent, rad (same size as t)
PlotSpec MakeHeadingErrorPlot(const std::vector<double>& t,
                              const std::vector<double>& heading_error);

}  // namespace capsim::render
