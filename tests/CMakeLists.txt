include(GoogleTest)

# Data that lives beside the repository in CI and on developers' machines, never in a user's clone:
# tests that need it skip with a message when it is absent.
set(INDOORMAP_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data")

function(indoormap_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE INDOORMAP_SHARED_DATA="${INDOORMAP_SHARED_DATA}"
                                             INDOORMAP_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

indoormap_test(test_core
  SOURCES core/test_point_cloud.cpp core/test_context.cpp core/test_trajectory.cpp core/test_kdtree.cpp
  LIBS indoormap_core)

indoormap_test(test_io
  SOURCES io/test_roundtrip.cpp io/test_handmade.cpp io/test_bad_input.cpp io/test_scan_set.cpp io/test_e57.cpp
          io/test_las_files.cpp io/test_laz.cpp io/test_laz_codec.cpp io/test_cloud_reader.cpp
          io/test_cloud_writer.cpp
  LIBS indoormap_io nlohmann_json::nlohmann_json lzf)

if(NOT INDOORMAP_IO_ONLY)
  # Our readers against PCL's own reader/writer (an independent implementation of PCD/PLY).
  indoormap_test(test_io_pcl
    SOURCES io/test_pcl_compat.cpp
    LIBS indoormap_io indoormap_pcl)
  indoormap_test(test_preprocess
    SOURCES preprocess/test_height_histogram.cpp
    LIBS indoormap_preprocess indoormap_io)
  indoormap_test(test_cli
    SOURCES cli/test_cli.cpp cli/test_batch.cpp
    LIBS indoormap_io nlohmann_json::nlohmann_json)
  add_dependencies(test_cli indoormap)
endif()

if(NOT INDOORMAP_IO_ONLY)
  indoormap_test(test_synth
    SOURCES synth/test_synth.cpp
    LIBS indoormap_synth)
endif()

if(NOT INDOORMAP_IO_ONLY)
  indoormap_test(test_preprocess_chain
    SOURCES preprocess/test_preprocess.cpp
    LIBS indoormap_preprocess indoormap_synth)
  indoormap_test(test_preprocess_pcl
    SOURCES preprocess/test_preprocess_pcl.cpp
    LIBS indoormap_preprocess indoormap_io indoormap_pcl)
endif()

if(NOT INDOORMAP_IO_ONLY)
  indoormap_test(test_walls
    SOURCES walls/test_walls.cpp
    LIBS indoormap_eval indoormap_synth indoormap_preprocess)
endif()

if(NOT INDOORMAP_IO_ONLY)
  indoormap_test(test_rooms
    SOURCES rooms/test_rooms.cpp
    LIBS indoormap_rooms indoormap_synth indoormap_io indoormap_eval)
  indoormap_test(test_outputs
    SOURCES outputs/test_outputs.cpp
    LIBS indoormap_outputs indoormap_io)
  # building.ifc read back with IfcPlusPlus; the CLI's run and export-ifc.
  indoormap_test(test_ifc
    SOURCES outputs/test_ifc.cpp
    LIBS indoormap_outputs indoormap_io IfcPlusPlus::IfcPlusPlus nlohmann_json::nlohmann_json)
  add_dependencies(test_ifc indoormap)
endif()

if(NOT INDOORMAP_IO_ONLY)
  indoormap_test(test_navgraph
    SOURCES navigation/test_navgraph.cpp
    LIBS indoormap_navigation indoormap_eval indoormap_synth indoormap_preprocess)
endif()

if(NOT INDOORMAP_IO_ONLY)
  # report.html in Debian's headless Chromium (playwright-core from web/node_modules).
  add_test(NAME ReportPage
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/web/run_report_test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
            ${CMAKE_BINARY_DIR}/report-test ${INDOORMAP_SHARED_DATA})
  set_tests_properties(ReportPage PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
