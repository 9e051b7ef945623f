# libFuzzer harnesses of the readers (scenario, database, scene description,
# mesh), built with -DSP_FUZZ=ON by clang (scripts/test.sh, scripts/fuzz.sh).
# Each is a ctest (label "fuzz") that runs for SP_FUZZ_SECONDS on the seed
# corpus tests/fuzz/corpus/NAME (read only) and writes what it finds to
# build-dir/fuzz-corpus/NAME; a crash, leak, sanitizer report or an input
# slower than 10 s fails the test and is kept as fuzz-artifacts/NAME-*.
set(SP_FUZZ_SECONDS 20 CACHE STRING "seconds each fuzz ctest runs")
add_custom_target(fuzzers)
foreach(name scenario database scene mesh)
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.c)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/native/src
    ${PROJECT_BINARY_DIR}/generated)
  target_compile_definitions(fuzz_${name} PRIVATE SP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(fuzz_${name} PRIVATE synthpipe)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers fuzz_${name})
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz-corpus/${name} ${PROJECT_BINARY_DIR}/fuzz-artifacts)
  add_test(NAME fuzz_${name}
    COMMAND fuzz_${name} -max_total_time=${SP_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2560
            -dict=${CMAKE_CURRENT_SOURCE_DIR}/synthpipe.dict -print_final_stats=1
            -artifact_prefix=${PROJECT_BINARY_DIR}/fuzz-artifacts/${name}-
            ${PROJECT_BINARY_DIR}/fuzz-corpus/${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endforeach()
