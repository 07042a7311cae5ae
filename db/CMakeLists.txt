# db/: the SQLite store: connection, schema migrations, typed repository functions.
file(GLOB_RECURSE physiod_db_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(physiod_db STATIC ${physiod_db_sources})
target_include_directories(physiod_db PUBLIC ${PHYSIOD_ROOT})
target_link_libraries(physiod_db PUBLIC physiod_model SQLite::SQLite3 PRIVATE physiod_warnings)
