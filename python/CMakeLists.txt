# The Python module `capsim` (pybind11 over the simulator's libraries): build/python/capsim/ holds
# the compiled _capsim and the package's Python files; PYTHONPATH=build/python imports it.
# Debian's python3 (its numpy, pytest, matplotlib), not another one first on PATH.
if(EXISTS /usr/bin/python3 AND NOT DEFINED Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_capsim NO_EXTRAS capsim_module.cc)  # no LTO: its link step warned
target_link_libraries(_capsim PRIVATE capsim::sim nlohmann_json::nlohmann_json)
# capsim plot runs this package: building the program builds the module too
add_dependencies(capsim _capsim)
set(package_dir ${PROJECT_BINARY_DIR}/python/capsim)
set_target_properties(_capsim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
file(GLOB package_py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/capsim/*.py)
foreach(f ${package_py})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${package_dir}/${name} COPYONLY)
endforeach()
if(CAPSIM_WITH_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;CAPSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR};CAPSIM_BINARY_DIR=${PROJECT_BINARY_DIR}")
endif()
