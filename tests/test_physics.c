/*
 * test_physics.c - exact mesh collisions and settling with ODE
 * (docs/format-scenario.md#mesh-collisions, #settling), on the fixture
 * database tests/fixtures/physics_db and the scenarios of
 * tests/fixtures/scenarios/physics:
 *   - the triangle distance against a dense sampling of both triangles;
 *   - two L-shaped prisms nested corner in corner (boxes overlap, meshes do
 *     not): placed with collide="mesh", refused with collide="box";
 *   - 10 000 samples of up to six L prisms turned about z with
 *     collide="mesh": no two intersect (oracle: the L footprints as two
 *     rectangles each, clipped against each other; every prism stands on
 *     the ground with a vertical axis, so this is exact), and some pairs
 *     were accepted whose boxes overlap;
 *   - cubes dropped from above, turned any way, come to rest on the ground
 *     (lowest vertex within 1 cm of z = 0, the record says at rest);
 *   - two cubes dropped on a slab stack without interpenetrating;
 *   - a cube and a brick tipped on an edge fall flat;
 *   - the same sample gives byte-identical scenes, from two samplers and
 *     from two threads resolving at once;
 *   - a bad settle_time is reported with file:line and exit 2.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/collide_mesh.h"
#include "dataset/sampler_internal.h"
#include "dataset/sampler_place.h"
#include "synthpipe/database.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "testutil.h"

static char *g_dir;
static sp_database *g_db;

static int setup(void **state)
{
    (void)state;
    g_dir = tu_src("tests/fixtures/physics_db");
    g_db = tu_open_db(g_dir);
    return g_db ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    sp_database_free(g_db);
    free(g_dir);
    sp__xml_cleanup();
    return 0;
}

static sp_scenario *load(const char *name)
{
    char rel[256];
    snprintf(rel, sizeof rel, "tests/fixtures/scenarios/physics/%s", name);
    return tu_load_scenario(rel);
}

static sp_sampler *bind(const sp_scenario *sc)
{
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_sampler_options opt = SP_SAMPLER_OPTIONS_DEFAULT;
    sp_sampler *s = NULL;
    sp_status st = sp_sampler_new(sc, g_db, &opt, d, &s);
    sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    sp_diagnostics_free(d);
    return s;
}

static uint64_t g_rng = 0x9e3779b97f4a7c15ull;
static double rnd(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 7;
    g_rng ^= g_rng << 17;
    return (double)(g_rng >> 11) / 9007199254740992.0;
}

/* --- triangle distance against sampling -------------------------------------- */

static void tri_point(const double t[3][3], double u, double v, double p[3])
{
    if (u + v > 1) {
        u = 1 - u;
        v = 1 - v;
    }
    for (int i = 0; i < 3; i++)
        p[i] = t[0][i] + u * (t[1][i] - t[0][i]) + v * (t[2][i] - t[0][i]);
}

static void test_tri_distance(void **state)
{
    (void)state;
    int crossing = 0;
    for (int trial = 0; trial < 200; trial++) {
        double a[3][3], b[3][3];
        double off = trial % 4 == 0 ? 0 : 0.6 * rnd();
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 3; i++) {
                a[k][i] = rnd();
                b[k][i] = rnd() + (i == 2 ? off : 0);
            }
        double d = sp__tri_tri_distance(a, b);
        /* the oracle: both triangles sampled on a barycentric grid, and each
         * sample's exact distance to the other triangle's plane-clamped
         * closest point found by a finer grid */
        const int N = 60;
        double best = INFINITY;
        for (int i = 0; i <= N; i++)
            for (int j = 0; i + j <= N; j++) {
                double p[3];
                tri_point(a, (double)i / N, (double)j / N, p);
                for (int k = 0; k <= N; k++)
                    for (int l = 0; k + l <= N; l++) {
                        double q[3];
                        tri_point(b, (double)k / N, (double)l / N, q);
                        double dd = hypot(hypot(p[0] - q[0], p[1] - q[1]), p[2] - q[2]);
                        if (dd < best)
                            best = dd;
                    }
            }
        /* the sampled minimum is an upper bound within the grid spacing */
        double h = 0;
        for (int k = 0; k < 3; k++)
            for (int e = 0; e < 2; e++) {
                const double(*t)[3] = e ? b : a;
                double len = hypot(hypot(t[(k + 1) % 3][0] - t[k][0], t[(k + 1) % 3][1] - t[k][1]),
                                   t[(k + 1) % 3][2] - t[k][2]);
                h = fmax(h, len / N);
            }
        if (!(d <= best + 1e-12 && d >= best - 2 * h))
            fail_msg("trial %d: distance %.9g, sampled %.9g (spacing %.3g)", trial, d, best, h);
        crossing += d == 0;
        /* crossing agrees with distance 0 */
        assert_int_equal(sp__tri_tri_cross(a, b), d == 0);
    }
    assert_true(crossing > 10);
    assert_true(crossing < 190);
}

