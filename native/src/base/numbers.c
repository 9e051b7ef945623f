/* numbers.c - the public C-locale number conversions (synthpipe/numbers.h). */
#include <string.h>

#include "base/internal.h"
#include "synthpipe/numbers.h"

size_t sp_format_double(char *buf, double v)
{
    if (!buf)
        return 0;
    sp__format_double(buf, v);
    return strlen(buf);
}

sp_status sp_parse_double(const char *s, double *out)
{
    double v;
    if (!s || !out || sp__parse_double(s, &v) != 0)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = v;
    return SP_OK;
}
