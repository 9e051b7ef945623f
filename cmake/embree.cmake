# Embree 3 (ray traversal for the renderer: native/src/render/accel.c).  Included by
# CMakeLists.txt once the library target exists.  Debian 12: libembree-dev
# (3.13.5; its CMake config also finds TBB, Embree's tasking system).
find_package(embree 3 REQUIRED)
target_link_libraries(synthpipe_render PRIVATE embree)
