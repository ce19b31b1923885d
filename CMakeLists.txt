cmake_minimum_required(VERSION 3.22)
project(CapSim VERSION 0.1.0 LANGUAGES C CXX)

# CAPSIM_WITH_SIM=OFF: the hardware build: magnetics/, controller/, scene loading and hardware/
# (capsim-control), without Bullet, OSMesa or assimp.
option(CAPSIM_WITH_SIM "Build the Bullet simulator, renderer and CLI" ON)
option(CAPSIM_WITH_TESTS "Build the GoogleTest suites" ON)
option(CAPSIM_WITH_BENCH "Build the Google Benchmark programs" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
# -ffp-contract=off: no fused multiply-add contraction, so results do not depend on the compiler's choices.
add_compile_options(-Wall -Wextra -ffp-contract=off)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(CapsimHelpers)
include(CapsimLibFuzzer)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

if(CAPSIM_WITH_TESTS)
  enable_testing()  # before the folders: some register tests of their own (libFuzzer targets)
endif()
add_subdirectory(common)    # the one input-error type (header only)
add_subdirectory(magnetics)
add_subdirectory(controller)
# Scene loading (capsim_scene) and the hardware program need yaml-cpp, urdfdom and CLI11 in both.
include(CapsimSceneDeps)
if(CAPSIM_WITH_SIM)
  include(CapsimDeps)
  add_subdirectory(mesh)    # mesh files through assimp
  add_subdirectory(tether)
  add_subdirectory(render)
endif()
add_subdirectory(scene)     # capsim_scene: Bullet-free, in both configurations
add_subdirectory(hardware)  # capsim_hardware, capsim-control: Eigen, yaml-cpp, urdfdom, CLI11
if(CAPSIM_WITH_SIM)
  add_subdirectory(sim)
  add_subdirectory(sim_render)
  add_subdirectory(sweep)
  add_subdirectory(app)     # the capsim command line
endif()

if(CAPSIM_WITH_SIM)
  add_subdirectory(python)  # the Python module capsim (pybind11), its pytest suite
endif()
if(CAPSIM_WITH_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(CAPSIM_WITH_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
