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

# Used from another project (add_subdirectory, FetchContent) synthpipe builds
# its libraries and program only: no tests, no benchmarks.
option(SP_WERROR "Treat warnings as errors" OFF)
option(SP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SP_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(SP_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(SP_INSTALL "Install the libraries, headers, CMake package and pkg-config files"
       ${PROJECT_IS_TOP_LEVEL})
include(GNUInstallDirs)
option(SP_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; implies ASan+UBSan)" OFF)

# Directory-scoped, so they apply to synthpipe's own targets only, also when
# it is a subdirectory of another project.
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

if(SP_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SP_FUZZ needs clang (-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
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
# Jansson (Debian 12: libjansson-dev): reading a background photo's COCO
# labels (io/coco_read.c); the renderer links it privately.
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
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
file(GLOB SP_SCHEMAS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/schemas/*.rng)
set(SP_SCHEMA_C ${PROJECT_BINARY_DIR}/generated/schemas.c)
add_custom_command(
  OUTPUT ${SP_SCHEMA_C}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SP_SCHEMA_C} "-DIN=${SP_SCHEMAS}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_schemas.cmake
  VERBATIM
  DEPENDS ${SP_SCHEMAS} ${PROJECT_SOURCE_DIR}/cmake/embed_schemas.cmake
  COMMENT "Embedding RelaxNG schemas")

# The public headers: native/include/synthpipe/*.h and the generated
# synthpipe/version.h.
set(SP_PUBLIC_INCLUDE ${PROJECT_SOURCE_DIR}/native/include)
set(SP_GENERATED_INCLUDE ${PROJECT_BINARY_DIR}/generated/include)
configure_file(native/include/synthpipe/version.h.in
               ${SP_GENERATED_INCLUDE}/synthpipe/version.h @ONLY)

# The libraries, one per side of the architecture (docs/architecture.md):
#   synthpipe_dataset  native/src/base + native/src/dataset: database, scenario,
#                      sequences, sampler, scene writer (needs only libxml2);
#                      also native/src/post/lens.c, the lens model the
#                      sampler projects through for a background's distortion
#   synthpipe_render   native/src/render + native/src/io + native/src/post: the
#                      renderer, its outputs and the image processing stage
#                      (Embree, OpenImageIO, OpenEXRCore); uses the first
#   synthpipe          both (alias synthpipe::synthpipe)
# Sources include private headers by their subsystem path ("render/mesh.h").
# No public header includes a dependency's header, so every dependency is
# PRIVATE (for the static libraries CMake still passes them on to the link
# of whatever uses them: $<LINK_ONLY:...> in the exported targets).
file(GLOB SP_DATASET_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/native/src/base/*.c
  ${PROJECT_SOURCE_DIR}/native/src/dataset/*.c
  ${PROJECT_SOURCE_DIR}/native/src/post/lens.c)
add_library(synthpipe_dataset STATIC ${SP_DATASET_SOURCES} ${SP_SCHEMA_C})
target_include_directories(synthpipe_dataset
  PUBLIC $<BUILD_INTERFACE:${SP_PUBLIC_INCLUDE}> $<BUILD_INTERFACE:${SP_GENERATED_INCLUDE}>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/native/src ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(synthpipe_dataset PRIVATE PkgConfig::LIBXML2 Threads::Threads m)
# Settling placed objects (<place settle="true">) uses the Open Dynamics
# Engine, double precision (Debian 12: libode-dev).  Only
# native/src/dataset/settle.c includes it; without it (SP_WITH_ODE=OFF) the
# library needs libxml2 only and scenarios that settle are refused.
option(SP_WITH_ODE "Settle placed objects with the Open Dynamics Engine (libode-dev)" ON)
if(SP_WITH_ODE)
  pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
  target_link_libraries(synthpipe_dataset PRIVATE PkgConfig::ODE)
  target_compile_definitions(synthpipe_dataset PRIVATE SP_HAVE_ODE=1)
endif()
set_target_properties(synthpipe_dataset PROPERTIES POSITION_INDEPENDENT_CODE ON
  EXPORT_NAME dataset)

file(GLOB SP_RENDER_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/native/src/render/*.c
  ${PROJECT_SOURCE_DIR}/native/src/render/shader/*.c
  ${PROJECT_SOURCE_DIR}/native/src/io/*.c
  ${PROJECT_SOURCE_DIR}/native/src/io/*.cpp
  ${PROJECT_SOURCE_DIR}/native/src/post/*.c)
# the lens model is the dataset library's (above)
list(REMOVE_ITEM SP_RENDER_SOURCES ${PROJECT_SOURCE_DIR}/native/src/post/lens.c)
add_library(synthpipe_render STATIC ${SP_RENDER_SOURCES})
target_include_directories(synthpipe_render
  PUBLIC $<BUILD_INTERFACE:${SP_PUBLIC_INCLUDE}> $<BUILD_INTERFACE:${SP_GENERATED_INCLUDE}>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/native/src ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(synthpipe_render PUBLIC synthpipe_dataset
  PRIVATE PkgConfig::OIIO PkgConfig::JANSSON sp_openexrcore PkgConfig::LIBXML2 Threads::Threads m)
set_target_properties(synthpipe_render PROPERTIES POSITION_INDEPENDENT_CODE ON
  EXPORT_NAME render)
# image_io.cpp needs the C++ runtime: named, so that a C-only program linking
# the static library (with the C compiler) gets it too.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_link_libraries(synthpipe_render PRIVATE stdc++)
endif()
# The renderer's dependencies, one file each (Embree for ray traversal).
foreach(dep embree)
  if(EXISTS ${PROJECT_SOURCE_DIR}/cmake/${dep}.cmake)
    include(${PROJECT_SOURCE_DIR}/cmake/${dep}.cmake)
  endif()
endforeach()

add_library(synthpipe INTERFACE)
target_link_libraries(synthpipe INTERFACE synthpipe_render synthpipe_dataset)
add_library(synthpipe::synthpipe ALIAS synthpipe)
add_library(synthpipe::dataset ALIAS synthpipe_dataset)
add_library(synthpipe::render ALIAS synthpipe_render)

# The command line lives on the public API only: its include path is the
# public headers' (tests/api.cmake checks that its sources name no private
# header).
file(GLOB SP_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/native/cli/*.c)
add_executable(synthpipe_cli ${SP_CLI_SOURCES})
set_target_properties(synthpipe_cli PROPERTIES OUTPUT_NAME synthpipe)
target_link_libraries(synthpipe_cli PRIVATE synthpipe)
# `synthpipe report` and `yolo` run the Python package synthpipe
# (native/python/synthpipe, native/cli/python_cmd.c) with this interpreter,
# found beside the program (build/python/) or at its installed place.
set(SP_TOOLS_PYTHON "/usr/bin/python3" CACHE STRING
    "the Python that runs synthpipe report and synthpipe yolo (needs numpy, matplotlib, OpenImageIO)")
set(SP_PYTHON_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/synthpipe/python)
file(RELATIVE_PATH sp_cli_python_rel /sp/${CMAKE_INSTALL_BINDIR} /sp/${SP_PYTHON_PACKAGE_DIR})
target_compile_definitions(synthpipe_cli PRIVATE SP_CLI_PYTHON="${SP_TOOLS_PYTHON}"
                           SP_CLI_PYTHON_REL="${sp_cli_python_rel}")

# The Python module _synthpipe and the build tree's add-on (native/python).
add_subdirectory(native/python)

if(SP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SP_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

# Installation (docs/architecture.md, "The package"): the program, the
# libraries, the public headers, the CMake package synthpipe (targets
# synthpipe::synthpipe, synthpipe::dataset, synthpipe::render) and the
# pkg-config files synthpipe.pc and synthpipe-dataset.pc.
if(SP_INSTALL)
  install(TARGETS synthpipe_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  include(cmake/package.cmake)
endif()
