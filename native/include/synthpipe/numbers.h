/*
 * synthpipe/numbers.h - numbers as synthpipe's files write them.
 *
 * The library reads and writes numbers in the "C" locale, whatever the host
 * program set with setlocale(LC_NUMERIC) (a comma as decimal separator would
 * otherwise change files and break determinism); these calls give
 * applications the same conversions, e.g. to print sample vectors.
 * Thread-safe; no allocation.
 */
#ifndef SYNTHPIPE_NUMBERS_H
#define SYNTHPIPE_NUMBERS_H

#include <stddef.h>

#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Room for any number sp_format_double() writes, with its NUL. */
#define SP_DOUBLE_BUFSIZE 32

/* The shortest decimal form of v that reads back to exactly v ("0.1",
 * "1e-300", integers without a point, -0 as "0"), '.' as decimal point.
 * buf must hold SP_DOUBLE_BUFSIZE bytes.  Returns the length written. */
size_t sp_format_double(char *buf, double v);

/* A whole string as one finite number (leading and trailing ASCII spaces
 * allowed), '.' as decimal point.  SP_ERROR_INVALID_ARGUMENT when s is not
 * such a number (*out is then left unchanged). */
sp_status sp_parse_double(const char *s, double *out);

#ifdef __cplusplus
}
#endif
#endif
