/*
 * test_sampler.c - binding a scenario to a database and resolving samples
 * (native/src/dataset/sampler*.c): binding errors with file:line, material
 * compatibility, distributions and weighted selections end to end, restart
 * per model, the render order, ablation variants, splits (points, pools),
 * determinism, the slot="*" rule, and the API's error paths.
 *
 * Databases: the bundled materials_db, and tests/fixtures/sampler_db (pools,
 * a model with several dummy slots).  Scenarios: the examples in scenarios/ and
 * tests/fixtures/scenarios/{sampler,bind,good}/.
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

#include "dataset/sequence_internal.h"
#include "dataset/sampler_internal.h"
#include "synthpipe/database.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "synthpipe/sequence.h"
#include "testutil.h"

#define N(a) (sizeof(a) / sizeof *(a))

static sp_database *g_db;     /* materials_db */
static sp_database *g_fixdb;  /* tests/fixtures/sampler_db */
static sp_database *g_fxdb;   /* tests/fixtures/effects_db */

/* ---------------------------------------------------------------------- */
/* helpers                                                                */

static sp_database *open_db(const char *rel)
{
    char *dir = tu_src(rel);
    assert_non_null(dir);
    sp_database *db = tu_open_db(dir);
    free(dir);
    return db;
}

static int group_setup(void **state)
{
    (void)state;
    g_db = open_db("materials_db");
    g_fixdb = open_db("tests/fixtures/sampler_db");
    g_fxdb = open_db("tests/fixtures/effects_db");
    return 0;
}

static int group_teardown(void **state)
{
    (void)state;
    sp_database_free(g_db);
    sp_database_free(g_fixdb);
    sp_database_free(g_fxdb);
    sp__xml_cleanup();
    return 0;
}

static sp_sampler *bind(const sp_scenario *sc, const sp_database *db,
                        const char *split, const char *variant)
{
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_sampler_options o = SP_SAMPLER_OPTIONS_DEFAULT;
    o.split = split;
    o.variant = variant;
    sp_sampler *s = NULL;
    sp_status st = sp_sampler_new(sc, db, &o, d, &s);
    if (st != SP_OK)
        sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    assert_non_null(s);
    assert_int_equal(sp_diagnostics_count(d), 0);
    sp_diagnostics_free(d);
    return s;
}

static sp_scene *resolve(const sp_sampler *s, uint64_t i)
{
    sp_scene *scene = NULL;
    assert_int_equal(sp_sampler_resolve(s, i, &scene), SP_OK);
    assert_non_null(scene);
    assert_int_equal(sp_scene_index(scene), i);
    return scene;
}

static const char *xml_of(sp_scene *scene, size_t *len)
{
    /* static: GCC 12 at -O3 takes the returned text for a pointer into this
     * frame (a false -Wdangling-pointer); the text belongs to the scene */
    static const char *x;
    x = NULL;
    size_t n = 0;
    assert_int_equal(sp_scene_xml(scene, &x, &n), SP_OK);
    assert_non_null(x);
    assert_int_equal(strlen(x), n);
    if (len)
        *len = n;
    return x;
}

static double pvalue(const sp_scene *scene, const char *name, const char **id)
{
    double v = -1;
    sp_status st = sp_scene_param(scene, name, &v, id);
    if (st != SP_OK)
        fail_msg("sp_scene_param(%s): %s", name, sp_status_string(st));
    return v;
}

