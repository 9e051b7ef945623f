# Tests of the _synthpipe Python module (native/python, docs/python-module.md).
# Included by tests/CMakeLists.txt; registered only when the module is built
# (SP_BUILD_PYTHON, never under SP_SANITIZE: a sanitized module cannot be
# loaded by Blender or by /usr/bin/python3).
#
#   python_module    /usr/bin/python3 runs tests/python/test_module.py
#                    against build/python/_synthpipe*.so (label `python`)
#   python_module_abi3_X.Y
#                    tests/python/abi3_check.py: the one _synthpipe.abi3.so
#                    imported by python3.11 and by every other CPython >= 3.11
#                    found (or named in SP_ABI3_PYTHONS); prints the ABI tag
#   blender_native   Blender in the background: the same cases plus the
#                    add-on's native preview (tests/blender/native/, run by
#                    tests/blender/run.py --tests native; label `blender`)
if(NOT TARGET synthpipe_python)
  return()
endif()

add_test(NAME python_module
         COMMAND ${SP_PYTHON_EXECUTABLE} -m unittest discover -s ${CMAKE_SOURCE_DIR}/tests/python -v
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python_module PROPERTIES
  LABELS python
  TIMEOUT 600
  ENVIRONMENT "SYNTHPIPE_NATIVE_DIR=$<TARGET_FILE_DIR:synthpipe_python>;SYNTHPIPE_CLI=$<TARGET_FILE:synthpipe_cli>;SYNTHPIPE_SOURCE_DIR=${CMAKE_SOURCE_DIR}")

# The stable ABI (docs/python-module.md): the one _synthpipe.abi3.so imported
# by Debian's python3.11 (Blender 4.2's Python version), and by every other
# CPython >= 3.11 found here (e.g. 3.12, 3.13: Blender 5.x's), each as its
# own test python_module_abi3_X.Y.
find_program(SP_PYTHON311 NAMES python3.11 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SP_PYTHON311)
  find_program(SP_PYTHON311 NAMES python3.11)
endif()
set(SP_ABI3_PYTHONS "" CACHE STRING
    "further CPython interpreters (>= 3.11, e.g. a 3.13) that must import the abi3 module")
set(sp_abi3_pythons ${SP_PYTHON311})
foreach(v 3.12 3.13 3.14)
  find_program(SP_PYTHON_${v} NAMES python${v})
endforeach()
foreach(py IN ITEMS ${SP_PYTHON_3.12} ${SP_PYTHON_3.13} ${SP_PYTHON_3.14} ${SP_ABI3_PYTHONS})
  # a found name may be a wrapper that does not run (e.g. a pyenv shim)
  execute_process(COMMAND ${py} -c "import sys; print(sys.version_info[:2] >= (3, 11))"
                  OUTPUT_VARIABLE sp_ok OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(sp_ok STREQUAL "True")
    list(APPEND sp_abi3_pythons ${py})
  elseif(py IN_LIST SP_ABI3_PYTHONS)
    message(FATAL_ERROR "SP_ABI3_PYTHONS: ${py} is not a CPython >= 3.11")
  endif()
endforeach()
if(NOT SP_PYTHON311)
  message(FATAL_ERROR "python3.11 not found: the stable-ABI test needs it (Debian 12: python3)")
endif()
foreach(py IN LISTS sp_abi3_pythons)
  execute_process(COMMAND ${py} -c "import sys; print('%d.%d' % sys.version_info[:2])"
                  OUTPUT_VARIABLE sp_v OUTPUT_STRIP_TRAILING_WHITESPACE)
  add_test(NAME python_module_abi3_${sp_v}
           COMMAND ${py} ${PROJECT_SOURCE_DIR}/tests/python/abi3_check.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python_module_abi3_${sp_v} PROPERTIES
    LABELS python
    ENVIRONMENT "SYNTHPIPE_NATIVE_DIR=$<TARGET_FILE_DIR:synthpipe_python>;SYNTHPIPE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()

if(SP_BLENDER_TESTS AND BLENDER)
  add_test(NAME blender_native
           COMMAND ${BLENDER} -b --factory-startup --python-exit-code 1
                   -P ${CMAKE_SOURCE_DIR}/tests/blender/run.py --
                   --tests native
                   --synthpipe $<TARGET_FILE:synthpipe_cli>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/blender_native
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(blender_native PROPERTIES
    LABELS blender
    TIMEOUT 1200
    ENVIRONMENT "SYNTHPIPE_NATIVE_DIR=$<TARGET_FILE_DIR:synthpipe_python>;SYNTHPIPE_CLI=$<TARGET_FILE:synthpipe_cli>")
endif()
