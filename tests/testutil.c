/* testutil.c - see testutil.h */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "base/internal.h"
#include "io/exr.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "testutil.h"

char *tu_mkdtemp(void)
{
    char tmpl[] = "/tmp/sp-test-XXXXXX";
    char *d = mkdtemp(tmpl);
    if (!d)
        return NULL;
    char *r = malloc(strlen(d) + 1);
    if (r)
        strcpy(r, d);
    return r;
}

static char *quoted(const char *s)
{
    size_t n = strlen(s);
    char *q = malloc(n * 4 + 3);
    if (!q)
        return NULL;
    char *w = q;
    *w++ = '\'';
    for (; *s; s++) {
        if (*s == '\'') {
            memcpy(w, "'\\''", 4);
            w += 4;
        } else {
            *w++ = *s;
        }
    }
    *w++ = '\'';
    *w = '\0';
    return q;
}

void tu_rmtree(const char *dir)
{
    if (!dir || strncmp(dir, "/tmp/", 5) != 0)
        return;
    char *q = quoted(dir);
    if (!q)
        return;
    char *cmd = malloc(strlen(q) + 16);
    if (cmd) {
        sprintf(cmd, "rm -rf %s", q);
        if (system(cmd) != 0)
            fprintf(stderr, "testutil: could not remove %s\n", dir);
        free(cmd);
    }
    free(q);
}

/* The rest of a stream, NUL-terminated (owned), NULL when out of memory. */
static char *read_stream(FILE *f, size_t *len)
{
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    size_t got;
    while (buf && (got = fread(buf + n, 1, cap - n - 1, f)) > 0) {
        n += got;
        if (cap - n - 1 == 0) {
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
    }
    if (buf)
        buf[n] = '\0';
    if (len)
        *len = n;
    return buf;
}

char *tu_read(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    char *buf = read_stream(f, len);
    fclose(f);
    return buf;
}

int tu_write(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    size_t n = strlen(text);
    int ok = fwrite(text, 1, n, f) == n;
    return (fclose(f) == 0 && ok) ? 0 : -1;
}

int tu_run(const char *command, char **out)
{
    char *cmd = malloc(strlen(command) + 8);
    if (!cmd)
        return -1;
    sprintf(cmd, "%s 2>&1", command);
    FILE *p = popen(cmd, "r");
    free(cmd);
    if (!p)
        return -1;
    char *buf = read_stream(p, NULL);
    int status = pclose(p);
    if (out)
        *out = buf;
    else
        free(buf);
    if (status == -1 || !WIFEXITED(status))
        return -1;
    return WEXITSTATUS(status);
}

int tu_copytree(const char *src, const char *dst)
{
    char *qs = quoted(src), *qd = quoted(dst);
    int rc = -1;
    if (qs && qd) {
        char *cmd = malloc(strlen(qs) + strlen(qd) + 16);
        if (cmd) {
            sprintf(cmd, "cp -R %s %s", qs, qd);
            rc = system(cmd) == 0 ? 0 : -1;
            free(cmd);
        }
    }
    free(qs);
    free(qd);
    return rc;
}

char *tu_src(const char *rel)
{
    const char *root = SP_SOURCE_DIR;
    char *r = malloc(strlen(root) + strlen(rel) + 2);
    if (r)
        sprintf(r, "%s/%s", root, rel);
    return r;
}

/* ---- databases, scenarios and frames in a temporary folder ---- */

/* dir/rel, its folder created. */
static void put_path(const char *dir, const char *rel, char *path, size_t cap)
{
    snprintf(path, cap, "%s/%s", dir, rel);
    char *slash = strrchr(path, '/');
    *slash = '\0';
    assert_int_equal(sp__mkdirs(path), SP_OK);
    *slash = '/';
}

void tu_putf(const char *dir, const char *rel, const char *fmt, ...)
{
    char path[1024];
    put_path(dir, rel, path, sizeof path);
    va_list ap;
    va_start(ap, fmt);
    char *text = sp__vasprintf(fmt, ap);
    va_end(ap);
    assert_non_null(text);
    assert_int_equal(tu_write(path, text), 0);
    free(text);
}

void tu_put(const char *dir, const char *rel, const char *text)
{
    tu_putf(dir, rel, "%s", text);
}

void tu_put_exr(const char *dir, const char *rel, int w, int h, const float *rgb)
{
    char path[1024];
    put_path(dir, rel, path, sizeof path);
    const sp__exr_channel ch[] = {{"R", SP__EXR_FLOAT, rgb + 0, 12, (size_t)12 * (size_t)w},
                                  {"G", SP__EXR_FLOAT, rgb + 1, 12, (size_t)12 * (size_t)w},
                                  {"B", SP__EXR_FLOAT, rgb + 2, 12, (size_t)12 * (size_t)w}};
    sp__exr_options opt = SP__EXR_OPTIONS_DEFAULT;
    char *err = NULL;
    assert_int_equal(sp__exr_write(path, w, h, ch, 3, &opt, &err), SP_OK);
    free(err);
}

int tu_ctx_open(void **state, char *dir)
{
    tu_ctx *c = calloc(1, sizeof *c);
    if (!c)
        return -1;
    c->dir = dir;
    *state = c;
    sp_diagnostics_new(&c->diag);
    if (sp_database_open(c->dir, c->diag, &c->db) != SP_OK) {
        sp_diagnostics_print(c->diag, stderr);
        return -1;
    }
    return 0;
}

int tu_ctx_close(void **state)
{
    tu_ctx *c = *state;
    if (!c)
        return 0;
    sp_database_free(c->db);
    sp_diagnostics_free(c->diag);
    tu_rmtree(c->dir);
    free(c->dir);
    free(c);
    return 0;
}

char *tu_scene_of(tu_ctx *c, const char *scenario_xml, uint64_t index)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/scenario.xml", c->dir);
    assert_int_equal(tu_write(path, scenario_xml), 0);
    sp_scenario *sc;
    sp_sampler *s;
    sp_diagnostics_clear(c->diag);
    if (sp_scenario_load(path, c->diag, &sc) != SP_OK ||
        sp_sampler_new(sc, c->db, NULL, c->diag, &s) != SP_OK) {
        sp_diagnostics_print(c->diag, stderr);
        fail();
    }
    sp_scene *scene;
    assert_int_equal(sp_sampler_resolve(s, index, &scene), SP_OK);
    const char *xml;
    size_t len;
    assert_int_equal(sp_scene_xml(scene, &xml, &len), SP_OK);
    char *copy = sp__strdup(xml);
    sp_scene_free(scene);
    sp_sampler_free(s);
    sp_scenario_free(sc);
    return copy;
}

