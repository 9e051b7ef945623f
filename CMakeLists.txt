cmake_minimum_required(VERSION 3.18)
project(synthpipe VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
# C++ only for native/src/io/image_io.cpp, the OpenImageIO wrapper behind a C header.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SP_WERROR "Treat warnings as errors" OFF)
option(SP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SP_BUILD_TESTS "Build the test suite" ON)
option(SP_BUILD_BENCH "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra -Wshadow
  "$<$<COMPILE_LANGUAGE:C>:-Wstrict-prototypes;-Wmissing-prototypes>"
  "$<$<COMPILE_LANGUAGE:CXX>:-Wmissing-declarations>")
if(SP_WERROR)
  add_compile_options(-Werror)
endif()
if(SP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
# Image I/O: OpenImageIO (C++, reading textures/HDRIs, writing PNG) and
# OpenEXRCore (the C API of OpenEXR 3, writing multi-channel EXR passes).
# Debian 12: libopenimageio-dev, libopenexr-dev.  Their CMake configs are not
# used: on Debian 12 both load Imath's, which fails (it lists
# libPyImath_Python3_11, shipped by another package), and OpenImageIO's names
# /usr/include/opencv4.  OpenImageIO comes through pkg-config; OpenEXRCore
# (a plain C library with no .pc file of its own) is found directly.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_path(SP_OPENEXR_INCLUDE_DIR openexr.h PATH_SUFFIXES OpenEXR
          DOC "directory of OpenEXRCore's openexr.h (libopenexr-dev)" REQUIRED)
find_library(SP_OPENEXRCORE_LIBRARY NAMES OpenEXRCore-3_1 OpenEXRCore
             DOC "the OpenEXRCore library (libopenexr-dev)" REQUIRED)
add_library(sp_openexrcore UNKNOWN IMPORTED)
set_target_properties(sp_openexrcore PROPERTIES
  IMPORTED_LOCATION ${SP_OPENEXRCORE_LIBRARY}
  INTERFACE_INCLUDE_DIRECTORIES ${SP_OPENEXR_INCLUDE_DIR})

# The RelaxNG schemas of docs/schemas are compiled into the library, so that
# validation does not depend on where synthpipe is installed.
file(GLOB SP_SCHEMAS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/docs/schemas/*.rng)
set(SP_SCHEMA_C ${CMAKE_BINARY_DIR}/generated/schemas.c)
add_custom_command(
  OUTPUT ${SP_SCHEMA_C}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SP_SCHEMA_C} "-DIN=${SP_SCHEMAS}"
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_schemas.cmake
  VERBATIM
  DEPENDS ${SP_SCHEMAS} ${CMAKE_SOURCE_DIR}/cmake/embed_schemas.cmake
  COMMENT "Embedding RelaxNG schemas")

configure_file(native/src/base/version.h.in ${CMAKE_BINARY_DIR}/generated/sp_version.h @ONLY)

# The libraries, one per side of the architecture (docs/architecture.md):
#   synthpipe_dataset  native/src/base + native/src/dataset: database, scenario,
#                      sequences, sampler, scene writer (needs only libxml2)
#   synthpipe_render   native/src/render + native/src/io: the renderer and its
#                      outputs (Embree, OpenImageIO, OpenEXRCore); uses the first
#   synthpipe          both (alias synthpipe::synthpipe)
# Sources include private headers by their subsystem path ("render/mesh.h").
file(GLOB SP_DATASET_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/native/src/base/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/native/src/dataset/*.c)
add_library(synthpipe_dataset STATIC ${SP_DATASET_SOURCES} ${SP_SCHEMA_C})
target_include_directories(synthpipe_dataset
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/native/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/native/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(synthpipe_dataset PUBLIC PkgConfig::LIBXML2 Threads::Threads m)
set_target_properties(synthpipe_dataset PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB SP_RENDER_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/native/src/render/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/native/src/render/shader/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/native/src/io/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/native/src/io/*.cpp)
add_library(synthpipe_render STATIC ${SP_RENDER_SOURCES})
target_include_directories(synthpipe_render
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/native/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/native/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(synthpipe_render PUBLIC synthpipe_dataset
  PRIVATE PkgConfig::OIIO sp_openexrcore)
set_target_properties(synthpipe_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The renderer's dependencies, one file each (Embree for ray traversal).
foreach(dep embree)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/${dep}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/${dep}.cmake)
  endif()
endforeach()

add_library(synthpipe INTERFACE)
target_link_libraries(synthpipe INTERFACE synthpipe_render synthpipe_dataset)
add_library(synthpipe::synthpipe ALIAS synthpipe)

file(GLOB SP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/native/cli/*.c)
add_executable(synthpipe_cli ${SP_CLI_SOURCES})
set_target_properties(synthpipe_cli PROPERTIES OUTPUT_NAME synthpipe)
target_include_directories(synthpipe_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/native/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(synthpipe_cli PRIVATE synthpipe)

# The Python module _synthpipe and the build tree's add-on (native/python).
add_subdirectory(native/python)

if(SP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SP_BUILD_BENCH)
  add_subdirectory(bench)
endif()

install(TARGETS synthpipe_cli RUNTIME DESTINATION bin)
