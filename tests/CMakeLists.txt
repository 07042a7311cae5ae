# tests/: one GoogleTest executable per folder of the tree; each *_test.cpp of a
# folder belongs to it. Tests read reference data from tests/data/ (support/test_data.h),
# each folder with its source and licence in a README: a plain clone has all they need.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(physiod_test_support STATIC support/process.cpp support/pty.cpp support/raw_http.cpp support/temp_dir.cpp support/daemon.cpp
  support/test_data.cpp support/sqlite_rows.cpp support/watch_client.cpp support/tls_client.cpp)
target_include_directories(physiod_test_support PUBLIC ${PHYSIOD_ROOT})
target_link_libraries(physiod_test_support PUBLIC GTest::gtest nlohmann_json::nlohmann_json Boost::headers Threads::Threads
  OpenSSL::SSL
  PRIVATE SQLite::SQLite3 physiod_warnings)
# Beast configured as api/CMakeLists.txt configures it: the support's headers hold Beast
# types (watch_client.h), and a test that includes them links physiod_api, so that two
# configurations would be two definitions of one inline function (ODR).
target_compile_definitions(physiod_test_support PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW BOOST_ASIO_NO_DEPRECATED)
# support/daemon.cpp asks the daemon with the real `physio health`.
target_compile_definitions(physiod_test_support PRIVATE PHYSIO_BIN="$<TARGET_FILE:physio>"
  PHYSIOD_TEST_DATA_DIR="${PHYSIOD_ROOT}/tests/data")
# Zip archives and xlsx packages written for the import tests.
target_sources(physiod_test_support PRIVATE support/zip_writer.cpp)
target_link_libraries(physiod_test_support PRIVATE PkgConfig::LIBZIP)

function(physiod_test_suite name dir)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} physiod_test_support GTest::gtest_main GTest::gmock physiod_warnings)
  target_compile_definitions(${name} PRIVATE
    PHYSIOD_SOURCE_DIR="${PHYSIOD_ROOT}"
    PHYSIOD_BIN="$<TARGET_FILE:physiod>"
    PHYSIO_BIN="$<TARGET_FILE:physio>")
  add_dependencies(${name} physiod physio)
  # SERIAL_TESTS (a gtest filter, optional): tests that run alone, below, not discovered here.
  if(DEFINED PHYSIOD_SERIAL_TESTS_${name})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${PHYSIOD_SERIAL_TESTS_${name}}"
      PROPERTIES LABELS ${dir})
    add_test(NAME ${PHYSIOD_SERIAL_TESTS_${name}} COMMAND ${name} --gtest_filter=${PHYSIOD_SERIAL_TESTS_${name}})
    set_tests_properties(${PHYSIOD_SERIAL_TESTS_${name}} PROPERTIES LABELS ${dir} RUN_SERIAL TRUE TIMEOUT 600)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${dir})
  endif()
endfunction()

physiod_test_suite(model_tests model physiod_model)
physiod_test_suite(drivers_tests drivers physiod_drivers)
physiod_test_suite(db_tests db physiod_db)
# The power-cut VFS shim the db tests open the store through.
target_sources(db_tests PRIVATE db/power_cut_vfs.cpp)
physiod_test_suite(api_tests api physiod_api)
physiod_test_suite(daemon_tests daemon physiod_daemon)
# The whole simulated session at 20 times real time runs alone: its daemon's threads must
# keep up with the accelerated devices, which a parallel test starving the 2 cores
# can prevent (the session's phases then lag its truth).
set(PHYSIOD_SERIAL_TESTS_integration_tests "PhysiodFullSession.*")
physiod_test_suite(integration_tests integration physiod_daemon)
# The systemd unit's sandbox reproduced without systemd (sandbox/unit_sandbox.cpp), with its
# seccomp filters from libseccomp; integration/unit_sandbox_test.cpp runs physiod in it.
pkg_check_modules(LIBSECCOMP REQUIRED IMPORTED_TARGET libseccomp)
add_executable(unit_sandbox sandbox/unit_sandbox.cpp)
target_link_libraries(unit_sandbox PRIVATE PkgConfig::LIBSECCOMP physiod_warnings)
target_compile_definitions(integration_tests PRIVATE UNIT_SANDBOX_BIN="$<TARGET_FILE:unit_sandbox>")
add_dependencies(integration_tests unit_sandbox)

# The libFuzzer targets, built with clang (scripts/fuzz), each a fixed number of inputs from
# seed 1 so that every machine runs the same ones (about 20 s each here): the gas
# protocol, and the HTTP request path (parser, router, static files, JSON bodies, watch frames).
add_test(NAME GasProtocolFuzz COMMAND ${PHYSIOD_ROOT}/scripts/fuzz gas --runs 60000)
set_tests_properties(GasProtocolFuzz PROPERTIES LABELS fuzz TIMEOUT 300)
add_test(NAME HttpRequestFuzz COMMAND ${PHYSIOD_ROOT}/scripts/fuzz http --runs 120000)
set_tests_properties(HttpRequestFuzz PROPERTIES LABELS fuzz TIMEOUT 600)

# The dashboard in headless Chromium (tests/web; scripts/test installs Chromium and the
# npm packages). It leaves its screenshot in the build folder.
find_program(PHYSIOD_NODE node)
if(NOT PHYSIOD_NODE)
  set(PHYSIOD_NODE node)  # the test then fails saying so: scripts/deps browser installs it
endif()
add_test(NAME DashboardBrowser COMMAND ${PHYSIOD_NODE} --test ${PHYSIOD_ROOT}/tests/web/dashboard.test.mjs)
set_tests_properties(DashboardBrowser PROPERTIES LABELS web TIMEOUT 120
  ENVIRONMENT "PHYSIOD_BIN=$<TARGET_FILE:physiod>;SCREENSHOT_DIR=${CMAKE_BINARY_DIR}")
# The OpenAPI document (api/openapi.json) through an independent OpenAPI 3.1 validator from
# npm (tests/web/package-lock.json pins it; scripts/test installs it).
add_test(NAME OpenApiValidator COMMAND ${PHYSIOD_NODE} --test ${PHYSIOD_ROOT}/tests/web/openapi.test.mjs)
set_tests_properties(OpenApiValidator PROPERTIES LABELS web TIMEOUT 60)
# The watch under load (bench/watch_load/load.mjs, node's ws from the same lock): a 60-s
# real-speed session watched by 20 clients with exports and a 200-client REST burst; the
# functional results asserted, the latency printed (bench/watch_load_study is the 12-min run).
add_test(NAME WatchLoadSmoke COMMAND ${PHYSIOD_NODE} --test ${PHYSIOD_ROOT}/tests/web/watch_load.test.mjs)
set_tests_properties(WatchLoadSmoke PROPERTIES LABELS web TIMEOUT 150 ENVIRONMENT "PHYSIOD_BIN=$<TARGET_FILE:physiod>")
