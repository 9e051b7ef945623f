/* testutil.c - see testutil.h */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "base/internal.h"
#include "io/exr.h"
#include "render/mesh.h"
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

sp_scene *tu_resolve(const sp_sampler *s, uint64_t index)
{
    sp_scene *scene = NULL;
    assert_int_equal(sp_sampler_resolve(s, index, &scene), SP_OK);
    return scene;
}

sp_renderer *tu_renderer(sp_database *db, uint32_t threads)
{
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    opt.threads = threads;
    sp_renderer *r = NULL;
    assert_int_equal(sp_renderer_new(db, &opt, &r), SP_OK);
    return r;
}

sp_frame *tu_load(tu_ctx *c, sp_renderer *r, const char *scene_xml)
{
    sp_frame *f = NULL;
    sp_diagnostics_clear(c->diag);
    if (sp_frame_load_memory(r, scene_xml, strlen(scene_xml), "scene.xml", c->diag, &f) !=
        SP_OK) {
        sp_diagnostics_print(c->diag, stderr);
        fail();
    }
    return f;
}

sp_frame *tu_render(tu_ctx *c, const char *scene_xml, uint32_t threads, uint32_t spp,
                    sp_renderer **r_out)
{
    sp_renderer *r = tu_renderer(c->db, threads);
    sp_frame *f = tu_load(c, r, scene_xml);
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

/* ---- meshes ---- */

void tu_mesh_alloc(sp__mesh *m, uint32_t nv, uint32_t nt, int normals, int uvs)
{
    memset(m, 0, sizeof *m);
    m->vertex_count = nv;
    m->triangle_count = nt;
    m->slot_count = 1;
    m->positions = calloc(3 * (size_t)nv + 1, sizeof(float));
    m->normals = normals ? calloc(3 * (size_t)nv, sizeof(float)) : NULL;
    m->uvs = uvs ? calloc(2 * (size_t)nv, sizeof(float)) : NULL;
    m->indices = calloc(3 * (size_t)nt, sizeof(uint32_t));
    m->slots = calloc(nt, sizeof(uint16_t));
    assert_non_null(m->positions);
    assert_true(!normals || m->normals);
    assert_true(!uvs || m->uvs);
    assert_non_null(m->indices);
    assert_non_null(m->slots);
    m->bytes = 1000; /* what the caller holds already; only the increase is checked */
}

/* A wavy height field of n x n quads, vertices shared.  mirror: u = |2x - 1|
 * (the left half's UV triangles flipped: the seam's vertices belong to both
 * orientations); split: the middle column's vertices duplicated (a seam of
 * vertices at the same position, as an exporter writes UV seams), the right
 * half naming the copies. */
void tu_mesh_grid(sp__mesh *m, uint32_t n, int mirror, int split)
{
    uint32_t row = n + 1, nv = row * row + (split ? row : 0);
    tu_mesh_alloc(m, nv, 2 * n * n, 1, 1);
    for (uint32_t j = 0; j <= n; j++)
        for (uint32_t i = 0; i <= n; i++) {
            size_t v = (size_t)j * row + i;
            float x = (float)i / n, y = (float)j / n;
            float dzx = 0.6f * cosf(12.0f * x) * cosf(9.0f * y);
            float dzy = -0.45f * sinf(12.0f * x) * sinf(9.0f * y);
            float l = sqrtf(1 + dzx * dzx + dzy * dzy);
            float *p = m->positions + 3 * v, *nn = m->normals + 3 * v, *uv = m->uvs + 2 * v;
            p[0] = x - 0.5f; /* the middle column is at x = 0: some -0 products */
            p[1] = y;
            p[2] = 0.05f * sinf(12.0f * x) * cosf(9.0f * y);
            nn[0] = -dzx / l;
            nn[1] = -dzy / l;
            nn[2] = 1 / l;
            uv[0] = mirror ? fabsf(2 * x - 1) : 2 * x;
            uv[1] = 2 * y;
        }
    if (split)
        for (uint32_t j = 0; j <= n; j++) {
            size_t from = (size_t)j * row + n / 2, to = (size_t)row * row + j;
            memcpy(m->positions + 3 * to, m->positions + 3 * from, 3 * sizeof(float));
            memcpy(m->normals + 3 * to, m->normals + 3 * from, 3 * sizeof(float));
            memcpy(m->uvs + 2 * to, m->uvs + 2 * from, 2 * sizeof(float));
            m->positions[3 * to] = -0.0f; /* -0 where the original has +0: they weld */
        }
    size_t t = 0;
    for (uint32_t j = 0; j < n; j++)
        for (uint32_t i = 0; i < n; i++) {
            uint32_t a = j * row + i, b = a + 1, c = a + row + 1, d = a + row;
            if (split && i == n / 2) { /* the right half's quads name the copies */
                a = row * row + j;
                d = row * row + j + 1;
            }
            uint32_t q[6] = {a, b, c, a, c, d};
            memcpy(m->indices + 3 * t, q, sizeof q);
            t += 2;
        }
}

static uint64_t rng_state;
static uint32_t mesh_rnd(uint32_t n)
{
    rng_state = rng_state * 6364136223846793005u + 1442695040888963407u;
    return (uint32_t)((rng_state >> 33) % n);
}

/* A soup: vertices with coordinates from a few values (so that unrelated
 * vertices have the same keys and weld, and many triangles are degenerate),
 * random triangles (some naming a vertex twice), some zero normals (flat
 * triangles: the face normal is the key's), -0, NaN and huge values. */
void tu_mesh_soup(sp__mesh *m, uint32_t nv, uint32_t nt, int normals, uint64_t seed)
{
    static const float vals[] = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, 2.0f, 0.25f, 1e-30f};
    tu_mesh_alloc(m, nv, nt, normals, 1);
    rng_state = seed;
    for (uint32_t v = 0; v < nv; v++) {
        for (int k = 0; k < 3; k++)
            m->positions[3 * (size_t)v + k] = vals[mesh_rnd(8)];
        for (int k = 0; k < 2; k++)
            m->uvs[2 * (size_t)v + k] = vals[mesh_rnd(6)];
        if (normals && mesh_rnd(5) != 0) {
            float nx = (float)mesh_rnd(3) - 1, ny = (float)mesh_rnd(3) - 1, nz = 1;
            float l = sqrtf(nx * nx + ny * ny + nz * nz);
            m->normals[3 * (size_t)v] = nx / l;
            m->normals[3 * (size_t)v + 1] = ny / l;
            m->normals[3 * (size_t)v + 2] = nz / l;
        }
        if (mesh_rnd(97) == 0)
            m->uvs[2 * (size_t)v] = NAN;
        if (mesh_rnd(89) == 0)
            m->positions[3 * (size_t)v + 2] = 3e38f; /* the UV tangent's length overflows */
    }
    for (uint32_t t = 0; t < nt; t++)
        for (int k = 0; k < 3; k++)
            m->indices[3 * (size_t)t + k] = mesh_rnd(nv);
}