/* --- nested L prisms -------------------------------------------------------- */

static size_t placed_of(const char *name)
{
    sp_scenario *sc = load(name);
    sp_sampler *s = bind(sc);
    sp_scene *scene = NULL;
    assert_int_equal(sp_sampler_resolve(s, 0, &scene), SP_OK);
    size_t placed = scene->place->placed;
    assert_int_equal(scene->place->requested, 1);
    sp_scene_free(scene);
    sp_sampler_free(s);
    sp_scenario_free(sc);
    return placed;
}

static void test_ells_nested(void **state)
{
    (void)state;
    assert_int_equal(placed_of("ells_mesh.xml"), 1);
    assert_int_equal(placed_of("ells_box.xml"), 0);
}

/* The L footprint of an ell under m: two rectangles, ccw. */
static void ell_rects(const double m[16], double r[2][8])
{
    static const double local[2][8] = {{0, 0, 0.6, 0, 0.6, 0.2, 0, 0.2},
                                       {0, 0.2, 0.2, 0.2, 0.2, 0.6, 0, 0.6}};
    for (int k = 0; k < 2; k++)
        for (int v = 0; v < 4; v++) {
            double x = local[k][2 * v], y = local[k][2 * v + 1];
            r[k][2 * v] = m[0] * x + m[1] * y + m[3];
            r[k][2 * v + 1] = m[4] * x + m[5] * y + m[7];
        }
}

