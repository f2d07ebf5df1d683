# FindFreenect: libfreenect (Kinect v1; Debian libfreenect-dev), for the kinect1 frame
# source (docs/sources.md).
#   Freenect_FOUND              whether libfreenect.h and libfreenect.so were found
#   Freenect::freenect          imported target
#   Freenect_FAKENECT_LIBRARY   libfreenect's playback library (fakenect), a drop-in
#                               libfreenect.so in a folder of its own; the tests put that
#                               folder first in LD_LIBRARY_PATH. Empty when not installed.
find_path(Freenect_INCLUDE_DIR libfreenect.h PATH_SUFFIXES libfreenect)
find_library(Freenect_LIBRARY NAMES freenect)
if(Freenect_LIBRARY)
  get_filename_component(_freenect_dir ${Freenect_LIBRARY} DIRECTORY)
  find_library(Freenect_FAKENECT_LIBRARY NAMES freenect
               PATHS ${_freenect_dir}/fakenect NO_DEFAULT_PATH)
endif()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Freenect REQUIRED_VARS Freenect_LIBRARY Freenect_INCLUDE_DIR)
if(Freenect_FOUND AND NOT TARGET Freenect::freenect)
  add_library(Freenect::freenect UNKNOWN IMPORTED)
  set_target_properties(Freenect::freenect PROPERTIES IMPORTED_LOCATION ${Freenect_LIBRARY}
                        INTERFACE_INCLUDE_DIRECTORIES ${Freenect_INCLUDE_DIR})
endif()
mark_as_advanced(Freenect_INCLUDE_DIR Freenect_LIBRARY Freenect_FAKENECT_LIBRARY)
