# api/: Boost.Beast HTTP (+ WebSocket) server over TCP or TLS (OpenSSL), pure routing, JSON mapping.
# It reaches the rest of physiod only through the Backend interface it declares.
file(GLOB_RECURSE physiod_api_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(physiod_api STATIC ${physiod_api_sources})
target_include_directories(physiod_api PUBLIC ${PHYSIOD_ROOT})
target_link_libraries(physiod_api PUBLIC physiod_model Boost::headers nlohmann_json::nlohmann_json Threads::Threads OpenSSL::SSL
  PRIVATE physiod_warnings)
target_compile_definitions(physiod_api PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW BOOST_ASIO_NO_DEPRECATED)
