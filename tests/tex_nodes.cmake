# The procedural texture nodes against Blender (docs/shader-nodes.md).  Included by
# tests/CMakeLists.txt.
#
#   tex_eval           helper program (not a test): evaluates texture node cases with
#                      render/shader/tex_procedural.h (tests/tex_eval.c)
#   tex_nodes_blender  tests/tex_nodes.py: every texture node, every enum value, many
#                      parameter sets, evaluated by Blender 3.4 / Cycles through
#                      tests/blender/node_oracle.py and by tex_eval; passes when every
#                      output agrees within 1e-4 at every point.  Prints the worst case per
#                      node.  Label `blender`.
#
# Needs Debian's blender and /usr/bin/python3 with numpy; SP_BLENDER_TESTS=OFF leaves the
# test out (tex_eval is built either way).
add_executable(tex_eval ${CMAKE_CURRENT_SOURCE_DIR}/tex_eval.c)
target_include_directories(tex_eval PRIVATE ${CMAKE_SOURCE_DIR}/native/src
  ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(tex_eval PRIVATE synthpipe)

if(SP_BLENDER_TESTS)
  find_program(SP_TEX_BLENDER blender DOC "Blender 3.4 (Debian package blender), for tex_nodes_blender")
  find_program(SP_TEX_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH
               DOC "A Python 3 with numpy, for tests/tex_nodes.py")
  if(NOT SP_TEX_BLENDER OR NOT SP_TEX_PYTHON)
    message(FATAL_ERROR "tex_nodes_blender: need blender and /usr/bin/python3 with numpy "
            "(found: '${SP_TEX_BLENDER}', '${SP_TEX_PYTHON}'); run scripts/install-deps.sh, "
            "or configure with -DSP_BLENDER_TESTS=OFF")
  endif()
  add_test(NAME tex_nodes_blender
           COMMAND ${SP_TEX_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tex_nodes.py
                   --blender ${SP_TEX_BLENDER}
                   --tex-eval $<TARGET_FILE:tex_eval>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/tex_nodes)
  set_tests_properties(tex_nodes_blender PROPERTIES LABELS blender TIMEOUT 600)
endif()
