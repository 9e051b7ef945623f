# test_overscan (a cmocka test of tests/test_*.c) counts the library's heap
# allocations for its memory-estimate check: malloc, calloc, realloc and
# free of the statically linked library go through the test's wrappers.
target_link_options(test_overscan PRIVATE
  "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free")
