# test_locale (tests/test_locale.c) runs the sampler and the readers under a
# comma-decimal locale.  The locale is generated here, into the build tree,
# from the glibc sources of Debian's `locales` package
# (/usr/share/i18n/locales, scripts/install-deps.sh), so the test needs no
# system-wide locale and no root: localedef writes
# build/tests/locales/de_DE.UTF-8 and the test finds it through LOCPATH.
find_program(SP_LOCALEDEF localedef REQUIRED)
set(SP_LOCALE_DIR ${CMAKE_CURRENT_BINARY_DIR}/locales)
add_test(NAME locale_generate
         COMMAND ${CMAKE_COMMAND} -DLOCALEDEF=${SP_LOCALEDEF} -DOUT=${SP_LOCALE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/locale/generate.cmake)
set_tests_properties(locale_generate PROPERTIES FIXTURES_SETUP sp_locale)
set(sp_locale_env "LOCPATH=${SP_LOCALE_DIR}")
if(SP_SANITIZE)
  # a leak of glibc's newlocale() under LOCPATH, inside libp11-kit's
  # constructor (tests/locale/lsan.supp)
  list(APPEND sp_locale_env
       "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/locale/lsan.supp:fast_unwind_on_malloc=0")
endif()
set_tests_properties(test_locale PROPERTIES FIXTURES_REQUIRED sp_locale
                     ENVIRONMENT "${sp_locale_env}")
