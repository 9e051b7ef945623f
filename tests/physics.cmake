# Settled scenes against the scene schema, with the shard and range
# guarantees (tests/validate_outputs.sh; the <settle> record and the
# settled transforms are byte-identical whichever shard or range samples
# them).  test_physics.c (a cmocka program, tests/CMakeLists.txt) tests the
# physics itself.
if(SP_WITH_ODE)
  find_program(XMLLINT xmllint REQUIRED)
  add_test(NAME schema_outputs_physics
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/validate_outputs.sh $<TARGET_FILE:synthpipe_cli>
                   ${XMLLINT} ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/schemas/physics
                   ${CMAKE_SOURCE_DIR}/tests/fixtures/scenarios/physics/stack.xml
                   ${CMAKE_SOURCE_DIR}/tests/fixtures/physics_db)
  set_tests_properties(schema_outputs_physics PROPERTIES TIMEOUT 300)
endif()
