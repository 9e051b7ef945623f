/* status.c - status names and the diagnostics list. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"

const char *sp_status_string(sp_status status)
{
    switch (status) {
    case SP_OK: return "SP_OK";
    case SP_ERROR_INVALID_ARGUMENT: return "SP_ERROR_INVALID_ARGUMENT";
    case SP_ERROR_OUT_OF_MEMORY: return "SP_ERROR_OUT_OF_MEMORY";
    case SP_ERROR_IO: return "SP_ERROR_IO";
    case SP_ERROR_INVALID_INPUT: return "SP_ERROR_INVALID_INPUT";
    case SP_ERROR_NOT_FOUND: return "SP_ERROR_NOT_FOUND";
    case SP_ERROR_OUT_OF_RANGE: return "SP_ERROR_OUT_OF_RANGE";
    case SP_ERROR_CANCELLED: return "SP_ERROR_CANCELLED";
    }
    return "SP_ERROR_UNKNOWN";
}

typedef struct diag_entry {
    char *file;
    int line;
    char *message;
} diag_entry;

/* Per file: how many entries are kept, how many more were counted, and
 * where the "... and N more problems" entry is (SIZE_MAX: none yet). */
typedef struct diag_file {
    char *file;
    size_t kept, more, summary;
} diag_file;

struct sp_diagnostics {
    diag_entry *items;
    size_t count, capacity;
    diag_file *files;
    size_t file_count, file_capacity;
};

sp_status sp_diagnostics_new(sp_diagnostics **out)
{
    if (!out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = calloc(1, sizeof **out);
    return *out ? SP_OK : SP_ERROR_OUT_OF_MEMORY;
}

void sp_diagnostics_clear(sp_diagnostics *diag)
{
    if (!diag)
        return;
    for (size_t i = 0; i < diag->count; i++) {
        free(diag->items[i].file);
        free(diag->items[i].message);
    }
    diag->count = 0;
    for (size_t i = 0; i < diag->file_count; i++)
        free(diag->files[i].file);
    diag->file_count = 0;
}

void sp_diagnostics_free(sp_diagnostics *diag)
{
    if (!diag)
        return;
    sp_diagnostics_clear(diag);
    free(diag->items);
    free(diag->files);
    free(diag);
}

size_t sp_diagnostics_count(const sp_diagnostics *diag)
{
    return diag ? diag->count : 0;
}

const char *sp_diagnostics_file(const sp_diagnostics *diag, size_t i)
{
    return diag && i < diag->count ? diag->items[i].file : "";
}

int sp_diagnostics_line(const sp_diagnostics *diag, size_t i)
{
    return diag && i < diag->count ? diag->items[i].line : 0;
}

const char *sp_diagnostics_message(const sp_diagnostics *diag, size_t i)
{
    return diag && i < diag->count ? diag->items[i].message : "";
}

static sp_status push_entry(sp_diagnostics *diag, const char *file, int line,
                            const char *message)
{
    sp_status st = sp__grow((void **)&diag->items, &diag->capacity,
                            diag->count + 1, sizeof *diag->items);
    if (st != SP_OK)
        return st;
    diag_entry *e = &diag->items[diag->count];
    e->file = sp__strdup(file);
    e->message = sp__strdup(message);
    e->line = line < 0 ? 0 : line;
    if (!e->file || !e->message) {
        free(e->file);
        free(e->message);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    diag->count++;
    return SP_OK;
}

sp_status sp_diagnostics_add(sp_diagnostics *diag, const char *file, int line,
                             const char *message)
{
    if (!diag || !message)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!file)
        file = "";
    diag_file *df = NULL;
    for (size_t i = 0; i < diag->file_count && !df; i++)
        if (strcmp(diag->files[i].file, file) == 0)
            df = &diag->files[i];
    if (!df) {
        sp_status st = sp__grow((void **)&diag->files, &diag->file_capacity,
                                diag->file_count + 1, sizeof *diag->files);
        if (st != SP_OK)
            return st;
        df = &diag->files[diag->file_count];
        df->file = sp__strdup(file);
        if (!df->file)
            return SP_ERROR_OUT_OF_MEMORY;
        df->kept = df->more = 0;
        df->summary = SIZE_MAX;
        diag->file_count++;
    }
    if (df->kept < SP_DIAGNOSTICS_PER_FILE) {
        sp_status st = push_entry(diag, file, line, message);
        if (st == SP_OK)
            df->kept++;
        return st;
    }
    /* Past the cap: count it in the file's summary entry. */
    char text[64];
    snprintf(text, sizeof text, "... and %zu more problem%s", df->more + 1,
             df->more + 1 == 1 ? "" : "s");
    if (df->summary == SIZE_MAX) {
        sp_status st = push_entry(diag, file, 0, text);
        if (st != SP_OK)
            return st;
        df->summary = diag->count - 1;
    } else {
        char *t = sp__strdup(text);
        if (!t)
            return SP_ERROR_OUT_OF_MEMORY;
        free(diag->items[df->summary].message);
        diag->items[df->summary].message = t;
    }
    df->more++;
    return SP_OK;
}

void sp__diag_addf(sp_diagnostics *diag, const char *file, int line,
                   const char *fmt, ...)
{
    if (!diag)
        return;
    va_list ap;
    va_start(ap, fmt);
    char *msg = sp__vasprintf(fmt, ap);
    va_end(ap);
    /* the same message at the same place once (instance slots of an
     * <object max="M"> share their declarations) */
    for (size_t i = 0; msg && i < diag->count; i++) {
        const diag_entry *e = &diag->items[i];
        if (e->line == line && strcmp(e->message, msg) == 0 &&
            strcmp(e->file, file ? file : "") == 0) {
            free(msg);
            return;
        }
    }
    if (msg)
        sp_diagnostics_add(diag, file, line, msg);
    free(msg);
}

void sp_diagnostics_print(const sp_diagnostics *diag, FILE *stream)
{
    if (!diag || !stream)
        return;
    for (size_t i = 0; i < diag->count; i++) {
        const diag_entry *e = &diag->items[i];
        if (e->line > 0)
            fprintf(stream, "%s:%d: %s\n", e->file, e->line, e->message);
        else if (e->file[0])
            fprintf(stream, "%s: %s\n", e->file, e->message);
        else
            fprintf(stream, "%s\n", e->message);
    }
}
