# The Blender add-on's tests (addon/, tests/blender/).  Included by
# tests/CMakeLists.txt.
#
#   blender_addon   Blender 3.4 in the background registers addon/ from the
#                   source tree and runs tests/blender/test_*.py
#                   (tests/blender/run.py); the exports are checked with the
#                   synthpipe program built here.  Label `blender`.
#   materials_db_regenerate
#                   scripts/gen_materials_db.py regenerates the bundled
#                   database into a temporary folder, which must be
#                   byte-identical to the committed materials_db/ (README.md
#                   aside) and up to date for a second run
#                   (tests/materials_db_regenerate.sh; about 15 s).  Label
#                   `blender`; not in sanitizer builds.
#
# Needs Debian's blender package (scripts/install-deps.sh installs it).
# Configure with -DSP_BLENDER_TESTS=OFF to leave the test out.
option(SP_BLENDER_TESTS "Register the Blender add-on tests (need blender)" ON)

if(SP_BLENDER_TESTS)
  find_program(BLENDER blender DOC "Blender 3.4 or later (Debian package blender), for the add-on tests")
  if(NOT BLENDER)
    message(FATAL_ERROR "blender_addon test: the program 'blender' was not found. Install it "
            "with scripts/install-deps.sh (Debian package blender), point -DBLENDER=/path/to/blender "
            "at one, or configure with -DSP_BLENDER_TESTS=OFF")
  endif()
  add_test(NAME blender_addon
           COMMAND ${BLENDER} -b --factory-startup --python-exit-code 1
                   -P ${CMAKE_SOURCE_DIR}/tests/blender/run.py --
                   --synthpipe $<TARGET_FILE:synthpipe_cli>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/blender_addon
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(blender_addon PROPERTIES
    LABELS blender
    TIMEOUT 1200
    ENVIRONMENT "SYNTHPIPE_CLI=$<TARGET_FILE:synthpipe_cli>")
  if(NOT SP_SANITIZE)  # the files do not depend on the sanitizers
    add_test(NAME materials_db_regenerate
             COMMAND sh ${CMAKE_SOURCE_DIR}/tests/materials_db_regenerate.sh ${BLENDER}
                     $<TARGET_FILE:synthpipe_cli> ${CMAKE_CURRENT_BINARY_DIR}/materials_db_regenerate)
    set_tests_properties(materials_db_regenerate PROPERTIES LABELS blender TIMEOUT 300)
  endif()
endif()
