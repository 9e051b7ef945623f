# The command line and the Python module live on the public API.
#
# Compile level: their targets have only the public headers on the include
# path (native/include and the generated synthpipe/version.h: see
# CMakeLists.txt and native/python/CMakeLists.txt), so the normal build
# fails when one of them includes a private header by its subsystem path.
# api_public_includes also compiles each of their sources with nothing but
# those two folders (and Python's headers for the module) on the include
# path, and refuses an #include "..." that climbs out of its own folder
# (a relative path to native/src would defeat the include path).
find_package(Python3 COMPONENTS Development.Module QUIET)
# every source of the command line and of the module, as the build sees them
file(GLOB sp_api_client_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/native/cli/*.c ${PROJECT_SOURCE_DIR}/native/python/*.c)
list(JOIN sp_api_client_sources "|" sp_api_client_list)
add_test(NAME api_public_includes
         COMMAND ${CMAKE_COMMAND}
                 -DCC=${CMAKE_C_COMPILER}
                 -DSOURCES=${sp_api_client_list}
                 -DINCLUDES=${PROJECT_SOURCE_DIR}/native/include|${PROJECT_BINARY_DIR}/generated/include
                 -DPYTHON_INCLUDES=${Python3_INCLUDE_DIRS}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/api/public_includes.cmake)
