# Compositing rendered objects into a photo (issue 12, docs/compositing.md).
# Included by tests/CMakeLists.txt.
#
#   composite   /usr/bin/python3 tests/composite/test_composite.py: a photo
#               rendered by synthpipe from the bundled city HDRI with a known
#               K; the composite of a cube on a shadow catcher over it vs the
#               full render with the HDRI as environment (rel_mad <= 3 % on
#               the cube and its shadow), occlusion by a depth map, merged
#               COCO (json) and KITTI (a parser in the test) labels, the
#               background's distortion against cv2.projectPoints, bad
#               backgrounds (file:line, exit 2, nothing written), 1 and 2
#               threads byte for byte, colour matching, the composite hook
#               with a real script, the photo's COCO labels, and the whole
#               chain scenario <background> -> sample -> render; needs
#               oiiotool and OpenCV
find_program(SP_COMPOSITE_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SP_OIIOTOOL oiiotool)
if(NOT SP_COMPOSITE_PYTHON3 OR NOT SP_OIIOTOOL)
  message(FATAL_ERROR "composite test: /usr/bin/python3 and oiiotool are needed (scripts/install-deps.sh)")
endif()
add_test(NAME composite
         COMMAND ${SP_COMPOSITE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/composite/test_composite.py
                 $<TARGET_FILE:synthpipe_cli> ${CMAKE_CURRENT_BINARY_DIR}/composite
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(composite PROPERTIES TIMEOUT 900)
# composite_post   tests/composite/test_composite_post.py: `synthpipe post` on
#                  composite frames (the layers of the raw EXR read with
#                  OpenImageIO, render then post byte for byte with the same
#                  and with another <post> chain, the hook, refusals);
#                  composite_post_blender: Blender 3.4 opens that EXR
add_test(NAME composite_post
         COMMAND ${SP_COMPOSITE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/composite/test_composite_post.py
                 $<TARGET_FILE:synthpipe_cli> ${CMAKE_CURRENT_BINARY_DIR}/composite_post
                 ${PROJECT_SOURCE_DIR} CompositePost)
set_tests_properties(composite_post PROPERTIES TIMEOUT 900)
if(SP_BLENDER_TESTS AND BLENDER)
  add_test(NAME composite_post_blender
           COMMAND ${SP_COMPOSITE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/composite/test_composite_post.py
                   $<TARGET_FILE:synthpipe_cli> ${CMAKE_CURRENT_BINARY_DIR}/composite_post_blender
                   ${PROJECT_SOURCE_DIR} --blender ${BLENDER} Blender)
  set_tests_properties(composite_post_blender PROPERTIES LABELS blender TIMEOUT 600)
endif()
