# Header-only pieces every library may use: the one input-error type.
capsim_add_library(common ${CMAKE_CURRENT_SOURCE_DIR})
