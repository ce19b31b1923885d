# libFuzzer targets, built with clang (-fsanitize=fuzzer,address,undefined) outside the project's
# own compiler when clang can link them (scripts/setup installs clang and libclang-rt-14-dev);
# each is a CTest test that fuzzes for a bounded time, and a program a longer job runs
# (docs/testing.md).
#   capsim_add_libfuzzer(NAME name SOURCES a.cc... [FLAGS -I...] [LIBS -l...] [ARGS run flags...])
find_program(CAPSIM_CLANGXX NAMES clang++ clang++-14)
if(CAPSIM_CLANGXX AND NOT DEFINED CAPSIM_LIBFUZZER_WORKS)
  # does this clang link libFuzzer + ASan? (a clang without libclang-rt cannot)
  set(probe ${CMAKE_BINARY_DIR}/libfuzzer_probe)
  file(WRITE ${probe}.cc "#include <cstdint>\n#include <cstddef>\nextern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
  execute_process(COMMAND ${CAPSIM_CLANGXX} -fsanitize=fuzzer,address ${probe}.cc -o ${probe}
    RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_QUIET)
  if(probe_rc EQUAL 0)
    set(CAPSIM_LIBFUZZER_WORKS ON CACHE BOOL "clang++ -fsanitize=fuzzer works")
  else()
    set(CAPSIM_LIBFUZZER_WORKS OFF CACHE BOOL "clang++ -fsanitize=fuzzer works")
    message(STATUS "clang++ cannot build libFuzzer targets: the *_libfuzzer tests are skipped")
  endif()
endif()

function(capsim_add_libfuzzer)
  cmake_parse_arguments(F "" "NAME;TEST" "SOURCES;FLAGS;LIBS;ARGS" ${ARGN})
  if(NOT (CAPSIM_CLANGXX AND CAPSIM_LIBFUZZER_WORKS))
    return()
  endif()
  set(flags -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
    -I${PROJECT_SOURCE_DIR} ${F_FLAGS})
  # one object per source, so that the build compiles them in parallel
  set(objects)
  foreach(src ${F_SOURCES})
    file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${src})
    string(REPLACE "/" "_" obj ${rel})
    set(obj ${CMAKE_CURRENT_BINARY_DIR}/${F_NAME}_objects/${obj}.o)
    add_custom_command(OUTPUT ${obj}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/${F_NAME}_objects
      COMMAND ${CAPSIM_CLANGXX} ${flags} -MD -MF ${obj}.d -c ${src} -o ${obj}
      DEPENDS ${src}
      DEPFILE ${obj}.d
      COMMENT "libFuzzer ${F_NAME}: ${rel}"
      VERBATIM COMMAND_EXPAND_LISTS)
    list(APPEND objects ${obj})
  endforeach()
  set(fuzzer ${CMAKE_CURRENT_BINARY_DIR}/${F_NAME})
  add_custom_command(OUTPUT ${fuzzer}
    COMMAND ${CAPSIM_CLANGXX} -fsanitize=fuzzer,address,undefined ${objects} ${F_LIBS} -o ${fuzzer}
    DEPENDS ${objects}
    COMMENT "Linking the libFuzzer target ${F_NAME}"
    VERBATIM COMMAND_EXPAND_LISTS)
  add_custom_target(${F_NAME} ALL DEPENDS ${fuzzer})
  # a finding's reproducer goes next to the fuzzer, not into the working directory
  add_test(NAME ${F_TEST} COMMAND ${fuzzer} ${F_ARGS} -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${F_NAME}_)
endfunction()
