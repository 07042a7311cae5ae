# bench/: Google Benchmark programs and side-by-side studies.
#   build/release/bench/physiod_bench         timings (see each *_bench.cpp for its command)
#   build/release/bench/physiod_seed_study    the seed's simulation study, as a table
#   build/release/bench/physiod_calibration_study  the seed's calibration study (bench/reports/)
#   bench/kill_study [KILLS [SEED]]           kill -9 of a running physiod, 100 times (a script)
#   bench/imu_export_study [SESSION_S]         the raw IMU download of a 12-min session read slowly (a script)
#   bench/watch_load_study [SESSION_S]         20 watch clients, exports and 200 REST clients on a real-speed session (node)
find_package(benchmark REQUIRED)
file(GLOB physiod_bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
add_executable(physiod_bench ${physiod_bench_sources})
target_link_libraries(physiod_bench PRIVATE physiod_daemon benchmark::benchmark_main physiod_warnings)

add_executable(physiod_seed_study seed_simulation_study.cpp)
target_link_libraries(physiod_seed_study PRIVATE physiod_model physiod_warnings)

add_executable(physiod_calibration_study calibration_study.cpp)
target_link_libraries(physiod_calibration_study PRIVATE physiod_model physiod_warnings)

# The session store's cost: commit latency (fsync), bytes to disk per session-minute, CPU.
add_executable(physiod_store_study store_cost_study.cpp)
target_link_libraries(physiod_store_study PRIVATE physiod_db physiod_warnings)

# The session stages' cost per session-second (issue 14): a recorded closed-loop session
# run again through the stages at the live order and at n = 400.
add_executable(physiod_session_cost session_cost_study.cpp)
target_link_libraries(physiod_session_cost PRIVATE physiod_daemon physiod_warnings)
