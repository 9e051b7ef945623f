# The amodal labels as written (docs/format-outputs.md#amodal-labels).
# Included by tests/CMakeLists.txt.
#
#   amodal_outputs   /usr/bin/python3 tests/amodal/test_amodal_outputs.py:
#                    scenes sampled and rendered with the CLI (pinhole and
#                    through a barrel lens); the JSON and COCO files read with
#                    Python's json, the instance PNG with OpenCV; every field
#                    checked against the masks
find_program(SP_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH
             DOC "/usr/bin/python3, with numpy and OpenCV's binding")
if(NOT SP_SYSTEM_PYTHON3)
  message(FATAL_ERROR "amodal_outputs test: /usr/bin/python3 was not found (scripts/install-deps.sh)")
endif()
add_test(NAME amodal_outputs
         COMMAND ${SP_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/amodal/test_amodal_outputs.py
                 $<TARGET_FILE:synthpipe_cli> ${CMAKE_CURRENT_BINARY_DIR}/amodal_outputs)
set_tests_properties(amodal_outputs PROPERTIES TIMEOUT 300)
