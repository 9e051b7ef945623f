# test_bad_input runs the command line under a fault-injection library
# (tests/fault/fault_write.c, LD_PRELOAD) that makes writes to regular files
# fail with ENOSPC after a byte budget: a disk filling up, without root or a
# mount.  Included by tests/CMakeLists.txt after the test_*.c programs.
add_library(sp_fault_write SHARED ${CMAKE_CURRENT_SOURCE_DIR}/fault/fault_write.c)
target_link_libraries(sp_fault_write PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
# The preloaded library must not carry the sanitizer runtime itself.
target_compile_options(sp_fault_write PRIVATE -fno-sanitize=all)
target_link_options(sp_fault_write PRIVATE -fno-sanitize=all)
target_compile_definitions(test_bad_input PRIVATE
  SP_FAULT_LIB="$<TARGET_FILE:sp_fault_write>")
add_dependencies(test_bad_input sp_fault_write)
