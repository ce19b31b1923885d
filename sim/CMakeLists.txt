# The simulator: the Bullet world, the step loop, the magnetic callback, sensors, the open and
# closed loops and their outputs, and capsim serve's network peer (remote_endpoint).
capsim_add_library(sim ${CMAKE_CURRENT_SOURCE_DIR}
  capsim::common capsim::mesh capsim::scene capsim::tether capsim::controller capsim::magnetics
  capsim::hardware  # remote_endpoint.cc: capsim serve's network peer
  PkgConfig::BULLET yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
