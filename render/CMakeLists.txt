# OSMesa, assimp, Eigen, libpng: never Bullet.
capsim_add_library(render ${CMAKE_CURRENT_SOURCE_DIR} capsim::common PkgConfig::OSMESA assimp::assimp PNG::PNG Eigen3::Eigen)
