# OpenCV without its CMake package: Debian ships OpenCVConfig.cmake only in the full
# libopencv-dev (150+ packages). gausshand needs core, imgproc and imgcodecs (the library)
# and highgui (only the gausshand program, for `live`'s window), so it defines imported
# targets opencv_core / opencv_imgproc / opencv_imgcodecs / opencv_highgui from the
# per-module -dev packages when the config package is absent.
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs highgui)
if(NOT OpenCV_FOUND)
  find_path(GAUSSHAND_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  foreach(m core imgproc imgcodecs highgui)
    find_library(GAUSSHAND_OPENCV_${m}_LIBRARY opencv_${m} REQUIRED)
    add_library(opencv_${m} SHARED IMPORTED)
    set_target_properties(opencv_${m} PROPERTIES
        IMPORTED_LOCATION ${GAUSSHAND_OPENCV_${m}_LIBRARY}
        INTERFACE_INCLUDE_DIRECTORIES ${GAUSSHAND_OPENCV_INCLUDE_DIR})
  endforeach()
  set(OpenCV_FOUND TRUE)
  message(STATUS "OpenCV: using module libraries in ${GAUSSHAND_OPENCV_INCLUDE_DIR}")
endif()
