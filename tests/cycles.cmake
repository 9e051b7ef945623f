# The Cycles agreement check (docs/cycles-agreement.md).  Included by
# tests/CMakeLists.txt.
#
#   prim_dump          helper program (not a test): writes a primitive's
#                      tessellation as .spm (tests/prim_dump.c), so that the
#                      Blender scene gets the renderer's exact geometry
#   cycles_NAME        tests/cycles/NAME.xml sampled, rendered by
#                      `synthpipe render` and by Blender/Cycles
#                      (bench/cycles/scene_to_blender.py) at the same spp;
#                      passes when mean |synthpipe - cycles| / mean(cycles)
#                      <= 3 % (bench/cycles/compare.py).  Label `cycles`;
#                      each takes up to a minute on 2 cores and uses both
#                      (PROCESSORS 2), so `ctest -LE cycles` skips them.
#   cycles_estimator   compare.py --self-check: the noise-free estimate of
#                      the expected images' difference on known answers
#
# Needs Debian's blender (scripts/install-deps.sh), oiiotool
# (openimageio-tools) and /usr/bin/python3 with numpy.  SP_CYCLES_TESTS
# (default ON, OFF in sanitizer builds: the images do not depend on the
# sanitizers, test_render runs the renderer under them, and an ASan renderer
# would only make these the slowest tests) registers the comparisons;
# prim_dump is built either way.
if(SP_SANITIZE)
  set(SP_CYCLES_TESTS_DEFAULT OFF)
else()
  set(SP_CYCLES_TESTS_DEFAULT ON)
endif()
option(SP_CYCLES_TESTS "Register the Cycles agreement tests (need blender)"
       ${SP_CYCLES_TESTS_DEFAULT})

add_executable(prim_dump ${CMAKE_CURRENT_SOURCE_DIR}/prim_dump.c)
target_include_directories(prim_dump PRIVATE ${CMAKE_SOURCE_DIR}/native/src
  ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(prim_dump PRIVATE synthpipe)

if(SP_CYCLES_TESTS)
  find_program(SP_BLENDER blender DOC "Blender 3.4 (Debian package blender), for the cycles_* tests")
  find_program(SP_CYCLES_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH
               DOC "A Python 3 with numpy, for bench/cycles/compare.py")
  find_program(SP_CYCLES_OIIOTOOL oiiotool DOC "oiiotool (openimageio-tools), for compare.py")
  if(NOT SP_BLENDER OR NOT SP_CYCLES_PYTHON OR NOT SP_CYCLES_OIIOTOOL)
    message(FATAL_ERROR "cycles tests: need blender, /usr/bin/python3 (with numpy) and oiiotool "
            "(found: '${SP_BLENDER}', '${SP_CYCLES_PYTHON}', '${SP_CYCLES_OIIOTOOL}'); run "
            "scripts/install-deps.sh, or configure with -DSP_CYCLES_TESTS=OFF")
  endif()

  file(GLOB SP_CYCLES_SCENES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cycles/*.xml)
  list(SORT SP_CYCLES_SCENES)
  foreach(spcy_scene IN LISTS SP_CYCLES_SCENES)
    get_filename_component(spcy_name ${spcy_scene} NAME_WE)
    add_test(NAME cycles_${spcy_name}
             COMMAND ${SP_CYCLES_PYTHON} ${CMAKE_SOURCE_DIR}/bench/cycles/compare.py
                     --scene ${spcy_scene}
                     --db ${CMAKE_SOURCE_DIR}/materials_db
                     --synthpipe $<TARGET_FILE:synthpipe_cli>
                     --prim-dump $<TARGET_FILE:prim_dump>
                     --blender ${SP_BLENDER}
                     --oiiotool ${SP_CYCLES_OIIOTOOL}
                     --work ${CMAKE_CURRENT_BINARY_DIR}/cycles
                     --threads 2)
    set_tests_properties(cycles_${spcy_name} PROPERTIES
      LABELS cycles TIMEOUT 900 PROCESSORS 2)
  endforeach()

  # the noise-free estimator of compare.py on known answers (synthpipe
  # alone, four seeds: the same renderer against itself gives 0, a 5 %
  # scaled image its scale)
  add_test(NAME cycles_estimator
           COMMAND ${SP_CYCLES_PYTHON} ${CMAKE_SOURCE_DIR}/bench/cycles/compare.py --self-check
                   --scene ${CMAKE_CURRENT_SOURCE_DIR}/cycles/area_light.xml
                   --db ${CMAKE_SOURCE_DIR}/materials_db
                   --synthpipe $<TARGET_FILE:synthpipe_cli>
                   --prim-dump $<TARGET_FILE:prim_dump>
                   --oiiotool ${SP_CYCLES_OIIOTOOL}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/cycles
                   --threads 2 --spp 64)
  set_tests_properties(cycles_estimator PROPERTIES LABELS cycles TIMEOUT 300 PROCESSORS 2)

  # shader-graph materials (docs/format-graph.md): tests/cycles/graph/*.xml
  # (ms_*: Multiscatter GGX, beckmann_aniso: anisotropic Beckmann,
  # docs/cycles-agreement.md; 512 spp, under a minute each)
  # over the graph database tests/fixtures/graph_db
  file(GLOB SP_CYCLES_GRAPH_SCENES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cycles/graph/*.xml)
  list(SORT SP_CYCLES_GRAPH_SCENES)
  foreach(spcy_scene IN LISTS SP_CYCLES_GRAPH_SCENES)
    get_filename_component(spcy_name ${spcy_scene} NAME_WE)
    # beckmann_aniso: Cycles 3.4's sampling of the anisotropic Beckmann lobe
    # (docs/bsdf.md); 3.4 % when sampled as the true lobe, 0.5 % as Cycles
    # does, so the threshold is 1.5 %
    # rough_out_of_range: roughness -0.3 and 1.2 from Math nodes, 0.84 %
    # against a 0.72 % floor; 2.26 % with the roughness clamped to [0, 1]
    # before it was squared, so the threshold is 1.5 % too
    # transparent_rough_glass: a Transparent sample combined with the rough
    # Refraction as Cycles 3.4 does, 1.06 % against a 1.17 % floor; 3.24 %
    # before (R +4 %, B -4 %), so the threshold is 2 %
    set(spcy_extra)
    if(spcy_name STREQUAL "beckmann_aniso" OR spcy_name STREQUAL "rough_out_of_range")
      set(spcy_extra --threshold 0.015)
    elseif(spcy_name STREQUAL "transparent_rough_glass")
      set(spcy_extra --threshold 0.02)
    endif()
    add_test(NAME cycles_${spcy_name}
             COMMAND ${SP_CYCLES_PYTHON} ${CMAKE_SOURCE_DIR}/bench/cycles/compare.py
                     --scene ${spcy_scene}
                     --db ${CMAKE_SOURCE_DIR}/tests/fixtures/graph_db
                     --synthpipe $<TARGET_FILE:synthpipe_cli>
                     --prim-dump $<TARGET_FILE:prim_dump>
                     --blender ${SP_BLENDER}
                     --oiiotool ${SP_CYCLES_OIIOTOOL}
                     --work ${CMAKE_CURRENT_BINARY_DIR}/cycles
                     --threads 2 ${spcy_extra})
    set_tests_properties(cycles_${spcy_name} PROPERTIES
      LABELS cycles TIMEOUT 900 PROCESSORS 2)
  endforeach()
endif()
