/*
 * fuzz_common.h - shared by the libFuzzer harnesses of tests/fuzz: the
 * readers take file paths, so each input is written to one private file.
 */
#ifndef SP_FUZZ_COMMON_H
#define SP_FUZZ_COMMON_H
#define _POSIX_C_SOURCE 200809L
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* A fresh private folder for this process (made once). */
static inline const char *fuzz_dir(void)
{
    static char dir[64];
    if (!dir[0]) {
        const char *t = "/tmp/sp-fuzz-XXXXXX";
        memcpy(dir, t, strlen(t) + 1);
        if (!mkdtemp(dir))
            abort();
    }
    return dir;
}

/* Write data to path (overwriting); aborts on failure (not an input bug). */
static inline void fuzz_write(const char *path, const uint8_t *data, size_t size)
{
    FILE *f = fopen(path, "wb");
    if (!f || (size && fwrite(data, 1, size, f) != size) || fclose(f) != 0)
        abort();
}

static inline char *fuzz_path(const char *name)
{
    const char *d = fuzz_dir();
    char *p = malloc(strlen(d) + strlen(name) + 2);
    if (!p)
        abort();
    sprintf(p, "%s/%s", d, name);
    return p;
}
#endif
