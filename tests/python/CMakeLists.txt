# pytest files of the Python bindings (docs/python.md), one ctest each, run with the
# interpreter the bindings were built for and PYTHONPATH at the build tree's package.
#
# Under AddressSanitizer (tools/test.sh --sanitize) the extension is instrumented but the
# interpreter is not: the sanitizer runtimes are preloaded (LD_PRELOAD) and leak detection is
# off for the interpreter's process, whose own allocations at exit are not ours
# (tests/reliability/sanitizer/python.txt says why and what still runs).
set(python_env
    PYTHONPATH=${GAUSSHAND_PYTHON_PACKAGE_DIR}
    PYTHONDONTWRITEBYTECODE=1
    GAUSSHAND_CLI=$<TARGET_FILE:gausshand_cli>
    GAUSSHAND_BUILD_DIR=${PROJECT_BINARY_DIR}
    GAUSSHAND_PYTHON_INSTALL_DIR=${GAUSSHAND_PYTHON_INSTALL_DIR})
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
  set(preload "")
  foreach(runtime libasan.so libubsan.so)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${runtime}
                    OUTPUT_VARIABLE path OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(IS_ABSOLUTE "${path}")
      list(APPEND preload ${path})
    endif()
  endforeach()
  string(REPLACE ";" ":" preload "${preload}")
  set(supp ${PROJECT_SOURCE_DIR}/tests/reliability/sanitizer)
  list(APPEND python_env LD_PRELOAD=${preload}
       "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:check_initialization_order=1"
       "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:suppressions=${supp}/ubsan.supp")
endif()

file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)  # pytest's --basetemp needs its parent
foreach(name contract files errors known_answer install)
  string(REPLACE "_" ";" words ${name})
  set(test_name "")
  foreach(w IN LISTS words)
    string(SUBSTRING ${w} 0 1 first)
    string(TOUPPER ${first} first)
    string(SUBSTRING ${w} 1 -1 rest)
    string(APPEND test_name ${first}${rest})
  endforeach()
  add_test(NAME PythonBindings.${test_name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider
                   --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp/${name}
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py)
  set_tests_properties(PythonBindings.${test_name} PROPERTIES ENVIRONMENT "${python_env}" TIMEOUT 600)
endforeach()
# Installs the build tree into a temporary prefix, as install_and_consume does.
set_tests_properties(PythonBindings.Install PROPERTIES RUN_SERIAL TRUE)
