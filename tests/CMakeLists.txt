# Every tests/test_*.c is a cmocka test program linked with the library and
# registered with ctest under its file name.  Tests that need more (a Python
# reference, the command line) are declared in tests/*.cmake files.
find_library(CMOCKA_LIBRARY cmocka REQUIRED)
find_path(CMOCKA_INCLUDE_DIR cmocka.h REQUIRED)

file(GLOB SP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
# test_physics settles with ODE: only in a build that has it (SP_WITH_ODE).
if(NOT SP_WITH_ODE)
  list(FILTER SP_TEST_SOURCES EXCLUDE REGEX "/test_physics\\.c$")
endif()
foreach(src IN LISTS SP_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/testutil.c)
  target_include_directories(${name} PRIVATE ${CMOCKA_INCLUDE_DIR}
    ${CMAKE_SOURCE_DIR}/native/src ${CMAKE_BINARY_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    SP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SP_BINARY_DIR="${CMAKE_BINARY_DIR}"
    SP_CLI_PATH="$<TARGET_FILE:synthpipe_cli>")
  target_link_libraries(${name} PRIVATE synthpipe ${CMOCKA_LIBRARY})
  add_dependencies(${name} synthpipe_cli)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

file(GLOB SP_TEST_EXTRA CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f IN LISTS SP_TEST_EXTRA)
  include(${f})
endforeach()
