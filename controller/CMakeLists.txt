# Eigen and magnetics only: the hardware build links exactly this library.
capsim_add_library(controller ${CMAKE_CURRENT_SOURCE_DIR} capsim::magnetics Eigen3::Eigen)
