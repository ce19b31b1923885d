// The summary keys `expect:` may bound (see summary_keys.h); closed_loop.cc writes them.
#include "scene/summary_keys.h"

namespace capsim::sim {

const std::vector<const char*>& SummaryKeys() {
  static const std::vector<const char*> keys = {
      "lateral_deviation_mean_mm", "lateral_deviation_std_mm",   "lateral_deviation_max_mm",
      "heading_error_mean_rad",    "heading_error_std_rad",      "heading_error_max_rad",
      "max_magnetic_force_N",      "max_barrier_contact_force_N", "simulated_time_s",
      "wall_time_s",               "real_time_factor",
      // the pose estimate against the truth (sim/closed_loop.h)
      "estimate_position_error_mean_mm", "estimate_position_error_std_mm",
      "estimate_position_error_max_mm",  "estimate_heading_error_mean_rad",
      "estimate_heading_error_std_rad",  "estimate_heading_error_max_rad",
      "estimate_rejected_ticks",
      // the arm's and the EPM's contacts (arm.on_contact: report)
      "arm_contact_steps", "arm_contact_max_depth_mm",
      // where the capsule ended: its distance from the path's end point
      "path_end_distance_mm",
  };
  return keys;
}

}  // namespace capsim::sim
