# URDF -> KinematicChain (urdfdom only, no Bullet): also usable by the hardware build.
capsim_add_library(chain_loader ${CMAKE_CURRENT_SOURCE_DIR}/chain_loader capsim::controller ${urdfdom_TARGETS})
capsim_add_library(sim ${CMAKE_CURRENT_SOURCE_DIR}
  capsim::chain_loader capsim::tether capsim::controller capsim::magnetics
  PkgConfig::BULLET yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
# sim state -> render::RenderFrame / Camera (render_frame_builder): the one library where sim meets
# render, so capsim_sim itself never links OSMesa/assimp.
capsim_add_library(sim_render ${CMAKE_CURRENT_SOURCE_DIR}/sim_render capsim::sim capsim::render)

# The CLI.
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cc)
add_executable(capsim ${app_srcs})
target_link_libraries(capsim PRIVATE capsim::sim_render capsim::sim capsim::render CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(capsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
