# A third-party project on synthpipe (tests/package.cmake), in C only:
#   -DCMAKE_PREFIX_PATH=PREFIX        find_package(synthpipe) of an installation
#   -DSYNTHPIPE_SOURCE_DIR=DIR        add_subdirectory of the source tree
#   -DDATASET_ONLY=ON                 find_package(synthpipe COMPONENTS dataset),
#                                     synthpipe::dataset only
cmake_minimum_required(VERSION 3.18)
project(synthpipe_consumer LANGUAGES C)
option(DATASET_ONLY "only the data side" OFF)

if(SYNTHPIPE_SOURCE_DIR)
  add_subdirectory(${SYNTHPIPE_SOURCE_DIR} synthpipe EXCLUDE_FROM_ALL)
elseif(DATASET_ONLY)
  find_package(synthpipe 0.1 REQUIRED COMPONENTS dataset)
else()
  find_package(synthpipe 0.1 REQUIRED)
endif()

add_executable(dataset_consumer dataset_consumer.c)
target_link_libraries(dataset_consumer PRIVATE synthpipe::dataset)
if(NOT DATASET_ONLY)
  add_executable(consumer consumer.c)
  target_link_libraries(consumer PRIVATE synthpipe::synthpipe)
endif()

# The data library's interface names none of the renderer's dependencies.
if(TARGET synthpipe::dataset)
  get_target_property(sp_iface synthpipe::dataset INTERFACE_LINK_LIBRARIES)
  message(STATUS "synthpipe::dataset INTERFACE_LINK_LIBRARIES: ${sp_iface}")
  if(sp_iface MATCHES "embree|OpenImageIO|OIIO|OpenEXR|openexr")
    message(FATAL_ERROR "synthpipe::dataset links a renderer dependency: ${sp_iface}")
  endif()
endif()
