/*
 * test_database.c - the materials database (native/src/dataset/database.c):
 * the bundled default database, the compatibility rule, candidate order and
 * pools, and one fixture per kind of problem (tests/fixtures/db/).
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
#include <sys/stat.h>
#include <unistd.h>

#include "synthpipe/database.h"
#include "render/mesh.h"
#include "testutil.h"

/* ---------------------------------------------------------------------- */
/* helpers                                                                */

static char *fixture_dir(const char *name)
{
    char rel[256];
    snprintf(rel, sizeof rel, "tests/fixtures/db/%s", name);
    char *p = tu_src(rel);
    assert_non_null(p);
    return p;
}

static char *join(const char *a, const char *b)
{
    size_t n = strlen(a) + strlen(b) + 2;
    char *r = malloc(n);
    assert_non_null(r);
    snprintf(r, n, "%s/%s", a, b);
    return r;
}

static void print_diags(const sp_diagnostics *d)
{
    sp_diagnostics_print(d, stderr);
}

static sp_database *open_ok(const char *dir)
{
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_database *db = NULL;
    sp_status st = sp_database_open(dir, d, &db);
    if (st != SP_OK)
        print_diags(d);
    assert_int_equal(st, SP_OK);
    assert_non_null(db);
    assert_int_equal(sp_diagnostics_count(d), 0);
    sp_diagnostics_free(d);
    return db;
}

typedef struct expected {
    const char *file;     /* relative to the database folder */
    int line;
    const char *message;  /* a substring of the message */
} expected;

/* Open dir, which must fail; every expected problem must be reported (file
 * exactly dir/file, the line, a message containing the substring).  When
 * count is not (size_t)-1 the number of diagnostics must be exactly it. */
static void expect_problems_in(const char *dir, const expected *e, size_t n,
                               size_t count)
{
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_database *db = (sp_database *)&db; /* must be reset to NULL */
    sp_status st = sp_database_open(dir, d, &db);
    assert_int_equal(st, SP_ERROR_INVALID_INPUT);
    assert_null(db);
    int ok = 1;
    for (size_t k = 0; k < n; k++) {
        char *file = e[k].file ? join(dir, e[k].file) : NULL;
        int found = 0;
        for (size_t i = 0; i < sp_diagnostics_count(d) && !found; i++)
            found = strcmp(sp_diagnostics_file(d, i), file ? file : dir) == 0 &&
                    sp_diagnostics_line(d, i) == e[k].line &&
                    strstr(sp_diagnostics_message(d, i), e[k].message) != NULL;
        if (!found) {
            fprintf(stderr, "missing diagnostic: %s:%d: ...%s...\n",
                    file ? file : dir, e[k].line, e[k].message);
            ok = 0;
        }
        free(file);
    }
    if (count != (size_t)-1 && sp_diagnostics_count(d) != count) {
        fprintf(stderr, "expected %zu diagnostics, got %zu\n", count,
                sp_diagnostics_count(d));
        ok = 0;
    }
    if (!ok) {
        fprintf(stderr, "diagnostics were:\n");
        print_diags(d);
    }
    sp_diagnostics_free(d);
    assert_true(ok);
}

static void expect_problems(const char *fixture, const expected *e, size_t n,
                            size_t count)
{
    char *dir = fixture_dir(fixture);
    expect_problems_in(dir, e, n, count);
    free(dir);
}

#define N(a) (sizeof(a) / sizeof *(a))

static size_t material_index(const sp_database *db, const char *id)
{
    size_t i = (size_t)-1;
    assert_int_equal(sp_database_find_material(db, id, &i), SP_OK);
    return i;
}

static const sp_model_info *model(const sp_database *db, const char *id)
{
    size_t i = 0;
    assert_int_equal(sp_database_find_model(db, id, &i), SP_OK);
    return sp_database_model(db, i);
}

static const sp_slot_info *slot(const sp_model_info *m, const char *name)
{
    for (size_t i = 0; i < m->slot_count; i++)
        if (strcmp(m->slots[i].name, name) == 0)
            return &m->slots[i];
    fail_msg("model %s has no slot %s", m->id, name);
    return NULL;
}

/* The candidate ids of a slot joined with ' ' (into buf). */
static const char *candidates(const sp_database *db, const sp_slot_info *s,
                              unsigned pools, char *buf, size_t size)
{
    size_t idx[64], count = 0;
    assert_int_equal(
        sp_database_slot_candidates(db, s, pools, idx, N(idx), &count), SP_OK);
    assert_true(count <= N(idx));
    buf[0] = '\0';
    for (size_t i = 0; i < count; i++) {
        const sp_material_info *m = sp_database_material(db, idx[i]);
        assert_non_null(m);
        if (i)
            strncat(buf, " ", size - strlen(buf) - 1);
        strncat(buf, m->id, size - strlen(buf) - 1);
    }
    return buf;
}

/* ---------------------------------------------------------------------- */
/* the bundled default database                                           */

