# The capsim command line: one *_command.cc per subcommand (registered through command_registry.h).
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(capsim ${app_srcs})
target_include_directories(capsim PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(capsim PRIVATE capsim::sim_render capsim::sweep capsim::sim capsim::render
  CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(capsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
