# The installed package (docs/architecture.md, "The package").  Included by
# CMakeLists.txt when SP_INSTALL is ON.
#
#   lib/libsynthpipe_dataset.a, lib/libsynthpipe_render.a   static, PIC
#   include/synthpipe/*.h                                   the public headers
#   lib/cmake/synthpipe/synthpipeConfig.cmake (+ Version, Targets)
#       find_package(synthpipe [COMPONENTS dataset render])
#       targets synthpipe::dataset (libxml2 only), synthpipe::render (Embree,
#       OpenImageIO, OpenEXRCore), synthpipe::synthpipe (both)
#   lib/pkgconfig/synthpipe-dataset.pc, lib/pkgconfig/synthpipe.pc
include(CMakePackageConfigHelpers)

set(SP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/synthpipe)

install(TARGETS synthpipe_dataset synthpipe_render synthpipe
        EXPORT synthpipeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
file(GLOB SP_PUBLIC_HEADERS CONFIGURE_DEPENDS ${SP_PUBLIC_INCLUDE}/synthpipe/*.h)
install(FILES ${SP_PUBLIC_HEADERS} ${SP_GENERATED_INCLUDE}/synthpipe/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/synthpipe)
install(EXPORT synthpipeTargets NAMESPACE synthpipe:: DESTINATION ${SP_CMAKE_DIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/synthpipeConfig.cmake.in
  ${PROJECT_BINARY_DIR}/package/synthpipeConfig.cmake
  INSTALL_DESTINATION ${SP_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/synthpipeConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/package/synthpipeConfig.cmake
              ${PROJECT_BINARY_DIR}/package/synthpipeConfigVersion.cmake
        DESTINATION ${SP_CMAKE_DIR})

# pkg-config.  The libraries are static, so their dependencies are in
# Requires/Libs (not .private): `pkg-config --libs synthpipe` links.
# Embree and OpenEXRCore have no usable .pc file on Debian 12: their
# libraries are named by path.
set(SP_PC_EXTRA_LIBS "")
get_target_property(sp_embree_location embree IMPORTED_LOCATION_RELEASE)
if(NOT sp_embree_location)
  get_target_property(sp_embree_location embree IMPORTED_LOCATION)
endif()
if(NOT sp_embree_location)
  get_target_property(sp_embree_configs embree IMPORTED_CONFIGURATIONS)
  list(GET sp_embree_configs 0 sp_embree_config)
  get_target_property(sp_embree_location embree IMPORTED_LOCATION_${sp_embree_config})
endif()
string(APPEND SP_PC_EXTRA_LIBS " ${sp_embree_location} ${SP_OPENEXRCORE_LIBRARY} -lstdc++")
# Relocatable: the prefix is found from the .pc file's own folder, so that
# `cmake --install --prefix P` gives a working P/lib/pkgconfig.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(SP_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH sp_pc_up "/sp/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/sp")
  string(REGEX REPLACE "/$" "" sp_pc_up "${sp_pc_up}")
  set(SP_PC_PREFIX "\${pcfiledir}/${sp_pc_up}")
endif()
# settling links the Open Dynamics Engine (SP_WITH_ODE)
set(SP_PC_DATASET_REQUIRES "")
if(SP_WITH_ODE)
  set(SP_PC_DATASET_REQUIRES " ode")
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/synthpipe-dataset.pc.in
               ${PROJECT_BINARY_DIR}/package/synthpipe-dataset.pc @ONLY)
configure_file(${PROJECT_SOURCE_DIR}/cmake/synthpipe.pc.in
               ${PROJECT_BINARY_DIR}/package/synthpipe.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/package/synthpipe-dataset.pc
              ${PROJECT_BINARY_DIR}/package/synthpipe.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
