# bench/: Google Benchmark programs. Run: build/release/bench/physiod_bench
find_package(benchmark REQUIRED)
file(GLOB physiod_bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
add_executable(physiod_bench ${physiod_bench_sources})
target_link_libraries(physiod_bench PRIVATE physiod_daemon benchmark::benchmark_main physiod_warnings)