static void test_bundled_counts_and_order(void **state)
{
    (void)state;
    char *dir = tu_src("materials_db");
    sp_database *db = open_ok(dir);
    assert_string_equal(sp_database_dir(db), dir);
    assert_string_equal(sp_database_name(db), "synthpipe default");
    assert_true(sp_database_material_count(db) >= 20);
    assert_true(sp_database_material_count(db) >= 28);
    assert_int_equal(sp_database_model_count(db), 15);
    assert_int_equal(sp_database_environment_count(db), 8);
    assert_int_equal(sp_database_class_count(db), 11);

    size_t universal = 0;
    for (size_t i = 0; i < sp_database_material_count(db); i++) {
        const sp_material_info *m = sp_database_material(db, i);
        if (i)
            assert_true(strcmp(sp_database_material(db, i - 1)->id, m->id) < 0);
        universal += (m->kinds & SP_KIND_UNIVERSAL) != 0;
        for (size_t t = 1; t < m->tag_count; t++)
            assert_true(strcmp(m->tags[t - 1], m->tags[t]) < 0);
        size_t k = 0;
        assert_int_equal(sp_database_find_material(db, m->id, &k), SP_OK);
        assert_int_equal(k, i);
    }
    assert_true(universal >= 14);
    for (size_t i = 1; i < sp_database_model_count(db); i++)
        assert_true(strcmp(sp_database_model(db, i - 1)->id,
                           sp_database_model(db, i)->id) < 0);
    for (size_t i = 1; i < sp_database_environment_count(db); i++)
        assert_true(strcmp(sp_database_environment(db, i - 1)->id,
                           sp_database_environment(db, i)->id) < 0);
    for (size_t i = 1; i < sp_database_class_count(db); i++)
        assert_true(strcmp(sp_database_class(db, i - 1)->name,
                           sp_database_class(db, i)->name) < 0);

    /* Every model is a mesh written by the add-on (scripts/gen_materials_db.py)
     * whose every slot holds triangles and has a candidate in every pool. */
    for (size_t i = 0; i < sp_database_model_count(db); i++) {
        const sp_model_info *m = sp_database_model(db, i);
        assert_int_equal(m->geometry, SP_GEOMETRY_MESH);
        char rel[128];
        snprintf(rel, sizeof rel, "materials_db/meshes/%s.spm", m->id);
        assert_string_equal(m->mesh_file, rel + strlen("materials_db/"));
        assert_true(m->slot_count >= 1);
        char *path = tu_src(rel);
        sp__mesh mesh;
        char *err = NULL;
        assert_int_equal(sp__mesh_load(path, (uint32_t)m->slot_count, &mesh, &err), SP_OK);
        assert_non_null(mesh.normals);
        assert_non_null(mesh.uvs);
        assert_true(mesh.triangle_count >= 2);
        assert_int_equal(mesh.slot_count, m->slot_count);
        unsigned used[16] = {0};
        assert_true(m->slot_count <= N(used));
        for (uint32_t t = 0; t < mesh.triangle_count; t++)
            used[mesh.slots[t]]++;
        for (size_t s = 0; s < m->slot_count; s++)
            assert_true(used[s] > 0);
        /* centred on the bounding box, like the primitives */
        for (int k = 0; k < 3; k++)
            assert_true(fabsf(mesh.bounds_min[k] + mesh.bounds_max[k]) < 1e-5f);
        sp__mesh_free(&mesh);
        free(path);
        assert_true(m->class_index < sp_database_class_count(db));
        assert_string_equal(sp_database_class(db, m->class_index)->name,
                            m->class_name);
        for (size_t s = 0; s < m->slot_count; s++) {
            const unsigned pools[] = {SP_POOL_TRAIN, SP_POOL_VAL, SP_POOL_TEST};
            for (size_t p = 0; p < N(pools); p++) {
                size_t count = 0;
                assert_int_equal(sp_database_slot_candidates(
                                     db, &m->slots[s], pools[p], NULL, 0, &count),
                                 SP_OK);
                assert_true(count >= 1);
            }
        }
    }
    const char *envs[] = {"city", "courtyard", "forest", "interior",
                          "night", "studio", "sunrise", "sunset"};
    for (size_t i = 0; i < N(envs); i++) {
        const sp_environment_info *e = sp_database_environment(db, i);
        assert_string_equal(e->id, envs[i]);
        char file[64];
        snprintf(file, sizeof file, "hdri/%s.exr", envs[i]);
        assert_string_equal(e->file, file);
        assert_true(e->intensity == 1.0f);
        assert_int_equal(e->pools, SP_POOL_ALL);
        assert_true(e->tag_count >= 2);
    }
    sp_database_free(db);
    free(dir);
}

static void test_bundled_known_materials(void **state)
{
    (void)state;
    char *dir = tu_src("materials_db");
    sp_database *db = open_ok(dir);

    const sp_material_info *g =
        sp_database_material(db, material_index(db, "glass_clear"));
    assert_string_equal(g->name, "Clear glass");
    assert_int_equal(g->kinds, SP_KIND_UNIVERSAL);
    assert_int_equal(g->tag_count, 1);
    assert_string_equal(g->tags[0], "glass");
    assert_int_equal(g->target_count, 0);
    assert_int_equal(g->pools, SP_POOL_ALL);
    assert_float_equal(g->params.transmission, 1.0f, 0.0f);
    assert_float_equal(g->params.ior, 1.5f, 0.0f);
    assert_float_equal(g->params.roughness, 0.0f, 0.0f);
    assert_float_equal(g->params.metallic, 0.0f, 0.0f);
    assert_float_equal(g->params.alpha, 1.0f, 0.0f);
    assert_null(g->params.texture[SP_PARAM_BASE_COLOR].file);
    char *src = join(dir, "materials/glass_clear.xml");
    assert_string_equal(g->source_file, src);
    free(src);
    assert_int_equal(g->source_line, 2);

    const sp_material_info *oak =
        sp_database_material(db, material_index(db, "oak_planks"));
    const sp_texture_ref *t = &oak->params.texture[SP_PARAM_BASE_COLOR];
    assert_string_equal(t->file, "textures/wood_grain_albedo.png");
    assert_int_equal(t->colorspace, SP_COLORSPACE_SRGB);
    assert_float_equal(t->scale[0], 2.0f, 0.0f);
    assert_float_equal(t->scale[1], 2.0f, 0.0f);
    /* with a texture and no value the base color multiplier is white */
    assert_float_equal(oak->params.base_color[0], 1.0f, 0.0f);
    assert_int_equal(oak->tag_count, 2);
    assert_string_equal(oak->tags[0], "furniture");
    assert_string_equal(oak->tags[1], "wood");

    const sp_material_info *steel =
        sp_database_material(db, material_index(db, "steel_brushed"));
    assert_float_equal(steel->params.metallic, 1.0f, 0.0f);
    assert_float_equal(steel->params.base_color[1], 0.57f, 0.0f);

    const sp_material_info *rubber =
        sp_database_material(db, material_index(db, "rubber_black"));
    assert_int_equal(rubber->kinds, SP_KIND_UNIVERSAL | SP_KIND_TARGETED);
    assert_string_equal(rubber->targets[0], "tire");

    const sp_material_info *beacon =
        sp_database_material(db, material_index(db, "beacon_light_orange"));
    assert_int_equal(beacon->kinds, 0);
    assert_float_equal(beacon->params.emission_strength, 8.0f, 0.0f);

    sp_database_free(db);
    free(dir);
}

static void test_bundled_classes_and_meta(void **state)
{
    (void)state;
    char *dir = tu_src("materials_db");
    sp_database *db = open_ok(dir);
    size_t i = 0;
    assert_int_equal(sp_database_find_class(db, "chair", &i), SP_OK);
    assert_string_equal(sp_database_class(db, i)->name, "chair");
    assert_int_equal(sp_database_class(db, i)->id, 1);
    assert_int_equal(sp_database_find_class(db, "background", &i),
                     SP_ERROR_NOT_FOUND);
    uint32_t seen[64] = {0};
    for (size_t k = 0; k < sp_database_class_count(db); k++) {
        uint32_t id = sp_database_class(db, k)->id;
        assert_true(id >= 1 && id < 64);
        assert_int_equal(seen[id], 0);
        seen[id] = 1;
    }
    const char *license = NULL;
    for (size_t k = 0; k < sp_database_meta_count(db); k++)
        if (strcmp(sp_database_meta(db, k)->key, "license") == 0)
            license = sp_database_meta(db, k)->value;
    assert_non_null(license);
    assert_string_equal(license, "CC0");
    assert_string_equal(sp_database_meta(db, 0)->key, "author");
    assert_null(sp_database_meta(db, sp_database_meta_count(db)));
    sp_database_free(db);
    free(dir);
}

