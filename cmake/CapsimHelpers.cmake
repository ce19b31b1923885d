# capsim_add_library(NAME DIR DEPS...): one library from every .cc in DIR (not recursive).
# Header-only until the folder has sources, so sources added later need no change to CMake.
function(capsim_add_library name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*.cc)
  if(srcs)
    add_library(capsim_${name} ${srcs})
    target_include_directories(capsim_${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(capsim_${name} PUBLIC ${ARGN})
  else()
    add_library(capsim_${name} INTERFACE)
    target_include_directories(capsim_${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(capsim_${name} INTERFACE ${ARGN})
  endif()
  add_library(capsim::${name} ALIAS capsim_${name})
endfunction()

# capsim_add_test_dir(DIR DEPS...): one GoogleTest program from every *.cc in tests/DIR.
function(capsim_add_test_dir dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cc)
  if(NOT srcs)
    return()
  endif()
  string(REPLACE "/" "_" name ${dir})
  add_executable(test_${name} ${srcs})
  target_link_libraries(test_${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(test_${name} PRIVATE
    CAPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CAPSIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(test_${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
endfunction()
