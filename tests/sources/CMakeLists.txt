gausshand_add_test(sources_test
  SOURCES sequence_source_test.cc pngdir_source_test.cc
  DEPS gausshand::sources gausshand::io gausshand::core)
target_compile_definitions(sources_test PRIVATE
    $<$<BOOL:${GAUSSHAND_WITH_FREENECT}>:GAUSSHAND_WITH_FREENECT>
    $<$<BOOL:${GAUSSHAND_WITH_OPENNI2}>:GAUSSHAND_WITH_OPENNI2>)

# The fakenect recording writer, also used by the tests of `gausshand live`.
add_library(gausshand_fakenect_recording STATIC fakenect_recording.cc)
target_include_directories(gausshand_fakenect_recording PUBLIC ${PROJECT_SOURCE_DIR}/tests
                           PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(gausshand_fakenect_recording PUBLIC gausshand::io gausshand::image
                      gausshand::core PRIVATE gausshand_warnings)

# kinect1 without a Kinect: libfreenect's playback library (fakenect) is a libfreenect.so of
# its own in a folder of its own; putting that folder first in LD_LIBRARY_PATH makes the
# test process load it instead of the real one (it is not preloaded, so under the
# sanitizers the ASan runtime still comes first). FAKENECT_PATH is set by each test.
if(GAUSSHAND_WITH_FREENECT)
  find_library(GAUSSHAND_FAKENECT_LIBRARY NAMES freenect PATHS ${FREENECT_LIBDIR}/fakenect
               NO_DEFAULT_PATH)
endif()
if(GAUSSHAND_WITH_FREENECT AND GAUSSHAND_FAKENECT_LIBRARY)
  get_filename_component(fakenect_dir ${GAUSSHAND_FAKENECT_LIBRARY} DIRECTORY)
  gausshand_add_test(sources_kinect1_test
    SOURCES freenect_source_test.cc
    DEPS gausshand::sources gausshand_fakenect_recording gausshand::io gausshand::core
    ENVIRONMENT "LD_LIBRARY_PATH=${fakenect_dir}")
elseif(GAUSSHAND_WITH_FREENECT)
  message(STATUS "gausshand sources: libfreenect's fakenect not found: no kinect1 playback tests")
endif()

if(GAUSSHAND_WITH_OPENNI2)
  gausshand_add_test(sources_openni2_test
    SOURCES openni2_source_test.cc
    DEPS gausshand::sources gausshand::io gausshand::core PkgConfig::OPENNI2 ${CMAKE_DL_LIBS})
endif()