int tu_each_spm(const char *rel, void (*fn)(sp__mesh *m, const char *what))
{
    char *dir = tu_src(rel);
    DIR *d = opendir(dir);
    assert_non_null(d);
    int count = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".spm") != 0)
            continue;
        char *path = sp__path_join(dir, e->d_name);
        assert_non_null(path);
        sp__mesh m;
        char *err = NULL;
        assert_int_equal(sp__mesh_load(path, UINT32_MAX, &m, &err), SP_OK);
        fn(&m, path);
        sp__mesh_free(&m);
        free(path);
        count++;
    }
    closedir(d);
    free(dir);
    return count;
}

double tu_ggx_aniso_reflect(const double wo[3], const double wi[3], double ax, double ay)
{
    double h[3] = {wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]};
    double hl = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    for (int c = 0; c < 3; c++)
        h[c] /= hl;
    double t = (h[0] / ax) * (h[0] / ax) + (h[1] / ay) * (h[1] / ay) + h[2] * h[2];
    double D = 1.0 / (3.14159265358979323846 * ax * ay * t * t), G1[2];
    const double *w[2] = {wo, wi};
    for (int s = 0; s < 2; s++) {
        double a2t2 = (ax * ax * w[s][0] * w[s][0] + ay * ay * w[s][1] * w[s][1]) /
                      (w[s][2] * w[s][2]);
        G1[s] = 2.0 / (1.0 + sqrt(1.0 + a2t2));
    }
    return D * G1[0] * G1[1] / (4 * wo[2]);
}
