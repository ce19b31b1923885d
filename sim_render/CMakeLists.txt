# World state -> render::RenderFrame and Camera: the one library where sim meets render, so
# capsim_sim itself never links OSMesa or assimp.
capsim_add_library(sim_render ${CMAKE_CURRENT_SOURCE_DIR} capsim::sim capsim::render)
