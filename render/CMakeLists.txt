# OSMesa, libpng, Eigen and the mesh files (mesh/, assimp): never Bullet.
capsim_add_library(render ${CMAKE_CURRENT_SOURCE_DIR} capsim::common capsim::mesh PkgConfig::OSMESA PNG::PNG Eigen3::Eigen)
