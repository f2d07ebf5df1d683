# Camera backends are optional: each is on when pkg-config found its library (root
# CMakeLists.txt) and can be switched off; switched on without the library is an error.
option(GAUSSHAND_WITH_FREENECT "kinect1 frame source (libfreenect)" ${FREENECT_FOUND})
option(GAUSSHAND_WITH_OPENNI2 "openni2 frame source (OpenNI2)" ${OPENNI2_FOUND})
find_package(Threads REQUIRED)
set(sources_backends)
set(sources_backend_libs)
if(GAUSSHAND_WITH_FREENECT)
  if(NOT FREENECT_FOUND)
    message(FATAL_ERROR "GAUSSHAND_WITH_FREENECT is ON but libfreenect was not found (Debian: libfreenect-dev)")
  endif()
  list(APPEND sources_backends freenect_source.cc)
  list(APPEND sources_backend_libs PkgConfig::FREENECT ${CMAKE_DL_LIBS} Threads::Threads)
endif()
if(GAUSSHAND_WITH_OPENNI2)
  if(NOT OPENNI2_FOUND)
    message(FATAL_ERROR "GAUSSHAND_WITH_OPENNI2 is ON but OpenNI2 was not found (Debian: libopenni2-dev)")
  endif()
  list(APPEND sources_backends openni2_source.cc)
  list(APPEND sources_backend_libs PkgConfig::OPENNI2)
endif()
message(STATUS "gausshand sources: kinect1 ${GAUSSHAND_WITH_FREENECT}, openni2 ${GAUSSHAND_WITH_OPENNI2}")

gausshand_add_module(sources
  SOURCES
    frame_source.cc
    pngdir_source.cc
    ${sources_backends}
  DEPS gausshand::core gausshand::image
  PRIVATE_DEPS gausshand::io ${sources_backend_libs})
target_compile_definitions(gausshand_sources PRIVATE
    $<$<BOOL:${GAUSSHAND_WITH_FREENECT}>:GAUSSHAND_WITH_FREENECT>
    $<$<BOOL:${GAUSSHAND_WITH_OPENNI2}>:GAUSSHAND_WITH_OPENNI2>)
