# The converter and colour nodes against Blender (docs/shader-nodes.md).  Included by
# tests/CMakeLists.txt.
#
#   conv_nodes_eval     helper program (not a test): evaluates converter / colour node
#                       cases with render/shader/node_math.h and node_color.h
#                       (tests/conv_nodes_eval.c)
#   conv_nodes_blender  tests/conv_nodes.py: Math, Vector Math, Map Range, Clamp, Mapping,
#                       Mix / MixRGB, ColorRamp, RGB / Vector / Float Curves, Separate /
#                       Combine, Hue/Saturation/Value, Bright/Contrast, Gamma, Invert, RGB to
#                       BW, Blackbody, Wavelength and the implicit socket conversions, every
#                       mode, many inputs (edge cases included), evaluated by Blender 3.4 /
#                       Cycles through tests/blender/node_oracle.py and by conv_nodes_eval;
#                       passes when every value agrees within 1e-4 (relative beyond 1 in
#                       magnitude).  Prints the worst case per node and mode.  Label `blender`.
#
# Needs Debian's blender and /usr/bin/python3 with numpy; SP_BLENDER_TESTS=OFF leaves the
# test out (conv_nodes_eval is built either way).
add_executable(conv_nodes_eval ${CMAKE_CURRENT_SOURCE_DIR}/conv_nodes_eval.c)
target_include_directories(conv_nodes_eval PRIVATE ${CMAKE_SOURCE_DIR}/native/src
  ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(conv_nodes_eval PRIVATE synthpipe)

if(SP_BLENDER_TESTS)
  find_program(SP_CONV_BLENDER blender DOC "Blender 3.4 (Debian package blender), for conv_nodes_blender")
  find_program(SP_CONV_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH
               DOC "A Python 3 with numpy, for tests/conv_nodes.py")
  if(NOT SP_CONV_BLENDER OR NOT SP_CONV_PYTHON)
    message(FATAL_ERROR "conv_nodes_blender: need blender and /usr/bin/python3 with numpy "
            "(found: '${SP_CONV_BLENDER}', '${SP_CONV_PYTHON}'); run scripts/install-deps.sh, "
            "or configure with -DSP_BLENDER_TESTS=OFF")
  endif()
  add_test(NAME conv_nodes_blender
           COMMAND ${SP_CONV_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/conv_nodes.py
                   --blender ${SP_CONV_BLENDER}
                   --eval $<TARGET_FILE:conv_nodes_eval>
                   --oracle ${CMAKE_CURRENT_SOURCE_DIR}/blender/node_oracle.py
                   --work ${CMAKE_CURRENT_BINARY_DIR}/conv_nodes)
  set_tests_properties(conv_nodes_blender PROPERTIES LABELS blender TIMEOUT 600)
endif()