static void test_bundled_targets_and_slots(void **state)
{
    (void)state;
    char *dir = tu_src("materials_db");
    sp_database *db = open_ok(dir);
    char buf[1024];
    const char *targets[] = {"tv_screen", "book_cover", "tire", "road_sign"};
    for (size_t i = 0; i < N(targets); i++) {
        sp_slot_info s = {0};
        s.name = "probe";
        s.kind = SP_SLOT_TARGET;
        s.target = targets[i];
        size_t count = 0;
        assert_int_equal(
            sp_database_slot_candidates(db, &s, SP_POOL_ALL, NULL, 0, &count),
            SP_OK);
        assert_true(count >= 2);
    }
    const sp_model_info *tire = model(db, "tire");
    assert_string_equal(
        candidates(db, slot(tire, "tread"), SP_POOL_ALL, buf, sizeof buf),
        "rubber_black tire_worn");
    const sp_model_info *chair = model(db, "chair_wood");
    assert_string_equal(
        candidates(db, slot(chair, "seat"), SP_POOL_ALL, buf, sizeof buf),
        "fabric_checker_red fabric_linen oak_planks pine walnut");
    /* the models of issue 4: chairs, a table, a TV, a cup, a book, a car, a
     * road sign on a pole, with tagged and targeted slots */
    const struct {
        const char *model, *cls, *slot, *cands;
    } want[] = {
        {"chair_cafe", "chair", "frame", "aluminium brass chrome oak_planks pine steel_brushed walnut"},
        {"chair_wood", "chair", "legs", "aluminium brass chrome oak_planks pine steel_brushed walnut"},
        {"table", "table", "top", "oak_planks pine walnut"},
        {"tv", "tv", "screen", "tv_screen_off tv_screen_test_pattern"},
        {"tv", "tv", "case", "aluminium brass chrome plastic_glossy_red plastic_matte_black plastic_white steel_brushed"},
        {"tv", "tv", "chrome", "chrome"},
        {"cup", "cup", "vessel", "ceramic_glazed_white glass_clear"},
        {"book", "book", "cover", "book_cover_blue_cloth book_cover_red_paper"},
        {"book", "book", "pages", "paper_white"},
        {"car", "car", "paint", "car_paint_blue car_paint_red car_paint_white"},
        {"car", "car", "tires", "rubber_black tire_worn"},
        {"car", "car", "windows", "glass_clear"},
        {"road_sign", "road_sign", "face", "road_sign_blank_blue road_sign_no_entry"},
        {"road_sign", "road_sign", "pole", "aluminium steel_brushed"},
    };
    for (size_t i = 0; i < N(want); i++) {
        const sp_model_info *m = model(db, want[i].model);
        assert_string_equal(m->class_name, want[i].cls);
        assert_string_equal(candidates(db, slot(m, want[i].slot), SP_POOL_ALL, buf, sizeof buf),
                            want[i].cands);
    }
    /* the "both" material in a tag slot too */
    const sp_model_info *ball = model(db, "ball");
    assert_non_null(strstr(
        candidates(db, slot(ball, "surface"), SP_POOL_ALL, buf, sizeof buf),
        "rubber_black"));
    const sp_model_info *beacon = model(db, "warning_beacon");
    const sp_slot_info *light = slot(beacon, "orange_beacon_light");
    assert_int_equal(light->kind, SP_SLOT_FIXED);
    assert_string_equal(candidates(db, light, SP_POOL_ALL, buf, sizeof buf),
                        "beacon_light_orange");
    assert_string_equal(beacon->mesh_file, "meshes/warning_beacon.spm");
    sp_database_free(db);
    free(dir);
}

/* ---------------------------------------------------------------------- */
/* the good fixture: fields, the compatibility rule, pools, order         */

