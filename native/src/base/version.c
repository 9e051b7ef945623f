/* version.c - the library's version (synthpipe/version.h). */
#include "synthpipe/version.h"

const char *sp_version_string(void)
{
    return SYNTHPIPE_VERSION_STRING;
}
