# api/: Boost.Beast HTTP (+ WebSocket) server over TCP or TLS (OpenSSL), pure routing, JSON mapping.
# It reaches the rest of physiod only through the Backend interface it declares.
file(GLOB_RECURSE physiod_api_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The OpenAPI document (openapi.json, by hand) built into the library as a string, so that
# the daemon serves the document of its own routes; a change of the file reconfigures.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json PHYSIOD_OPENAPI_JSON)
configure_file(openapi_document.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/openapi_document.cpp @ONLY)
add_library(physiod_api STATIC ${physiod_api_sources} ${CMAKE_CURRENT_BINARY_DIR}/generated/openapi_document.cpp)
target_include_directories(physiod_api PUBLIC ${PHYSIOD_ROOT})
target_link_libraries(physiod_api PUBLIC physiod_model Boost::headers nlohmann_json::nlohmann_json Threads::Threads OpenSSL::SSL
  PRIVATE physiod_warnings)
target_compile_definitions(physiod_api PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW BOOST_ASIO_NO_DEPRECATED)
