# Tests of the _synthpipe Python module (native/python, docs/python-module.md).
# Included by tests/CMakeLists.txt; registered only when the module is built
# (SP_BUILD_PYTHON, never under SP_SANITIZE: a sanitized module cannot be
# loaded by Blender or by /usr/bin/python3).
#
#   python_module    /usr/bin/python3 runs tests/python/test_module.py
#                    against build/python/_synthpipe*.so (label `python`)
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