static size_t pindex(const sp_scenario *sc, const char *name)
{
    long i = sp__scenario_find_param(sc, name);
    if (i < 0)
        fail_msg("no parameter '%s'", name);
    return (size_t)i;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

static int has_tag(const char *const *tags, size_t n, const char *t)
{
    for (size_t i = 0; i < n; i++)
        if (strcmp(tags[i], t) == 0)
            return 1;
    return 0;
}

static void assert_close(double a, double b, double tol, const char *what)
{
    if (!(fabs(a - b) <= tol))
        fail_msg("%s: %.6f, expected %.6f (tolerance %g)", what, a, b, tol);
}

/* Bind `rel` (a scenario) to db with split/variant; it must fail with
 * exactly one diagnostic: file ending in rel's file name, the line, and a
 * message containing msg. */
static void expect_bind_error(const char *rel, const sp_database *db,
                              const char *split, const char *variant, int line,
                              const char *msg)
{
    sp_scenario *sc = tu_load_scenario(rel);
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_sampler_options o = SP_SAMPLER_OPTIONS_DEFAULT;
    o.split = split;
    o.variant = variant;
    sp_sampler *s = (sp_sampler *)&s; /* must be reset to NULL */
    sp_status st = sp_sampler_new(sc, db, &o, d, &s);
    assert_int_equal(st, SP_ERROR_INVALID_INPUT);
    assert_null(s);
    const char *base = strrchr(rel, '/');
    int ok = sp_diagnostics_count(d) == 1 &&
             ends_with(sp_diagnostics_file(d, 0), base) &&
             sp_diagnostics_line(d, 0) == line &&
             strstr(sp_diagnostics_message(d, 0), msg) != NULL;
    if (!ok) {
        fprintf(stderr, "expected exactly: ...%s:%d: ...%s...\ngot:\n", base, line, msg);
        sp_diagnostics_print(d, stderr);
    }
    assert_true(ok);
    sp_diagnostics_free(d);
    sp_scenario_free(sc);
}

/* Lines of a text (pointers into a copy). */
typedef struct lines {
    char *buf;
    char **line;
    size_t count;
} lines;

static lines split_lines(const char *text)
{
    lines l = {0};
    l.buf = strdup(text);
    assert_non_null(l.buf);
    size_t cap = 16;
    l.line = malloc(cap * sizeof *l.line);
    assert_non_null(l.line);
    for (char *p = l.buf; *p;) {
        char *nl = strchr(p, '\n');
        if (l.count == cap) {
            cap *= 2;
            l.line = realloc(l.line, cap * sizeof *l.line);
            assert_non_null(l.line);
        }
        l.line[l.count++] = p;
        if (!nl)
            break;
        *nl = '\0';
        p = nl + 1;
    }
    return l;
}

static void free_lines(lines *l)
{
    free(l->buf);
    free(l->line);
}

/* Which lines may differ: the root <scene> line, lines containing one of
 * `mentions`, and the lines that start with one of `blocks`: with a
 * block_end, the whole block up to the next line starting with it; without,
 * that line alone. */
typedef struct allowed {
    const char *mentions[3];
    const char *blocks[2];
    const char *block_end;
} allowed;

static int starts_with(const char *s, const char *p) { return strncmp(s, p, strlen(p)) == 0; }

/* The lines of text that must be identical between two scenes (everything
 * not allowed to differ), as one string. */
static char *fixed_part(const char *text, const allowed *a)
{
    lines l = split_lines(text);
    sp__buf out = {0};
    int in_block = 0;
    for (size_t i = 0; i < l.count; i++) {
        const char *s = l.line[i];
        int skip = starts_with(s, "<scene ") || in_block;
        for (size_t k = 0; k < N(a->blocks) && a->blocks[k]; k++)
            if (starts_with(s, a->blocks[k])) {
                skip = 1;
                in_block = a->block_end != NULL; /* else: just this line */
            }
        if (in_block && a->block_end && starts_with(s, a->block_end))
            in_block = 0;
        for (size_t k = 0; k < N(a->mentions) && a->mentions[k]; k++)
            if (strstr(s, a->mentions[k]))
                skip = 1;
        if (!skip) {
            sp__buf_puts(&out, s);
            sp__buf_puts(&out, "\n");
        }
    }
    free_lines(&l);
    assert_false(out.failed);
    return out.data ? out.data : strdup("");
}

static const char *find_line(const char *text, const char *needle, char *buf, size_t cap)
{
    const char *hit = strstr(text, needle);
    if (!hit)
        return NULL;
    /* offsets, not pointer walks: GCC 12 at -O3 mistakes the walk back for
     * a dangling pointer (-Wdangling-pointer) */
    size_t start = (size_t)(hit - text);
    while (start > 0 && text[start - 1] != '\n')
        start--;
    const char *p = text + start;
    const char *e = strchr(p, '\n');
    size_t n = e ? (size_t)(e - p) : strlen(p);
    if (n >= cap)
        n = cap - 1;
    memcpy(buf, p, n);
    buf[n] = '\0';
    return buf;
}

/* ---------------------------------------------------------------------- */
/* binding errors                                                         */

static void test_bind_errors(void **state)
{
    (void)state;
    const char *B = "tests/fixtures/scenarios/bind/";
    char rel[256];
#define REL(f) (snprintf(rel, sizeof rel, "%s%s", B, (f)), rel)
    expect_bind_error(REL("unknown_class.xml"), g_db, NULL, NULL, 5,
                      "obj.model: unknown class 'truck'");
    expect_bind_error(REL("unknown_tag.xml"), g_db, NULL, NULL, 9,
                      "ship.model: no model of the database has any of the tags spaceship");
    expect_bind_error(REL("unknown_id.xml"), g_db, NULL, NULL, 8,
                      "environment: unknown environment id 'mars'");
    expect_bind_error(REL("no_material_rule.xml"), g_db, NULL, NULL, 8,
                      "object 'ball': model 'ball' has the dummy slot 'surface'");
    expect_bind_error(REL("rule_unknown_slot.xml"), g_db, NULL, NULL, 7,
                      "car.material.wheel: no candidate model of object 'car' has a dummy slot named 'wheel'");
    expect_bind_error(REL("class_weight.xml"), g_db, NULL, NULL, 7,
                      "car.material.paint: <weight class=\"car\">: classes apply to models only");
    expect_bind_error(REL("order_material.xml"), g_db, NULL, NULL, 4,
                      "<order by>: 'car.material.paint' is a material rule");
    /* a variant dropping the rule's override palette (the base binds) */
    expect_bind_error(REL("palette_mode.xml"), g_db, NULL, "plain", 12,
                      "car.material.paint: the rule draws a color from an override-mode palette");
    {
        sp_scenario *sc = tu_load_scenario(REL("palette_mode.xml"));
        sp_sampler *s = bind(sc, g_db, NULL, NULL);
        sp_sampler_free(s);
        sp_scenario_free(sc);
    }
    /* empty candidate lists in one split's pool; the other split binds */
    expect_bind_error(REL("empty_pool_model.xml"), g_fixdb, "val", NULL, 6,
                      "obj.model: no model matches ids=m_train in pool val");
    expect_bind_error(REL("empty_pool_material.xml"), g_fixdb, "train", NULL, 8,
                      "obj.material.trim: no material can fill slot 'trim' of model 'duo' in pool train");
    {
        sp_scenario *sc = tu_load_scenario(REL("empty_pool_model.xml"));
        sp_sampler *s = bind(sc, g_fixdb, "train", NULL);
        assert_int_equal(sp_sampler_count(s), 4);
        sp_sampler_free(s);
        sp_scenario_free(sc);
        sc = tu_load_scenario(REL("empty_pool_material.xml"));
        s = bind(sc, g_fixdb, "val", NULL);
        sp_scene *scene = resolve(s, 0);
        const char *id = NULL;
        pvalue(scene, "obj.material.trim", &id);
        assert_string_equal(id, "metal_val");
        sp_scene_free(scene);
        sp_sampler_free(s);
        sp_scenario_free(sc);
    }
#undef REL
    /* splits and variants by name */
    const char *splits = "tests/fixtures/scenarios/good/splits.xml";
    expect_bind_error(splits, g_db, "nope", NULL, 0, "the scenario has no split 'nope'");
    expect_bind_error(splits, g_db, "train", "nope", 0, "the scenario has no variant 'nope'");
    expect_bind_error(splits, g_db, NULL, NULL, 12, "the scenario declares splits: choose one (e.g. 'train')");
    expect_bind_error("scenarios/default.xml", g_db, "train", NULL, 0,
                      "the scenario has no split 'train'");
    expect_bind_error("scenarios/default.xml", g_db, NULL, "no-sun", 0,
                      "the scenario has no variant 'no-sun'");
}

/* ---------------------------------------------------------------------- */
/* compatibility                                                          */

static void test_compatibility(void **state)
{
    (void)state;
    sp_scenario *sc = tu_load_scenario("tests/fixtures/scenarios/sampler/compat.xml");
    sp_sampler *s = bind(sc, g_db, NULL, NULL);
    assert_int_equal(sp_sampler_count(s), 1000);
    const size_t nmod = sp_database_model_count(g_db), nmat = sp_database_material_count(g_db);
    /* seen[model][slot][material] for object "any" (primitives: one slot) */
    unsigned char *seen = calloc(nmod * 4 * nmat, 1);
    unsigned *model_seen = calloc(nmod, sizeof *model_seen);
    assert_non_null(seen);
    assert_non_null(model_seen);
    const long any_rule = (long)pindex(sc, "any.material.*");
    const long seat_rule = (long)pindex(sc, "furniture.material.seat");
    const long furn_rule = (long)pindex(sc, "furniture.material.*");
    size_t checked = 0, fixed = 0, tags = 0, target = 0, slots_drawn = 0;

    for (uint64_t i = 0; i < sp_sampler_count(s); i++) {
        sp_scene *scene = resolve(s, i);
        const char *xml = xml_of(scene, NULL);
        for (size_t oi = 0; oi < sc->object_count; oi++) {
            const sp__object_res *r = &scene->objects[oi];
            const sp_model_info *m = sp_database_model(g_db, r->model);
            assert_non_null(m);
            if (oi == 0)
                model_seen[r->model]++;
            assert_int_equal(r->slot_count, m->slot_count);
            slots_drawn += m->slot_count;
            for (size_t si = 0; si < m->slot_count; si++) {
                const sp__slot_choice *c = &r->slots[si];
                const sp_slot_info *slot = &m->slots[si];
                const sp_material_info *mat = sp_database_material(g_db, c->material);
                assert_ptr_equal(c->slot, slot);
                assert_non_null(mat);
                /* the compatibility rule, checked independently ... */
                switch (slot->kind) {
                case SP_SLOT_FIXED:
                    assert_int_equal(c->material, slot->material);
                    assert_int_equal(c->rule, -1);
                    fixed++;
                    break;
                case SP_SLOT_TAGS: {
                    assert_true(mat->kinds & SP_KIND_UNIVERSAL);
                    int share = 0;
                    for (size_t t = 0; t < slot->tag_count; t++)
                        share |= has_tag(mat->tags, mat->tag_count, slot->tags[t]);
                    assert_true(share);
                    tags++;
                    break;
                }
                case SP_SLOT_TARGET:
                    assert_true(mat->kinds & SP_KIND_TARGETED);
                    assert_true(has_tag(mat->targets, mat->target_count, slot->target));
                    target++;
                    break;
                }
                /* ... and by the database's own predicate */
                assert_int_equal(sp_material_fits_slot(mat, slot), 1);
                /* the rule that filled it, and its filters */
                if (slot->kind != SP_SLOT_FIXED) {
                    if (oi == 0) {
                        assert_int_equal(c->rule, any_rule);
                        assert_true(si < 4);
                        seen[(r->model * 4 + si) * nmat + c->material] = 1;
                    } else if (strcmp(slot->name, "seat") == 0) {
                        assert_int_equal(c->rule, seat_rule);
                        assert_true(has_tag(mat->tags, mat->tag_count, "fabric"));
                    } else {
                        assert_int_equal(c->rule, furn_rule);
                        assert_true(strcmp(mat->id, "oak_planks") == 0 ||
                                    strcmp(mat->id, "walnut") == 0 ||
                                    strcmp(mat->id, "pine") == 0);
                    }
                }
                /* the scene description says the same */
                char needle[256];
                snprintf(needle, sizeof needle, "<slot name=\"%s\" material=\"%s\" rule=\"%s\"",
                         slot->name, mat->id,
                         c->rule >= 0 ? sc->params[c->rule].name : "fixed");
                if (!strstr(xml, needle))
                    fail_msg("scene %llu: no '%s' in the XML", (unsigned long long)i, needle);
                checked++;
            }
        }
        sp_scene_free(scene);
    }
    /* every slot of both objects' models, 1000 samples: more than one slot
     * per object on average (chairs, tables, the TV, the car...) */
    assert_int_equal(checked, slots_drawn);
    assert_true(checked > 2000);
    assert_true(fixed > 0 && tags > 0 && target > 0);
    /* every model was drawn, and every legal material of each of its slots
     * was drawn at least once: the candidate lists are complete */
    for (size_t mi = 0; mi < nmod; mi++) {
        const sp_model_info *m = sp_database_model(g_db, mi);
        if (!model_seen[mi])
            fail_msg("model %s never drawn", m->id);
        for (size_t si = 0; si < m->slot_count; si++) {
            size_t cand[64], n = 0;
            assert_int_equal(sp_database_slot_candidates(g_db, &m->slots[si], SP_POOL_ALL,
                                                         cand, N(cand), &n), SP_OK);
            if (m->slots[si].kind == SP_SLOT_FIXED)
                continue;
            for (size_t k = 0; k < n; k++)
                if (!seen[(mi * 4 + si) * nmat + cand[k]])
                    fail_msg("model %s slot %s: legal material %s never drawn", m->id,
                             m->slots[si].name, sp_database_material(g_db, cand[k])->id);
            /* and nothing else */
            for (size_t k = 0; k < nmat; k++)
                if (seen[(mi * 4 + si) * nmat + k])
                    assert_int_equal(sp_material_fits_slot(sp_database_material(g_db, k),
                                                           &m->slots[si]), 1);
        }
    }
    free(seen);
    free(model_seen);
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

/* ---------------------------------------------------------------------- */
/* distributions end to end                                               */

static void check_tabular(const char *rel, sp_sequence_kind kind, int relative)
{
    sp_scenario *sc = tu_load_scenario(rel);
    assert_int_equal(sp_scenario_sequence(sc), kind);
    sp_sampler *s = bind(sc, g_db, NULL, NULL);
    const uint64_t n = sp_sampler_count(s);
    assert_int_equal(n, 100000);
    static const double values[] = {10, 20, 30, 40, 50, 60};
    static const double weights[] = {1, 0, 2, 3, 4, 0};
    unsigned long count[N(values)] = {0};
    for (uint64_t i = 0; i < n; i++) {
        sp_scene *scene = resolve(s, i);
        double v = pvalue(scene, "user.level", NULL);
        size_t k = 0;
        while (k < N(values) && values[k] != v)
            k++;
        if (k == N(values))
            fail_msg("sample %llu: value %g is not in the table", (unsigned long long)i, v);
        count[k]++;
        sp_scene_free(scene);
    }
    for (size_t k = 0; k < N(values); k++) {
        double p = weights[k] / 10.0, f = (double)count[k] / (double)n;
        char what[64];
        snprintf(what, sizeof what, "%s: frequency of %g", rel, values[k]);
        if (weights[k] == 0)
            assert_int_equal(count[k], 0);
        else
            /* Sobol: within 1% of the weight; random: within 1 point */
            assert_close(f, p, relative ? 0.01 * p : 0.01, what);
    }
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

static void test_tabular_frequencies(void **state)
{
    (void)state;
    check_tabular("tests/fixtures/scenarios/sampler/tabular_sobol.xml", SP_SEQUENCE_SOBOL, 1);
    check_tabular("tests/fixtures/scenarios/sampler/tabular_random.xml", SP_SEQUENCE_RANDOM, 0);
}

static size_t id_index(const char *const *ids, size_t n, const char *id)
{
    for (size_t i = 0; i < n; i++)
        if (strcmp(ids[i], id) == 0)
            return i;
    fail_msg("unexpected id '%s'", id);
    return 0;
}

static void test_weighted_selection(void **state)
{
    (void)state;
    sp_scenario *sc = tu_load_scenario("tests/fixtures/scenarios/sampler/weights.xml");
    sp_sampler *s = bind(sc, g_db, NULL, NULL);
    const uint64_t n = sp_sampler_count(s);
    assert_int_equal(n, 30000);

    static const char *const models[] = {"ball", "crate", "cup"};
    static const double pm[] = {3.0 / 6, 1.0 / 6, 2.0 / 6};
    static const char *const paints[] = {"car_paint_blue", "car_paint_red", "car_paint_white"};
    static const double pp[] = {0.5, 0, 0.5};
    static const char *const envs[] = {"city", "courtyard", "forest", "night", "sunrise", "sunset"};
    static const double pe[] = {3.0 / 13, 3.0 / 13, 3.0 / 13, 1.0 / 13, 3.0 / 13, 0};
    static const double pc[] = {3.0 / 9, 0, 3.0 / 9, 1.0 / 9, 2.0 / 9, 0};
    unsigned long cm[3] = {0}, cp[3] = {0}, ce[6] = {0}, cc[6] = {0};

    const size_t color_param = pindex(sc, "car.material.paint.color");
    const sp__selection *pal = &sc->params[pindex(sc, "car.material.paint")].sel;
    assert_int_equal(pal->palette_count, 6);
    for (uint64_t i = 0; i < n; i++) {
        sp_scene *scene = resolve(s, i);
        const char *id = NULL;
        double pos = pvalue(scene, "obj.model", &id);
        size_t k = id_index(models, 3, id);
        assert_true(pos == (double)k); /* the candidate position, in id order */
        cm[k]++;
        pvalue(scene, "car.material.paint", &id);
        cp[id_index(paints, 3, id)]++;
        pvalue(scene, "environment", &id);
        ce[id_index(envs, 6, id)]++;
        double ci = pvalue(scene, "car.material.paint.color", NULL);
        assert_true(ci >= 0 && ci < 6 && ci == floor(ci));
        cc[(size_t)ci]++;
        assert_true(scene->values[color_param].value == ci);
        /* the chosen color is applied to the car's paint slot */
        const sp__slot_choice *c = &scene->objects[1].slots[0];
        assert_true(c->has_color);
        assert_memory_equal(c->color, pal->palette[(size_t)ci].rgb, sizeof c->color);
        assert_string_equal(c->color_name, pal->palette[(size_t)ci].name);
        /* ... and written as the base color of the car's slot */
        if (i % 97 == 0) {
            char want[160], f[3][32];
            for (int j = 0; j < 3; j++)
                sp__format_float(f[j], (float)c->color[j]);
            snprintf(want, sizeof want, "rule=\"car.material.paint\" u=");
            const char *xml = xml_of(scene, NULL), *slot = strstr(xml, want);
            assert_non_null(slot);
            snprintf(want, sizeof want, "\n      <base_color value=\"%s %s %s\"/>\n", f[0], f[1], f[2]);
            const char *bc = strstr(slot, "\n      <base_color ");
            assert_non_null(bc);
            assert_memory_equal(bc, want, strlen(want));
        }
        sp_scene_free(scene);
    }
    for (size_t k = 0; k < 3; k++) {
        assert_close((double)cm[k] / n, pm[k], 0.01, models[k]);
        assert_close((double)cp[k] / n, pp[k], 0.01, paints[k]);
    }
    assert_int_equal(cp[1], 0);
    for (size_t k = 0; k < 6; k++) {
        assert_close((double)ce[k] / n, pe[k], 0.01, envs[k]);
        assert_close((double)cc[k] / n, pc[k], 0.01, pal->palette[k].name);
        if (pe[k] == 0)
            assert_int_equal(ce[k], 0);
        if (pc[k] == 0)
            assert_int_equal(cc[k], 0);
    }
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

/* ---------------------------------------------------------------------- */
/* restart per model                                                      */

static void test_restart_per_model(void **state)
{
    (void)state;
    sp_scenario *sc = tu_load_scenario("scenarios/pose-restart.xml");
    sp_sampler *s = bind(sc, g_db, NULL, NULL);
    const uint64_t per = 64;
    static const char *const models[] = {"ball", "book", "crate", "cup", "tv", "tv_screen_panel"};
    assert_int_equal(sp_sampler_count(s), per * N(models));
    const uint32_t dims = sp_sampler_dimensions(s);
    assert_int_equal(dims, 10);
    double *u0 = malloc(dims * sizeof *u0), *u1 = malloc(dims * sizeof *u1);
    assert_non_null(u0);
    assert_non_null(u1);
    const size_t model_param = pindex(sc, "object.model");
    const size_t material_param = pindex(sc, "object.material.*");
    const allowed a = {{"name=\"object.model\"", NULL, NULL}, {"  <object ", NULL}, "  </object>"};
    for (uint64_t k = 0; k < per; k++) {
        sp_scene *base = resolve(s, k);
        char *base_fixed = fixed_part(xml_of(base, NULL), &a);
        assert_int_equal(sp_sampler_vector(s, k, u0), SP_OK);
        for (size_t m = 0; m < N(models); m++) {
            const uint64_t i = m * per + k;
            assert_int_equal(sp_sampler_vector(s, i, u1), SP_OK);
            assert_memory_equal(u0, u1, dims * sizeof *u0);
            sp_scene *sc2 = resolve(s, i);
            assert_int_equal(sc2->point, k);
            /* the model is iterated, not sampled */
            const char *id = NULL;
            assert_true(pvalue(sc2, "object.model", &id) == (double)m);
            assert_string_equal(id, models[m]);
            /* every other value is bit-identical to sample k's */
            for (size_t j = 0; j < sc->param_count; j++) {
                assert_memory_equal(&sc2->values[j].u, &base->values[j].u, sizeof(double));
                if (j == model_param || j == material_param)
                    continue;
                assert_memory_equal(&sc2->values[j].value, &base->values[j].value, sizeof(double));
                assert_int_equal(sc2->values[j].item, base->values[j].item);
            }
            assert_memory_equal(sc2->cam_matrix, base->cam_matrix, sizeof base->cam_matrix);
            assert_memory_equal(sc2->lights[0].direction, base->lights[0].direction,
                                sizeof base->lights[0].direction);
            /* and the description outside the object (camera, environment,
             * light, the sample) is byte-identical */
            char *fx = fixed_part(xml_of(sc2, NULL), &a);
            assert_string_equal(fx, base_fixed);
            free(fx);
            sp_scene_free(sc2);
        }
        free(base_fixed);
        sp_scene_free(base);
    }
    /* the cameras do vary from one sample to the next */
    assert_int_equal(sp_sampler_vector(s, 1, u1), SP_OK);
    assert_int_equal(sp_sampler_vector(s, 0, u0), SP_OK);
    assert_true(memcmp(u0, u1, dims * sizeof *u0) != 0);
    free(u0);
    free(u1);
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

/* ---------------------------------------------------------------------- */
/* render order                                                           */

/* sp_sampler_order must be a permutation of the indices that is sorted by
 * the resolved values of `keys` (non-decreasing, lexicographic), with ties
 * in index order.  Returns the order (owned) and the number of groups. */
static uint64_t *check_order(const sp_sampler *s, const char *const *keys, size_t nkeys,
                             size_t *groups_out)
{
    const uint64_t n = sp_sampler_count(s);
    uint64_t *order = malloc(n * sizeof *order);
    unsigned char *hit = calloc(n, 1);
    double *prev = calloc(nkeys, sizeof *prev), *k = calloc(nkeys, sizeof *k);
    assert_non_null(order);
    assert_non_null(hit);
    assert_non_null(prev);
    assert_non_null(k);
    assert_int_equal(sp_sampler_order(s, order), SP_OK);
    size_t groups = n ? 1 : 0;
    for (uint64_t p = 0; p < n; p++) {
        assert_true(order[p] < n);
        assert_false(hit[order[p]]);
        hit[order[p]] = 1;
        sp_scene *scene = resolve(s, order[p]);
        for (size_t j = 0; j < nkeys; j++)
            k[j] = pvalue(scene, keys[j], NULL);
        if (p > 0) {
            int c = 0;
            for (size_t j = 0; j < nkeys && !c; j++)
                c = k[j] < prev[j] ? -1 : k[j] > prev[j];
            if (c < 0)
                fail_msg("position %llu: keys decrease", (unsigned long long)p);
            if (c == 0)
                assert_true(order[p] > order[p - 1]);
            else
                groups++;
        }
        memcpy(prev, k, nkeys * sizeof *k);
        sp_scene_free(scene);
    }
    free(hit);
    free(prev);
    free(k);
    *groups_out = groups;
    return order;
}

static void test_order(void **state)
{
    (void)state;
    sp_scenario *so = tu_load_scenario("tests/fixtures/scenarios/sampler/order.xml");
    sp_scenario *sn = tu_load_scenario("tests/fixtures/scenarios/sampler/noorder.xml");
    sp_sampler *o = bind(so, g_db, NULL, NULL), *u = bind(sn, g_db, NULL, NULL);
    const uint64_t n = sp_sampler_count(o);
    assert_int_equal(n, 200);
    assert_int_equal(sp_sampler_count(u), n);
    /* grouped by environment, model, field of view: 3 x 4 x 2 groups */
    static const char *const keys[] = {"environment", "obj.model", "camera.fov"};
    size_t groups = 0;
    uint64_t *order = check_order(o, keys, N(keys), &groups);
    assert_int_equal(groups, 24);
    size_t moved = 0;
    for (uint64_t p = 0; p < n; p++)
        moved += order[p] != p;
    assert_true(moved > 0);
    /* without <order>: the natural order */
    uint64_t *plain = malloc(n * sizeof *plain);
    assert_non_null(plain);
    assert_int_equal(sp_sampler_order(u, plain), SP_OK);
    for (uint64_t p = 0; p < n; p++)
        assert_int_equal(plain[p], p);
    /* the order never changes a scene's content */
    for (uint64_t i = 0; i < n; i++) {
        sp_scene *a = resolve(o, i), *b = resolve(u, i);
        size_t la, lb;
        const char *xa = xml_of(a, &la), *xb = xml_of(b, &lb);
        assert_int_equal(la, lb);
        assert_string_equal(xa, xb);
        sp_scene_free(a);
        sp_scene_free(b);
    }
    free(order);
    free(plain);
    sp_sampler_free(o);
    sp_sampler_free(u);
    sp_scenario_free(so);
    sp_scenario_free(sn);
}

/* With restart per model the order keys use the iterated model. */
static void test_order_with_restart(void **state)
{
    (void)state;
    sp_scenario *sc = tu_load_scenario("tests/fixtures/scenarios/sampler/restart_order.xml");
    sp_sampler *s = bind(sc, g_db, NULL, NULL);
    assert_int_equal(sp_sampler_count(s), 48);
    static const char *const keys[] = {"obj.model", "environment"};
    size_t groups = 0;
    uint64_t *order = check_order(s, keys, N(keys), &groups);
    assert_int_equal(groups, 6);
    /* model m owns indices [16 m, 16 m + 16): the first 16 positions are
     * model 0's samples, and so on */
    for (uint64_t p = 0; p < 48; p++)
        assert_int_equal(order[p] / 16, p / 16);
    /* cup has weight 0 but restart iterates every candidate: 16 samples */
    static const char *const models[] = {"ball", "crate", "cup"};
    for (uint64_t i = 0; i < 48; i++) {
        sp_scene *scene = resolve(s, i);
        const char *id = NULL;
        assert_true(pvalue(scene, "obj.model", &id) == (double)(i / 16));
        assert_string_equal(id, models[i / 16]);
        sp_scene_free(scene);
    }
    free(order);
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

/* ---------------------------------------------------------------------- */
/* ablation variants                                                      */

/* Compare every sample of `variant` with the base: the sample vectors and
 * every parameter but `changed` (u, value, item) are bit-identical, the
 * changed one keeps its u; the XML outside the lines `a` allows is
 * byte-identical, and the root line only gains variant="...".  Returns how
 * many samples changed `changed`'s value or item. */
static size_t compare_variant(const char *rel, const sp_database *db, const char *split,
                              const char *variant, const char *const *changed,
                              size_t nchanged, const allowed *a)
{
    sp_scenario *sc = tu_load_scenario(rel);
    sp_sampler *base = bind(sc, db, split, NULL), *var = bind(sc, db, split, variant);
    assert_int_equal(sp_sampler_count(var), sp_sampler_count(base));
    assert_int_equal(sp_sampler_dimensions(var), sp_sampler_dimensions(base));
    size_t differ = 0;
    for (uint64_t i = 0; i < sp_sampler_count(base); i++) {
        sp_scene *b = resolve(base, i), *v = resolve(var, i);
        assert_int_equal(b->point, v->point);
        assert_memory_equal(b->u, v->u, sp_sampler_dimensions(base) * sizeof(double));
        int this_differs = 0;
        for (size_t j = 0; j < sc->param_count; j++) {
            assert_memory_equal(&b->values[j].u, &v->values[j].u, sizeof(double));
            int is_changed = 0;
            for (size_t c = 0; c < nchanged; c++)
                is_changed |= strcmp(sc->params[j].name, changed[c]) == 0;
            if (is_changed) {
                this_differs |= b->values[j].value != v->values[j].value ||
                                b->values[j].item != v->values[j].item;
                continue;
            }
            if (memcmp(&b->values[j].value, &v->values[j].value, sizeof(double)) != 0 ||
                b->values[j].item != v->values[j].item)
                fail_msg("%s/%s sample %llu: '%s' changed", rel, variant,
                         (unsigned long long)i, sc->params[j].name);
        }
        differ += this_differs;
        const char *xb = xml_of(b, NULL), *xv = xml_of(v, NULL);
        char *fb = fixed_part(xb, a), *fv = fixed_part(xv, a);
        assert_string_equal(fb, fv);
        free(fb);
        free(fv);
        /* root line: the base's with variant="..." before the '>' */
        char rb[512], rv[512], want[600];
        assert_non_null(find_line(xb, "<scene ", rb, sizeof rb));
        assert_non_null(find_line(xv, "<scene ", rv, sizeof rv));
        size_t lb = strlen(rb);
        assert_true(lb > 0 && rb[lb - 1] == '>');
        snprintf(want, sizeof want, "%.*s variant=\"%s\">", (int)(lb - 1), rb, variant);
        assert_string_equal(rv, want);
        sp_scene_free(b);
        sp_scene_free(v);
    }
    sp_sampler_free(base);
    sp_sampler_free(var);
    sp_scenario_free(sc);
    return differ;
}

static void test_ablation_variants(void **state)
{
    (void)state;
    const char *street = "scenarios/street-ablation.xml";
    {
        const char *ch[] = {"light.sun.strength"};
        const allowed a = {{"name=\"light.sun.strength\"", NULL, NULL}, {"  <light name=\"sun\"", NULL}, NULL};
        size_t d = compare_variant(street, g_db, NULL, "no-sun", ch, 1, &a);
        assert_int_equal(d, 128); /* base strength is uniform in [1, 4] */
        /* and in the sun's line only the strength differs */
        sp_scenario *sc = tu_load_scenario(street);
        sp_sampler *b = bind(sc, g_db, NULL, NULL), *v = bind(sc, g_db, NULL, "no-sun");
        for (uint64_t i = 0; i < sp_sampler_count(b); i++) {
            sp_scene *x = resolve(b, i), *y = resolve(v, i);
            char lb[512], lv[512], want[600];
            assert_non_null(find_line(xml_of(x, NULL), "  <light name=\"sun\"", lb, sizeof lb));
            assert_non_null(find_line(xml_of(y, NULL), "  <light name=\"sun\"", lv, sizeof lv));
            const char *st = strstr(lb, " strength=\"");
            assert_non_null(st);
            const char *end = strchr(st + 11, '"');
            assert_non_null(end);
            snprintf(want, sizeof want, "%.*s strength=\"0\"%s", (int)(st - lb), lb, end + 1);
            assert_string_equal(lv, want);
            assert_true(pvalue(y, "light.sun.strength", NULL) == 0);
            sp_scene_free(x);
            sp_scene_free(y);
        }
        sp_sampler_free(b);
        sp_sampler_free(v);
        sp_scenario_free(sc);
    }
    {
        /* <set>: the amount's param and the dirt effects change */
        const char *ch[] = {"effect.dirt.amount"};
        const allowed a = {{"name=\"effect.dirt.amount\"", "<effect type=\"dirt\"", NULL},
                           {NULL, NULL}, NULL};
        size_t d = compare_variant(street, g_db, NULL, "light-dirt", ch, 1, &a);
        assert_true(d >= 127);
    }
    {
        /* <disable>: no parameter changes, only the dirt effects go */
        const allowed a = {{"<effect type=\"dirt\"", NULL, NULL}, {NULL, NULL}, NULL};
        assert_int_equal(compare_variant(street, g_db, NULL, "no-dirt", NULL, 0, &a), 0);
    }
    {
        /* fixed-sign always shows road_sign_plate (position 0 of one
         * candidate instead of 0 or 1 of [road_sign road_sign_plate]: the
         * value changes in every sample), and only the sign changes */
        const char *ch[] = {"sign.model", "sign.material.*"};
        const allowed a = {{"name=\"sign.model\"", "name=\"sign.material.*\"", NULL},
                           {"  <object name=\"sign\"", NULL}, "  </object>"};
        size_t d = compare_variant(street, g_db, NULL, "fixed-sign", ch, 2, &a);
        sp_scenario *sc = tu_load_scenario(street);
        sp_sampler *b = bind(sc, g_db, NULL, NULL), *v = bind(sc, g_db, NULL, "fixed-sign");
        size_t poles = 0;
        for (uint64_t i = 0; i < sp_sampler_count(b); i++) {
            sp_scene *x = resolve(b, i), *y = resolve(v, i);
            const char *id = NULL, *vid = NULL;
            pvalue(x, "sign.model", &id);
            assert_true(pvalue(y, "sign.model", &vid) == 0);
            assert_non_null(id);
            assert_string_equal(vid, "road_sign_plate");
            poles += strcmp(id, "road_sign") == 0;
            sp_scene_free(x);
            sp_scene_free(y);
        }
        sp_sampler_free(b);
        sp_sampler_free(v);
        sp_scenario_free(sc);
        assert_true(poles > 0 && poles < 128); /* both signs in the base */
        assert_int_equal(d, 128);
    }
    const char *splits = "tests/fixtures/scenarios/good/splits.xml";
    {
        /* a model override that does change the model (ball or crate ->
         * crate): only the model's param line and the object differ */
        const char *ch[] = {"obj.model", "obj.material.*"};
        const allowed a = {{"name=\"obj.model\"", NULL, NULL}, {"  <object name=\"obj\"", NULL}, "  </object>"};
        /* every sample: the position (crate was 1 of [ball crate], now 0
         * of [crate]) or the model (ball -> crate) changes */
        assert_int_equal(compare_variant(splits, g_db, "train", "crates", ch, 2, &a), 100);
        sp_scenario *sc = tu_load_scenario(splits);
        sp_sampler *b = bind(sc, g_db, "train", NULL), *v = bind(sc, g_db, "train", "crates");
        size_t balls = 0;
        for (uint64_t i = 0; i < 100; i++) {
            sp_scene *x = resolve(b, i), *y = resolve(v, i);
            const char *idx = NULL, *idy = NULL;
            pvalue(x, "obj.model", &idx);
            assert_true(pvalue(y, "obj.model", &idy) == 0);
            assert_string_equal(idy, "crate");
            balls += strcmp(idx, "ball") == 0;
            sp_scene_free(x);
            sp_scene_free(y);
        }
        assert_int_equal(balls, 50); /* half the base samples change model */
        sp_sampler_free(b);
        sp_sampler_free(v);
        sp_scenario_free(sc);
    }
    {
        /* a <set> in a variant wins over the split's override */
        const char *ch[] = {"camera.fov"};
        const allowed a = {{"name=\"camera.fov\"", NULL, NULL}, {"  <camera ", NULL}, NULL};
        assert_int_equal(compare_variant(splits, g_db, "train", "wide", ch, 1, &a), 100);
        sp_scenario *sc = tu_load_scenario(splits);
        sp_sampler *s = bind(sc, g_db, "train", "wide");
        sp_scene *scene = resolve(s, 3);
        assert_true(pvalue(scene, "camera.fov", NULL) == 90);
        assert_non_null(strstr(xml_of(scene, NULL), "<camera projection=\"perspective\" fov=\"90\">"));
        sp_scene_free(scene);
        sp_sampler_free(s);
        sp_scenario_free(sc);
    }
    {
        /* the paper's grey cars: the paint rule and its color change */
        const char *ch[] = {"car.material.paint", "car.material.paint.color"};
        const allowed a = {{"name=\"car.material.paint.color\"", NULL, NULL},
                           {"    <slot name=\"paint\"", NULL}, "    </slot>"};
        compare_variant("scenarios/car-hdri.xml", g_db, "test", "grey-cars", ch, 2, &a);
        sp_scenario *sc = tu_load_scenario("scenarios/car-hdri.xml");
        sp_sampler *s = bind(sc, g_db, "test", "grey-cars");
        for (uint64_t i = 0; i < sp_sampler_count(s); i++) {
            sp_scene *scene = resolve(s, i);
            const char *id = NULL;
            pvalue(scene, "car.material.paint", &id);
            assert_string_equal(id, "car_paint_white");
            const sp__slot_choice *c = &scene->objects[0].slots[0];
            assert_true(c->has_color && c->color[0] == 0.18 && c->color[2] == 0.19);
            assert_string_equal(c->color_name, "grey");
            sp_scene_free(scene);
        }
        sp_sampler_free(s);
        sp_scenario_free(sc);
    }
}

/* ---------------------------------------------------------------------- */
/* splits                                                                 */

static void check_pools(const sp_sampler *s, const sp_scene *scene, unsigned pools)
{
    const sp_database *db = g_fixdb;
    const sp_scenario *sc = s->scenario;
    for (size_t oi = 0; oi < sc->object_count; oi++) {
        const sp__object_res *r = &scene->objects[oi];
        const sp_model_info *m = sp_database_model(db, r->model);
        if (!(m->pools & pools))
            fail_msg("model %s is not in the split's pools", m->id);
        for (size_t si = 0; si < r->slot_count; si++) {
            const sp__slot_choice *c = &r->slots[si];
            const sp_material_info *mat = sp_database_material(db, c->material);
            assert_int_equal(sp_material_fits_slot(mat, c->slot), 1);
            if (c->slot->kind == SP_SLOT_FIXED)
                assert_int_equal(c->material, c->slot->material); /* whatever its pools */
            else if (!(mat->pools & pools))
                fail_msg("material %s is not in the split's pools", mat->id);
        }
    }
    const sp_environment_info *e = sp_database_environment(db, scene->env);
    if (!(e->pools & pools))
        fail_msg("environment %s is not in the split's pools", e->id);
}

static void test_splits_points_and_pools(void **state)
{
    (void)state;
    sp_scenario *sc = tu_load_scenario("tests/fixtures/scenarios/sampler/pools.xml");
    static const struct {
        const char *name;
        uint64_t samples, offset, seed;
        unsigned pools;
        const char *must[4];   /* ids that must be drawn */
        const char *never[8];  /* ids that must never be drawn */
    } sp[] = {
        {"train", 96, 0, 21, SP_POOL_TRAIN, {"m_train", "m_all", "e_train", "p_train"},
         {"m_val", "m_test", "e_val", "e_test", "p_val", "p_test", "metal_val", "scr_val"}},
        {"val", 32, 96, 5, SP_POOL_VAL, {"m_val", "e_val", "p_val", "scr_val"},
         {"m_train", "m_test", "e_train", "e_test", "p_train", "p_test", "scr_train", NULL}},
        {"test", 32, 4096, 21, SP_POOL_TEST, {"m_test", "e_test", "p_test", NULL},
         {"m_train", "m_val", "e_train", "e_val", "p_train", "p_val", "scr_train", "scr_val"}},
        {"trainval", 16, 4128, 21, SP_POOL_TRAIN | SP_POOL_VAL, {NULL},
         {"m_test", "e_test", "p_test", NULL}},
    };
    /* every point of every split, to check they are disjoint */
    uint64_t points[96 + 32 + 32 + 16];
    size_t np = 0;
    for (size_t k = 0; k < N(sp); k++) {
        sp_sampler *s = bind(sc, g_fixdb, sp[k].name, NULL);
        assert_int_equal(sp_sampler_count(s), sp[k].samples);
        const uint32_t dims = sp_sampler_dimensions(s);
        sp_sequence *seq = NULL;
        assert_int_equal(sp_sequence_new(SP_SEQUENCE_SOBOL_OWEN, dims, sp[k].seed, &seq), SP_OK);
        double *u = malloc(dims * sizeof *u), *w = malloc(dims * sizeof *w);
        assert_non_null(u);
        assert_non_null(w);
        sp__buf seen = {0};
        for (uint64_t i = 0; i < sp[k].samples; i++) {
            sp_scene *scene = resolve(s, i);
            assert_int_equal(scene->point, sp[k].offset + i);
            points[np++] = scene->point;
            /* the split's point and seed, also in the description */
            char needle[128];
            snprintf(needle, sizeof needle, " seed=\"%llu\" point=\"%llu\" ",
                     (unsigned long long)sp[k].seed, (unsigned long long)(sp[k].offset + i));
            const char *xml = xml_of(scene, NULL);
            assert_non_null(strstr(xml, needle));
            snprintf(needle, sizeof needle, " split=\"%s\">", sp[k].name);
            assert_non_null(strstr(xml, needle));
            assert_int_equal(sp_sampler_vector(s, i, u), SP_OK);
            assert_int_equal(sp_sequence_point(seq, sp[k].offset + i, w), SP_OK);
            assert_memory_equal(u, w, dims * sizeof *u);
            check_pools(s, scene, sp[k].pools);
            /* collect the ids drawn: models, environment, slot materials */
            for (size_t oi = 0; oi < sc->object_count; oi++) {
                const sp__object_res *r = &scene->objects[oi];
                sp__buf_printf(&seen, " %s ", sp_database_model(g_fixdb, r->model)->id);
                for (size_t si = 0; si < r->slot_count; si++)
                    if (r->slots[si].slot->kind != SP_SLOT_FIXED)
                        sp__buf_printf(&seen, " %s ",
                                       sp_database_material(g_fixdb, r->slots[si].material)->id);
            }
            sp__buf_printf(&seen, " %s ", sp_database_environment(g_fixdb, scene->env)->id);
            sp_scene_free(scene);
        }
        assert_false(seen.failed);
        for (size_t j = 0; j < N(sp[k].must) && sp[k].must[j]; j++) {
            char t[64];
            snprintf(t, sizeof t, " %s ", sp[k].must[j]);
            if (!strstr(seen.data, t))
                fail_msg("split %s never drew %s", sp[k].name, sp[k].must[j]);
        }
        for (size_t j = 0; j < N(sp[k].never) && sp[k].never[j]; j++) {
            char t[64];
            snprintf(t, sizeof t, " %s ", sp[k].never[j]);
            if (strstr(seen.data, t))
                fail_msg("split %s drew %s", sp[k].name, sp[k].never[j]);
        }
        sp__buf_free(&seen);
        free(u);
        free(w);
        sp_sequence_free(seq);
        sp_sampler_free(s);
    }
    assert_int_equal(np, N(points));
    for (size_t i = 0; i < np; i++)
        for (size_t j = i + 1; j < np; j++)
            assert_int_not_equal(points[i], points[j]);
    sp_scenario_free(sc);
}

/* A split's overrides replace the base distributions, keeping coordinates. */
static void test_split_overrides(void **state)
{
    (void)state;
    sp_scenario *sc = tu_load_scenario("tests/fixtures/scenarios/good/splits.xml");
    sp_sampler *tr = bind(sc, g_db, "train", NULL), *va = bind(sc, g_db, "val", NULL);
    sp_sampler *te = bind(sc, g_db, "test", NULL);
    assert_int_equal(sp_sampler_count(tr), 100);
    assert_int_equal(sp_sampler_count(va), 20);
    assert_int_equal(sp_sampler_count(te), 30);
    const size_t fov = pindex(sc, "camera.fov");
    size_t n30 = 0;
    for (uint64_t i = 0; i < 100; i++) {
        sp_scene *scene = resolve(tr, i);
        double f = pvalue(scene, "camera.fov", NULL);
        assert_true(f == 30 || f == 40);
        n30 += f == 30;
        assert_true(pvalue(scene, "user.x", NULL) == 2);
        /* the override maps the same coordinate */
        assert_true(scene->values[fov].u == scene->u[sc->params[fov].coord]);
        assert_int_equal(scene->point, i);
        sp_scene_free(scene);
    }
    assert_int_equal(n30, 50); /* a choice of 2 over 100 Sobol points */
    for (uint64_t i = 0; i < 20; i++) {
        sp_scene *scene = resolve(va, i);
        double f = pvalue(scene, "camera.fov", NULL), x = pvalue(scene, "user.x", NULL);
        assert_true(f >= 30 && f <= 60);
        assert_true(x >= 0 && x < 1);
        assert_int_equal(scene->point, 100 + i);
        sp_scene_free(scene);
    }
    sp_scene *scene = resolve(te, 29);
    assert_int_equal(scene->point, 1029);
    sp_scene_free(scene);
    sp_sampler_free(tr);
    sp_sampler_free(va);
    sp_sampler_free(te);
    sp_scenario_free(sc);
}

/* ---------------------------------------------------------------------- */
/* determinism                                                            */

static void test_determinism(void **state)
{
    (void)state;
    sp_scenario *sc1 = tu_load_scenario("scenarios/car-hdri.xml");
    sp_scenario *sc2 = tu_load_scenario("scenarios/car-hdri.xml");
    sp_database *db2 = open_db("materials_db");
    sp_sampler *s1 = bind(sc1, g_db, "test", NULL);
    sp_sampler *s2 = bind(sc2, db2, "test", NULL);
    assert_int_equal(sp_sampler_count(s1), 64);
    const uint32_t dims = sp_sampler_dimensions(s1);
    assert_int_equal(dims, 11);
    sp_sequence *seq = NULL;
    assert_int_equal(sp_sequence_new(SP_SEQUENCE_SOBOL_OWEN, dims, 2022, &seq), SP_OK);
    double u[11], w[11];
    for (uint64_t i = 0; i < 64; i++) {
        sp_scene *a = resolve(s1, i), *b = resolve(s1, i), *c = resolve(s2, i);
        size_t la, lb, lc;
        const char *xa = xml_of(a, &la), *xb = xml_of(b, &lb), *xc = xml_of(c, &lc);
        assert_int_equal(la, lb);
        assert_int_equal(la, lc);
        assert_memory_equal(xa, xb, la);
        assert_memory_equal(xa, xc, la);
        /* the XML is kept: asking again gives the same text */
        const char *xa2 = xml_of(a, NULL);
        assert_ptr_equal(xa, xa2);
        /* the vector is the sequence point offset + i (the test split
         * starts after the 192 training samples) */
        assert_int_equal(sp_sampler_vector(s1, i, u), SP_OK);
        assert_int_equal(sp_sequence_point(seq, 192 + i, w), SP_OK);
        assert_memory_equal(u, w, sizeof u);
        assert_memory_equal(a->u, u, sizeof u);
        assert_int_equal(a->point, 192 + i);
        sp_scene_free(a);
        sp_scene_free(b);
        sp_scene_free(c);
    }
    /* the train split: offset 0, and values bound as in the paper */
    sp_sampler *t = bind(sc1, g_db, "train", NULL);
    assert_int_equal(sp_sampler_count(t), 192);
    for (uint64_t i = 0; i < 192; i++) {
        assert_int_equal(sp_sampler_vector(t, i, u), SP_OK);
        assert_int_equal(sp_sequence_point(seq, i, w), SP_OK);
        assert_memory_equal(u, w, sizeof u);
        sp_scene *a = resolve(t, i);
        /* x0: the vertical angle, the split's choice 25 / 50 / 70 */
        double el = pvalue(a, "camera.elevation", NULL);
        assert_true(el == (u[0] < 1.0 / 3 ? 25 : u[0] < 2.0 / 3 ? 50 : 70));
        double yaw = pvalue(a, "car.yaw", NULL);
        assert_close(yaw, 360 * u[1], 1e-9, "car.yaw");
        double rot = pvalue(a, "environment.rotation", NULL);
        assert_close(rot, 360 * u[4], 1e-9, "environment.rotation");
        sp_scene_free(a);
    }
    sp_sampler_free(t);
    sp_sequence_free(seq);
    sp_sampler_free(s1);
    sp_sampler_free(s2);
    sp_database_free(db2);
    sp_scenario_free(sc1);
    sp_scenario_free(sc2);
}

/* ---------------------------------------------------------------------- */
/* slot="*"                                                               */

static uint32_t fixed32(double u) { return (uint32_t)(u * 4294967296.0); }

/* docs/format-scenario.md, material rules: r(name) = top 32 bits of
 * sp__hash64(FNV-1a-64(name)). */
static uint32_t documented_rotation(const char *name)
{
    uint64_t h = 0xcbf29ce484222325ull;
    for (const unsigned char *c = (const unsigned char *)name; *c; c++) {
        h ^= *c;
        h *= 0x100000001b3ull;
    }
    return (uint32_t)(sp__hash64(h) >> 32);
}

static void test_catch_all_rule(void **state)
{
    (void)state;
    sp_scenario *sc = tu_load_scenario("tests/fixtures/scenarios/sampler/star.xml");
    sp_sampler *s = bind(sc, g_fixdb, NULL, NULL);
    const size_t star = pindex(sc, "d.material.*"), trim = pindex(sc, "d.material.trim");
    const uint32_t cstar = sc->params[star].coord, ctrim = sc->params[trim].coord;
    assert_int_equal(cstar, 1);
    assert_int_equal(ctrim, 2);
    uint32_t shift_left = 0, shift_right = 0;
    size_t different = 0;
    unsigned char left_seen[32] = {0}, right_seen[32] = {0};
    for (uint64_t i = 0; i < sp_sampler_count(s); i++) {
        sp_scene *scene = resolve(s, i);
        const sp__object_res *r = &scene->objects[0];
        assert_int_equal(r->slot_count, 4);
        const sp__slot_choice *l = &r->slots[0], *rt = &r->slots[1], *t = &r->slots[2],
                              *b = &r->slots[3];
        assert_string_equal(l->slot->name, "left");
        assert_string_equal(rt->slot->name, "right");
        assert_string_equal(t->slot->name, "trim");
        assert_string_equal(b->slot->name, "bolt");
        assert_int_equal(l->rule, (int)star);
        assert_int_equal(rt->rule, (int)star);
        assert_int_equal(t->rule, (int)trim);
        assert_int_equal(b->rule, -1);
        assert_string_equal(sp_database_material(g_fixdb, b->material)->id, "bolt");
        /* a slot-specific rule uses its coordinate as is */
        assert_true(t->u == scene->u[ctrim]);
        /* the catch-all's slots: one coordinate, each slot rotated by its
         * own constant (Cranley-Patterson) shift */
        const uint32_t raw = fixed32(scene->u[cstar]);
        assert_true(l->u >= 0 && l->u < 1 && rt->u >= 0 && rt->u < 1);
        assert_true(l->u != rt->u);
        uint32_t sl = fixed32(l->u) - raw, sr = fixed32(rt->u) - raw;
        assert_true((double)fixed32(l->u) / 4294967296.0 == l->u); /* exact */
        if (i == 0) {
            shift_left = sl;
            shift_right = sr;
            assert_int_not_equal(shift_left, 0);
            assert_int_not_equal(shift_right, 0);
            assert_int_not_equal(shift_left, shift_right);
            assert_int_equal(shift_left, documented_rotation("left"));
            assert_int_equal(shift_right, documented_rotation("right"));
        } else {
            assert_int_equal(sl, shift_left);
            assert_int_equal(sr, shift_right);
        }
        /* legal materials, from the catch-all's candidates */
        for (size_t si = 0; si < 4; si++)
            assert_int_equal(sp_material_fits_slot(sp_database_material(g_fixdb, r->slots[si].material),
                                                   r->slots[si].slot), 1);
        const sp__slot_bind *bl = &s->objects[0].models[0].slots[0];
        assert_true(bl->catch_all);
        assert_int_equal(l->material, bl->cand[l->position]);
        different += l->material != rt->material;
        left_seen[l->material] = right_seen[rt->material] = 1;
        /* sp_scene_param gives the first slot the rule filled */
        const char *id = NULL;
        double pos = pvalue(scene, "d.material.*", &id);
        assert_string_equal(id, sp_database_material(g_fixdb, l->material)->id);
        assert_true(pos == (double)l->position);
        const char *xml = xml_of(scene, NULL);
        assert_non_null(strstr(xml, "<slot name=\"bolt\" material=\"bolt\" rule=\"fixed\">"));
        sp_scene_free(scene);
    }
    /* the two slots are not filled alike, and each sees every plastic */
    assert_true(different > sp_sampler_count(s) / 2);
    size_t nl = 0, nr = 0;
    for (size_t k = 0; k < 32; k++) {
        nl += left_seen[k];
        nr += right_seen[k];
    }
    size_t ncand = 0;
    assert_int_equal(sp_database_slot_candidates(g_fixdb,
                                                 &sp_database_model(g_fixdb, 0)->slots[0],
                                                 SP_POOL_ALL, NULL, 0, &ncand), SP_OK);
    assert_int_equal(ncand, 6); /* duo (first by id): left, plastic: 5 + scr_both */
    assert_int_equal(nl, 6);
    assert_int_equal(nr, 6);
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

/* ---------------------------------------------------------------------- */
/* API error paths                                                        */

static void test_api_errors(void **state)
{
    (void)state;
    sp_scenario *sc = tu_load_scenario("tests/fixtures/scenarios/one-object.xml");
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_sampler *s = NULL;
    assert_int_equal(sp_sampler_new(NULL, g_db, NULL, d, &s), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sampler_new(sc, NULL, NULL, d, &s), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sampler_new(sc, g_db, NULL, NULL, &s), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sampler_new(sc, g_db, NULL, d, NULL), SP_ERROR_INVALID_ARGUMENT);
    sp_sampler_options small = SP_SAMPLER_OPTIONS_DEFAULT;
    small.struct_size = sizeof(size_t);
    assert_int_equal(sp_sampler_new(sc, g_db, &small, d, &s), SP_ERROR_INVALID_ARGUMENT);
    assert_null(s);
    assert_int_equal(sp_diagnostics_count(d), 0);

    s = bind(sc, g_db, NULL, NULL);
    const uint64_t n = sp_sampler_count(s);
    assert_int_equal(n, 64);
    assert_int_equal(sp_sampler_dimensions(s), 11);
    double u[11];
    assert_int_equal(sp_sampler_vector(NULL, 0, u), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sampler_vector(s, 0, NULL), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sampler_vector(s, n, u), SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(sp_sampler_vector(s, UINT64_MAX, u), SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(sp_sampler_vector(s, n - 1, u), SP_OK);
    uint64_t order[64];
    assert_int_equal(sp_sampler_order(NULL, order), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sampler_order(s, NULL), SP_ERROR_INVALID_ARGUMENT);
    sp_scene *scene = (sp_scene *)&scene;
    assert_int_equal(sp_sampler_resolve(NULL, 0, &scene), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sampler_resolve(s, 0, NULL), SP_ERROR_INVALID_ARGUMENT);
    scene = (sp_scene *)&scene;
    assert_int_equal(sp_sampler_resolve(s, n, &scene), SP_ERROR_OUT_OF_RANGE);
    assert_null(scene);
    assert_int_equal(sp_sampler_resolve(s, UINT64_MAX, &scene), SP_ERROR_OUT_OF_RANGE);
    assert_null(scene);

    scene = resolve(s, n - 1);
    const char *x = NULL;
    size_t len = 0;
    assert_int_equal(sp_scene_xml(NULL, &x, &len), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_scene_xml(scene, NULL, &len), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_scene_xml(scene, &x, NULL), SP_OK); /* len is optional */
    assert_non_null(x);
    assert_non_null(strstr(x, "index=\"63\""));
    double v;
    const char *id;
    assert_int_equal(sp_scene_param(NULL, "camera.fov", &v, &id), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_scene_param(scene, NULL, &v, &id), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_scene_param(scene, "camera.zoom", &v, &id), SP_ERROR_NOT_FOUND);
    assert_int_equal(sp_scene_param(scene, "camera.fov", NULL, NULL), SP_OK);
    id = "x";
    assert_int_equal(sp_scene_param(scene, "camera.fov", &v, &id), SP_OK);
    assert_true(v == 40);
    assert_null(id); /* numbers have no id */
    assert_int_equal(sp_scene_param(scene, "environment", &v, &id), SP_OK);
    assert_non_null(id);
    size_t k;
    assert_int_equal(sp_database_find_environment(g_db, id, &k), SP_OK);
    assert_int_equal(scene->env, k);

    /* NULL handles are harmless */
    assert_int_equal(sp_sampler_count(NULL), 0);
    assert_int_equal(sp_sampler_dimensions(NULL), 0);
    assert_int_equal(sp_scene_index(NULL), 0);
    sp_scene_free(NULL);
    sp_sampler_free(NULL);

    sp_scene_free(scene);
    sp_sampler_free(s);
    sp_diagnostics_free(d);
    sp_scenario_free(sc);
}

/* ---------------------------------------------------------------------- */
/* procedural effects                                                     */

/* The acceptance of tests/fixtures/effects_db written out by hand
 * (docs/format-database.md#effect-acceptance): bit 0 dirt, 1 rust,
 * 2 scratches, 3 icing. */
static unsigned fx_accepts(const char *material, const char *cls)
{
    if (!strcmp(material, "steel"))
        return 2u | 4u;
    if (!strcmp(material, "glass"))
        return 0;
    return !strcmp(cls, "car") ? 1u | 4u : 0; /* paint, wood: the class */
}

/* The text of attribute `name` in the tag starting at `tag` (into buf). */
static const char *attr_in(const char *tag, const char *name, char *buf, size_t cap)
{
    char key[64];
    snprintf(key, sizeof key, " %s=\"", name);
    const char *end = strchr(tag, '>');
    const char *a = strstr(tag, key);
    assert_non_null(a);
    assert_true(a < end);
    a += strlen(key);
    const char *q = strchr(a, '"');
    assert_true((size_t)(q - a) < cap);
    memcpy(buf, a, (size_t)(q - a));
    buf[q - a] = '\0';
    return buf;
}

static double attr_double(const char *tag, const char *name)
{
    char b[64];
    return strtod(attr_in(tag, name, b, sizeof b), NULL);
}

/* Every slot of every scene of tests/fixtures/scenarios/good/effects.xml
 * gets exactly the effects the rule gives (scenario selection x database
 * acceptance, probability), in the scenario's order, with the drawn values;
 * the scene text has them as <effect> elements inside the slot. */
static void test_effects_resolve(void **state)
{
    (void)state;
    sp_scenario *sc = tu_load_scenario("tests/fixtures/scenarios/good/effects.xml");
    sp_sampler *s = bind(sc, g_fxdb, "all", NULL);
    /* frost (icing) is accepted by no material: a warning, not an error */
    const sp_diagnostics *w = sp_sampler_warnings(s);
    assert_int_equal(sp_diagnostics_count(w), 1);
    assert_int_equal(sp_diagnostics_line(w, 0), 30);
    assert_non_null(strstr(sp_diagnostics_message(w, 0),
                           "warning: effect 'frost' (icing) can apply to no slot"));
    size_t on_count = 0, seen[3] = {0, 0, 0};
    for (uint64_t i = 0; i < sp_sampler_count(s); i++) {
        sp_scene *scene = resolve(s, i);
        int on = pvalue(scene, "effect.grime.on", NULL) == 1.0;
        on_count += (size_t)on;
        const char *xml = xml_of(scene, NULL);
        const char *cursor = xml;
        for (size_t oi = 0; oi < sc->object_count; oi++) {
            const sp__object_res *r = &scene->objects[oi];
            const sp_model_info *m = sp_database_model(g_fxdb, r->model);
            const char *cls = sp_database_class(g_fxdb, m->class_index)->name;
            for (size_t k = 0; k < r->slot_count; k++) {
                const char *mat = sp_database_material(g_fxdb, r->slots[k].material)->id;
                unsigned acc = fx_accepts(mat, cls);
                size_t want[4], nwant = 0;
                if (on && (acc & 1u) && (!strcmp(cls, "car") || !strcmp(cls, "crate")))
                    want[nwant++] = 0; /* grime: classes car crate */
                if ((acc & 2u) && !strcmp(sc->objects[oi].name, "box") && !strcmp(mat, "steel"))
                    want[nwant++] = 1; /* rust: objects box, tags metal */
                if ((acc & 4u) && (!strcmp(mat, "steel") || !strcmp(mat, "paint")))
                    want[nwant++] = 2; /* scuffs: materials steel paint */
                assert_int_equal(r->slots[k].effect_count, nwant);
                for (size_t e = 0; e < nwant; e++) {
                    assert_int_equal(r->slots[k].effects[e], want[e]);
                    seen[want[e]]++;
                }
                /* the text: this slot's element, then its effects */
                char needle[128];
                snprintf(needle, sizeof needle, "<slot name=\"%s\" material=\"%s\"",
                         r->slots[k].slot->name, mat);
                const char *slot = strstr(cursor, needle);
                assert_non_null(slot);
                const char *close = strstr(slot, "</slot>");
                assert_non_null(close);
                const char *fx = slot;
                for (size_t e = 0; e < nwant; e++) {
                    fx = strstr(fx + 1, "<effect ");
                    assert_non_null(fx);
                    assert_true(fx < close);
                    char b[64];
                    static const char *const types[] = {"dirt", "rust", "scratches"};
                    assert_string_equal(attr_in(fx, "type", b, sizeof b), types[want[e]]);
                    assert_string_equal(attr_in(fx, "seed", b, sizeof b), (snprintf(needle, sizeof needle, "%u", r->effect_seed[want[e]]), needle));
                    if (want[e] == 0) {
                        assert_true(attr_double(fx, "amount") == pvalue(scene, "effect.grime.amount", NULL));
                        assert_true(attr_double(fx, "scale") == pvalue(scene, "effect.grime.scale", NULL));
                        assert_true(attr_double(fx, "extent-max") == pvalue(scene, "effect.grime.extent-max", NULL));
                        assert_true(attr_double(fx, "extent-min") == 0.0);
                        assert_string_equal(attr_in(fx, "color", b, sizeof b), "0.2 0.1 0.05");
                        assert_string_equal(attr_in(fx, "space", b, sizeof b), "object");
                        /* the seed: the drawn seed with the instance mixed in */
                        uint32_t base = (uint32_t)floor(pvalue(scene, "effect.grime.seed", NULL));
                        uint64_t h = sp__hash64(((uint64_t)base << 32) | (uint64_t)(oi + 1));
                        assert_int_equal(r->effect_seed[0], (uint32_t)(sp__hash64(h) >> 32));
                    } else if (want[e] == 1) {
                        assert_true(attr_double(fx, "amount") == 0.6);
                        assert_string_equal(attr_in(fx, "space", b, sizeof b), "world");
                        assert_string_equal(attr_in(fx, "color", b, sizeof b), "0.28 0.09 0.025");
                        /* undeclared: the type's defaults */
                        assert_true(attr_double(fx, "scale") == 0.2);
                        assert_true(attr_double(fx, "contrast") == 0.5);
                        /* no seed parameter: the sequence point's index */
                        uint64_t h = sp__hash64(((uint64_t)(uint32_t)scene->point << 32) |
                                               (uint64_t)(oi + 1));
                        assert_int_equal(r->effect_seed[1], (uint32_t)(sp__hash64(h + 1) >> 32));
                    } else {
                        assert_true(attr_double(fx, "angle") == pvalue(scene, "effect.scuffs.angle", NULL));
                        assert_true(attr_double(fx, "scale") == 0.05);
                    }
                }
                const char *extra = strstr(fx + 1, "<effect ");
                assert_true(extra == NULL || extra > close);
                cursor = close;
            }
        }
        /* objects get different patterns */
        assert_true(scene->objects[0].effect_seed[2] != scene->objects[1].effect_seed[2]);
        sp_scene_free(scene);
    }
    /* probability 0.75 over 64 points of a (0,1)-sequence: exactly 48 */
    assert_int_equal(on_count, 48);
    assert_true(seen[0] > 0 && seen[1] > 0 && seen[2] > 0);
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

/* Counts of dirt effect lines of the scenes of a sampler. */
static size_t count_in_scenes(const sp_sampler *s, const char *needle)
{
    size_t n = 0;
    for (uint64_t i = 0; i < sp_sampler_count(s); i++) {
        sp_scene *scene = resolve(s, i);
        for (const char *p = strstr(xml_of(scene, NULL), needle); p; p = strstr(p + 1, needle))
            n++;
        sp_scene_free(scene);
    }
    return n;
}

/* <disable effect>: the same dataset, every value and every other line
 * bit-identical, without that effect; <set> and <override> act on effect
 * parameters; splits override them too. */
static void test_effects_variants(void **state)
{
    (void)state;
    const char *rel = "tests/fixtures/scenarios/good/effects.xml";
    {
        const allowed a = {{"<effect type=\"dirt\"", NULL, NULL}, {NULL, NULL}, NULL};
        assert_int_equal(compare_variant(rel, g_fxdb, "all", "no-grime", NULL, 0, &a), 0);
        const allowed b = {{"<effect type=\"dirt\"", "<effect type=\"rust\"", NULL},
                           {NULL, NULL}, NULL};
        assert_int_equal(compare_variant(rel, g_fxdb, "all", "no-rust-no-grime", NULL, 0, &b), 0);
        const char *ch[] = {"effect.grime.on"};
        const allowed c = {{"<effect type=\"dirt\"", "name=\"effect.grime.on\"", NULL},
                           {NULL, NULL}, NULL};
        /* 16 of the 64 scenes had grime off */
        assert_int_equal(compare_variant(rel, g_fxdb, "all", "grime-always", ch, 1, &c), 16);
        const char *ch2[] = {"effect.grime.amount"};
        const allowed d = {{"<effect type=\"dirt\"", "name=\"effect.grime.amount\"", NULL},
                           {NULL, NULL}, NULL};
        assert_int_equal(compare_variant(rel, g_fxdb, "all", "grime-thin", ch2, 1, &d), 64);
    }
    sp_scenario *sc = tu_load_scenario(rel);
    sp_sampler *base = bind(sc, g_fxdb, "all", NULL);
    sp_sampler *off = bind(sc, g_fxdb, "all", "no-grime");
    sp_sampler *both = bind(sc, g_fxdb, "all", "no-rust-no-grime");
    sp_sampler *always = bind(sc, g_fxdb, "all", "grime-always");
    size_t dirt = count_in_scenes(base, "<effect type=\"dirt\"");
    assert_true(dirt > 0);
    assert_int_equal(count_in_scenes(off, "<effect type=\"dirt\""), 0);
    assert_int_equal(count_in_scenes(off, "<effect type=\"rust\""),
                     count_in_scenes(base, "<effect type=\"rust\""));
    assert_int_equal(count_in_scenes(both, "<effect type=\"rust\""), 0);
    assert_int_equal(count_in_scenes(both, "<effect type=\"scratches\""),
                     count_in_scenes(base, "<effect type=\"scratches\""));
    /* one car body per scene takes grime when it is on: 48 of 64, then all */
    assert_int_equal(dirt, 48);
    assert_int_equal(count_in_scenes(always, "<effect type=\"dirt\""), 64);
    /* a disabled effect that applies nowhere else gives no warning */
    assert_int_equal(sp_diagnostics_count(sp_sampler_warnings(off)), 1);
    sp_sampler_free(base);
    sp_sampler_free(off);
    sp_sampler_free(both);
    sp_sampler_free(always);
    /* the split's <set> */
    sp_sampler *low = bind(sc, g_fxdb, "lowdirt", NULL);
    for (uint64_t i = 0; i < sp_sampler_count(low); i++) {
        sp_scene *scene = resolve(low, i);
        assert_true(pvalue(scene, "effect.grime.amount", NULL) == 0.1);
        const char *fx = strstr(xml_of(scene, NULL), "<effect type=\"dirt\"");
        if (fx)
            assert_true(attr_double(fx, "amount") == 0.1);
        sp_scene_free(scene);
    }
    sp_sampler_free(low);
    sp_scenario_free(sc);
}

static void test_effects_bind_errors(void **state)
{
    (void)state;
    const char *B = "tests/fixtures/scenarios/bind/";
    char rel[256];
#define REL(f) (snprintf(rel, sizeof rel, "%s%s", B, (f)), rel)
    expect_bind_error(REL("effect_unknown_class.xml"), g_fxdb, NULL, NULL, 5,
                      "effect 'd': unknown class 'truck' (not declared in the database)");
    expect_bind_error(REL("effect_unknown_material.xml"), g_fxdb, NULL, NULL, 5,
                      "effect 'd': unknown material id 'unobtainium'");
    expect_bind_error(REL("effect_unknown_tag.xml"), g_fxdb, NULL, NULL, 5,
                      "effect 'd': no material of the database has any of the tags kryptonite");
    /* the base is fine (0.5 <= 0.5); the variants overlap */
    sp_scenario *sc = tu_load_scenario(REL("effect_extent.xml"));
    sp_sampler_free(bind(sc, g_fxdb, NULL, NULL));
    sp_scenario_free(sc);
    expect_bind_error(REL("effect_extent.xml"), g_fxdb, NULL, "overlap", 9,
                      "effect 'd': extent-min can exceed extent-max (extent-min reaches 0.5, "
                      "extent-max goes down to 0.4)");
    expect_bind_error(REL("effect_extent.xml"), g_fxdb, NULL, "low", 10,
                      "effect 'd': extent-min can exceed extent-max (extent-min reaches 0.6");
#undef REL
}

/* The bundled ablation example: every variant binds, disabling keeps
 * everything else, the per-object seeds are independent of the order and
 * of other effects. */
static void test_effects_ablation_example(void **state)
{
    (void)state;
    const char *rel = "scenarios/effects-ablation.xml";
    const allowed a = {{"<effect type=\"dirt\"", NULL, NULL}, {NULL, NULL}, NULL};
    assert_int_equal(compare_variant(rel, g_db, NULL, "no-dirt", NULL, 0, &a), 0);
    const allowed r = {{"<effect type=\"rust\"", NULL, NULL}, {NULL, NULL}, NULL};
    assert_int_equal(compare_variant(rel, g_db, NULL, "no-rust", NULL, 0, &r), 0);
    const allowed all = {{"<effect type=", NULL, NULL}, {NULL, NULL}, NULL};
    assert_int_equal(compare_variant(rel, g_db, NULL, "clean", NULL, 0, &all), 0);
    sp_scenario *sc = tu_load_scenario(rel);
    sp_sampler *base = bind(sc, g_db, NULL, NULL), *clean = bind(sc, g_db, NULL, "clean");
    assert_int_equal(sp_diagnostics_count(sp_sampler_warnings(base)), 0);
    assert_true(count_in_scenes(base, "<effect type=\"dirt\"") > 0);
    assert_true(count_in_scenes(base, "<effect type=\"rust\"") > 0);
    assert_true(count_in_scenes(base, "<effect type=\"scratches\"") > 0);
    assert_true(count_in_scenes(base, "<effect type=\"icing\"") > 0);
    assert_int_equal(count_in_scenes(clean, "<effect "), 0);
    sp_sampler_free(base);
    sp_sampler_free(clean);
    sp_scenario_free(sc);
}

/* sp_sampler_param_map: the sampler's own mapping, at any u.  For every
 * sample of the one-object scenario (the former default), every numeric, model and environment parameter at
 * the sample's coordinate gives the value sp_scene_param resolved; material
 * rules have none; the ends of the distributions; bad arguments. */
static void test_param_map(void **state)
{
    (void)state;
    sp_scenario *sc = tu_load_scenario("tests/fixtures/scenarios/one-object.xml");
    sp_sampler *s = bind(sc, g_db, NULL, NULL);
    const size_t np = sp_scenario_param_count(sc);
    double u[11];
    assert_int_equal(sp_sampler_dimensions(s), 11);
    for (uint64_t i = 0; i < sp_sampler_count(s); i++) {
        sp_scene *scene = resolve(s, i);
        assert_int_equal(sp_sampler_vector(s, i, u), SP_OK);
        for (size_t k = 0; k < np; k++) {
            const char *name = sp_scenario_param_name(sc, k);
            double uk = u[sp_scenario_param_coordinate(sc, k)];
            double mv = -1, sv = -2;
            const char *mid = NULL, *sid = NULL;
            sp_status st = sp_sampler_param_map(s, name, uk, &mv, &mid);
            if (strstr(name, ".material.")) {
                assert_int_equal(st, SP_ERROR_INVALID_ARGUMENT);
                continue;
            }
            assert_int_equal(st, SP_OK);
            sv = pvalue(scene, name, &sid);
            if (mv != sv)
                fail_msg("sample %llu, %s: param_map %.17g, resolved %.17g",
                         (unsigned long long)i, name, mv, sv);
            if (sid || mid) {
                assert_non_null(sid);
                assert_non_null(mid);
                assert_string_equal(mid, sid);
            }
        }
        sp_scene_free(scene);
    }
    /* the normal elevation: mean 20 at u = 0.5, clamped into [2, 60] */
    double v;
    assert_int_equal(sp_sampler_param_map(s, "camera.elevation", 0.5, &v, NULL), SP_OK);
    assert_true(v == 20.0);
    assert_int_equal(sp_sampler_param_map(s, "camera.elevation", 0.0, &v, NULL), SP_OK);
    assert_true(v == 2.0);
    assert_int_equal(sp_sampler_param_map(s, "camera.elevation", 1.0, &v, NULL), SP_OK);
    assert_true(v <= 60.0 && v > 40.0);
    /* uniform yaw in [0, 360): u clamped below 1 */
    assert_int_equal(sp_sampler_param_map(s, "object.yaw", 0.25, &v, NULL), SP_OK);
    assert_true(v == 90.0);
    assert_int_equal(sp_sampler_param_map(s, "object.yaw", 2.0, &v, NULL), SP_OK);
    assert_true(v < 360.0);
    const char *id = NULL;
    assert_int_equal(sp_sampler_param_map(s, "environment", 0.0, &v, &id), SP_OK);
    assert_true(v == 0.0);
    assert_non_null(id);
    assert_int_equal(sp_sampler_param_map(s, "environment", 0.0, NULL, NULL), SP_OK);
    assert_int_equal(sp_sampler_param_map(NULL, "camera.fov", 0.5, &v, NULL),
                     SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sampler_param_map(s, NULL, 0.5, &v, NULL), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sampler_param_map(s, "camera.zoom", 0.5, &v, NULL), SP_ERROR_NOT_FOUND);
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bind_errors),
        cmocka_unit_test(test_compatibility),
        cmocka_unit_test(test_tabular_frequencies),
        cmocka_unit_test(test_weighted_selection),
        cmocka_unit_test(test_restart_per_model),
        cmocka_unit_test(test_order),
        cmocka_unit_test(test_order_with_restart),
        cmocka_unit_test(test_ablation_variants),
        cmocka_unit_test(test_splits_points_and_pools),
        cmocka_unit_test(test_split_overrides),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_catch_all_rule),
        cmocka_unit_test(test_api_errors),
        cmocka_unit_test(test_param_map),
        cmocka_unit_test(test_effects_resolve),
        cmocka_unit_test(test_effects_variants),
        cmocka_unit_test(test_effects_bind_errors),
        cmocka_unit_test(test_effects_ablation_example),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
