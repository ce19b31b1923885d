# Scene loading: the YAML sections, the URDF chain (urdfdom), the trajectory and the scene's
# ControlNode. Bullet-free and built in both configurations, so the hardware program
# (capsim-control) loads the very same scene files as the simulator.
capsim_add_library(scene ${CMAKE_CURRENT_SOURCE_DIR}
  capsim::common capsim::controller capsim::magnetics ${urdfdom_TARGETS} yaml-cpp)