static void test_good_fields(void **state)
{
    (void)state;
    char *dir = fixture_dir("good");
    sp_database *db = open_ok(dir);
    assert_string_equal(sp_database_name(db), "good fixture");
    assert_int_equal(sp_database_material_count(db), 6);
    const char *ids[] = {"bolt", "fabric_a", "screen_a",
                         "screen_b", "wood_a", "wood_b"};
    for (size_t i = 0; i < N(ids); i++)
        assert_string_equal(sp_database_material(db, i)->id, ids[i]);
    assert_null(sp_database_material(db, 6));

    /* classes sorted by name, whatever their ids */
    assert_int_equal(sp_database_class_count(db), 3);
    assert_string_equal(sp_database_class(db, 0)->name, "chair");
    assert_int_equal(sp_database_class(db, 0)->id, 2);
    assert_int_equal(sp_database_class(db, 0)->source_line, 4);
    assert_string_equal(sp_database_class(db, 2)->name, "tv");
    assert_int_equal(sp_database_class(db, 2)->id, 3);
    /* meta in file order */
    assert_int_equal(sp_database_meta_count(db), 2);
    assert_string_equal(sp_database_meta(db, 0)->key, "author");
    assert_string_equal(sp_database_meta(db, 0)->value, "tests");
    assert_string_equal(sp_database_meta(db, 1)->key, "license");

    const sp_material_info *w = sp_database_material(db, 4);
    assert_string_equal(w->name, "wood_a"); /* defaults to the id */
    assert_int_equal(w->pools, SP_POOL_TRAIN);
    const sp_material_params *p = &w->params;
    assert_float_equal(p->base_color[0], 0.5f, 0.0f);
    assert_float_equal(p->base_color[1], 0.25f, 0.0f);
    assert_float_equal(p->base_color[2], 0.125f, 0.0f);
    assert_float_equal(p->metallic, 0.25f, 0.0f);
    assert_float_equal(p->roughness, 0.75f, 0.0f);
    assert_float_equal(p->specular, 0.125f, 0.0f);
    assert_float_equal(p->ior, 1.5f, 0.0f);
    assert_float_equal(p->transmission, 0.5f, 0.0f);
    assert_float_equal(p->emission_color[0], 1.0f, 0.0f);
    assert_float_equal(p->emission_color[1], 0.5f, 0.0f);
    assert_float_equal(p->emission_color[2], 0.0f, 0.0f);
    assert_float_equal(p->emission_strength, 2.0f, 0.0f);
    assert_float_equal(p->alpha, 0.5f, 0.0f);
    assert_float_equal(p->normal_strength, 0.5f, 0.0f);
    const sp_texture_ref *bt = &p->texture[SP_PARAM_BASE_COLOR];
    assert_string_equal(bt->file, "textures/grain.png");
    assert_int_equal(bt->colorspace, SP_COLORSPACE_SRGB);
    assert_float_equal(bt->scale[0], 2.0f, 0.0f);
    assert_float_equal(bt->scale[1], 3.0f, 0.0f);
    assert_float_equal(bt->offset[0], 0.5f, 0.0f);
    assert_float_equal(bt->offset[1], 0.25f, 0.0f);
    assert_float_equal(bt->rotation, 90.0f, 0.0f);
    const sp_texture_ref *nt = &p->texture[SP_PARAM_NORMAL];
    assert_string_equal(nt->file, "textures/grain.png");
    assert_int_equal(nt->colorspace, SP_COLORSPACE_LINEAR);
    assert_float_equal(nt->scale[0], 1.0f, 0.0f);
    for (int i = 0; i < SP_PARAM_COUNT; i++)
        if (i != SP_PARAM_BASE_COLOR && i != SP_PARAM_NORMAL)
            assert_null(p->texture[i].file);
    char *src = join(dir, "materials/2.xml");
    assert_string_equal(w->source_file, src);
    free(src);
    assert_int_equal(w->source_line, 2);

    const sp_material_info *wb = sp_database_material(db, 5);
    assert_string_equal(wb->name, "Wood B");
    assert_int_equal(wb->pools, SP_POOL_VAL | SP_POOL_TEST);
    assert_float_equal(wb->params.roughness, 0.7f, 0.0f);
    assert_float_equal(wb->params.base_color[0], 0.8f, 0.0f);
    const sp_material_info *sb = sp_database_material(db, 3);
    assert_int_equal(sb->target_count, 2);
    assert_string_equal(sb->targets[0], "monitor");
    assert_string_equal(sb->targets[1], "tv_screen");

    assert_int_equal(sp_database_model_count(db), 2);
    const sp_model_info *chair = sp_database_model(db, 0);
    assert_string_equal(chair->id, "chair_01");
    assert_string_equal(chair->name, "Chair");
    assert_string_equal(chair->class_name, "chair");
    assert_int_equal(chair->class_index, 0);
    assert_int_equal(chair->pools, SP_POOL_TRAIN | SP_POOL_VAL);
    assert_int_equal(chair->tag_count, 2);
    assert_string_equal(chair->tags[0], "furniture");
    assert_int_equal(chair->geometry, SP_GEOMETRY_MESH);
    assert_string_equal(chair->mesh_file, "meshes/chair.spm");
    assert_int_equal(chair->slot_count, 3);
    assert_string_equal(chair->slots[0].name, "seat");
    assert_int_equal(chair->slots[0].kind, SP_SLOT_TAGS);
    assert_int_equal(chair->slots[0].tag_count, 2);
    assert_string_equal(chair->slots[0].tags[0], "fabric");
    assert_string_equal(chair->slots[0].tags[1], "wood");
    assert_int_equal(chair->slots[0].source_line, 4);
    assert_string_equal(chair->slots[1].name, "legs");
    assert_int_equal(chair->slots[1].kind, SP_SLOT_FIXED);
    assert_int_equal(chair->slots[1].material, 0);
    assert_string_equal(chair->slots[2].name, "back");
    const sp_model_info *tv = sp_database_model(db, 1);
    assert_string_equal(tv->name, "tv_01");
    assert_int_equal(tv->geometry, SP_GEOMETRY_PRIMITIVE);
    assert_int_equal(tv->primitive, SP_PRIMITIVE_PLANE);
    assert_float_equal(tv->primitive_size, 0.5f, 0.0f);
    assert_null(tv->mesh_file);
    assert_int_equal(tv->pools, SP_POOL_ALL);
    assert_int_equal(tv->slots[0].kind, SP_SLOT_TARGET);
    assert_string_equal(tv->slots[0].target, "tv_screen");

    assert_int_equal(sp_database_environment_count(db), 2);
    const sp_environment_info *field = sp_database_environment(db, 0);
    assert_string_equal(field->id, "field");
    assert_string_equal(field->name, "Field");
    assert_string_equal(field->file, "hdri/field.exr");
    assert_float_equal(field->intensity, 1.0f, 0.0f);
    assert_int_equal(field->pools, SP_POOL_ALL);
    assert_int_equal(field->tag_count, 0);
    const sp_environment_info *room = sp_database_environment(db, 1);
    assert_string_equal(room->name, "room");
    assert_string_equal(room->file, "hdri/room.hdr");
    assert_float_equal(room->intensity, 2.5f, 0.0f);
    assert_int_equal(room->pools, SP_POOL_TEST);
    assert_string_equal(room->tags[0], "indoor");
    size_t i = 0;
    assert_int_equal(sp_database_find_environment(db, "room", &i), SP_OK);
    assert_int_equal(i, 1);
    assert_int_equal(sp_database_find_environment(db, "nope", &i),
                     SP_ERROR_NOT_FOUND);
    assert_int_equal(sp_database_find_model(db, "nope", &i), SP_ERROR_NOT_FOUND);
    assert_int_equal(sp_database_find_material(db, "wood", &i),
                     SP_ERROR_NOT_FOUND);
    sp_database_free(db);
    free(dir);
}

static void test_compat_tags(void **state)
{
    (void)state;
    char *dir = fixture_dir("good");
    sp_database *db = open_ok(dir);
    char buf[512];
    const sp_slot_info *seat = slot(model(db, "chair_01"), "seat");
    /* universal materials sharing a tag, in id order; never targeted-only
     * or fixed materials */
    assert_string_equal(candidates(db, seat, SP_POOL_ALL, buf, sizeof buf),
                        "fabric_a wood_a wood_b");
    assert_true(sp_material_fits_slot(
        sp_database_material(db, material_index(db, "wood_b")), seat));
    assert_false(sp_material_fits_slot(
        sp_database_material(db, material_index(db, "screen_b")), seat));
    assert_false(sp_material_fits_slot(
        sp_database_material(db, material_index(db, "bolt")), seat));
    sp_database_free(db);
    free(dir);
}

static void test_compat_target_only(void **state)
{
    (void)state;
    char *dir = fixture_dir("good");
    sp_database *db = open_ok(dir);
    char buf[512];
    const sp_slot_info *screen = slot(model(db, "tv_01"), "screen");
    assert_string_equal(candidates(db, screen, SP_POOL_ALL, buf, sizeof buf),
                        "screen_a screen_b");
    /* a universal material with a tag equal to the target is no candidate */
    sp_material_info fake = {0};
    const char *tags[] = {"tv_screen"};
    fake.id = "fake";
    fake.kinds = SP_KIND_UNIVERSAL;
    fake.tags = tags;
    fake.tag_count = 1;
    assert_false(sp_material_fits_slot(&fake, screen));
    /* a targeted material with another target is no candidate */
    const char *targets[] = {"book_cover"};
    fake.kinds = SP_KIND_TARGETED;
    fake.tags = NULL;
    fake.tag_count = 0;
    fake.targets = targets;
    fake.target_count = 1;
    assert_false(sp_material_fits_slot(&fake, screen));
    targets[0] = "tv_screen";
    assert_true(sp_material_fits_slot(&fake, screen));
    sp_database_free(db);
    free(dir);
}

