# Eigen only: no Bullet, urdfdom, assimp or OSMesa header may appear here.
capsim_add_library(magnetics ${CMAKE_CURRENT_SOURCE_DIR} capsim::common Eigen3::Eigen)
