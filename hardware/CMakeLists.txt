# The hardware build: the protocol, links, safety guard and control server (capsim_hardware),
# and capsim-control. Eigen, controller, magnetics and the scene loader only: no Bullet, OSMesa or
# assimp (tests/hardware checks capsim-control's link line).
capsim_add_library(hardware ${CMAKE_CURRENT_SOURCE_DIR} capsim::controller capsim::magnetics)

add_executable(capsim-control ${CMAKE_CURRENT_SOURCE_DIR}/app/control_main.cc)
target_link_libraries(capsim-control PRIVATE capsim::hardware capsim::scene CLI11::CLI11)
set_target_properties(capsim-control PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(CAPSIM_WITH_TESTS)
  # capsim-control's link line and loaded libraries must hold no Bullet, OSMesa or assimp: checked
  # on the real link command (link.txt, Makefile generators) and on ldd. The same check run on
  # capsim (which links them, full configuration) must fail, so the check itself is tested.
  set(link_check ${CMAKE_CURRENT_SOURCE_DIR}/check_link_line.cmake)
  add_test(NAME hardware.control_links_no_simulator_libraries
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:capsim-control>
      -DLINK_TXT=${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/capsim-control.dir/link.txt -P ${link_check})
  if(CAPSIM_WITH_SIM)
    add_test(NAME hardware.link_check_catches_the_simulator
      COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:capsim>
        -DLINK_TXT=${PROJECT_BINARY_DIR}/app/CMakeFiles/capsim.dir/link.txt -P ${link_check})
    set_tests_properties(hardware.link_check_catches_the_simulator PROPERTIES WILL_FAIL TRUE)
  endif()

  # libFuzzer on the packet parser, for a bounded time; the seeded mutation loop in tests/hardware
  # runs always.
  capsim_add_libfuzzer(NAME protocol_fuzzer TEST hardware.protocol_libfuzzer
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/protocol.cc ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/protocol_fuzzer.cc
    ARGS -max_total_time=5 -seed=1 -rss_limit_mb=1024 -max_len=600 -print_final_stats=1)
endif()