static void test_compat_both(void **state)
{
    (void)state;
    char *dir = fixture_dir("good");
    sp_database *db = open_ok(dir);
    char buf[512];
    const sp_model_info *chair = model(db, "chair_01");
    const sp_model_info *tv = model(db, "tv_01");
    const sp_material_info *both =
        sp_database_material(db, material_index(db, "screen_b"));
    assert_int_equal(both->kinds, SP_KIND_UNIVERSAL | SP_KIND_TARGETED);
    assert_true(sp_material_fits_slot(both, slot(chair, "back")));
    assert_true(sp_material_fits_slot(both, slot(tv, "screen")));
    assert_string_equal(
        candidates(db, slot(chair, "back"), SP_POOL_ALL, buf, sizeof buf),
        "screen_b");
    assert_non_null(strstr(
        candidates(db, slot(tv, "screen"), SP_POOL_ALL, buf, sizeof buf),
        "screen_b"));
    sp_database_free(db);
    free(dir);
}

static void test_compat_fixed(void **state)
{
    (void)state;
    char *dir = fixture_dir("good");
    sp_database *db = open_ok(dir);
    const sp_slot_info *legs = slot(model(db, "chair_01"), "legs");
    size_t bolt = material_index(db, "bolt");
    assert_int_equal(legs->kind, SP_SLOT_FIXED);
    assert_int_equal(legs->material, bolt);
    /* exactly its material, whatever the pools (bolt is in val only) */
    const unsigned masks[] = {SP_POOL_TRAIN, SP_POOL_VAL, SP_POOL_TEST,
                              SP_POOL_ALL, 0};
    for (size_t k = 0; k < N(masks); k++) {
        size_t out[4] = {99, 99, 99, 99}, count = 0;
        assert_int_equal(
            sp_database_slot_candidates(db, legs, masks[k], out, 4, &count),
            SP_OK);
        assert_int_equal(count, 1);
        assert_int_equal(out[0], bolt);
        assert_int_equal(out[1], 99);
    }
    for (size_t i = 0; i < sp_database_material_count(db); i++)
        assert_int_equal(
            sp_material_fits_slot(sp_database_material(db, i), legs), i == bolt);
    /* a fixed material fits no tag or target slot */
    const sp_material_info *b = sp_database_material(db, bolt);
    for (size_t m = 0; m < sp_database_model_count(db); m++) {
        const sp_model_info *mi = sp_database_model(db, m);
        for (size_t s = 0; s < mi->slot_count; s++)
            if (mi->slots[s].kind != SP_SLOT_FIXED)
                assert_false(sp_material_fits_slot(b, &mi->slots[s]));
    }
    sp_database_free(db);
    free(dir);
}

static void test_pool_filtering(void **state)
{
    (void)state;
    char *dir = fixture_dir("good");
    sp_database *db = open_ok(dir);
    char buf[512];
    const sp_slot_info *seat = slot(model(db, "chair_01"), "seat");
    const sp_slot_info *screen = slot(model(db, "tv_01"), "screen");
    assert_string_equal(candidates(db, seat, SP_POOL_TRAIN, buf, sizeof buf),
                        "fabric_a wood_a");
    assert_string_equal(candidates(db, seat, SP_POOL_VAL, buf, sizeof buf),
                        "fabric_a wood_b");
    assert_string_equal(candidates(db, seat, SP_POOL_TEST, buf, sizeof buf),
                        "fabric_a wood_b");
    assert_string_equal(
        candidates(db, seat, SP_POOL_TRAIN | SP_POOL_TEST, buf, sizeof buf),
        "fabric_a wood_a wood_b");
    assert_string_equal(candidates(db, screen, SP_POOL_TRAIN, buf, sizeof buf),
                        "screen_b");
    assert_string_equal(candidates(db, screen, SP_POOL_TEST, buf, sizeof buf),
                        "screen_a screen_b");
    assert_string_equal(candidates(db, screen, 0, buf, sizeof buf), "");

    /* capacity smaller than the count: the first ones, and the full count */
    size_t out[2] = {99, 99}, count = 0;
    assert_int_equal(
        sp_database_slot_candidates(db, seat, SP_POOL_ALL, out, 1, &count),
        SP_OK);
    assert_int_equal(count, 3);
    assert_int_equal(out[0], material_index(db, "fabric_a"));
    assert_int_equal(out[1], 99);
    sp_database_free(db);
    free(dir);
}

/* The same fixture with the files renamed so that the directory order is
 * reversed: identical order and candidate lists. */
static void test_order_independent_of_file_names(void **state)
{
    (void)state;
    char *src = fixture_dir("good");
    char *tmp = tu_mkdtemp();
    assert_non_null(tmp);
    char *copy = join(tmp, "db");
    assert_int_equal(tu_copytree(src, copy), 0);
    const char *renames[][2] = {
        {"materials/1.xml", "materials/z6.xml"},
        {"materials/2.xml", "materials/y5.xml"},
        {"materials/3.xml", "materials/x4.xml"},
        {"materials/4.xml", "materials/w3.xml"},
        {"materials/5.xml", "materials/v2.xml"},
        {"materials/6.xml", "materials/u1.xml"},
        {"models/a.xml", "models/zz.xml"},
        {"environments/e.xml", "environments/a.xml"},
    };
    for (size_t i = 0; i < N(renames); i++) {
        char *from = join(copy, renames[i][0]);
        char *to = join(copy, renames[i][1]);
        assert_int_equal(rename(from, to), 0);
        free(from);
        free(to);
    }
    sp_database *a = open_ok(src);
    sp_database *b = open_ok(copy);
    assert_int_equal(sp_database_material_count(a),
                     sp_database_material_count(b));
    for (size_t i = 0; i < sp_database_material_count(a); i++)
        assert_string_equal(sp_database_material(a, i)->id,
                            sp_database_material(b, i)->id);
    assert_int_equal(sp_database_model_count(a), sp_database_model_count(b));
    for (size_t i = 0; i < sp_database_environment_count(a); i++)
        assert_string_equal(sp_database_environment(a, i)->id,
                            sp_database_environment(b, i)->id);
    const unsigned masks[] = {SP_POOL_TRAIN, SP_POOL_VAL, SP_POOL_TEST,
                              SP_POOL_ALL};
    for (size_t m = 0; m < sp_database_model_count(a); m++) {
        const sp_model_info *ma = sp_database_model(a, m);
        const sp_model_info *mb = sp_database_model(b, m);
        assert_string_equal(ma->id, mb->id);
        assert_int_equal(ma->slot_count, mb->slot_count);
        for (size_t s = 0; s < ma->slot_count; s++)
            for (size_t k = 0; k < N(masks); k++) {
                size_t oa[16], ob[16], na = 0, nb = 0;
                assert_int_equal(sp_database_slot_candidates(
                                     a, &ma->slots[s], masks[k], oa, 16, &na),
                                 SP_OK);
                assert_int_equal(sp_database_slot_candidates(
                                     b, &mb->slots[s], masks[k], ob, 16, &nb),
                                 SP_OK);
                assert_int_equal(na, nb);
                assert_memory_equal(oa, ob, na * sizeof *oa);
            }
    }
    /* source_file follows the file actually read */
    char *wood_a = join(copy, "materials/y5.xml");
    assert_string_equal(
        sp_database_material(b, material_index(b, "wood_a"))->source_file,
        wood_a);
    free(wood_a);
    sp_database_free(a);
    sp_database_free(b);
    tu_rmtree(tmp);
    free(copy);
    free(tmp);
    free(src);
}

