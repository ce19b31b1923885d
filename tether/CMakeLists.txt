capsim_add_library(tether ${CMAKE_CURRENT_SOURCE_DIR} capsim::common PkgConfig::BULLET Eigen3::Eigen)
