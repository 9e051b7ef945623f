/* bench_util.h - small pieces the benchmark programs share (header only:
 * every bench/bench_*.c is a program of its own). */
#ifndef SP_BENCH_UTIL_H
#define SP_BENCH_UTIL_H

#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "synthpipe/database.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"

/* Seconds of the monotonic clock. */
static inline double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A scenario given as text (through a temporary file), loaded and bound to
 * db with the default options.  0, or -1 after printing why (name: the
 * program, for the message). */
static inline int bench_sampler_of_text(const char *name, const char *text,
                                        const sp_database *db, sp_diagnostics *diag,
                                        sp_scenario **sc, sp_sampler **s)
{
    char path[] = "/tmp/sp-bench-XXXXXX";
    int fd = mkstemp(path);
    if (fd < 0 || write(fd, text, strlen(text)) < 0) {
        perror(name);
        return -1;
    }
    close(fd);
    int rc = 0;
    if (sp_scenario_load(path, diag, sc) != SP_OK ||
        sp_sampler_new(*sc, db, NULL, diag, s) != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        rc = -1;
    }
    remove(path);
    return rc;
}

#endif
