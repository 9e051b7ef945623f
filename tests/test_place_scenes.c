/*
 * test_place_scenes.c - counts, instances and placement end to end
 * (docs/format-scenario.md#counts-and-instances, #place): over the 10 000
 * samples of tests/fixtures/scenarios/place/crowd.xml no two objects
 * intersect (an oracle independent of the separating-axis test: the convex
 * hulls of the boxes' footprints clipped against each other, and their z
 * ranges; every box of the fixture has a vertical axis, so this is exact),
 * every instance is inside its region and rests on the ground or on its
 * support, counts and placements add up; the same sample gives
 * byte-identical scenes; a variant that changes only the count keeps every
 * other coordinate; bad input is reported with file:line and exit 2.
 *
 * Database: the bundled materials_db (its table declares its top as a
 * <support> surface).
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/sampler_internal.h"
#include "dataset/sampler_place.h"
#include "synthpipe/database.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "testutil.h"

static char *g_dir;       /* materials_db */
static sp_database *g_db;

static int setup(void **state)
{
    (void)state;
    g_dir = tu_src("materials_db");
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

static sp_sampler *bind(const sp_scenario *sc, const char *variant)
{
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_sampler_options opt = SP_SAMPLER_OPTIONS_DEFAULT;
    opt.variant = variant;
    sp_sampler *s = NULL;
    sp_status st = sp_sampler_new(sc, g_db, &opt, d, &s);
    sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    sp_diagnostics_free(d);
    return s;
}

/* --- the oracle ------------------------------------------------------------ */

typedef struct shape {
    double hull[16];   /* ccw convex hull of the footprint */
    size_t n;
    double z[2];
} shape;

static double cross(const double *o, const double *a, const double *b)
{
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

/* The box lo..hi under m, each half extent grown by g/2 in world units. */
static void shape_of(const double lo[3], const double hi[3], const double m[16], double g,
                     shape *s)
{
    double pts[8][2];
    s->z[0] = INFINITY;
    s->z[1] = -INFINITY;
    double sc = sqrt(m[0] * m[0] + m[4] * m[4] + m[8] * m[8]);
    for (int k = 0; k < 8; k++) {
        double p[3];
        for (int i = 0; i < 3; i++) {
            double c = 0.5 * (lo[i] + hi[i]), h = 0.5 * (hi[i] - lo[i]) + 0.5 * g / sc;
            p[i] = (k >> i & 1) ? c + h : c - h;
        }
        double w[3];
        for (int i = 0; i < 3; i++)
            w[i] = m[4 * i] * p[0] + m[4 * i + 1] * p[1] + m[4 * i + 2] * p[2] + m[4 * i + 3];
        pts[k][0] = w[0];
        pts[k][1] = w[1];
        s->z[0] = fmin(s->z[0], w[2]);
        s->z[1] = fmax(s->z[1], w[2]);
    }
    /* gift wrapping */
    int start = 0;
    for (int k = 1; k < 8; k++)
        if (pts[k][0] < pts[start][0] || (pts[k][0] == pts[start][0] && pts[k][1] < pts[start][1]))
            start = k;
    s->n = 0;
    int cur = start;
    do {
        s->hull[2 * s->n] = pts[cur][0];
        s->hull[2 * s->n + 1] = pts[cur][1];
        s->n++;
        int next = (cur + 1) % 8;
        for (int k = 0; k < 8; k++) {
            double c = cross(pts[cur], pts[next], pts[k]);
            double dn = hypot(pts[next][0] - pts[cur][0], pts[next][1] - pts[cur][1]);
            double dk = hypot(pts[k][0] - pts[cur][0], pts[k][1] - pts[cur][1]);
            if (c < -1e-12 || (fabs(c) <= 1e-12 && dk > dn))
                next = k;
        }
        cur = next;
    } while (cur != start && s->n < 8);
}

static double overlap_area(const shape *a, const shape *b)
{
    return tu_convex_overlap(a->hull, a->n, b->hull, b->n);
}

/* --- the regions of crowd.xml, written out again ----------------------------- */

static double seg_dist(const double p[2], double ax, double ay, double bx, double by)
{
    double dx = bx - ax, dy = by - ay;
    double u = ((p[0] - ax) * dx + (p[1] - ay) * dy) / (dx * dx + dy * dy);
    u = u < 0 ? 0 : (u > 1 ? 1 : u);
    return hypot(p[0] - ax - u * dx, p[1] - ay - u * dy);
}

static int in_region(const char *name, const double p[2])
{
    const double e = 1e-9;
    if (strcmp(name, "table") == 0)
        return p[0] >= -3 - e && p[0] <= 3 + e && p[1] >= -8 - e && p[1] <= -5 + e;
    if (strcmp(name, "car") == 0)
        return fmin(seg_dist(p, -12, -1.75, 0, -1.75), seg_dist(p, 0, -1.75, 8, 2)) <= 0.3 + e;
    if (strcmp(name, "crate") == 0) /* the L: [2,6]x[3,5] and [2,4]x[5,7] */
        return (p[0] >= 2 - e && p[0] <= 6 + e && p[1] >= 3 - e && p[1] <= 5 + e) ||
               (p[0] >= 2 - e && p[0] <= 4 + e && p[1] >= 5 - e && p[1] <= 7 + e);
    if (strcmp(name, "tire") == 0)
        return hypot(p[0] + 4, p[1] - 4) <= 1.5 + e;
    return 1;
}

static void test_no_intersection(void **state)
{
    (void)state;
    sp_scenario *sc = tu_load_scenario("tests/fixtures/scenarios/place/crowd.xml");
    sp_sampler *s = bind(sc, NULL);
    assert_int_equal(sp_sampler_count(s), 10000);
    size_t n = sc->object_count;
    shape *sh = calloc(n, sizeof *sh);
    assert_non_null(sh);
    size_t failures = 0, placed_total = 0, on_table = 0;
    for (uint64_t i = 0; i < 10000; i++) {
        sp_scene *scene = NULL;
        assert_int_equal(sp_sampler_resolve(s, i, &scene), SP_OK);
        const sp__scene_place *pl = scene->place;
        size_t requested = 0, placed = 0;
        for (size_t a = 0; a < n; a++) {
            const sp__object *o = &sc->objects[a];
            const sp__object *g = &sc->objects[o->first];
            double count = g->count_param >= 0 ? scene->values[g->count_param].value
                                               : (double)g->fixed_count;
            int want = (double)o->slot < count;
            assert_int_equal(pl->items[a].present, want);
            if (o->place && want) {
                requested++;
                placed += (size_t)pl->items[a].placed;
            }
            if (!pl->present[a])
                continue;
            const double *m = scene->objects[a].matrix;
            double gap = o->place ? o->place->spacing : 0;
            shape_of(pl->items[a].lo, pl->items[a].hi, m, gap, &sh[a]);
            double c[2] = {m[3], m[7]};
            if (o->place && !o->place->on_support && !in_region(o->name, c))
                fail_msg("sample %llu: %s instance %zu at (%g, %g) is outside its region",
                         (unsigned long long)i, o->name, a + 1, c[0], c[1]);
            if (o->place) {
                /* resting: the box's lowest point on the ground or the table top */
                double floor_z = 0;
                if (o->place->on_support) {
                    long t = pl->items[a].on;
                    assert_true(t >= 0 && pl->present[t]);
                    assert_string_equal(sc->objects[t].name, "table");
                    floor_z = scene->objects[t].matrix[11] + (double)0.385f;
                    /* inside the top's rectangle, in the table's frame */
                    const double *tm = scene->objects[t].matrix;
                    double dx = c[0] - tm[3], dy = c[1] - tm[7];
                    double lx = tm[0] * dx + tm[4] * dy, ly = tm[1] * dx + tm[5] * dy;
                    assert_true(fabs(lx) <= 0.6 + 1e-9 && fabs(ly) <= 0.4 + 1e-9);
                    on_table++;
                }
                shape tight;
                shape_of(pl->items[a].lo, pl->items[a].hi, m, 0, &tight);
                if (fabs(tight.z[0] - floor_z) > 1e-9)
                    fail_msg("sample %llu: %s instance %zu: lowest point at z = %.17g, not %g",
                             (unsigned long long)i, o->name, a + 1, tight.z[0], floor_z);
            }
        }
        assert_int_equal(pl->requested, requested);
        assert_int_equal(pl->placed, placed);
        failures += requested - placed;
        placed_total += placed;
        for (size_t a = 0; a < n; a++) {
            if (!pl->present[a])
                continue;
            for (size_t b = 0; b < a; b++) {
                if (!pl->present[b])
                    continue;
                if (pl->items[a].on == (long)b || pl->items[b].on == (long)a)
                    continue; /* a cup on its table */
                int placed_pair = sc->objects[a].place || sc->objects[b].place;
                if (!placed_pair)
                    continue; /* fixed objects are where the scenario puts them */
                /* each grown by its own spacing: separated by at least the
                 * smaller of the two */
                double zo = fmin(sh[a].z[1], sh[b].z[1]) - fmax(sh[a].z[0], sh[b].z[0]);
                double area = overlap_area(&sh[a], &sh[b]);
                if (zo > 1e-9 && area > 1e-9)
                    fail_msg("sample %llu: %s instance %zu and %s instance %zu intersect "
                             "(footprints share %g m^2)", (unsigned long long)i,
                             sc->objects[b].name, b + 1, sc->objects[a].name, a + 1, area);
            }
        }
        sp_scene_free(scene);
    }
    /* the regions are crowded enough for some failures, and tables carry cups */
    assert_true(failures > 0);
    assert_true(placed_total > 100000);
    assert_true(on_table > 10000);
    free(sh);
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

static char *scene_xml(sp_sampler *s, uint64_t i)
{
    sp_scene *scene = NULL;
    assert_int_equal(sp_sampler_resolve(s, i, &scene), SP_OK);
    const char *xml;
    size_t len;
    assert_int_equal(sp_scene_xml(scene, &xml, &len), SP_OK);
    char *copy = malloc(len + 1);
    memcpy(copy, xml, len);
    copy[len] = 0;
    sp_scene_free(scene);
    return copy;
}

static void test_deterministic(void **state)
{
    (void)state;
    sp_scenario *a = tu_load_scenario("tests/fixtures/scenarios/place/crowd.xml");
    sp_scenario *b = tu_load_scenario("tests/fixtures/scenarios/place/crowd.xml");
    sp_sampler *sa = bind(a, NULL), *sb = bind(b, NULL);
    for (uint64_t i = 0; i < 10000; i += 97) {
        char *x = scene_xml(sa, i), *y = scene_xml(sb, i), *z = scene_xml(sa, i);
        assert_string_equal(x, y);
        assert_string_equal(x, z);
        assert_non_null(strstr(x, "<placement requested="));
        assert_non_null(strstr(x, "<framing aim=\"group\""));
        assert_non_null(strstr(x, " annotated=\"false\""));
        free(x);
        free(y);
        free(z);
    }
    sp_sampler_free(sa);
    sp_sampler_free(sb);
    sp_scenario_free(a);
    sp_scenario_free(b);
}

/* four-cars sets car.count: the sample vectors, every coordinate and every
 * value but the count's, the placement draws' and the camera's are the
 * base's. */
static void test_count_variant(void **state)
{
    (void)state;
    sp_scenario *sc = tu_load_scenario("tests/fixtures/scenarios/place/crowd.xml");
    sp_sampler *base = bind(sc, NULL), *var = bind(sc, "four-cars");
    assert_int_equal(sp_sampler_dimensions(base), sp_sampler_dimensions(var));
    size_t changed_counts = 0;
    for (uint64_t i = 0; i < 500; i++) {
        sp_scene *x = NULL, *y = NULL;
        assert_int_equal(sp_sampler_resolve(base, i, &x), SP_OK);
        assert_int_equal(sp_sampler_resolve(var, i, &y), SP_OK);
        assert_memory_equal(x->u, y->u, sp_sampler_dimensions(base) * sizeof *x->u);
        for (size_t k = 0; k < sc->param_count; k++) {
            const char *nm = sc->params[k].name;
            if (strcmp(nm, "car.count") == 0) {
                assert_true(y->values[k].value == 4);
                changed_counts += x->values[k].value != 4;
                continue;
            }
            if (strstr(nm, ".place.") || strncmp(nm, "camera.", 7) == 0)
                continue; /* the rejection sequences see other obstacles */
            assert_true(x->values[k].u == y->values[k].u);
            assert_true(x->values[k].value == y->values[k].value);
        }
        size_t cars = 0;
        for (size_t a = 0; a < sc->object_count; a++)
            cars += strcmp(sc->objects[a].name, "car") == 0 && y->place->items[a].present;
        assert_int_equal(cars, 4);
        sp_scene_free(x);
        sp_scene_free(y);
    }
    assert_true(changed_counts > 300);
    sp_sampler_free(base);
    sp_sampler_free(var);
    sp_scenario_free(sc);
}

static void expect_cli_error(const char *rel, const char *line, const char *message)
{
    char *path = tu_src(rel);
    char *cmd = sp__asprintf("'%s' check --db '%s' --scenario '%s'", SP_CLI_PATH, g_dir, path);
    char *out = NULL;
    int rc = tu_run(cmd, &out);
    char *want = sp__asprintf("%s:%s: %s", path, line, message);
    if (rc != 2 || !strstr(out, want))
        fail_msg("%s: exit %d, expected 2 and '%s' in:\n%s", rel, rc, want, out);
    free(want);
    free(out);
    free(cmd);
    free(path);
}

static void test_bad_input(void **state)
{
    (void)state;
    const char *d = "tests/fixtures/scenarios/place/";
    char rel[256];
    snprintf(rel, sizeof rel, "%sbad_polygon.xml", d);
    expect_cli_error(rel, "7", "crate: <polygon>: a polygon needs at least 3 points");
    snprintf(rel, sizeof rel, "%sbad_count.xml", d);
    expect_cli_error(rel, "6", "crate.count must be a number of instances in [0, max=2], but its "
                           "distribution reaches [3, 4]");
    snprintf(rel, sizeof rel, "%sbad_count_attr.xml", d);
    expect_cli_error(rel, "4", "object 'crate': count=\"5\" exceeds max=\"2\"");
    snprintf(rel, sizeof rel, "%sbad_support_object.xml", d);
    expect_cli_error(rel, "6", "object 'cup': <on object=\"shelf\">: unknown support: the scenario "
                           "has no object 'shelf'");
    snprintf(rel, sizeof rel, "%sbad_two_places.xml", d);
    expect_cli_error(rel, "7", "object 'crate': only one <place> is allowed");
    {
        /* reported once, not once per instance slot */
        char *path = tu_src(rel);
        char *cmd = sp__asprintf("'%s' check --db '%s' --scenario '%s'", SP_CLI_PATH, g_dir, path);
        char *out = NULL;
        tu_run(cmd, &out);
        const char *first = strstr(out, "only one <place>");
        assert_non_null(first);
        assert_null(strstr(first + 1, "only one <place>"));
        free(out);
        free(cmd);
        free(path);
    }
    snprintf(rel, sizeof rel, "%sbad_support_model.xml", d);
    expect_cli_error(rel, "10", "object 'cup': <on object=\"box\">: unknown support: model 'crate'");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_no_intersection),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_count_variant),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
