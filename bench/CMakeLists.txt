# Benchmarks print tables; they are not part of the test suite. Run: build/bin/bench_io
add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE indoormap_io benchmark::benchmark)
