# The installed package and the source tree used by other projects
# (tests/package/run.sh, docs/architecture.md "The package"): install into
# build/tests/package/prefix, then build a C program against it with
# find_package(synthpipe), with find_package(... COMPONENTS dataset) (whose
# link must have no renderer library), with pkg-config, and one that
# consumes the source tree with add_subdirectory.
# Not in sanitizer builds: their static libraries need the sanitizer
# runtimes in every consumer's link, and such a build is never installed.
if(NOT SP_INSTALL OR SP_SANITIZE)
  return()
endif()
set(SP_PACKAGE_WORK ${CMAKE_CURRENT_BINARY_DIR}/package)
set(SP_PACKAGE_RUN ${CMAKE_CURRENT_SOURCE_DIR}/package/run.sh)
add_test(NAME package_install
         COMMAND bash ${SP_PACKAGE_RUN} install ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                 ${SP_PACKAGE_WORK})
set_tests_properties(package_install PROPERTIES FIXTURES_SETUP sp_package)
foreach(mode find_package dataset_only pkg_config)
  add_test(NAME package_${mode}
           COMMAND bash ${SP_PACKAGE_RUN} ${mode} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                   ${SP_PACKAGE_WORK})
  set_tests_properties(package_${mode} PROPERTIES FIXTURES_REQUIRED sp_package)
endforeach()
add_test(NAME package_add_subdirectory
         COMMAND bash ${SP_PACKAGE_RUN} add_subdirectory ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR} ${SP_PACKAGE_WORK})