static void test_ells_crowd(void **state)
{
    (void)state;
    sp_scenario *sc = load("ells_crowd.xml");
    sp_sampler *s = bind(sc);
    assert_int_equal(sp_sampler_count(s), 10000);
    size_t n = sc->object_count, close_pairs = 0, placed_total = 0;
    for (uint64_t i = 0; i < 10000; i++) {
        sp_scene *scene = NULL;
        assert_int_equal(sp_sampler_resolve(s, i, &scene), SP_OK);
        const sp__scene_place *pl = scene->place;
        placed_total += pl->placed;
        for (size_t a = 0; a < n; a++) {
            if (!pl->present[a])
                continue;
            const double *ma = scene->objects[a].matrix;
            assert_true(fabs(ma[11]) < 1e-12 && fabs(ma[10] - 1) < 1e-12);
            double ra[2][8];
            ell_rects(ma, ra);
            for (size_t b = 0; b < a; b++) {
                if (!pl->present[b])
                    continue;
                double rb[2][8];
                ell_rects(scene->objects[b].matrix, rb);
                double area = 0;
                for (int k = 0; k < 2; k++)
                    for (int l = 0; l < 2; l++)
                        area += tu_convex_overlap(ra[k], 4, rb[l], 4);
                if (area > 1e-9)
                    fail_msg("sample %llu: ells %zu and %zu intersect (%g m^2)",
                             (unsigned long long)i, b + 1, a + 1, area);
                sp__box ba, bb;
                sp__box_from_bounds(pl->items[a].lo, pl->items[a].hi, ma, &ba);
                sp__box_from_bounds(pl->items[b].lo, pl->items[b].hi, scene->objects[b].matrix,
                                    &bb);
                close_pairs += (size_t)sp__box_overlap(&ba, &bb, 0);
            }
        }
        sp_scene_free(scene);
    }
    /* mesh tests let in pairs the boxes would have refused */
    assert_true(close_pairs > 1000);
    assert_true(placed_total > 30000);
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

/* --- settling ------------------------------------------------------------------- */

/* The world positions of the corners of an object's bounds (every model of
 * the fixture is a box, so they are its vertices). */
static void corners(const sp__place_item *it, const double m[16], double c[8][3])
{
    for (int k = 0; k < 8; k++) {
        double p[3] = {(k & 1) ? it->hi[0] : it->lo[0], (k & 2) ? it->hi[1] : it->lo[1],
                       (k & 4) ? it->hi[2] : it->lo[2]};
        for (int i = 0; i < 3; i++)
            c[k][i] = m[4 * i] * p[0] + m[4 * i + 1] * p[1] + m[4 * i + 2] * p[2] + m[4 * i + 3];
    }
}

static double lowest(const sp__place_item *it, const double m[16])
{
    double c[8][3], z = INFINITY;
    corners(it, m, c);
    for (int k = 0; k < 8; k++)
        z = fmin(z, c[k][2]);
    return z;
}

/* The largest angle (degrees) between a local axis of m and the nearest of
 * +-z: 0 when the box lies flat on a face. */
static double tilt(const double m[16])
{
    double best = 0;
    for (int j = 0; j < 3; j++) {
        double v[3] = {m[j], m[4 + j], m[8 + j]};
        double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        best = fmax(best, fabs(v[2]) / len);
    }
    return acos(fmin(1, best)) * (180 / 3.14159265358979323846);
}

static void test_drop(void **state)
{
    (void)state;
    sp_scenario *sc = load("drop.xml");
    sp_sampler *s = bind(sc);
    size_t bodies = 0, lone = 0;
    for (uint64_t i = 0; i < 64; i++) {
        sp_scene *scene = NULL;
        assert_int_equal(sp_sampler_resolve(s, i, &scene), SP_OK);
        const sp__scene_place *pl = scene->place;
        assert_true(pl->settled);
        assert_true(pl->settle_resting);
        assert_true(pl->settle_speed < 0.01);
        assert_int_equal(pl->settle_bodies, pl->placed);
        for (size_t a = 0; a < sc->object_count; a++) {
            if (!pl->present[a])
                continue;
            bodies++;
            const double *m = scene->objects[a].matrix;
            double z = lowest(&pl->items[a], m);
            if (fabs(z) > 0.01)
                fail_msg("sample %llu: cube %zu: lowest point at z = %g", (unsigned long long)i,
                         a + 1, z);
            /* alone (not leaning on another cube) it lies on a face */
            sp__box ba;
            sp__box_from_bounds(pl->items[a].lo, pl->items[a].hi, m, &ba);
            int alone = 1;
            for (size_t b = 0; b < sc->object_count; b++) {
                if (b == a || !pl->present[b])
                    continue;
                sp__box bb;
                sp__box_from_bounds(pl->items[b].lo, pl->items[b].hi, scene->objects[b].matrix,
                                    &bb);
                alone &= !sp__box_overlap(&ba, &bb, 0.01);
            }
            lone += (size_t)alone;
            if (alone && tilt(m) > 2)
                fail_msg("sample %llu: cube %zu does not lie on a face (%g degrees)",
                         (unsigned long long)i, a + 1, tilt(m));
        }
        sp_scene_free(scene);
    }
    assert_true(bodies > 64);
    assert_true(lone > 64);
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

/* 1 when a corner of box a is inside box b shrunk by tol. */
static int corner_inside(const sp__place_item *ia, const double ma[16], const sp__place_item *ib,
                         const double mb[16], double tol)
{
    double c[8][3];
    corners(ia, ma, c);
    sp__box bb;
    sp__box_from_bounds(ib->lo, ib->hi, mb, &bb);
    for (int k = 0; k < 8; k++) {
        int in = 1;
        for (int j = 0; j < 3 && in; j++) {
            double d = (c[k][0] - bb.c[0]) * bb.axis[j][0] + (c[k][1] - bb.c[1]) * bb.axis[j][1] +
                       (c[k][2] - bb.c[2]) * bb.axis[j][2];
            in = fabs(d) < bb.e[j] - tol;
        }
        if (in)
            return 1;
    }
    return 0;
}

static void test_stack(void **state)
{
    (void)state;
    sp_scenario *sc = load("stack.xml");
    sp_sampler *s = bind(sc);
    for (uint64_t i = 0; i < 16; i++) {
        sp_scene *scene = NULL;
        assert_int_equal(sp_sampler_resolve(s, i, &scene), SP_OK);
        const sp__scene_place *pl = scene->place;
        assert_int_equal(pl->placed, 3);
        assert_int_equal(pl->settle_bodies, 3);
        /* triangle mesh on triangle mesh keeps a residual jitter in ODE
         * (docs/format-scenario.md#settling): the record says so */
        assert_int_equal(pl->settle_resting, pl->settle_speed < 0.01);
        assert_true(pl->settle_speed < 0.5);
        const sp__place_item *it = pl->items;
        const double *m[3] = {scene->objects[0].matrix, scene->objects[1].matrix,
                              scene->objects[2].matrix};
        /* slab on the ground, low on the slab, high on low */
        double z0 = lowest(&it[0], m[0]), z1 = lowest(&it[1], m[1]), z2 = lowest(&it[2], m[2]);
        if (fabs(z0) > 0.01 || fabs(z1 - 0.1) > 0.01 || fabs(z2 - 0.4) > 0.01)
            fail_msg("sample %llu: lowest points %g %g %g, not 0 0.1 0.4",
                     (unsigned long long)i, z0, z1, z2);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                if (a != b && corner_inside(&it[a], m[a], &it[b], m[b], 0.003))
                    fail_msg("sample %llu: %s reaches 3 mm into %s", (unsigned long long)i,
                             sc->objects[a].name, sc->objects[b].name);
        sp_scene_free(scene);
    }
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

static void test_tip(void **state)
{
    (void)state;
    sp_scenario *sc = load("tip.xml");
    sp_sampler *s = bind(sc);
    for (uint64_t i = 0; i < 16; i++) {
        sp_scene *scene = NULL;
        assert_int_equal(sp_sampler_resolve(s, i, &scene), SP_OK);
        const sp__scene_place *pl = scene->place;
        assert_true(pl->settle_resting);
        for (size_t a = 0; a < 2; a++) {
            /* placed on an edge (its lowest corner on the ground, tipped) ... */
            int roll = sc->objects[a].field[SP__OBJ_ROLL];
            double placed_tilt = fabs(scene->values[roll].value);
            placed_tilt = fmin(fmod(placed_tilt, 90), 90 - fmod(placed_tilt, 90));
            assert_true(placed_tilt >= 5 - 1e-9);
            /* ... lies flat on a face */
            const double *m = scene->objects[a].matrix;
            double t = tilt(m), z = lowest(&pl->items[a], m);
            if (t > 1 || fabs(z) > 0.01)
                fail_msg("sample %llu: %s tilted %g degrees, lowest point %g",
                         (unsigned long long)i, sc->objects[a].name, t, z);
        }
        sp_scene_free(scene);
    }
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

/* --- determinism ---------------------------------------------------------------- */

static char *scene_xml(sp_sampler *s, uint64_t i)
{
    sp_scene *scene = NULL;
    if (sp_sampler_resolve(s, i, &scene) != SP_OK)
        return NULL;
    const char *xml;
    size_t len;
    char *copy = NULL;
    if (sp_scene_xml(scene, &xml, &len) == SP_OK && (copy = malloc(len + 1))) {
        memcpy(copy, xml, len);
        copy[len] = 0;
    }
    sp_scene_free(scene);
    return copy;
}

typedef struct job {
    sp_sampler *s;
    uint64_t first, count;
    char **out;
} job;

static void *run_job(void *arg)
{
    job *j = arg;
    for (uint64_t i = 0; i < j->count; i++)
        j->out[i] = scene_xml(j->s, j->first + i);
    return NULL;
}

static void test_deterministic(void **state)
{
    (void)state;
    const char *files[] = {"drop.xml", "stack.xml"};
    for (int f = 0; f < 2; f++) {
        sp_scenario *a = load(files[f]), *b = load(files[f]);
        sp_sampler *sa = bind(a), *sb = bind(b);
        enum { N = 16 };
        char *seq[N], *par[N];
        for (uint64_t i = 0; i < N; i++)
            seq[i] = scene_xml(sa, i);
        /* two threads on one sampler, resolving at the same time, in the
         * other order of samples */
        job j0 = {sb, 0, N / 2, par}, j1 = {sb, N / 2, N / 2, par + N / 2};
        pthread_t t0, t1;
        assert_int_equal(pthread_create(&t0, NULL, run_job, &j1), 0);
        assert_int_equal(pthread_create(&t1, NULL, run_job, &j0), 0);
        pthread_join(t0, NULL);
        pthread_join(t1, NULL);
        for (uint64_t i = 0; i < N; i++) {
            assert_non_null(seq[i]);
            assert_non_null(par[i]);
            assert_non_null(strstr(seq[i], "<settle engine=\"ode\""));
            assert_string_equal(seq[i], par[i]);
            char *again = scene_xml(sa, i);
            assert_string_equal(seq[i], again);
            free(again);
            free(seq[i]);
            free(par[i]);
        }
        sp_sampler_free(sa);
        sp_sampler_free(sb);
        sp_scenario_free(a);
        sp_scenario_free(b);
    }
}

/* --- bad input ------------------------------------------------------------------ */

static void test_bad_input(void **state)
{
    (void)state;
    char *path = tu_src("tests/fixtures/scenarios/physics/bad_settle_time.xml");
    char *cmd = sp__asprintf("'%s' check --db '%s' --scenario '%s'", SP_CLI_PATH, g_dir, path);
    char *out = NULL;
    int rc = tu_run(cmd, &out);
    char *want = sp__asprintf("%s:%d: cube: <place settle_time>: give 0 to 60 seconds (more "
                              "than 0)", path, 13);
    if (rc != 2 || !strstr(out, want))
        fail_msg("exit %d, expected 2 and '%s' in:\n%s", rc, want, out);
    free(want);
    free(out);
    free(cmd);
    free(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tri_distance), cmocka_unit_test(test_ells_nested),
        cmocka_unit_test(test_ells_crowd),   cmocka_unit_test(test_drop),
        cmocka_unit_test(test_stack),        cmocka_unit_test(test_tip),
        cmocka_unit_test(test_deterministic), cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
