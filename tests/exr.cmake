# The EXR of `synthpipe render` as compositors read it (docs/format-outputs.md):
# Blender's multilayer names, Cryptomatte, chromaticities, worldToCamera and
# worldToNDC.  Included by tests/CMakeLists.txt.
#
#   exr_interop   /usr/bin/python3 tests/exr/test_exr_interop.py: a scene
#                 rendered with the CLI, read with OpenImageIO's Python
#                 binding (python3-openimageio); MurmurHash3 written in the
#                 test, the scene's camera and geometry as oracles
#   exr_blender   the same file opened by Blender 3.4 (multilayer image, the
#                 compositor's passes, Cryptomatte mattes by name); label
#                 `blender`, registered with the other Blender tests
find_program(SP_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH
             DOC "/usr/bin/python3, with numpy and OpenImageIO's binding")
if(NOT SP_SYSTEM_PYTHON3)
  message(FATAL_ERROR "exr_interop test: /usr/bin/python3 was not found (scripts/install-deps.sh)")
endif()
add_test(NAME exr_interop
         COMMAND ${SP_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/exr/test_exr_interop.py
                 $<TARGET_FILE:synthpipe_cli> ${CMAKE_CURRENT_BINARY_DIR}/exr_interop Exr)
set_tests_properties(exr_interop PROPERTIES TIMEOUT 300)
if(SP_BLENDER_TESTS AND BLENDER)
  add_test(NAME exr_blender
           COMMAND ${SP_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/exr/test_exr_interop.py
                   $<TARGET_FILE:synthpipe_cli> ${CMAKE_CURRENT_BINARY_DIR}/exr_blender
                   --blender ${BLENDER} Blender.test_blender_reads_the_layers_and_mattes)
  set_tests_properties(exr_blender PROPERTIES LABELS blender TIMEOUT 600)
endif()
