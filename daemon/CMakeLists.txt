# daemon/: the physiod process (sees every layer) and, in cli/, the physio command.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/physiod_version.h @ONLY)

file(GLOB physiod_daemon_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/import/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/records/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/session/*.cpp)
list(REMOVE_ITEM physiod_daemon_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(physiod_daemon STATIC ${physiod_daemon_sources})
target_include_directories(physiod_daemon PUBLIC ${PHYSIOD_ROOT} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(physiod_daemon PUBLIC physiod_api physiod_db physiod_drivers physiod_model PRIVATE physiod_warnings)
# import/ reads xlsx files: libzip and pugixml stay behind its headers.
target_link_libraries(physiod_daemon PRIVATE PkgConfig::LIBZIP PkgConfig::PUGIXML)

add_executable(physiod main.cpp)
target_link_libraries(physiod PRIVATE physiod_daemon physiod_warnings)

# Every file in cli/ is part of physio; a subcommand registers itself (see cli/command.h).
file(GLOB physio_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(physio ${physio_sources})
target_link_libraries(physio PRIVATE physiod_daemon physiod_warnings)
# physio token --qr: the QR code (libqrencode-dev) and its PNG file (libpng-dev).
pkg_check_modules(QRENCODE REQUIRED IMPORTED_TARGET libqrencode)
find_package(PNG REQUIRED)
target_link_libraries(physio PRIVATE PkgConfig::QRENCODE PNG::PNG)

install(TARGETS physiod physio RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
