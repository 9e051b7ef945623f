# The CPython extension module _synthpipe (native/python/*.c, module.h:
# docs/python-module.md): the library inside Blender's Python.
#
#   SP_BUILD_PYTHON   build it (default ON when Python 3 development files
#                     are found: Debian python3-dev; OFF under SP_SANITIZE,
#                     since a sanitized module cannot be loaded by Blender
#                     or /usr/bin/python3)
#
# The module is built against CPython's stable ABI for 3.11 (Py_LIMITED_API
# 0x030B0000 in module.h, PEP 384): one file, _synthpipe.abi3.so,
# loads in every CPython from 3.11 on, so in every Blender from 4.2 (3.11)
# to 5.x (3.13).  The headers are those of /usr/bin/python3 (Debian's 3.11)
# unless -DPython3_EXECUTABLE=... says otherwise (it must be 3.11 or later).
# Outputs:
#   build/python/_synthpipe.abi3.so         the module
#   build/addon/synthpipe/                  a copy of addon/ with the module in
#                                           _native/, ready to link or copy into
#                                           Blender's add-ons folder
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python of Blender (for _synthpipe)")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(SP_SANITIZE)
  set(sp_python_default OFF)
else()
  set(sp_python_default ${Python3_Development.Module_FOUND})
endif()
option(SP_BUILD_PYTHON "Build the _synthpipe Python module (needs python3-dev)" ${sp_python_default})
if(NOT SP_BUILD_PYTHON)
  message(STATUS "_synthpipe Python module: not built (SP_BUILD_PYTHON=OFF)")
  return()
endif()
if(NOT Python3_Development.Module_FOUND)
  message(FATAL_ERROR "SP_BUILD_PYTHON is ON but the Python 3 development files were not found: "
          "install python3-dev (scripts/install-deps.sh) or configure with -DSP_BUILD_PYTHON=OFF")
endif()
if(Python3_VERSION VERSION_LESS 3.11)
  message(FATAL_ERROR "_synthpipe is built for the stable ABI of CPython 3.11: "
          "${Python3_EXECUTABLE} is ${Python3_VERSION}")
endif()
message(STATUS "_synthpipe Python module: stable ABI (abi3) of CPython 3.11, "
        "headers of ${Python3_EXECUTABLE} (${Python3_VERSION})")
# for tests/python.cmake (another directory: find_package results stay here)
set(SP_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "the Python of the _synthpipe module")

file(GLOB sp_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
Python3_add_library(synthpipe_python MODULE ${sp_python_sources})
# A module of an older build (_synthpipe.cpython-311-*.so) would be found
# first by some loaders: remove it.
file(GLOB sp_stale_modules ${PROJECT_BINARY_DIR}/python/_synthpipe.cpython-*.so)
if(sp_stale_modules)
  file(REMOVE ${sp_stale_modules})
endif()
set_target_properties(synthpipe_python PROPERTIES
  OUTPUT_NAME _synthpipe
  PREFIX ""
  SUFFIX ".abi3.so"
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python
  C_VISIBILITY_PRESET hidden)
# The module lives on the public API only (the include path of synthpipe's
# targets is native/include; tests/api.cmake checks it names no private header).
target_include_directories(synthpipe_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(synthpipe_python PRIVATE synthpipe)
# only PyInit__synthpipe is exported: the static library's symbols stay inside
target_link_options(synthpipe_python PRIVATE -Wl,--exclude-libs,ALL)
target_link_libraries(synthpipe_python PRIVATE Python3::Module)

# The build tree's add-on: addon/ plus the module in _native/.
file(GLOB SP_ADDON_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/addon/*.py
     ${PROJECT_SOURCE_DIR}/addon/*.md ${PROJECT_SOURCE_DIR}/addon/*.toml
     ${PROJECT_SOURCE_DIR}/addon/_native/*.py)
set(SP_ADDON_BUILD ${PROJECT_BINARY_DIR}/addon/synthpipe)
set(SP_ADDON_STAMP ${PROJECT_BINARY_DIR}/addon/synthpipe.stamp)
add_custom_command(
  OUTPUT ${SP_ADDON_STAMP}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${SP_ADDON_BUILD}
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/addon ${SP_ADDON_BUILD}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${SP_ADDON_BUILD}/__pycache__ ${SP_ADDON_BUILD}/_native/__pycache__
  COMMAND ${CMAKE_COMMAND} -E remove -f ${SP_ADDON_BUILD}/_native/_synthpipe.so
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:synthpipe_python> ${SP_ADDON_BUILD}/_native/
  COMMAND ${CMAKE_COMMAND} -E touch ${SP_ADDON_STAMP}
  DEPENDS ${SP_ADDON_FILES} synthpipe_python
  COMMENT "Add-on with the native module: ${SP_ADDON_BUILD}"
  VERBATIM)
add_custom_target(synthpipe_addon ALL DEPENDS ${SP_ADDON_STAMP})

# `cmake --install build --prefix PREFIX`: the add-on with the module, ready to
# link into Blender's add-ons folder (docs/python-module.md).
if(SP_INSTALL)
  install(DIRECTORY ${SP_ADDON_BUILD}/ DESTINATION share/synthpipe/blender-addon/synthpipe
          PATTERN __pycache__ EXCLUDE)
endif()
