# Benchmarks print tables; they are not part of the test suite. Run: build/bin/bench_io
add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE indoormap_io benchmark::benchmark)

add_executable(bench_preprocess bench_preprocess.cpp)
target_link_libraries(bench_preprocess PRIVATE indoormap_preprocess indoormap_io indoormap_pcl)
target_compile_definitions(bench_preprocess PRIVATE INDOORMAP_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

add_executable(bench_walls bench_walls.cpp)
target_link_libraries(bench_walls PRIVATE indoormap_eval indoormap_synth indoormap_preprocess)
