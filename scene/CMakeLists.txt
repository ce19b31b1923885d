# Scene loading: the YAML sections, the URDF chain (urdfdom), the trajectory and the scene's
# ControlNode. Bullet-free and built in both configurations, so the hardware program
# (capsim-control) loads the very same scene files as the simulator.
capsim_add_library(scene ${CMAKE_CURRENT_SOURCE_DIR}
  capsim::common capsim::controller capsim::magnetics ${urdfdom_TARGETS} yaml-cpp)

# libFuzzer on the scene loader (cmake/CapsimLibFuzzer.cmake), in the full configuration: 5 s from
# the shipped scenes in every test run; a hang past 10 s or memory past 2 GB is a failure.
if(CAPSIM_WITH_TESTS AND CAPSIM_WITH_SIM)
  file(GLOB fuzz_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scene/*.cc ${PROJECT_SOURCE_DIR}/controller/*.cc
    ${PROJECT_SOURCE_DIR}/magnetics/*.cc)
  file(GLOB fuzz_seeds ${PROJECT_SOURCE_DIR}/scenes/*.yaml)
  string(REPLACE ";" "," fuzz_seed_list "${fuzz_seeds}")
  capsim_add_libfuzzer(NAME scene_fuzzer TEST scene.scene_libfuzzer
    SOURCES ${fuzz_sources} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/scene_fuzzer.cc
    FLAGS -I/usr/include/eigen3 -DCAPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    LIBS -lyaml-cpp -lurdfdom_model -lconsole_bridge -ltinyxml
    ARGS -max_total_time=5 -seed=1 -timeout=10 -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1
      -seed_inputs=${fuzz_seed_list})
endif()
