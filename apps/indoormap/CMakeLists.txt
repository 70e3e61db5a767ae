add_executable(indoormap
  main.cpp
  cmd_batch.cpp
  cmd_compare.cpp
  cmd_convert.cpp
  cmd_eval.cpp
  cmd_export_ifc.cpp
  cmd_info.cpp
  cmd_navgraph.cpp
  cmd_preprocess.cpp
  cmd_rooms.cpp
  cmd_run.cpp
  cmd_synth.cpp
  cmd_walls.cpp)
target_link_libraries(indoormap PRIVATE indoormap_io indoormap_preprocess indoormap_walls indoormap_rooms indoormap_navigation indoormap_eval indoormap_synth indoormap_report indoormap_outputs indoormap_pipeline CLI11::CLI11 yaml-cpp nlohmann_json::nlohmann_json OpenVDB::openvdb)
target_compile_definitions(indoormap PRIVATE INDOORMAP_VERSION="${PROJECT_VERSION}")
# Where `batch` finds its driver, batch/indoormap_batch.py, when none lies beside the binary.
set_source_files_properties(cmd_batch.cpp PROPERTIES COMPILE_DEFINITIONS INDOORMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
