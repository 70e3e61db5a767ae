# Benchmarks print tables; they are not part of the test suite. Run: build/bin/bench_io
add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE indoormap_io benchmark::benchmark)

add_executable(bench_preprocess bench_preprocess.cpp)
target_link_libraries(bench_preprocess PRIVATE indoormap_preprocess indoormap_io indoormap_pcl)
target_compile_definitions(bench_preprocess PRIVATE INDOORMAP_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

add_executable(bench_walls bench_walls.cpp)
target_link_libraries(bench_walls PRIVATE indoormap_eval indoormap_synth indoormap_preprocess)

# The project's benchmark table (drives the indoormap binary; see the header of bench_pipeline.cpp).
add_executable(bench_pipeline bench_pipeline.cpp)
target_link_libraries(bench_pipeline PRIVATE nlohmann_json::nlohmann_json fmt::fmt PkgConfig::CAIRO)
target_compile_definitions(bench_pipeline PRIVATE INDOORMAP_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
add_dependencies(bench_pipeline indoormap bench_preprocess)

add_executable(bench_dynamic bench_dynamic.cpp)
target_link_libraries(bench_dynamic PRIVATE indoormap_preprocess indoormap_synth)

add_executable(bench_navigation bench_navigation.cpp)
target_link_libraries(bench_navigation PRIVATE indoormap_navigation indoormap_synth benchmark::benchmark)

add_executable(bench_navquality bench_navquality.cpp)
target_link_libraries(bench_navquality PRIVATE indoormap_navigation indoormap_eval indoormap_rooms indoormap_walls indoormap_synth indoormap_preprocess)
