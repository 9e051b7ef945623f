# cmake -DLOCALEDEF=... -DOUT=DIR -P tests/locale/generate.cmake: DIR/de_DE.UTF-8
# from the glibc locale sources (tests/locale.cmake).
if(NOT EXISTS /usr/share/i18n/locales/de_DE)
  message(FATAL_ERROR "/usr/share/i18n/locales/de_DE is missing: install the `locales` "
                      "package (scripts/install-deps.sh)")
endif()
file(MAKE_DIRECTORY ${OUT})
execute_process(COMMAND ${LOCALEDEF} -i de_DE -f UTF-8 ${OUT}/de_DE.UTF-8
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
# localedef exits 1 for warnings it still wrote the locale for
if(NOT EXISTS ${OUT}/de_DE.UTF-8/LC_NUMERIC)
  message(FATAL_ERROR "localedef failed (${rc}): ${out}${err}")
endif()
message(STATUS "locale ${OUT}/de_DE.UTF-8 (localedef status ${rc})")
