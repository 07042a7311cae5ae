# model/: the pure modelling library. Eigen and the standard library only:
# no I/O, no clock, no threads, no logging. Every source under model/ is part of it.
file(GLOB_RECURSE physiod_model_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(physiod_model STATIC ${physiod_model_sources})
target_include_directories(physiod_model PUBLIC ${PHYSIOD_ROOT})
target_link_libraries(physiod_model PUBLIC Eigen3::Eigen PRIVATE physiod_warnings)
