# The input nodes that read the shading point and the vector nodes against Blender
# (docs/shader-nodes.md).  Included by tests/CMakeLists.txt.
#
#   geom_nodes_eval     helper program (not a test): evaluates shader graphs at the shading
#                       points of the oracle scene with the renderer's mesh interpolation and
#                       shader VM (tests/geom_nodes_eval.c)
#   geom_nodes_blender  tests/geom_nodes.py: Geometry, Texture Coordinate, Layer Weight,
#                       Fresnel, Light Path, Tangent, Object Info, UV Map, Attribute, Bump,
#                       Normal Map, Vector Transform rendered by Blender 3.4 / Cycles in one
#                       scene (tests/blender/geom_oracle.py) and evaluated by geom_nodes_eval
#                       at the same points; passes when every value agrees within 1e-4
#                       (relative beyond 1).  Label `blender`.
#
# Needs Debian's blender and /usr/bin/python3 with numpy; SP_BLENDER_TESTS=OFF leaves the
# test out (geom_nodes_eval is built either way).
add_executable(geom_nodes_eval ${CMAKE_CURRENT_SOURCE_DIR}/geom_nodes_eval.c)
target_include_directories(geom_nodes_eval PRIVATE ${CMAKE_SOURCE_DIR}/native/src
  ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(geom_nodes_eval PRIVATE synthpipe)

if(SP_BLENDER_TESTS)
  find_program(SP_GEOM_BLENDER blender DOC "Blender 3.4 (Debian package blender), for geom_nodes_blender")
  find_program(SP_GEOM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH
               DOC "A Python 3 with numpy, for tests/geom_nodes.py")
  if(NOT SP_GEOM_BLENDER OR NOT SP_GEOM_PYTHON)
    message(FATAL_ERROR "geom_nodes_blender: need blender and /usr/bin/python3 with numpy "
            "(found: '${SP_GEOM_BLENDER}', '${SP_GEOM_PYTHON}'); run scripts/install-deps.sh, "
            "or configure with -DSP_BLENDER_TESTS=OFF")
  endif()
  add_test(NAME geom_nodes_blender
           COMMAND ${SP_GEOM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/geom_nodes.py
                   --blender ${SP_GEOM_BLENDER}
                   --eval $<TARGET_FILE:geom_nodes_eval>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/geom_nodes)
  set_tests_properties(geom_nodes_blender PROPERTIES LABELS blender TIMEOUT 600)
endif()
