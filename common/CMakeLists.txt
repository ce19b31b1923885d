# Header-only pieces every library may use: the one input-error type and the cross-product matrix.
capsim_add_library(common ${CMAKE_CURRENT_SOURCE_DIR} Eigen3::Eigen)
