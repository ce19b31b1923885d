#pragma once
// The summary.json keys a scene's `expect:` section may bound. Declared here, apart from the
// closed loop (sim/closed_loop.h declares the same function), so that scene loading stays
// Bullet-free: the hardware build (capsim_scene without the simulator) parses `expect:` too.
#include <vector>

namespace capsim::sim {

const std::vector<const char*>& SummaryKeys();

}  // namespace capsim::sim
