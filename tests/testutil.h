/* testutil.h - small helpers shared by the cmocka tests. */
#ifndef SP_TESTUTIL_H
#define SP_TESTUTIL_H
#include <stddef.h>
#include <stdint.h>

#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"

/* A fresh empty directory under /tmp (owned string); removed by tu_rmtree. */
char *tu_mkdtemp(void);
/* Remove a directory tree (rm -rf). */
void tu_rmtree(const char *dir);
/* Read a whole file, NUL-terminated (owned), NULL when unreadable. */
char *tu_read(const char *path, size_t *len);
/* Write a file (creating parents is the caller's job). 0 on success. */
int tu_write(const char *path, const char *text);
/* Run a shell command; returns its exit status (or -1).  When out is not
 * NULL, its standard output and error are captured into *out (owned). */
int tu_run(const char *command, char **out);
/* Copy a directory tree (cp -R src dst). 0 on success. */
int tu_copytree(const char *src, const char *dst);
/* Path of a source file: SP_SOURCE_DIR "/" rel (owned). */
char *tu_src(const char *rel);

/* ---- databases, scenarios and frames in a temporary folder ----
 * These use cmocka's assertions: a failure fails the running test. */

/* Write dir/rel (its folders created): the text, or printf's fmt. */
void tu_put(const char *dir, const char *rel, const char *text);
void tu_putf(const char *dir, const char *rel, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* Write dir/rel as a w x h float RGB OpenEXR (rgb: interleaved, rows top
 * first). */
void tu_put_exr(const char *dir, const char *rel, int w, int h, const float *rgb);

/* A database folder opened for a group of tests. */
typedef struct tu_ctx {
    char *dir;             /* the folder (owned, removed by tu_ctx_close) */
    sp_database *db;
    sp_diagnostics *diag;
} tu_ctx;
/* cmocka setup: open dir (owned; a folder of tu_mkdtemp) as *state, a
 * tu_ctx; -1 after printing the diagnostics. */
int tu_ctx_open(void **state, char *dir);
/* cmocka teardown of tu_ctx_open. */
int tu_ctx_close(void **state);
/* Sample `index` of a scenario given as XML text (written to
 * DIR/scenario.xml): the scene description XML (owned). */
char *tu_scene_of(tu_ctx *c, const char *scenario_xml, uint64_t index);
/* A renderer on db with `threads` threads and the default options
 * otherwise (the test fails when it cannot be made).  Owned. */
sp_renderer *tu_renderer(sp_database *db, uint32_t threads);
/* Scene `index` of a sampler (the test fails when it does not resolve).
 * Owned (sp_scene_free). */
sp_scene *tu_resolve(const sp_sampler *s, uint64_t index);
/* Load a scene description (named scene.xml) on r; the test fails (its
 * diagnostics printed) when it does not load.  The frame, owned. */
sp_frame *tu_load(tu_ctx *c, sp_renderer *r, const char *scene_xml);
/* Load and render a scene description: the frame (*r_out its renderer,
 * both owned); spp 0 keeps the scene's own. */
sp_frame *tu_render(tu_ctx *c, const char *scene_xml, uint32_t threads, uint32_t spp,
                    sp_renderer **r_out);
/* Open a database folder; the test fails (diagnostics printed) when it
 * does not open.  Owned. */
sp_database *tu_open_db(const char *dir);
/* Load the scenario at SP_SOURCE_DIR/rel; the test fails (diagnostics
 * printed) when it does not load.  Owned. */
sp_scenario *tu_load_scenario(const char *rel);

/* The oracle of an anisotropic GGX reflection without Fresnel (Cycles'
 * separable Smith G1(wo) G1(wi)): D(h) G1(wo) G1(wi) / (4 wo.z) for local
 * unit directions wo, wi (z the normal, x the tangent of alpha ax). */
double tu_ggx_aniso_reflect(const double wo[3], const double wi[3], double ax, double ay);

/* The area of the intersection of two convex polygons, counter-clockwise
 * (x y pairs, at most 64 corners): a clipped by every edge of b. */
double tu_convex_overlap(const double *a, size_t na, const double *b, size_t nb);

/* ---- meshes (render/mesh.h) for the tests of the mesh steps ---- */
struct sp__mesh;
/* Zeroed arrays for nv vertices (normals, uvs when asked) and nt
 * triangles of slot 0; bytes 1000. */
void tu_mesh_alloc(struct sp__mesh *m, uint32_t nv, uint32_t nt, int normals, int uvs);
/* A wavy height field of n x n quads, vertices shared.  mirror: u = |2x - 1|
 * (the left half's UV triangles flipped); split: the middle column's
 * vertices duplicated (a seam at the same positions, the copies' x -0),
 * the right half naming the copies. */
void tu_mesh_grid(struct sp__mesh *m, uint32_t n, int mirror, int split);
/* A soup of nv vertices on a few coordinate values (unrelated vertices
 * share positions, many triangles are degenerate) and nt random triangles;
 * some zero normals, -0, NaN uvs and huge z (3e38). */
void tu_mesh_soup(struct sp__mesh *m, uint32_t nv, uint32_t nt, int normals, uint64_t seed);
/* fn on every .spm of the folder SP_SOURCE_DIR/rel, loaded (what: its
 * path; the mesh is freed after); the count of meshes. */
int tu_each_spm(const char *rel, void (*fn)(struct sp__mesh *m, const char *what));
#endif
