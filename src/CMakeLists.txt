# One static library per module; each depends only on core, io and the modules before it in the data flow
# (docs/DESIGN.md §2).

add_library(indoormap_core STATIC
  core/context.cpp
  core/distance_transform.cpp
  core/grid_path.cpp
  core/kdtree.cpp
  core/outline.cpp
  core/point_cloud.cpp
  core/scan_set.cpp)
target_include_directories(indoormap_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(indoormap_core PUBLIC Eigen3::Eigen spdlog::spdlog fmt::fmt TBB::tbb Threads::Threads PRIVATE nanoflann::nanoflann)
add_library(indoormap::core ALIAS indoormap_core)

add_library(indoormap_io STATIC
  io/cloud_stream.cpp
  io/common.cpp
  io/e57.cpp
  io/e57_cv.cpp
  io/e57_pages.cpp
  io/e57_stream.cpp
  io/e57_write.cpp
  io/e57_xml.cpp
  io/file.cpp
  io/json_io.cpp
  io/las.cpp
  io/las_stream.cpp
  io/las_write.cpp
  io/laz.cpp
  io/laz_arith.cpp
  io/laz_chunks.cpp
  io/laz_gpstime.cpp
  io/laz_integer.cpp
  io/laz_point10.cpp
  io/laz_point14.cpp
  io/laz_point14_write.cpp
  io/laz_stream.cpp
  io/laz_write.cpp
  io/pcd.cpp
  io/ply.cpp
  io/record_codec.cpp
  io/record_stream.cpp
  io/record_write.cpp
  io/scan_set_io.cpp
  io/scan_set_stream.cpp
  io/xyz.cpp)
target_link_libraries(indoormap_io PUBLIC indoormap_core PRIVATE nlohmann_json::nlohmann_json lzf pugixml::pugixml)
add_library(indoormap::io ALIAS indoormap_io)

# The stages (not built in the sanitizer job, which covers core and io).
if(NOT INDOORMAP_IO_ONLY)
  add_library(indoormap_preprocess STATIC
    preprocess/dynamic_objects.cpp
    preprocess/height_filter.cpp
    preprocess/height_histogram.cpp
    preprocess/mls.cpp
    preprocess/outliers.cpp
    preprocess/pipeline.cpp
    preprocess/storeys.cpp
    preprocess/voxel_grid.cpp)
  target_link_libraries(indoormap_preprocess PUBLIC indoormap_core nlohmann_json::nlohmann_json)
  add_library(indoormap::preprocess ALIAS indoormap_preprocess)

  add_library(indoormap_synth STATIC
    synth/dataset.cpp
    synth/generator.cpp
    synth/geometry2d.cpp
    synth/plan.cpp
    synth/png_grey.cpp
    synth/scanner.cpp)
  target_link_libraries(indoormap_synth PUBLIC indoormap_io nlohmann_json::nlohmann_json PRIVATE embree PNG::PNG)
  add_library(indoormap::synth ALIAS indoormap_synth)

  add_library(indoormap_report STATIC
    report/plan_canvas.cpp)
  target_link_libraries(indoormap_report PUBLIC indoormap_io PRIVATE PkgConfig::CAIRO fmt::fmt)
  add_library(indoormap::report ALIAS indoormap_report)

  add_library(indoormap_walls STATIC
    walls/clipping.cpp
    walls/clustering.cpp
    walls/doorways.cpp
    walls/faces.cpp
    walls/fitting.cpp
    walls/jambs.cpp
    walls/junctions.cpp
    walls/openings.cpp
    walls/ransac.cpp
    walls/seen_faces.cpp
    walls/slice.cpp
    walls/walls.cpp)
  target_link_libraries(indoormap_walls PUBLIC indoormap_preprocess PRIVATE CGAL::CGAL)
  add_library(indoormap::walls ALIAS indoormap_walls)

  add_library(indoormap_eval STATIC
    eval/cloud_compare.cpp
    eval/nav_eval.cpp
    eval/rooms_eval.cpp
    eval/walls_eval.cpp)
  target_link_libraries(indoormap_eval PUBLIC indoormap_walls indoormap_navigation nlohmann_json::nlohmann_json)
  add_library(indoormap::eval ALIAS indoormap_eval)

  add_library(indoormap_rooms STATIC
    rooms/band_plan.cpp
    rooms/column_surfaces.cpp
    rooms/contacts.cpp
    rooms/distance_transform.cpp
    rooms/door_cuts.cpp
    rooms/joining.cpp
    rooms/occupancy.cpp
    rooms/passages.cpp
    rooms/rooms.cpp
    rooms/rooms_and_doors.cpp
    rooms/sphere_packing.cpp
    rooms/splitting.cpp
    rooms/station_rooms.cpp
    rooms/unseen_space.cpp
    rooms/wall_faces.cpp
    rooms/wavefront_growth.cpp)
  target_link_libraries(indoormap_rooms PUBLIC indoormap_preprocess indoormap_walls PRIVATE Boost::graph)
  add_library(indoormap::rooms ALIAS indoormap_rooms)

  add_library(indoormap_navigation STATIC
    navigation/barriers.cpp
    navigation/navgraph.cpp
    navigation/navgraph_json.cpp
    navigation/ray_evidence.cpp
    navigation/rooms_link.cpp
    navigation/routing.cpp
    navigation/shortcuts.cpp)
  target_link_libraries(indoormap_navigation PUBLIC indoormap_rooms indoormap_walls nlohmann_json::nlohmann_json PRIVATE Boost::graph)
  add_library(indoormap::navigation ALIAS indoormap_navigation)

  # The report viewer (web/report.js + three.js) bundled into one script, and the page template, compiled in.
  set(REPORT_BUNDLE ${CMAKE_CURRENT_BINARY_DIR}/report.bundle.js)
  add_custom_command(OUTPUT ${REPORT_BUNDLE}
    COMMAND ${INDOORMAP_ESBUILD} report.js --bundle --format=iife --minify --target=es2020 --log-level=warning --outfile=${REPORT_BUNDLE}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/web
    DEPENDS ${PROJECT_SOURCE_DIR}/web/report.js ${PROJECT_SOURCE_DIR}/web/package-lock.json
    COMMENT "Bundling the report viewer with three.js")
  set(REPORT_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/report_script.cpp ${CMAKE_CURRENT_BINARY_DIR}/report_template.cpp)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/report_script.cpp
    COMMAND ${CMAKE_COMMAND} -DIN=${REPORT_BUNDLE} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/report_script.cpp -DNAME=kReportScript -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
    DEPENDS ${REPORT_BUNDLE} ${PROJECT_SOURCE_DIR}/cmake/embed.cmake)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/report_template.cpp
    COMMAND ${CMAKE_COMMAND} -DIN=${PROJECT_SOURCE_DIR}/web/report.html -DOUT=${CMAKE_CURRENT_BINARY_DIR}/report_template.cpp -DNAME=kReportTemplate -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
    DEPENDS ${PROJECT_SOURCE_DIR}/web/report.html ${PROJECT_SOURCE_DIR}/cmake/embed.cmake)

  add_library(indoormap_outputs STATIC
    outputs/dxf.cpp
    outputs/ifc.cpp
    outputs/ifc_doors_stairs.cpp
    outputs/ifc_input.cpp
    outputs/ifc_project.cpp
    outputs/ifc_spaces.cpp
    outputs/ifc_walls.cpp
    outputs/indoorgml.cpp
    outputs/labels.cpp
    outputs/report_html.cpp
    outputs/routes.cpp
    outputs/stage_outputs.cpp
    ${REPORT_ASSETS})
  target_link_libraries(indoormap_outputs PUBLIC indoormap_navigation indoormap_walls nlohmann_json::nlohmann_json
                                          PRIVATE indoormap_report indoormap_io OpenVDB::openvdb fmt::fmt IfcPlusPlus::IfcPlusPlus)
  target_compile_definitions(indoormap_outputs PRIVATE INDOORMAP_VERSION="${PROJECT_VERSION}")
  add_library(indoormap::outputs ALIAS indoormap_outputs)

  # indoormap run as functions (the stages wired as run wires them, the run folder) and its configuration
  # table: the CLI and the Python module both call them.
  add_library(indoormap_pipeline STATIC
    pipeline/output_dir.cpp
    pipeline/run_config.cpp
    pipeline/run_folder.cpp
    pipeline/stages.cpp)
  target_link_libraries(indoormap_pipeline PUBLIC indoormap_outputs indoormap_navigation indoormap_rooms indoormap_walls
                                           nlohmann_json::nlohmann_json PRIVATE indoormap_io yaml-cpp fmt::fmt)
  add_library(indoormap::pipeline ALIAS indoormap_pipeline)
endif()
