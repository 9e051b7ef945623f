/*
 * test_scenario.c - parsing and checking scenarios (native/src/dataset/scenario*.c):
 * coordinate assignment, canonical names, every distribution and selection
 * with its parameters, splits and variants, and one fixture per kind of
 * problem (tests/fixtures/scenarios/bad/), each reported with file, exact
 * line and message.  Nothing here looks at a database.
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

#include "dataset/scenario_internal.h"
#include "synthpipe/scenario.h"
#include "testutil.h"

/* ---------------------------------------------------------------------- */
/* helpers                                                                */

static char *src_path(const char *rel)
{
    char *p = tu_src(rel);
    assert_non_null(p);
    return p;
}

static sp_scenario *load_ok(const char *rel)
{
    char *path = src_path(rel);
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_scenario *s = NULL;
    sp_status st = sp_scenario_load(path, d, &s);
    if (st != SP_OK)
        sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    assert_non_null(s);
    assert_int_equal(sp_diagnostics_count(d), 0);
    assert_string_equal(sp_scenario_path(s), path);
    sp_diagnostics_free(d);
    free(path);
    return s;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

typedef struct expected {
    int line;
    const char *message; /* a substring of the message */
} expected;

/* Load bad/<name>.xml, which must fail with SP_ERROR_INVALID_INPUT and *out
 * reset to NULL; every expected problem must be reported with the file
 * (ending in fixtures/scenarios/bad/<name>.xml), the exact line and a message
 * containing the substring.  When count is not (size_t)-1 the number of
 * diagnostics must be exactly that. */
static void expect_problems(const char *name, const expected *e, size_t n,
                            size_t count)
{
    char rel[256], suffix[256];
    snprintf(rel, sizeof rel, "tests/fixtures/scenarios/bad/%s.xml", name);
    snprintf(suffix, sizeof suffix, "fixtures/scenarios/bad/%s.xml", name);
    char *path = src_path(rel);
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_scenario *s = (sp_scenario *)&s; /* must be reset to NULL */
    sp_status st = sp_scenario_load(path, d, &s);
    assert_int_equal(st, SP_ERROR_INVALID_INPUT);
    assert_null(s);
    int bad = 0;
    for (size_t k = 0; k < n; k++) {
        int found = 0;
        for (size_t i = 0; i < sp_diagnostics_count(d) && !found; i++)
            found = ends_with(sp_diagnostics_file(d, i), suffix) &&
                    sp_diagnostics_line(d, i) == e[k].line &&
                    strstr(sp_diagnostics_message(d, i), e[k].message) != NULL;
        if (!found) {
            fprintf(stderr, "missing: %s:%d: ...%s...\n", suffix, e[k].line,
                    e[k].message);
            bad = 1;
        }
    }
    if (count != (size_t)-1 && sp_diagnostics_count(d) != count) {
        fprintf(stderr, "expected %zu diagnostics, got %zu\n", count,
                sp_diagnostics_count(d));
        bad = 1;
    }
    if (bad) {
        fprintf(stderr, "the diagnostics were:\n");
        sp_diagnostics_print(d, stderr);
    }
    assert_false(bad);
    sp_diagnostics_free(d);
    free(path);
}

#define N(a) (sizeof(a) / sizeof *(a))
#define ONE(name, line, msg)                                                  \
    do {                                                                      \
        const expected e_[] = {{(line), (msg)}};                              \
        expect_problems((name), e_, 1, 1);                                    \
    } while (0)

static const sp__param *param(const sp_scenario *s, const char *name)
{
    long i = sp__scenario_find_param(s, name);
    if (i < 0)
        fail_msg("no parameter '%s'", name);
    return &s->params[i];
}

static uint32_t coord_of(const sp_scenario *s, const char *name)
{
    long i = sp__scenario_find_param(s, name);
    if (i < 0)
        fail_msg("no parameter '%s'", name);
    assert_string_equal(sp_scenario_param_name(s, (size_t)i), name);
    return sp_scenario_param_coordinate(s, (size_t)i);
}

/* ---------------------------------------------------------------------- */
/* coordinates                                                            */

/* The paper's car example (section 3.1, Figure 3): x0, x1 the view of the
 * car (vertical angle: the camera's elevation; horizontal: the car's yaw),
 * x2 the palette color, x3 the environment, x4 its rotation, x5 the model. */
static void test_car_hdri_coordinates(void **state)
{
    (void)state;
    sp_scenario *s = load_ok("scenarios/car-hdri.xml");
    assert_string_equal(sp_scenario_name(s), "car-hdri");
    assert_int_equal(coord_of(s, "camera.elevation"), 0);
    assert_int_equal(coord_of(s, "car.yaw"), 1);
    assert_int_equal(coord_of(s, "car.material.paint.color"), 2);
    assert_int_equal(coord_of(s, "environment"), 3);
    assert_int_equal(coord_of(s, "environment.rotation"), 4);
    assert_int_equal(coord_of(s, "car.model"), 5);
    assert_int_equal(coord_of(s, "car.material.paint"), 6);
    /* the fixed camera parameters still bind coordinates: the lowest free
     * ones, in document order */
    assert_int_equal(coord_of(s, "car.material.*"), 7);
    assert_int_equal(coord_of(s, "camera.azimuth"), 8);
    assert_int_equal(coord_of(s, "camera.distance"), 9);
    assert_int_equal(coord_of(s, "camera.fov"), 10);
    assert_int_equal(sp_scenario_param_count(s), 11);
    assert_int_equal(sp_scenario_dimensions(s), 11);
    assert_int_equal(sp_scenario_sequence(s), SP_SEQUENCE_SOBOL_OWEN);
    assert_int_equal(sp_scenario_seed(s), 2022);
    const sp__param *el = param(s, "camera.elevation");
    assert_int_equal(el->dist.kind, SP__DIST_UNIFORM);
    assert_true(el->dist.min == 0 && el->dist.max == 70);
    /* the parameters in document order */
    static const char *const order[] = {
        "car.model", "car.yaw", "car.material.paint",
        "car.material.paint.color", "car.material.*", "environment", "environment.rotation",
        "camera.azimuth", "camera.elevation", "camera.distance", "camera.fov"};
    for (size_t i = 0; i < N(order); i++)
        assert_string_equal(sp_scenario_param_name(s, i), order[i]);
    assert_null(sp_scenario_param_name(s, N(order)));
    /* <order by="environment car.model"> */
    assert_int_equal(s->order_count, 2);
    assert_string_equal(s->params[s->order_params[0]].name, "environment");
    assert_string_equal(s->params[s->order_params[1]].name, "car.model");
    assert_int_equal(s->order_line, 18);
    /* splits, variant */
    assert_int_equal(sp_scenario_split_count(s), 2);
    assert_string_equal(sp_scenario_split_name(s, 0), "train");
    assert_string_equal(sp_scenario_split_name(s, 1), "test");
    assert_int_equal(sp_scenario_variant_count(s), 1);
    assert_string_equal(sp_scenario_variant_name(s, 0), "grey-cars");
    sp_scenario_free(s);
}

static void test_explicit_and_auto_coordinates(void **state)
{
    (void)state;
    sp_scenario *s = load_ok("tests/fixtures/scenarios/good/coords.xml");
    /* explicit: pitch 1, material 4, azimuth 9, user.b 2 (declared last, yet
     * reserved before any automatic one) */
    assert_int_equal(coord_of(s, "obj.pitch"), 1);
    assert_int_equal(coord_of(s, "obj.material.*"), 4);
    assert_int_equal(coord_of(s, "camera.azimuth"), 9);
    assert_int_equal(coord_of(s, "user.b"), 2);
    /* automatic, lowest free in document order: 0, 3, 5, 6, 7 */
    assert_int_equal(coord_of(s, "obj.model"), 0);
    assert_int_equal(coord_of(s, "obj.yaw"), 3);
    assert_int_equal(coord_of(s, "obj.scale"), 5);
    assert_int_equal(coord_of(s, "camera.fov"), 6);
    assert_int_equal(coord_of(s, "user.a"), 7);
    assert_true(param(s, "obj.pitch")->explicit_coord);
    assert_false(param(s, "obj.yaw")->explicit_coord);
    assert_int_equal(sp_scenario_param_count(s), 9);
    /* one more than the highest bound coordinate; 8 stays unbound */
    assert_int_equal(sp_scenario_dimensions(s), 10);
    assert_int_equal(s->dims, 10);
    for (size_t i = 0; i < s->param_count; i++)
        assert_int_not_equal(s->params[i].coord, 8);
    assert_int_equal(sp_scenario_sequence(s), SP_SEQUENCE_RANDOM);
    assert_int_equal(sp_scenario_seed(s), 5);
    assert_int_equal(s->samples, 8);
    /* the implicit split */
    assert_int_equal(sp_scenario_split_count(s), 0);
    assert_null(sp_scenario_split_name(s, 0));
    assert_int_equal(s->split_count, 1);
    assert_true(s->implicit_split);
    assert_int_equal(s->splits[0].samples, 8);
    assert_int_equal(s->splits[0].offset, 0);
    assert_int_equal(s->splits[0].seed, 5);
    assert_int_equal(s->splits[0].pools, SP_POOL_ALL);
    sp_scenario_free(s);
}

/* All automatic: coordinates 0..n-1 in document order (the bundled default). */
static void test_all_auto_coordinates(void **state)
{
    (void)state;
    sp_scenario *s = load_ok("tests/fixtures/scenarios/one-object.xml");
    static const char *const order[] = {
        "object.model", "object.yaw", "object.material.*", "environment",
        "environment.rotation", "environment.intensity", "camera.azimuth",
        "camera.elevation", "camera.distance", "camera.target_z", "camera.fov"};
    assert_int_equal(sp_scenario_param_count(s), N(order));
    for (size_t i = 0; i < N(order); i++) {
        assert_string_equal(sp_scenario_param_name(s, i), order[i]);
        assert_int_equal(sp_scenario_param_coordinate(s, i), i);
    }
    assert_int_equal(sp_scenario_dimensions(s), N(order));
    sp_scenario_free(s);
}

/* ---------------------------------------------------------------------- */
/* distributions, selections, canonical names                             */

static void test_distributions_and_names(void **state)
{
    (void)state;
    sp_scenario *s = load_ok("tests/fixtures/scenarios/good/dists.xml");
    assert_string_equal(sp_scenario_name(s), "dists");
    assert_string_equal(s->description, "every distribution and selection");
    assert_int_equal(s->width, 320);
    assert_int_equal(s->height, 200);
    assert_int_equal(s->spp, 16);
    assert_int_equal(s->max_bounces, 4);

    static const struct { const char *name; sp__param_kind kind; int line; } names[] = {
        {"car.model", SP__PARAM_MODEL, 6},
        {"car.yaw", SP__PARAM_NUMBER, 7},
        {"car.scale", SP__PARAM_NUMBER, 8},
        {"car.material.paint", SP__PARAM_MATERIAL, 9},
        {"car.material.paint.color", SP__PARAM_COLOR, 10},
        {"car.material.*", SP__PARAM_MATERIAL, 15},
        {"environment", SP__PARAM_ENVIRONMENT, 17},
        {"environment.rotation", SP__PARAM_NUMBER, 19},
        {"environment.intensity", SP__PARAM_NUMBER, 20},
        {"light.sun.elevation", SP__PARAM_NUMBER, 23},
        {"light.sun.azimuth", SP__PARAM_NUMBER, 24},
        {"light.lamp.power", SP__PARAM_NUMBER, 26},
        {"light.lamp.radius", SP__PARAM_NUMBER, 26},
        {"camera.fov", SP__PARAM_NUMBER, 28},
        {"effect.dirt.amount", SP__PARAM_NUMBER, 30},
        {"user.noise", SP__PARAM_NUMBER, 31},
    };
    assert_int_equal(s->param_count, N(names));
    for (size_t i = 0; i < N(names); i++) {
        assert_string_equal(s->params[i].name, names[i].name);
        assert_int_equal(s->params[i].kind, names[i].kind);
        assert_int_equal(s->params[i].line, names[i].line);
        assert_int_equal(s->params[i].coord, i); /* all automatic */
    }
    assert_int_equal(sp__scenario_find_param(s, "car.material"), -1);
    assert_int_equal(sp__scenario_find_param(s, "camera.azimuth"), -1);

    const sp__param *q;
    /* uniform */
    q = param(s, "car.yaw");
    assert_int_equal(q->dist.kind, SP__DIST_UNIFORM);
    assert_true(q->dist.min == -10.0 && q->dist.max == 350.0);
    q = param(s, "effect.dirt.amount");
    assert_int_equal(q->dist.kind, SP__DIST_UNIFORM);
    assert_true(q->dist.min == 0.0 && q->dist.max == 0.8);
    /* loguniform */
    q = param(s, "car.scale");
    assert_int_equal(q->dist.kind, SP__DIST_LOGUNIFORM);
    assert_true(q->dist.min == 0.5 && q->dist.max == 2.0);
    assert_true(sp__dist_map(&q->dist, 0.5) == 1.0); /* sqrt(min * max) */
    q = param(s, "user.noise");
    assert_int_equal(q->dist.kind, SP__DIST_LOGUNIFORM);
    assert_true(q->dist.min == 0.001 && q->dist.max == 0.1);
    /* normal, unbounded and bounded */
    q = param(s, "environment.rotation");
    assert_int_equal(q->dist.kind, SP__DIST_NORMAL);
    assert_true(q->dist.mean == 180.0 && q->dist.stddev == 30.0);
    assert_true(isinf(q->dist.min) && q->dist.min < 0);
    assert_true(isinf(q->dist.max) && q->dist.max > 0);
    q = param(s, "environment.intensity");
    assert_int_equal(q->dist.kind, SP__DIST_NORMAL);
    assert_true(q->dist.mean == 1.0 && q->dist.stddev == 0.25);
    assert_true(q->dist.min == 0.5 && q->dist.max == 1.5);
    /* choice */
    q = param(s, "light.sun.elevation");
    assert_int_equal(q->dist.kind, SP__DIST_CHOICE);
    assert_int_equal(q->dist.n, 4);
    assert_true(q->dist.values[0] == 15 && q->dist.values[1] == 30 &&
                q->dist.values[2] == 45 && q->dist.values[3] == 60);
    assert_null(q->dist.weights);
    /* tabular: values, weights, and the prepared cdf */
    q = param(s, "light.sun.azimuth");
    assert_int_equal(q->dist.kind, SP__DIST_TABULAR);
    assert_int_equal(q->dist.n, 3);
    assert_true(q->dist.values[0] == 0 && q->dist.values[1] == 90 &&
                q->dist.values[2] == 180);
    assert_true(q->dist.weights[0] == 1 && q->dist.weights[1] == 2 &&
                q->dist.weights[2] == 0.5);
    assert_non_null(q->dist.cdf);
    assert_true(fabs(q->dist.cdf[0] - 1 / 3.5) < 1e-15);
    assert_true(fabs(q->dist.cdf[1] - 3 / 3.5) < 1e-15);
    assert_true(q->dist.cdf[2] == 1.0);
    /* fixed */
    q = param(s, "light.lamp.power");
    assert_int_equal(q->dist.kind, SP__DIST_FIXED);
    assert_true(q->dist.value == 750);
    q = param(s, "camera.fov");
    assert_int_equal(q->dist.kind, SP__DIST_FIXED);
    assert_true(q->dist.value == 45);
    q = param(s, "light.lamp.radius");
    assert_int_equal(q->dist.kind, SP__DIST_UNIFORM);
    assert_true(q->dist.min == 0.05 && q->dist.max == 0.2);

    /* model selection: filters (sorted) and weights by id, class, tag */
    q = param(s, "car.model");
    assert_int_equal(q->sel.classes.count, 2);
    assert_string_equal(q->sel.classes.items[0], "ball");
    assert_string_equal(q->sel.classes.items[1], "car");
    assert_int_equal(q->sel.tags.count, 2);
    assert_string_equal(q->sel.tags.items[0], "outdoor");
    assert_string_equal(q->sel.tags.items[1], "street");
    assert_int_equal(q->sel.ids.count, 0);
    assert_int_equal(q->sel.weight_count, 3);
    assert_int_equal(q->sel.weights[0].key, SP__W_ID);
    assert_string_equal(q->sel.weights[0].name, "car");
    assert_true(q->sel.weights[0].value == 2);
    assert_int_equal(q->sel.weights[1].key, SP__W_CLASS);
    assert_string_equal(q->sel.weights[1].name, "car");
    assert_true(q->sel.weights[1].value == 0.5);
    assert_int_equal(q->sel.weights[2].key, SP__W_TAG);
    assert_string_equal(q->sel.weights[2].name, "street");
    assert_true(q->sel.weights[2].value == 3);
    assert_int_equal(q->sel.weights[2].line, 6);
    assert_int_equal(q->object, 0);
    assert_int_equal(s->object_count, 1);
    assert_string_equal(s->objects[0].name, "car");
    assert_int_equal(s->objects[0].model_param, sp__scenario_find_param(s, "car.model"));
    assert_int_equal(s->objects[0].field[SP__OBJ_YAW], sp__scenario_find_param(s, "car.yaw"));
    assert_int_equal(s->objects[0].field[SP__OBJ_SCALE], sp__scenario_find_param(s, "car.scale"));
    assert_int_equal(s->objects[0].field[SP__OBJ_PITCH], -1);
    assert_int_equal(s->objects[0].material_count, 2);

    /* material with an override palette: its own COLOR parameter */
    q = param(s, "car.material.paint");
    assert_string_equal(q->slot, "paint");
    assert_int_equal(q->sel.ids.count, 2);
    assert_string_equal(q->sel.ids.items[0], "car_paint_blue");
    assert_string_equal(q->sel.ids.items[1], "car_paint_red");
    assert_int_equal(q->sel.tags.count, 1);
    assert_int_equal(q->sel.palette_count, 2);
    assert_false(q->sel.palette_filter);
    assert_true(q->sel.palette_tolerance == 0.2);
    assert_string_equal(q->sel.palette[0].name, "black");
    assert_true(q->sel.palette[0].rgb[0] == 0.01 && q->sel.palette[0].rgb[1] == 0.02 &&
                q->sel.palette[0].rgb[2] == 0.03);
    assert_true(q->sel.palette[0].weight == 3);
    assert_null(q->sel.palette[1].name);
    assert_true(q->sel.palette[1].weight == 1); /* default */
    assert_true(q->has_color_param);
    const sp__param *c = &s->params[q->color_param];
    assert_string_equal(c->name, "car.material.paint.color");
    assert_int_equal(c->kind, SP__PARAM_COLOR);
    assert_int_equal(c->material_param, sp__scenario_find_param(s, "car.material.paint"));
    assert_int_equal(c->dist.kind, SP__DIST_TABULAR);
    assert_int_equal(c->dist.n, 2);
    assert_true(c->dist.values[0] == 0 && c->dist.values[1] == 1);
    assert_true(c->dist.weights[0] == 3 && c->dist.weights[1] == 1);
    assert_true(c->dist.cdf[0] == 0.75 && c->dist.cdf[1] == 1.0);

    /* material with a filter palette: no COLOR parameter */
    q = param(s, "car.material.*");
    assert_string_equal(q->slot, "*");
    assert_true(q->sel.palette_filter);
    assert_true(q->sel.palette_tolerance == 0.3);
    assert_int_equal(q->sel.palette_count, 1);
    assert_false(q->has_color_param);

    /* environment */
    assert_true(s->has_environment);
    assert_int_equal(s->environment_param, sp__scenario_find_param(s, "environment"));
    q = param(s, "environment");
    assert_int_equal(q->sel.ids.count, 2);
    assert_string_equal(q->sel.ids.items[0], "city");
    assert_string_equal(q->sel.ids.items[1], "forest");
    assert_int_equal(q->sel.weight_count, 1);
    assert_string_equal(q->sel.weights[0].name, "city");
    assert_true(q->sel.weights[0].value == 4);
    assert_int_equal(s->env_field[SP__ENV_ROTATION], sp__scenario_find_param(s, "environment.rotation"));
    assert_int_equal(s->env_field[SP__ENV_INTENSITY], sp__scenario_find_param(s, "environment.intensity"));

    /* lights */
    assert_int_equal(s->light_count, 2);
    assert_string_equal(s->lights[0].name, "sun");
    assert_int_equal(s->lights[0].type, SP__LIGHT_SUN);
    assert_true(s->lights[0].color[0] == 1 && s->lights[0].color[1] == 0.9 &&
                s->lights[0].color[2] == 0.8);
    assert_int_equal(s->lights[0].field[SP__LIGHT_ELEVATION],
                     sp__scenario_find_param(s, "light.sun.elevation"));
    assert_int_equal(s->lights[0].field[SP__LIGHT_STRENGTH], -1);
    assert_string_equal(s->lights[1].name, "lamp");
    assert_int_equal(s->lights[1].type, SP__LIGHT_POINT);
    assert_true(s->lights[1].color[0] == 1 && s->lights[1].color[2] == 1); /* default white */
    assert_int_equal(s->lights[1].field[SP__LIGHT_POWER],
                     sp__scenario_find_param(s, "light.lamp.power"));

    /* camera */
    assert_int_equal(s->camera_field[SP__CAM_FOV], sp__scenario_find_param(s, "camera.fov"));
    assert_int_equal(s->camera_field[SP__CAM_AZIMUTH], -1);
    assert_false(s->has_intrinsics);
    assert_false(s->restart);
    assert_int_equal(s->order_count, 0);
    sp_scenario_free(s);
}

static void test_restart_and_intrinsics(void **state)
{
    (void)state;
    sp_scenario *s = load_ok("scenarios/pose-restart.xml");
    assert_true(s->restart);
    assert_string_equal(s->params[s->restart_param].name, "object.model");
    assert_int_equal(s->params[s->restart_param].kind, SP__PARAM_MODEL);
    assert_int_equal(s->restart_line, 8);
    assert_true(s->has_intrinsics);
    assert_true(s->fx == 280 && s->fy == 280 && s->cx == 128 && s->cy == 128 && s->skew == 0);
    assert_int_equal(s->camera_field[SP__CAM_FOV], -1);
    assert_int_equal(sp_scenario_sequence(s), SP_SEQUENCE_SOBOL);
    assert_int_equal(coord_of(s, "light.key.strength"), 9);
    assert_int_equal(sp_scenario_dimensions(s), 10);
    sp_scenario_free(s);
}

static void test_splits_and_variants(void **state)
{
    (void)state;
    sp_scenario *s = load_ok("tests/fixtures/scenarios/good/splits.xml");
    assert_int_equal(sp_scenario_split_count(s), 4);
    assert_false(s->implicit_split);
    static const char *const names[] = {"train", "val", "test", "extra"};
    for (size_t i = 0; i < N(names); i++)
        assert_string_equal(sp_scenario_split_name(s, i), names[i]);
    assert_null(sp_scenario_split_name(s, 4));
    const sp__split *tr = &s->splits[0], *va = &s->splits[1], *te = &s->splits[2],
                    *ex = &s->splits[3];
    /* samples (default: the scenario's), pools, seeds */
    assert_int_equal(tr->samples, 100);
    assert_int_equal(va->samples, 20);
    assert_int_equal(te->samples, 30);
    assert_int_equal(ex->samples, 50);
    assert_int_equal(tr->pools, SP_POOL_TRAIN);
    assert_int_equal(va->pools, SP_POOL_VAL | SP_POOL_TEST);
    assert_int_equal(te->pools, SP_POOL_ALL);
    assert_int_equal(tr->seed, 9);
    assert_int_equal(va->seed, 3);
    /* offsets: default ones continue after the previous split */
    assert_int_equal(tr->offset, 0);
    assert_int_equal(va->offset, 100);
    assert_int_equal(te->offset, 1000);
    assert_int_equal(ex->offset, 1030);
    assert_int_equal(tr->line, 12);
    /* overrides: a distribution and a <set>, resolved to their params */
    assert_int_equal(tr->override_count, 2);
    assert_string_equal(tr->overrides[0].param_name, "camera.fov");
    assert_int_equal(tr->overrides[0].param, sp__scenario_find_param(s, "camera.fov"));
    assert_true(tr->overrides[0].is_dist);
    assert_int_equal(tr->overrides[0].dist.kind, SP__DIST_CHOICE);
    assert_int_equal(tr->overrides[0].dist.n, 2);
    assert_true(tr->overrides[0].dist.values[1] == 40);
    assert_int_equal(tr->overrides[0].line, 13);
    assert_string_equal(tr->overrides[1].param_name, "user.x");
    assert_int_equal(tr->overrides[1].param, sp__scenario_find_param(s, "user.x"));
    assert_true(tr->overrides[1].is_dist);
    assert_int_equal(tr->overrides[1].dist.kind, SP__DIST_FIXED);
    assert_true(tr->overrides[1].dist.value == 2);
    assert_int_equal(va->override_count, 0);
    /* the base distributions are untouched by the overrides */
    assert_int_equal(param(s, "camera.fov")->dist.kind, SP__DIST_UNIFORM);
    assert_int_equal(param(s, "user.x")->dist.kind, SP__DIST_UNIFORM);

    assert_int_equal(sp_scenario_variant_count(s), 2);
    assert_string_equal(sp_scenario_variant_name(s, 0), "crates");
    assert_string_equal(sp_scenario_variant_name(s, 1), "wide");
    assert_null(sp_scenario_variant_name(s, 2));
    const sp__split *v = &s->variants[0];
    assert_int_equal(v->override_count, 1);
    assert_false(v->overrides[0].is_dist);
    assert_int_equal(v->overrides[0].param, sp__scenario_find_param(s, "obj.model"));
    assert_int_equal(v->overrides[0].sel.ids.count, 1);
    assert_string_equal(v->overrides[0].sel.ids.items[0], "crate");
    assert_int_equal(v->overrides[0].sel.weight_count, 1);
    assert_true(v->overrides[0].sel.weights[0].value == 2);
    v = &s->variants[1];
    assert_int_equal(v->override_count, 1);
    assert_true(v->overrides[0].is_dist);
    assert_int_equal(v->overrides[0].dist.kind, SP__DIST_FIXED);
    assert_true(v->overrides[0].dist.value == 90);
    /* overrides keep the coordinates: still 4 params, 4 dimensions */
    assert_int_equal(sp_scenario_param_count(s), 4);
    assert_int_equal(sp_scenario_dimensions(s), 4);
    sp_scenario_free(s);
}

static void test_invalid_arguments(void **state)
{
    (void)state;
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    char *path = src_path("scenarios/default.xml");
    sp_scenario *s = NULL;
    assert_int_equal(sp_scenario_load(NULL, d, &s), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_scenario_load(path, NULL, &s), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_scenario_load(path, d, NULL), SP_ERROR_INVALID_ARGUMENT);
    assert_null(s);
    /* a missing file: invalid input with a diagnostic for the file */
    char *missing = src_path("tests/fixtures/scenarios/no-such-file.xml");
    s = (sp_scenario *)&s;
    assert_int_equal(sp_scenario_load(missing, d, &s), SP_ERROR_INVALID_INPUT);
    assert_null(s);
    assert_true(sp_diagnostics_count(d) >= 1);
    assert_true(ends_with(sp_diagnostics_file(d, 0), "no-such-file.xml"));
    /* accessors accept NULL */
    sp_scenario_free(NULL);
    assert_null(sp_scenario_name(NULL));
    assert_int_equal(sp_scenario_dimensions(NULL), 0);
    assert_int_equal(sp_scenario_param_count(NULL), 0);
    assert_null(sp_scenario_param_name(NULL, 0));
    assert_int_equal(sp_scenario_split_count(NULL), 0);
    assert_int_equal(sp_scenario_variant_count(NULL), 0);
    free(missing);
    free(path);
    sp_diagnostics_free(d);
}

/* ---------------------------------------------------------------------- */
/* bad input: one problem per fixture                                     */

static void test_bad_malformed(void **state)
{
    (void)state;
    /* <camera> (line 4) is closed by </scenario> on line 6 */
    const expected e[] = {{6, "Opening and ending tag mismatch"}};
    expect_problems("malformed", e, N(e), (size_t)-1);
}

static void test_bad_schema_element(void **state)
{
    (void)state;
    const expected e[] = {{6, "zoom"}};
    expect_problems("schema_element", e, N(e), (size_t)-1);
}

static void test_bad_schema_attribute(void **state)
{
    (void)state;
    const expected e[] = {{3, "sequence"}};
    expect_problems("schema_attribute", e, N(e), (size_t)-1);
}

static void test_bad_coordinate_twice(void **state)
{
    (void)state;
    ONE("coord_twice", 7, "coordinate 2 is bound twice");
}

static void test_bad_duplicate_param(void **state)
{
    (void)state;
    ONE("duplicate_param", 6, "parameter 'user.dirt.amount' is already defined at line 4");
}

static void test_bad_duplicate_object(void **state)
{
    (void)state;
    /* the object, and with it its model parameter */
    const expected e[] = {{10, "object 'car' is already defined at line 4"},
                          {11, "parameter 'car.model' is already defined at line 5"}};
    expect_problems("duplicate_object", e, N(e), 2);
}

static void test_bad_duplicate_light(void **state)
{
    (void)state;
    ONE("duplicate_light", 7, "light 'key' is already defined at line 4");
}

static void test_bad_duplicate_split(void **state)
{
    (void)state;
    ONE("duplicate_split", 9, "split 'train' is already defined at line 7");
}

static void test_bad_order_unknown(void **state)
{
    (void)state;
    ONE("order_unknown", 4, "unknown parameter 'camera.zoom'");
}

static void test_bad_override_unknown(void **state)
{
    (void)state;
    ONE("override_unknown", 9, "unknown parameter 'camera.distance'");
}

static void test_bad_restart_not_a_model(void **state)
{
    (void)state;
    ONE("restart_nonmodel", 3, "restart=\"camera.fov\": not a model parameter");
}

static void test_bad_uniform_min_max(void **state)
{
    (void)state;
    ONE("uniform_min_max", 6, "camera.elevation: <uniform>: min must not exceed max");
}

static void test_bad_tabular_count(void **state)
{
    (void)state;
    ONE("tabular_count", 5, "user.level: <tabular> has 3 values but 2 weights");
}

static void test_bad_tabular_zero_weights(void **state)
{
    (void)state;
    ONE("tabular_zero", 6, "user.other: <tabular>: weights must not all be zero");
}

static void test_bad_loguniform_min(void **state)
{
    (void)state;
    ONE("loguniform_min", 5, "environment.intensity: <loguniform>: a log-uniform min must be positive");
}

static void test_bad_normal_stddev(void **state)
{
    (void)state;
    ONE("normal_stddev", 5, "camera.elevation: <normal>: stddev must not be negative");
}

static void test_bad_sun_power(void **state)
{
    (void)state;
    ONE("sun_power", 6, "a sun light has no <power>");
}

static void test_bad_fov_and_intrinsics(void **state)
{
    (void)state;
    ONE("fov_intrinsics", 4, "either <fov> or <intrinsics>");
}

static void test_bad_override_numeric_with_filters(void **state)
{
    (void)state;
    ONE("override_numeric_filters", 8, "'camera.fov' is a numeric parameter");
}

static void test_bad_override_model_with_distribution(void **state)
{
    (void)state;
    ONE("override_model_distribution", 9, "'car.model' is a selection parameter");
}

static void test_bad_doctype_entity(void **state)
{
    (void)state;
    /* Refused before anything is expanded, at the DOCTYPE's line. */
    ONE("doctype_entity", 2, "a DOCTYPE is not allowed");
}

/* Several problems in one file: every one is reported, also the ones that
 * come after the first (distributions are checked even after an earlier
 * problem elsewhere in the file). */
static void test_bad_all_reported(void **state)
{
    (void)state;
    const expected e[] = {
        {3, "restart=\"car.yaw\": not a model parameter"},
        {4, "<order by>: unknown parameter 'camera.zoom'"},
        {9, "object 'car' is already defined at line 5"},
        {10, "parameter 'car.model' is already defined at line 6"},
        {12, "car.material.paint.color: palette: weights must not all be zero"},
        {16, "camera.elevation: <uniform>: min must not exceed max"},
        {16, "coordinate 3 is bound twice: to 'car.yaw' (line 7) and to 'camera.elevation'"},
        {17, "camera.distance: <loguniform>: a log-uniform min must be positive"},
        {20, "light 'sun': a sun light has no <power>"},
        {22, "user.level: <tabular>: weights must not all be zero"},
        {24, "unknown parameter 'camera.fov'"},
    };
    expect_problems("multi", e, N(e), N(e));
}

/* ---------------------------------------------------------------------- */
/* procedural effects                                                     */

static void test_effects(void **state)
{
    (void)state;
    sp_scenario *s = load_ok("tests/fixtures/scenarios/good/effects.xml");
    assert_int_equal(s->effect_count, 4);
    const sp__effect *g = &s->effects[0], *r = &s->effects[1], *sc = &s->effects[2],
                     *f = &s->effects[3];
    assert_string_equal(g->name, "grime");
    assert_int_equal(g->type, 0); /* dirt */
    assert_int_equal(g->line, 16);
    assert_int_equal(g->space, 0);
    assert_true(g->has_color);
    assert_true(g->color[0] == 0.2 && g->color[1] == 0.1 && g->color[2] == 0.05);
    assert_int_equal(g->classes.count, 2);
    assert_string_equal(g->classes.items[0], "car");
    assert_string_equal(g->classes.items[1], "crate");
    assert_string_equal(r->name, "rust");
    assert_int_equal(r->type, 1);
    assert_int_equal(r->space, 1); /* world */
    assert_false(r->has_color);
    assert_int_equal(r->objects.count, 1);
    assert_int_equal(r->tags.count, 1);
    assert_int_equal(sc->type, 2);
    assert_int_equal(sc->materials.count, 2);
    assert_string_equal(sc->materials.items[0], "paint"); /* sorted */
    assert_int_equal(f->type, 3);
    for (int k = 0; k < SP__FX_FIELDS; k++)
        assert_int_equal(f->field[k], -1); /* no parameters: the defaults */

    /* parameters in document order; explicit coordinates first (0-4, 9),
     * then the lowest free one */
    static const struct {
        const char *name;
        sp__param_kind kind;
        uint32_t coord;
        int line;
    } names[] = {
        {"car.model", SP__PARAM_MODEL, 0, 8},
        {"car.material.*", SP__PARAM_MATERIAL, 1, 9},
        {"box.model", SP__PARAM_MODEL, 2, 12},
        {"box.x", SP__PARAM_NUMBER, 3, 13},
        {"box.material.*", SP__PARAM_MATERIAL, 4, 14},
        {"effect.grime.on", SP__PARAM_NUMBER, 5, 17},
        {"effect.grime.amount", SP__PARAM_NUMBER, 6, 18},
        {"effect.grime.scale", SP__PARAM_NUMBER, 9, 19},
        {"effect.grime.seed", SP__PARAM_NUMBER, 7, 20},
        {"effect.grime.extent-min", SP__PARAM_NUMBER, 8, 21},
        {"effect.grime.extent-max", SP__PARAM_NUMBER, 10, 22},
        {"effect.rust.amount", SP__PARAM_NUMBER, 11, 25},
        {"effect.scuffs.angle", SP__PARAM_NUMBER, 12, 28},
    };
    assert_int_equal(s->param_count, N(names));
    for (size_t i = 0; i < N(names); i++) {
        assert_string_equal(s->params[i].name, names[i].name);
        assert_int_equal(s->params[i].kind, names[i].kind);
        assert_int_equal(s->params[i].coord, names[i].coord);
        assert_int_equal(s->params[i].line, names[i].line);
    }
    assert_int_equal(sp_scenario_dimensions(s), 13);
    assert_int_equal(g->field[SP__FX_ON], 5);
    assert_int_equal(g->field[SP__FX_AMOUNT], 6);
    assert_int_equal(g->field[SP__FX_SCALE], 7);
    assert_int_equal(g->field[SP__FX_CONTRAST], -1);
    assert_int_equal(g->field[SP__FX_EXTENT_MAX], 10);
    assert_int_equal(r->field[SP__FX_AMOUNT], 11);
    assert_int_equal(sc->field[SP__FX_ANGLE], 12);
    /* probability 0.75: on (1) for u < 0.75, off (0) from 0.75 on */
    const sp__dist *on = &param(s, "effect.grime.on")->dist;
    assert_true(sp__dist_map(on, 0.0) == 1.0);
    assert_true(sp__dist_map(on, 0.7499) == 1.0);
    assert_true(sp__dist_map(on, 0.75) == 0.0);
    assert_true(sp__dist_map(on, 0.9999) == 0.0);
    /* disables, resolved to effect indices */
    assert_int_equal(s->variant_count, 4);
    assert_int_equal(s->variants[0].disable_count, 1);
    assert_int_equal(s->variants[0].disables[0].effect, 0);
    assert_int_equal(s->variants[1].disable_count, 2);
    assert_int_equal(s->variants[1].disables[0].effect, 1);
    assert_int_equal(s->variants[1].disables[1].effect, 0);
    assert_int_equal(s->variants[2].override_count, 1);
    assert_int_equal(s->splits[1].override_count, 1);
    sp_scenario_free(s);
}

/* Adding an effect to a scenario whose parameters have explicit
 * coordinates moves none of them. */
static void test_effects_keep_coordinates(void **state)
{
    (void)state;
    sp_scenario *a = load_ok("scenarios/effects-ablation.xml");
    for (size_t i = 0; i < a->param_count; i++)
        assert_true(a->params[i].explicit_coord);
    sp_scenario_free(a);
    /* the same file without its effects: every other coordinate as before */
    char *path = src_path("scenarios/effects-ablation.xml");
    size_t len = 0;
    char *text = tu_read(path, &len);
    assert_non_null(text);
    char *start = strstr(text, "  <effect name=\"dirt\"");
    char *end = strstr(text, "  <variant ");
    assert_non_null(start);
    assert_non_null(end);
    memmove(start, end, strlen(end) + 1);
    char *tmp = tu_mkdtemp();
    char file[512];
    snprintf(file, sizeof file, "%s/no-effects.xml", tmp);
    /* the variants' disables and sets refer to the effects: drop them too */
    char *v = strstr(text, "  <variant ");
    strcpy(v, "</scenario>\n");
    assert_int_equal(tu_write(file, text), 0);
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_scenario *b = NULL;
    if (sp_scenario_load(file, d, &b) != SP_OK)
        sp_diagnostics_print(d, stderr);
    assert_non_null(b);
    a = load_ok("scenarios/effects-ablation.xml");
    assert_true(b->param_count < a->param_count);
    for (size_t i = 0; i < b->param_count; i++) {
        assert_string_equal(a->params[i].name, b->params[i].name);
        assert_int_equal(a->params[i].coord, b->params[i].coord);
    }
    sp_scenario_free(a);
    sp_scenario_free(b);
    sp_diagnostics_free(d);
    tu_rmtree(tmp);
    free(tmp);
    free(text);
    free(path);
}

static void test_bad_effects(void **state)
{
    (void)state;
    const expected e[] = {
        {5, "effect 'dirt': color needs 3 numbers (r g b), got 2"},
        {5, "effect 'dirt': objects: the scenario has no object 'ghost'"},
        {6, "effect.dirt.amount must be an amount in [0, 1], but its distribution reaches [0, 1.5]"},
        {7, "effect.dirt.scale must be a feature size > 0 (metres), but its distribution reaches [0, 1]"},
        {8, "effect.dirt.on: <probability value=\"1.2\">: a probability must be between 0 and 1"},
        {9, "effect.dirt.seed must be a seed in [0, 4294967295], but its distribution reaches [-1, -1]"},
        {11, "effect 'dirt' is already defined at line 5"},
        {11, "effect 'dirt': color components must not be negative"},
        {12, "effect name 'a.b': '.' is not allowed in effect names"},
        {15, "<disable effect=\"mud\">: the scenario has no <effect name=\"mud\">"},
        {17, "effect 'dirt' is already disabled at line 16"},
        {18, "effect.dirt.amount must be an amount in [0, 1], but its distribution reaches [2, 2]"},
    };
    expect_problems("effects", e, N(e), N(e));
}

/* effect.* is no free namespace any more: <param name="effect.…"> points to
 * <effect>; unknown and empty effect parameters are explained. */
static void test_bad_effect_param(void **state)
{
    (void)state;
    const expected e[] = {
        {4, "'effect.dirt.amount': effect parameters are declared by an <effect> element"},
        {5, "unknown parameter <depth> in <effect>; expected one of: amount, scale, contrast, "
            "seed, color-variation, extent-min, extent-max, angle, probability"},
        {6, "effect.ice.amount needs a distribution"},
        {7, "effect 'mud': unknown type 'mud' (the types are dirt, rust, scratches and icing)"},
    };
    expect_problems("effect_param", e, N(e), N(e));
}

/* <post>: post.* is no free namespace; unknown types and fields are
 * explained in the scenario's terms (docs/format-scenario.md#post). */
static void test_bad_post_param(void **state)
{
    (void)state;
    const expected e[] = {
        {4, "'post.noise': image processing is declared by a <post> element"},
        {5, "unknown parameter <k1> in <post>; expected one of: iso, full-well, read-noise, "
            "seed, probability"},
        {6, "post 'x': unknown type 'sharpen' (the types are distortion, chromatic-aberration, "
            "defocus, motion-blur, blur, longitudinal-ca, vignetting, exposure, noise, "
            "hot-pixels, bayer, white-balance, tone, saturation, jpeg)"},
    };
    expect_problems("post_param", e, N(e), N(e));
}

/* <post> elements that pass the schema but not the parser: every problem
 * once, at its line. */
static void test_bad_posts(void **state)
{
    (void)state;
    const expected e[] = {
        {5, "post 'lens': the fisheye model has the coefficients k1 k2 k3 k4 only, not k5"},
        {8, "post.sensor.iso must be an ISO > 0, but its distribution reaches [-5, 100]"},
        {9, "post.sensor.on: <probability value=\"1.5\">: a probability must be between 0 and 1"},
        {11, "post 'sensor2': a <post type=\"noise\"> is already defined at line 7 ('sensor'); "
             "the stage applies each type once, in a fixed order"},
        {12, "post name 'a.b': '.' is not allowed in post names"},
        {13, "post 'lens' is already defined at line 4"},
        {14, "post 'j': a jpeg has no curve attribute"},
        {14, "post.j.quality must be a JPEG quality in [1, 100], but its distribution reaches "
             "[101, 101]"},
        {16, "<disable post=\"nothing\">: the scenario has no <post name=\"nothing\">"},
        {18, "post 'sensor' is already disabled at line 17"},
    };
    expect_problems("posts", e, N(e), N(e));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad_post_param),
        cmocka_unit_test(test_bad_posts),
        cmocka_unit_test(test_car_hdri_coordinates),
        cmocka_unit_test(test_explicit_and_auto_coordinates),
        cmocka_unit_test(test_all_auto_coordinates),
        cmocka_unit_test(test_distributions_and_names),
        cmocka_unit_test(test_restart_and_intrinsics),
        cmocka_unit_test(test_splits_and_variants),
        cmocka_unit_test(test_invalid_arguments),
        cmocka_unit_test(test_bad_malformed),
        cmocka_unit_test(test_bad_schema_element),
        cmocka_unit_test(test_bad_schema_attribute),
        cmocka_unit_test(test_bad_coordinate_twice),
        cmocka_unit_test(test_bad_duplicate_param),
        cmocka_unit_test(test_bad_duplicate_object),
        cmocka_unit_test(test_bad_duplicate_light),
        cmocka_unit_test(test_bad_duplicate_split),
        cmocka_unit_test(test_bad_order_unknown),
        cmocka_unit_test(test_bad_override_unknown),
        cmocka_unit_test(test_bad_restart_not_a_model),
        cmocka_unit_test(test_bad_uniform_min_max),
        cmocka_unit_test(test_bad_tabular_count),
        cmocka_unit_test(test_bad_tabular_zero_weights),
        cmocka_unit_test(test_bad_loguniform_min),
        cmocka_unit_test(test_bad_normal_stddev),
        cmocka_unit_test(test_bad_sun_power),
        cmocka_unit_test(test_bad_fov_and_intrinsics),
        cmocka_unit_test(test_bad_override_numeric_with_filters),
        cmocka_unit_test(test_bad_override_model_with_distribution),
        cmocka_unit_test(test_bad_doctype_entity),
        cmocka_unit_test(test_bad_all_reported),
        cmocka_unit_test(test_effects),
        cmocka_unit_test(test_effects_keep_coordinates),
        cmocka_unit_test(test_bad_effects),
        cmocka_unit_test(test_bad_effect_param),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    sp__xml_cleanup();
    return rc;
}
