# URDF -> KinematicChain (urdfdom only, no Bullet): also usable by the hardware build.
capsim_add_library(chain_loader ${CMAKE_CURRENT_SOURCE_DIR}/chain_loader capsim::controller ${urdfdom_TARGETS})
# Scene loading: every sim/scene*.cc plus summary_keys.cc (YAML sections, URDF chain, trajectory,
# the scene's ControlNode). Bullet-free and built in both configurations, so the hardware program
# (capsim-control) loads the very same scene files as the simulator.
file(GLOB scene_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scene*.cc)
list(APPEND scene_srcs ${CMAKE_CURRENT_SOURCE_DIR}/summary_keys.cc)
add_library(capsim_scene ${scene_srcs})
target_include_directories(capsim_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(capsim_scene PUBLIC capsim::chain_loader capsim::controller capsim::magnetics yaml-cpp)
add_library(capsim::scene ALIAS capsim_scene)
if(NOT CAPSIM_WITH_SIM)
  return()
endif()

# The simulator: every other sim/*.cc.
file(GLOB sim_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM sim_srcs ${scene_srcs})
add_library(capsim_sim ${sim_srcs})
target_include_directories(capsim_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(capsim_sim PUBLIC
  capsim::scene capsim::chain_loader capsim::tether capsim::controller capsim::magnetics
  capsim::hardware  # remote_endpoint.cc: capsim serve's network peer
  PkgConfig::BULLET yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
add_library(capsim::sim ALIAS capsim_sim)
# sim state -> render::RenderFrame / Camera (render_frame_builder): the one library where sim meets
# render, so capsim_sim itself never links OSMesa/assimp.
capsim_add_library(sim_render ${CMAKE_CURRENT_SOURCE_DIR}/sim_render capsim::sim capsim::render)

# The CLI.
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cc)
add_executable(capsim ${app_srcs})
target_link_libraries(capsim PRIVATE capsim::sim_render capsim::sim capsim::render CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(capsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