static void test_params_default(void **state)
{
    (void)state;
    sp_material_params p;
    memset(&p, 0x5a, sizeof p);
    sp_material_params_default(&p);
    for (int i = 0; i < 3; i++) {
        assert_float_equal(p.base_color[i], 0.8f, 0.0f);
        assert_float_equal(p.emission_color[i], 0.0f, 0.0f);
    }
    assert_float_equal(p.metallic, 0.0f, 0.0f);
    assert_float_equal(p.roughness, 0.5f, 0.0f);
    assert_float_equal(p.specular, 0.5f, 0.0f);
    assert_float_equal(p.ior, 1.45f, 0.0f);
    assert_float_equal(p.transmission, 0.0f, 0.0f);
    assert_float_equal(p.emission_strength, 0.0f, 0.0f);
    assert_float_equal(p.alpha, 1.0f, 0.0f);
    assert_float_equal(p.normal_strength, 1.0f, 0.0f);
    for (int i = 0; i < SP_PARAM_COUNT; i++) {
        assert_null(p.texture[i].file);
        assert_float_equal(p.texture[i].scale[0], 1.0f, 0.0f);
        assert_float_equal(p.texture[i].scale[1], 1.0f, 0.0f);
        assert_float_equal(p.texture[i].offset[0], 0.0f, 0.0f);
        assert_float_equal(p.texture[i].rotation, 0.0f, 0.0f);
        assert_int_equal(p.texture[i].colorspace,
                         i == SP_PARAM_BASE_COLOR || i == SP_PARAM_EMISSION
                             ? SP_COLORSPACE_SRGB
                             : SP_COLORSPACE_LINEAR);
    }
    /* a material without parameter elements gets exactly the defaults */
    char *dir = fixture_dir("good");
    sp_database *db = open_ok(dir);
    const sp_material_info *f =
        sp_database_material(db, material_index(db, "fabric_a"));
    assert_memory_equal(&f->params, &p, sizeof p);
    sp_database_free(db);
    free(dir);
}