sp_frame *tu_render(tu_ctx *c, const char *scene_xml, uint32_t threads, uint32_t spp,
                    sp_renderer **r_out)
{
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    opt.threads = threads;
    sp_renderer *r;
    assert_int_equal(sp_renderer_new(c->db, &opt, &r), SP_OK);
    sp_frame *f = NULL;
    sp_diagnostics_clear(c->diag);
    if (sp_frame_load_memory(r, scene_xml, strlen(scene_xml), "scene.xml", c->diag, &f) !=
        SP_OK) {
        sp_diagnostics_print(c->diag, stderr);
        fail();
    }
    if (spp) {
        sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
        fs.spp = spp;
        assert_int_equal(sp_frame_configure(f, &fs), SP_OK);
    }
    assert_int_equal(sp_frame_render(f, 0, NULL, NULL), SP_OK);
    *r_out = r;
    return f;
}

/* ---- oracles shared by tests ---- */

double tu_convex_overlap(const double *a, size_t na, const double *b, size_t nb)
{
    enum { MAX = 64 };
    double buf[2][2 * MAX];
    size_t n = na < MAX ? na : MAX;
    memcpy(buf[0], a, 2 * n * sizeof(double));
    int from = 0;
    for (size_t e = 0; e < nb && n > 0; e++) {
        const double *p0 = &b[2 * e], *p1 = &b[2 * ((e + 1) % nb)];
        const double *in = buf[from];
        double *out = buf[1 - from];
        size_t m = 0;
        for (size_t i = 0; i < n && m < MAX - 1; i++) {
            const double *p = &in[2 * i], *q = &in[2 * ((i + 1) % n)];
            double sp = (p1[0] - p0[0]) * (p[1] - p0[1]) - (p1[1] - p0[1]) * (p[0] - p0[0]);
            double sq = (p1[0] - p0[0]) * (q[1] - p0[1]) - (p1[1] - p0[1]) * (q[0] - p0[0]);
            if (sp >= 0) {
                out[2 * m] = p[0];
                out[2 * m + 1] = p[1];
                m++;
            }
            if ((sp >= 0) != (sq >= 0)) {
                double f = sp / (sp - sq);
                out[2 * m] = p[0] + f * (q[0] - p[0]);
                out[2 * m + 1] = p[1] + f * (q[1] - p[1]);
                m++;
            }
        }
        n = m;
        from = 1 - from;
    }
    if (n < 3)
        return 0;
    double area = 0;
    const double *c = buf[from];
    for (size_t i = 0; i < n; i++)
        area += c[2 * i] * c[2 * ((i + 1) % n) + 1] - c[2 * ((i + 1) % n)] * c[2 * i + 1];
    return 0.5 * area;
}

sp_database *tu_open_db(const char *dir)
{
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_database *db = NULL;
    sp_status st = sp_database_open(dir, d, &db);
    if (st != SP_OK)
        sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    sp_diagnostics_free(d);
    return db;
}

sp_scenario *tu_load_scenario(const char *rel)
{
    char *path = tu_src(rel);
    assert_non_null(path);
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_scenario *sc = NULL;
    sp_status st = sp_scenario_load(path, d, &sc);
    if (st != SP_OK)
        sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    sp_diagnostics_free(d);
    free(path);
    return sc;
}
