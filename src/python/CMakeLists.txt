# The Python package `gausshand` (docs/python.md): the extension module gausshand._gausshand
# (pybind11 over the public API) and the pure-Python gausshand/__init__.py.
#
# Build tree: the package is assembled in ${GAUSSHAND_PYTHON_PACKAGE_DIR}/gausshand, so that
# PYTHONPATH=${GAUSSHAND_PYTHON_PACKAGE_DIR} imports it (the tests do).
# Install: `cmake --install` puts gausshand/ and gausshand-<version>.dist-info (METADATA, so
# that pip and importlib.metadata list it) into GAUSSHAND_PYTHON_INSTALL_DIR, relative to the
# install prefix unless absolute. The extension's RPATH points from there to the installed
# gausshand libraries, which find the installed models (core/shipped_models.h).
pybind11_add_module(gausshand_python MODULE NO_EXTRAS
  module.cc
  py_util.cc
  py_types.cc
  py_tracker.cc
  py_files.cc
)
set(GAUSSHAND_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "")
set_target_properties(gausshand_python PROPERTIES
    OUTPUT_NAME _gausshand
    LIBRARY_OUTPUT_DIRECTORY ${GAUSSHAND_PYTHON_PACKAGE_DIR}/gausshand)
target_include_directories(gausshand_python PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(gausshand_python PRIVATE gausshand::gausshand gausshand_warnings)
target_compile_definitions(gausshand_python PRIVATE GAUSSHAND_VERSION="${PROJECT_VERSION}")

# The pure-Python part, copied next to the extension at build time.
set(python_sources gausshand/__init__.py)
foreach(f IN LISTS python_sources)
  configure_file(${f} ${GAUSSHAND_PYTHON_PACKAGE_DIR}/${f} COPYONLY)
endforeach()

# Where the package is installed: the interpreter's platlib for the install prefix, relative
# to it (`cmake --install --prefix P` then puts it under P): lib/python3.X/site-packages, or
# on Debian's python for the prefixes /usr/local and /usr the dist-packages folders its
# sys.path holds.
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c [=[
import sys, sysconfig
prefix = sys.argv[1].rstrip("/")
schemes = sysconfig.get_scheme_names()
vars = {"base": prefix, "platbase": prefix}
if "deb_system" in schemes and prefix == "/usr":
    path = sysconfig.get_path("platlib", "deb_system", vars=vars)
elif "deb_system" in schemes:
    path = prefix + "/lib/python%d.%d/dist-packages" % sys.version_info[:2]
else:
    path = sysconfig.get_path("platlib", "posix_prefix", vars=vars)
print(path[len(prefix) + 1:] if path.startswith(prefix + "/") else path)
]=] ${CMAKE_INSTALL_PREFIX}
  OUTPUT_VARIABLE default_install_dir OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE result)
if(NOT result EQUAL 0 OR default_install_dir STREQUAL "")
  set(default_install_dir lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
endif()
set(GAUSSHAND_PYTHON_INSTALL_DIR ${default_install_dir} CACHE STRING
    "Where cmake --install puts the Python package (relative to the install prefix unless absolute)")

# RPATH from <install dir>/gausshand to the installed libraries.
if(IS_ABSOLUTE ${GAUSSHAND_PYTHON_INSTALL_DIR})
  set(py_dir ${GAUSSHAND_PYTHON_INSTALL_DIR}/gausshand)
else()
  set(py_dir ${CMAKE_INSTALL_PREFIX}/${GAUSSHAND_PYTHON_INSTALL_DIR}/gausshand)
endif()
file(RELATIVE_PATH lib_from_package ${py_dir} ${CMAKE_INSTALL_FULL_LIBDIR})
set_target_properties(gausshand_python PROPERTIES INSTALL_RPATH "$ORIGIN/${lib_from_package}")

install(TARGETS gausshand_python LIBRARY DESTINATION ${GAUSSHAND_PYTHON_INSTALL_DIR}/gausshand)
install(FILES ${python_sources} DESTINATION ${GAUSSHAND_PYTHON_INSTALL_DIR}/gausshand)
set(dist_info gausshand-${PROJECT_VERSION}.dist-info)
configure_file(METADATA.in ${CMAKE_CURRENT_BINARY_DIR}/${dist_info}/METADATA @ONLY)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${dist_info}/INSTALLER "cmake\n")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${dist_info}/RECORD CONTENT
"gausshand/__init__.py,,
gausshand/$<TARGET_FILE_NAME:gausshand_python>,,
${dist_info}/METADATA,,
${dist_info}/INSTALLER,,
${dist_info}/RECORD,,
")
install(DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${dist_info} DESTINATION ${GAUSSHAND_PYTHON_INSTALL_DIR})