static void test_invalid_arguments(void **state)
{
    (void)state;
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_database *db = NULL;
    char *dir = fixture_dir("good");
    assert_int_equal(sp_database_open(NULL, d, &db), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_database_open(dir, NULL, &db), SP_ERROR_INVALID_ARGUMENT);
    assert_null(db);
    assert_int_equal(sp_database_open(dir, d, NULL), SP_ERROR_INVALID_ARGUMENT);
    db = open_ok(dir);
    size_t i = 0, count = 7;
    assert_int_equal(sp_database_find_material(db, NULL, &i),
                     SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_database_find_class(NULL, "chair", &i),
                     SP_ERROR_INVALID_ARGUMENT);
    const sp_slot_info *seat = slot(model(db, "chair_01"), "seat");
    assert_int_equal(
        sp_database_slot_candidates(db, seat, SP_POOL_ALL, NULL, 3, &count),
        SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(
        sp_database_slot_candidates(db, NULL, SP_POOL_ALL, NULL, 0, &count),
        SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(
        sp_database_slot_candidates(db, seat, SP_POOL_ALL, NULL, 0, NULL),
        SP_ERROR_INVALID_ARGUMENT);
    assert_null(sp_database_model(db, 99));
    assert_null(sp_database_environment(db, 99));
    assert_null(sp_database_class(db, 99));
    assert_int_equal(sp_database_material_count(NULL), 0);
    assert_null(sp_database_name(NULL));
    assert_false(sp_material_fits_slot(NULL, seat));
    sp_database_free(db);
    sp_database_free(NULL);
    sp_diagnostics_free(d);
    free(dir);
}

/* ---------------------------------------------------------------------- */
/* bad databases: one fixture per problem                                 */

static void test_bad_malformed(void **state)
{
    (void)state;
    const expected e[] = {
        {"materials/broken.xml", 4, "Opening and ending tag mismatch: metallic"}};
    expect_problems("malformed", e, N(e), (size_t)-1);
}

static void test_bad_schema_element(void **state)
{
    (void)state;
    const expected e[] = {
        {"materials/m.xml", 4, "Element material has extra content: shininess"}};
    expect_problems("schema_element", e, N(e), 1);
}

static void test_bad_schema_attribute(void **state)
{
    (void)state;
    const expected e[] = {
        {"materials/m.xml", 2, "Element material failed to validate attributes"}};
    expect_problems("schema_attribute", e, N(e), (size_t)-1);
}

static void test_bad_wrong_root(void **state)
{
    (void)state;
    const expected e[] = {
        {"materials/chair.xml", 2,
         "expected a <material> root element in materials/, found <model>"}};
    expect_problems("wrong_root", e, N(e), 1);
}

static void test_bad_duplicate_id(void **state)
{
    (void)state;
    const expected e[] = {
        {"materials/b.xml", 3, "material id 'wood' is already defined at a.xml:2"}};
    expect_problems("duplicate_id", e, N(e), 1);
}

static void test_bad_unknown_class(void **state)
{
    (void)state;
    const expected e[] = {
        {"models/sofa.xml", 2,
         "model 'sofa_01': class 'sofa' is not declared in database.xml"}};
    expect_problems("unknown_class", e, N(e), 1);
}

static void test_bad_slot_tags_match_nothing(void **state)
{
    (void)state;
    /* steel is universal but tagged metal; screen has target "wood" but is
     * not universal */
    const expected e[] = {
        {"models/chair.xml", 4,
         "slot 'seat' of model 'chair_01': no universal material has any of "
         "the tags wood, fabric"}};
    expect_problems("slot_tags_nothing", e, N(e), 1);
}

static void test_bad_target_without_materials(void **state)
{
    (void)state;
    const expected e[] = {
        {"models/tv.xml", 4,
         "slot 'screen' of model 'tv_01': no targeted material for target "
         "'tv_screen'"}};
    expect_problems("target_nothing", e, N(e), 1);
}

static void test_bad_fixed_missing(void **state)
{
    (void)state;
    const expected e[] = {
        {"models/chair.xml", 4,
         "slot 'legs' of model 'chair_01': there is no material 'steel_brushed'"}};
    expect_problems("fixed_missing", e, N(e), 1);
}

static void test_bad_missing_files(void **state)
{
    (void)state;
    const expected mesh[] = {
        {"models/chair.xml", 3,
         "mesh file 'meshes/chair.obj' does not exist in the database folder"}};
    expect_problems("missing_mesh", mesh, N(mesh), 1);
    const expected tex[] = {
        {"materials/wood.xml", 4,
         "texture file 'textures/oak.png' does not exist in the database folder"}};
    expect_problems("missing_texture", tex, N(tex), 1);
    const expected hdri[] = {
        {"environments/forest.xml", 3,
         "environment file 'hdri/forest.exr' does not exist"}};
    expect_problems("missing_hdri", hdri, N(hdri), 1);
}

static void test_bad_escape_dotdot(void **state)
{
    (void)state;
    const expected e[] = {
        {"materials/wood.xml", 3,
         "texture file 'textures/../../escape_dotdot.png': '..' is not allowed"}};
    expect_problems("escape_dotdot", e, N(e), 1);
}

static void test_bad_absolute_path(void **state)
{
    (void)state;
    const expected e[] = {
        {"models/chair.xml", 3,
         "mesh file '/etc/passwd': absolute paths are not allowed"}};
    expect_problems("absolute_path", e, N(e), 1);
}

static void test_bad_doctype_entity(void **state)
{
    (void)state;
    const expected e[] = {
        {"materials/evil.xml", 2, "a DOCTYPE is not allowed"}};
    expect_problems("doctype_entity", e, N(e), 1);
    /* never expanded: no diagnostic shows the entity's text */
    char *dir = fixture_dir("doctype_entity");
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_database *db = NULL;
    assert_int_equal(sp_database_open(dir, d, &db), SP_ERROR_INVALID_INPUT);
    for (size_t i = 0; i < sp_diagnostics_count(d); i++)
        assert_null(strstr(sp_diagnostics_message(d, i), "EXPANDED"));
    sp_diagnostics_free(d);
    free(dir);
}

static void test_bad_kind_tags(void **state)
{
    (void)state;
    const expected e[] = {
        {"materials/a_targeted_with_tags.xml", 2,
         "material 'screen' has kind 'targeted' and tags"},
        {"materials/b_universal_without_tags.xml", 2,
         "material 'oak' has kind 'universal' but no tags"},
        {"materials/c_fixed_with_targets.xml", 2,
         "material 'bolt' has kind 'fixed' and targets"},
        {"materials/d_both_without_targets.xml", 2,
         "material 'rubber' has kind 'both' but no targets"},
    };
    expect_problems("kind_tags", e, N(e), N(e));
}

static void test_bad_ranges(void **state)
{
    (void)state;
    const expected e[] = {
        {"materials/m.xml", 3, "<base_color> value '0.5 -0.1 0.5' is out of range"},
        {"materials/m.xml", 4, "<metallic> value '1.5' is out of range: must be between 0 and 1"},
        {"materials/m.xml", 5, "<ior> value '0.5' is out of range: must be >= 1"},
        {"materials/m.xml", 6, "<emission> strength '-1' is out of range"},
        {"materials/m.xml", 7, "<alpha> value 'INF' is not a finite number"},
    };
    expect_problems("ranges", e, N(e), N(e));
}

static void test_bad_no_database_xml(void **state)
{
    (void)state;
    const expected e[] = {{"database.xml", 0, "missing"}};
    expect_problems("no_database_xml", e, N(e), 1);
}

static void test_bad_missing_folder(void **state)
{
    (void)state;
    char *tmp = tu_mkdtemp();
    assert_non_null(tmp);
    char *dir = join(tmp, "no-such-db");
    const expected e[] = {{NULL, 0, "does not exist"}};
    expect_problems_in(dir, e, N(e), 1);
    tu_rmtree(tmp);
    free(dir);
    free(tmp);
}

/* Several problems in several files: every one is reported. */
static void test_bad_all_reported(void **state)
{
    (void)state;
    const expected e[] = {
        {"database.xml", 4, "class 'chair' is already declared at line 3"},
        {"database.xml", 5, "class id 1 of 'table' is already used by class 'chair'"},
        {"materials/a.xml", 3, "<roughness> value '2' is out of range"},
        {"materials/b.xml", 3, "texture file 'textures/missing.png' does not exist"},
        {"models/m.xml", 3, "<primitive> size '0' is out of range: must be > 0"},
        {"models/m.xml", 4, "no universal material has any of the tags fabric"},
        {"models/m.xml", 5, "slot name 'seat' is already used at line 4"},
        {"environments/e.xml", 2,
         "environment file 'hdri/sky.png' must be an OpenEXR (.exr) or Radiance HDR"},
        {"environments/f.xml", 3, "Couldn't find end of Start Tag environment"},
    };
    expect_problems("multi", e, N(e), N(e));
}

/* References that lead out of the folder through symbolic links. */
static void test_bad_symlink_escape(void **state)
{
    (void)state;
    char *tmp = tu_mkdtemp();
    assert_non_null(tmp);
    char *src = fixture_dir("missing_texture");
    char *db = join(tmp, "db");
    assert_int_equal(tu_copytree(src, db), 0);
    char *outside = join(tmp, "outside.png");
    assert_int_equal(tu_write(outside, "not inside the database"), 0);
    char *textures = join(db, "textures");
    assert_int_equal(mkdir(textures, 0777), 0);
    char *link = join(db, "textures/oak.png");
    assert_int_equal(symlink(outside, link), 0);
    /* and an XML file that is a link to a file outside */
    char *outside_xml = join(tmp, "outside.xml");
    assert_int_equal(
        tu_write(outside_xml,
                 "<material id=\"x\" kind=\"universal\" tags=\"x\"/>\n"),
        0);
    char *xml_link = join(db, "materials/linked.xml");
    assert_int_equal(symlink(outside_xml, xml_link), 0);
    const expected e[] = {
        {"materials/linked.xml", 0, "leads outside the folder"},
        {"materials/wood.xml", 4,
         "texture file 'textures/oak.png': the reference leads outside the "
         "folder (through a symbolic link)"},
    };
    expect_problems_in(db, e, N(e), N(e));
    /* a link that stays inside is fine */
    assert_int_equal(unlink(link), 0);
    char *real = join(db, "textures/real.png");
    assert_int_equal(tu_write(real, "png"), 0);
    assert_int_equal(symlink("real.png", link), 0);
    assert_int_equal(unlink(xml_link), 0);
    sp_database *ok = open_ok(db);
    sp_database_free(ok);
    tu_rmtree(tmp);
    free(real);
    free(xml_link);
    free(outside_xml);
    free(link);
    free(textures);
    free(outside);
    free(db);
    free(src);
    free(tmp);
}

/* ---------------------------------------------------------------------- */
/* procedural effect acceptance                                           */

static const sp_class_info *class_named(const sp_database *db, const char *name)
{
    size_t i = 0;
    assert_int_equal(sp_database_find_class(db, name, &i), SP_OK);
    return sp_database_class(db, i);
}

/* tests/fixtures/effects_db: a material's own list decides, else the
 * class's; accept="" and effects="" mean none; no list anywhere: none. */
static void test_effects_acceptance(void **state)
{
    (void)state;
    char *dir = tu_src("tests/fixtures/effects_db");
    sp_database *db = open_ok(dir);
    const sp_class_info *car = class_named(db, "car");
    const sp_class_info *sign = class_named(db, "sign");
    const sp_class_info *crate = class_named(db, "crate");
    assert_int_equal(car->effects, SP_EFFECT_DIRT | SP_EFFECT_SCRATCHES);
    assert_int_equal(sign->effects, 0);
    assert_int_equal(crate->effects, 0);
    const sp_material_info *paint = sp_database_material(db, material_index(db, "paint"));
    const sp_material_info *steel = sp_database_material(db, material_index(db, "steel"));
    const sp_material_info *glass = sp_database_material(db, material_index(db, "glass"));
    const sp_material_info *wood = sp_database_material(db, material_index(db, "wood"));
    assert_int_equal(paint->has_effects, 0);
    assert_int_equal(steel->has_effects, 1);
    assert_int_equal(steel->effects, SP_EFFECT_RUST | SP_EFFECT_SCRATCHES);
    assert_int_equal(glass->has_effects, 1);
    assert_int_equal(glass->effects, 0);
    assert_int_equal(wood->has_effects, 0);
    /* the rule */
    assert_int_equal(sp_database_effects_accepted(paint, car),
                     SP_EFFECT_DIRT | SP_EFFECT_SCRATCHES);
    assert_int_equal(sp_database_effects_accepted(paint, sign), 0);
    assert_int_equal(sp_database_effects_accepted(paint, crate), 0);
    assert_int_equal(sp_database_effects_accepted(paint, NULL), 0);
    for (const sp_class_info *const *c = (const sp_class_info *const[]){car, sign, crate, NULL};
         *c; c++) {
        assert_int_equal(sp_database_effects_accepted(steel, *c),
                         SP_EFFECT_RUST | SP_EFFECT_SCRATCHES);
        assert_int_equal(sp_database_effects_accepted(glass, *c), 0);
    }
    assert_int_equal(sp_database_effects_accepted(wood, car),
                     SP_EFFECT_DIRT | SP_EFFECT_SCRATCHES);
    assert_int_equal(sp_database_effects_accepted(NULL, car), 0);
    /* names */
    assert_string_equal(sp_effect_name(SP_EFFECT_DIRT), "dirt");
    assert_string_equal(sp_effect_name(SP_EFFECT_RUST), "rust");
    assert_string_equal(sp_effect_name(SP_EFFECT_SCRATCHES), "scratches");
    assert_string_equal(sp_effect_name(SP_EFFECT_ICING), "icing");
    assert_null(sp_effect_name(0));
    assert_null(sp_effect_name(SP_EFFECT_DIRT | SP_EFFECT_RUST));
    assert_null(sp_effect_name(16));
    sp_database_free(db);
    free(dir);
}

/* Unknown effect names, at the line of the element that names them. */
static void test_bad_effects(void **state)
{
    (void)state;
    const expected e[] = {
        {"database.xml", 3, "<class effects>: unknown effect 'mud' (the effects are dirt, rust, scratches and icing)"},
        {"materials/m.xml", 4, "<effects accept>: unknown effect 'gloss'"},
    };
    expect_problems("bad_effects", e, N(e), 2);
}

/* The bundled database: metals rust and scratch, car paints get dirt and
 * scratches, glass dirt and icing (docs/format-database.md). */
static void test_bundled_effects(void **state)
{
    (void)state;
    char *dir = tu_src("materials_db");
    sp_database *db = open_ok(dir);
    size_t with_list = 0;
    for (size_t i = 0; i < sp_database_material_count(db); i++)
        with_list += sp_database_material(db, i)->has_effects != 0;
    assert_true(with_list > 0);
    const sp_material_info *steel =
        sp_database_material(db, material_index(db, "steel_brushed"));
    assert_true(steel->has_effects);
    assert_true(steel->effects & SP_EFFECT_RUST);
    assert_true(steel->effects & SP_EFFECT_SCRATCHES);
    const sp_material_info *paint =
        sp_database_material(db, material_index(db, "car_paint_red"));
    assert_int_equal(sp_database_effects_accepted(paint, class_named(db, "car")) &
                         (SP_EFFECT_DIRT | SP_EFFECT_SCRATCHES),
                     SP_EFFECT_DIRT | SP_EFFECT_SCRATCHES);
    /* glass gets dirty and frosted, never rusty or scratched */
    assert_int_equal(sp_database_effects_accepted(
                         sp_database_material(db, material_index(db, "glass_clear")),
                         class_named(db, "car")), SP_EFFECT_DIRT | SP_EFFECT_ICING);
    sp_database_free(db);
    free(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bundled_counts_and_order),
        cmocka_unit_test(test_bundled_known_materials),
        cmocka_unit_test(test_bundled_classes_and_meta),
        cmocka_unit_test(test_bundled_targets_and_slots),
        cmocka_unit_test(test_good_fields),
        cmocka_unit_test(test_compat_tags),
        cmocka_unit_test(test_compat_target_only),
        cmocka_unit_test(test_compat_both),
        cmocka_unit_test(test_compat_fixed),
        cmocka_unit_test(test_pool_filtering),
        cmocka_unit_test(test_order_independent_of_file_names),
        cmocka_unit_test(test_params_default),
        cmocka_unit_test(test_invalid_arguments),
        cmocka_unit_test(test_bad_malformed),
        cmocka_unit_test(test_bad_schema_element),
        cmocka_unit_test(test_bad_schema_attribute),
        cmocka_unit_test(test_bad_wrong_root),
        cmocka_unit_test(test_bad_duplicate_id),
        cmocka_unit_test(test_bad_unknown_class),
        cmocka_unit_test(test_bad_slot_tags_match_nothing),
        cmocka_unit_test(test_bad_target_without_materials),
        cmocka_unit_test(test_bad_fixed_missing),
        cmocka_unit_test(test_bad_missing_files),
        cmocka_unit_test(test_bad_escape_dotdot),
        cmocka_unit_test(test_bad_absolute_path),
        cmocka_unit_test(test_bad_doctype_entity),
        cmocka_unit_test(test_bad_kind_tags),
        cmocka_unit_test(test_bad_ranges),
        cmocka_unit_test(test_bad_no_database_xml),
        cmocka_unit_test(test_bad_missing_folder),
        cmocka_unit_test(test_bad_all_reported),
        cmocka_unit_test(test_bad_symlink_escape),
        cmocka_unit_test(test_effects_acceptance),
        cmocka_unit_test(test_bad_effects),
        cmocka_unit_test(test_bundled_effects),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
