# Header-only pieces every library may use: the one input-error type, the cross-product matrix and
# the command-line number checks (cli_checks.h, for the two programs, which link CLI11).
capsim_add_library(common ${CMAKE_CURRENT_SOURCE_DIR} Eigen3::Eigen)
