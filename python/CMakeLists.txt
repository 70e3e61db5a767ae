# The Python module: build/python/indoormap/ holds the package (__init__.py and the compiled _indoormap),
# importable with PYTHONPATH=build/python; python/pyproject.toml installs the same with pip.
pybind11_add_module(_indoormap MODULE
  src/module.cpp
  src/convert.cpp
  src/errors.cpp
  src/params.cpp
  src/results.cpp
  src/scan_set.cpp
  src/stages.cpp)
target_include_directories(_indoormap PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(_indoormap PRIVATE indoormap_pipeline indoormap_io Python3::NumPy nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(_indoormap PRIVATE INDOORMAP_VERSION="${PROJECT_VERSION}")
set(INDOORMAP_PY_PACKAGE ${CMAKE_BINARY_DIR}/python/indoormap)
set_target_properties(_indoormap PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${INDOORMAP_PY_PACKAGE})
add_custom_command(TARGET _indoormap POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/indoormap/__init__.py ${INDOORMAP_PY_PACKAGE}/__init__.py)
# The interpreter the module is built for, for scripts/test.sh.
file(WRITE ${CMAKE_BINARY_DIR}/python/interpreter "${Python3_EXECUTABLE}\n")
