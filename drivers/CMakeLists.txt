# drivers/: device access. Small interfaces (I2C bus, serial port, data-ready line),
# their Linux backends, and device models for tests. May use model/ value types.
file(GLOB_RECURSE physiod_drivers_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(physiod_drivers STATIC ${physiod_drivers_sources})
target_include_directories(physiod_drivers PUBLIC ${PHYSIOD_ROOT})
target_link_libraries(physiod_drivers PUBLIC physiod_model PkgConfig::GPIOD PRIVATE physiod_warnings)
