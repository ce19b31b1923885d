# The hardware build: the protocol, links, safety guard and control server (capsim_hardware),
# and capsim-control. Eigen, controller, magnetics and the scene loader only: no Bullet, OSMesa or
# assimp (tests/hardware checks capsim-control's link line).
capsim_add_library(hardware ${CMAKE_CURRENT_SOURCE_DIR} capsim::controller capsim::magnetics)

add_executable(capsim-control ${CMAKE_CURRENT_SOURCE_DIR}/app/control_main.cc)
target_link_libraries(capsim-control PRIVATE capsim::hardware capsim::scene CLI11::CLI11)
set_target_properties(capsim-control PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(CAPSIM_WITH_TESTS)
  enable_testing()  # this folder is configured before the top level's enable_testing()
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

  # libFuzzer on the packet parser, for a bounded time, when clang can build fuzzers (scripts/setup
  # installs clang and libclang-rt-14-dev); the seeded mutation loop in tests/hardware runs always.
  find_program(CAPSIM_CLANGXX NAMES clang++ clang++-14)
  if(CAPSIM_CLANGXX AND NOT DEFINED CAPSIM_LIBFUZZER_WORKS)
    # does this clang link libFuzzer + ASan? (a clang without libclang-rt cannot)
    set(probe ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer_probe)
    file(WRITE ${probe}.cc "#include <cstdint>\n#include <cstddef>\nextern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
    execute_process(COMMAND ${CAPSIM_CLANGXX} -fsanitize=fuzzer,address ${probe}.cc -o ${probe}
      RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_QUIET)
    if(probe_rc EQUAL 0)
      set(CAPSIM_LIBFUZZER_WORKS ON CACHE BOOL "clang++ -fsanitize=fuzzer works")
    else()
      set(CAPSIM_LIBFUZZER_WORKS OFF CACHE BOOL "clang++ -fsanitize=fuzzer works")
      message(STATUS "clang++ cannot build libFuzzer targets: hardware.protocol_libfuzzer skipped")
    endif()
  endif()
  if(CAPSIM_CLANGXX AND CAPSIM_LIBFUZZER_WORKS)
    set(fuzzer ${CMAKE_CURRENT_BINARY_DIR}/protocol_fuzzer)
    add_custom_command(OUTPUT ${fuzzer}
      COMMAND ${CAPSIM_CLANGXX} -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined
        -fno-sanitize-recover=undefined -I${PROJECT_SOURCE_DIR}
        ${CMAKE_CURRENT_SOURCE_DIR}/protocol.cc ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/protocol_fuzzer.cc
        -o ${fuzzer}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/protocol.cc ${CMAKE_CURRENT_SOURCE_DIR}/protocol.h
        ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/protocol_fuzzer.cc
      COMMENT "Building the libFuzzer protocol fuzzer with clang")
    add_custom_target(protocol_fuzzer ALL DEPENDS ${fuzzer})
    add_test(NAME hardware.protocol_libfuzzer
      COMMAND ${fuzzer} -max_total_time=5 -seed=1 -rss_limit_mb=1024 -max_len=600 -print_final_stats=1)
  endif()
endif()
