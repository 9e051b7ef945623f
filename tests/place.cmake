# Instance counts against their distributions, with scipy as the oracle
# (tests/test_place_counts.py).  Included by tests/CMakeLists.txt; uses the
# same interpreter as tests/sequence.cmake (SP_SCIPY_PYTHON, which checks
# that it has scipy; this file may be included first).
find_program(SP_SCIPY_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH
             DOC "A Python 3 with numpy and scipy, for the sobol_scipy test")
add_test(NAME place_counts
         COMMAND ${SP_SCIPY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_place_counts.py
                 $<TARGET_FILE:synthpipe_cli> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/place_counts)
set_tests_properties(place_counts PROPERTIES TIMEOUT 300)

# Every placement branch of the scene writer against the scene schema, with
# the shard and range guarantees (tests/validate_outputs.sh, as the
# schema_outputs_* tests of tests/schemas.cmake).
find_program(XMLLINT xmllint REQUIRED)
add_test(NAME schema_outputs_place
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/validate_outputs.sh $<TARGET_FILE:synthpipe_cli>
                 ${XMLLINT} ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/schemas/place
                 ${CMAKE_SOURCE_DIR}/tests/fixtures/scenarios/place/schema.xml)
set_tests_properties(schema_outputs_place PROPERTIES TIMEOUT 300)
