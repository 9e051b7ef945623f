/*
 * synthpipe/status.h - status codes and diagnostics.
 *
 * Every synthpipe function that can fail returns an sp_status.  SP_OK is 0;
 * every other value names one class of failure, and sp_status_string() gives
 * its name as a static string (never NULL, never to be freed).
 *
 * Problems in input files are not reported through the status alone: the
 * loaders add one entry per problem to an sp_diagnostics list, each with the
 * file, the 1-based line (0 when no line applies) and a message, so that a
 * tool can print them as "file:line: message".  A loader that found problems
 * returns SP_ERROR_INVALID_INPUT after recording all of them, not just the
 * first.
 *
 * The values are part of the ABI: they never change, and new ones are only
 * ever appended.  A caller must treat an unknown nonzero value as a failure.
 *
 * Ownership: an sp_diagnostics is created with sp_diagnostics_new() and
 * released with sp_diagnostics_free(); the strings returned by its accessors
 * belong to it and stay valid until it is freed or cleared.
 */
#ifndef SYNTHPIPE_STATUS_H
#define SYNTHPIPE_STATUS_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sp_status {
    SP_OK = 0,
    SP_ERROR_INVALID_ARGUMENT = 1, /* a caller passed a NULL handle, a bad range,
                                      an option struct of unknown struct_size, ... */
    SP_ERROR_OUT_OF_MEMORY = 2,
    SP_ERROR_IO = 3,               /* a file could not be read, written or renamed */
    SP_ERROR_INVALID_INPUT = 4,    /* an input file is malformed or inconsistent;
                                      the diagnostics say where and why */
    SP_ERROR_NOT_FOUND = 5,        /* a looked-up id or name does not exist */
    SP_ERROR_OUT_OF_RANGE = 6,     /* an index or dimension beyond what is supported */
    SP_ERROR_CANCELLED = 7         /* a progress callback asked to stop */
} sp_status;

/* The status' name, e.g. "SP_ERROR_INVALID_INPUT".  Static storage. */
const char *sp_status_string(sp_status status);

typedef struct sp_diagnostics sp_diagnostics;

sp_status sp_diagnostics_new(sp_diagnostics **out);
void sp_diagnostics_free(sp_diagnostics *diag); /* NULL is allowed */
void sp_diagnostics_clear(sp_diagnostics *diag);
size_t sp_diagnostics_count(const sp_diagnostics *diag);
/* Entry i (0 <= i < count).  file is never NULL ("" when unknown); line is
 * 1-based, 0 when the problem is about the file as a whole. */
const char *sp_diagnostics_file(const sp_diagnostics *diag, size_t i);
int sp_diagnostics_line(const sp_diagnostics *diag, size_t i);
const char *sp_diagnostics_message(const sp_diagnostics *diag, size_t i);
/* At most this many entries are kept per file: the entries after them are
 * counted in one entry "... and N more problems" (line 0) of that file. */
#define SP_DIAGNOSTICS_PER_FILE 100

/* Add an entry; the strings are copied.  Usable by applications too.  Past
 * SP_DIAGNOSTICS_PER_FILE entries for the same file, only the count of that
 * file's summary entry grows. */
sp_status sp_diagnostics_add(sp_diagnostics *diag, const char *file, int line,
                             const char *message);
/* Write every entry as "file:line: message\n" (or "file: message" when line
 * is 0) to stream, in the order they were added. */
void sp_diagnostics_print(const sp_diagnostics *diag, FILE *stream);

#ifdef __cplusplus
}
#endif
#endif
