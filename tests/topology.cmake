# Geometry Pointiness and Random Per Island against Blender (docs/shader-nodes.md).  Included
# by tests/CMakeLists.txt.
#
#   topology_eval     helper program (not a test): the renderer's sp__mesh_topology of a .spm
#                     (tests/topology_eval.c)
#   topology_blender  tests/topology.py: Cycles bakes both outputs at every triangle corner of
#                     test meshes (tests/blender/topology_oracle.py); topology_eval computes them
#                     from the same meshes' .spm; pointiness within 1e-4, random per island
#                     equal (or, for the add-on's split export, the same islands).  Label
#                     `blender`.
add_executable(topology_eval ${CMAKE_CURRENT_SOURCE_DIR}/topology_eval.c)
target_include_directories(topology_eval PRIVATE ${CMAKE_SOURCE_DIR}/native/src
  ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(topology_eval PRIVATE synthpipe)

if(SP_BLENDER_TESTS)
  find_program(SP_TOPO_BLENDER blender DOC "Blender 3.4 (Debian package blender), for topology_blender")
  find_program(SP_TOPO_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH
               DOC "A Python 3 with numpy, for tests/topology.py")
  if(NOT SP_TOPO_BLENDER OR NOT SP_TOPO_PYTHON)
    message(FATAL_ERROR "topology_blender: need blender and /usr/bin/python3 with numpy "
            "(found: '${SP_TOPO_BLENDER}', '${SP_TOPO_PYTHON}'); run scripts/install-deps.sh, "
            "or configure with -DSP_BLENDER_TESTS=OFF")
  endif()
  add_test(NAME topology_blender
           COMMAND ${SP_TOPO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/topology.py
                   --blender ${SP_TOPO_BLENDER}
                   --eval $<TARGET_FILE:topology_eval>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/topology)
  set_tests_properties(topology_blender PROPERTIES LABELS blender TIMEOUT 300)
endif()
