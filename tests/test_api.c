/*
 * test_api.c - the public API's conventions: explicit status values,
 * size-tagged option structs versioned the OpenEXRCore way, scene
 * descriptions and manifests read through public calls (checked against the
 * sampler that wrote them), annotations freed by the library, the public
 * number conversions.
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "synthpipe/database.h"
#include "synthpipe/manifest.h"
#include "synthpipe/numbers.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "synthpipe/scene.h"
#include "synthpipe/status.h"
#include "synthpipe/version.h"
#include "testutil.h"

#define DB SP_SOURCE_DIR "/materials_db"
#define SCENARIO SP_SOURCE_DIR "/tests/fixtures/scenarios/one-object.xml"  /* one object */

static void test_status_values(void **state)
{
    (void)state;
    /* part of the ABI: fixed numbers */
    assert_int_equal(SP_OK, 0);
    assert_int_equal(SP_ERROR_INVALID_ARGUMENT, 1);
    assert_int_equal(SP_ERROR_OUT_OF_MEMORY, 2);
    assert_int_equal(SP_ERROR_IO, 3);
    assert_int_equal(SP_ERROR_INVALID_INPUT, 4);
    assert_int_equal(SP_ERROR_NOT_FOUND, 5);
    assert_int_equal(SP_ERROR_OUT_OF_RANGE, 6);
    assert_int_equal(SP_ERROR_CANCELLED, 7);
    assert_string_equal(sp_status_string(SP_ERROR_CANCELLED), "SP_ERROR_CANCELLED");
    assert_string_equal(sp_status_string((sp_status)99), "SP_ERROR_UNKNOWN");
    assert_string_equal(sp_version_string(), SYNTHPIPE_VERSION_STRING);
}

/* A struct that went through two versions, as a public one will: version 1
 * had a and b; version 2 appended c (a double: the sizes differ). */
typedef struct opts_v1 {
    size_t struct_size;
    uint32_t a;
    uint32_t b;
} opts_v1;
typedef struct opts {
    size_t struct_size;
    uint32_t a;
    uint32_t b;
    double c;
} opts;

static void test_options_versions(void **state)
{
    (void)state;
    static const opts defaults = {sizeof(opts), 1, 2, 3.5};
    static const size_t sizes[] = {sizeof(opts_v1), sizeof(opts)};
    assert_true(sizeof(opts_v1) < sizeof(opts));
    opts out;
    /* the current version: every field the caller's */
    opts cur = {sizeof(opts), 10, 20, 30.25};
    assert_int_equal(sp__options_read(&out, sizeof out, &defaults, &cur, sizes, 2), SP_OK);
    assert_int_equal(out.struct_size, sizeof(opts));
    assert_int_equal(out.a, 10);
    assert_int_equal(out.b, 20);
    assert_true(out.c == 30.25);
    /* an older program: its fields, the default for c */
    opts_v1 old = {sizeof(opts_v1), 11, 22};
    assert_int_equal(sp__options_read(&out, sizeof out, &defaults, &old, sizes, 2), SP_OK);
    assert_int_equal(out.struct_size, sizeof(opts));
    assert_int_equal(out.a, 11);
    assert_int_equal(out.b, 22);
    assert_true(out.c == 3.5);
    /* NULL: the defaults */
    assert_int_equal(sp__options_read(&out, sizeof out, &defaults, NULL, sizes, 2), SP_OK);
    assert_int_equal(out.a, 1);
    assert_true(out.c == 3.5);
    /* a newer program (unknown larger size) and sizes of no version */
    struct {
        opts o;
        double d;
    } newer = {{sizeof newer, 1, 1, 1}, 1};
    assert_int_equal(sp__options_read(&out, sizeof out, &defaults, &newer, sizes, 2),
                     SP_ERROR_INVALID_ARGUMENT);
    opts odd = {sizeof(opts_v1) + 4, 1, 1, 1};
    assert_int_equal(sp__options_read(&out, sizeof out, &defaults, &odd, sizes, 2),
                     SP_ERROR_INVALID_ARGUMENT);
    odd.struct_size = 0;
    assert_int_equal(sp__options_read(&out, sizeof out, &defaults, &odd, sizes, 2),
                     SP_ERROR_INVALID_ARGUMENT);
}

static void test_public_options(void **state)
{
    (void)state;
    sp_diagnostics *diag;
    assert_int_equal(sp_diagnostics_new(&diag), SP_OK);
    sp_database *db = NULL;
    sp_scenario *sc = NULL;
    assert_int_equal(sp_database_open(DB, diag, &db), SP_OK);
    assert_int_equal(sp_scenario_load(SCENARIO, diag, &sc), SP_OK);

    /* sampler: the current size, NULL, a newer (larger) one, a smaller unknown one */
    sp_sampler *s = NULL;
    sp_sampler_options so = SP_SAMPLER_OPTIONS_DEFAULT;
    assert_int_equal(sp_sampler_new(sc, db, &so, diag, &s), SP_OK);
    sp_sampler_free(s);
    assert_int_equal(sp_sampler_new(sc, db, NULL, diag, &s), SP_OK);
    sp_sampler_free(s);
    struct {
        sp_sampler_options o;
        void *future;
    } big = {SP_SAMPLER_OPTIONS_DEFAULT, NULL};
    big.o.struct_size = sizeof big;
    s = (sp_sampler *)&big;
    assert_int_equal(sp_sampler_new(sc, db, &big.o, diag, &s), SP_ERROR_INVALID_ARGUMENT);
    assert_null(s);
    so.struct_size = sizeof(size_t);
    assert_int_equal(sp_sampler_new(sc, db, &so, diag, &s), SP_ERROR_INVALID_ARGUMENT);

    /* renderer */
    sp_renderer *r = NULL;
    struct {
        sp_render_options o;
        uint64_t future;
    } rbig = {SP_RENDER_OPTIONS_DEFAULT, 0};
    rbig.o.struct_size = sizeof rbig;
    assert_int_equal(sp_renderer_new(db, &rbig.o, &r), SP_ERROR_INVALID_ARGUMENT);
    assert_null(r);
    sp_render_options ro = SP_RENDER_OPTIONS_DEFAULT;
    ro.threads = 1;
    assert_int_equal(sp_renderer_new(db, &ro, &r), SP_OK);

    /* frame settings: a newer size refused, the current one applied */
    assert_int_equal(sp_sampler_new(sc, db, NULL, diag, &s), SP_OK);
    sp_scene *scene = NULL;
    assert_int_equal(sp_sampler_resolve(s, 0, &scene), SP_OK);
    const char *xml;
    size_t len;
    assert_int_equal(sp_scene_xml(scene, &xml, &len), SP_OK);
    sp_frame *f = NULL;
    assert_int_equal(sp_frame_load_memory(r, xml, len, "scene_00000000.xml", diag, &f), SP_OK);
    struct {
        sp_frame_settings o;
        uint64_t future;
    } fbig = {SP_FRAME_SETTINGS_DEFAULT, 0};
    fbig.o.struct_size = sizeof fbig;
    fbig.o.width = 8;
    assert_int_equal(sp_frame_configure(f, &fbig.o), SP_ERROR_INVALID_ARGUMENT);
    /* version 1 (before the seed): accepted, the seed its default */
    struct {
        size_t struct_size;
        uint32_t width, height, spp, max_bounces;
    } fv1 = {sizeof fv1, 8, 6, 1, 0};
    assert_int_equal(sp_frame_configure(f, (const sp_frame_settings *)(const void *)&fv1), SP_OK);
    sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
    fs.width = 8;
    fs.height = 6;
    fs.spp = 1;
    fs.seed = 3;
    assert_int_equal(sp_frame_configure(f, &fs), SP_OK);
    uint32_t w, h;
    sp_frame_size(f, &w, &h);
    assert_int_equal(w, 8);
    assert_int_equal(h, 6);

    /* annotations: an array the library frees */
    assert_int_equal(sp_frame_render(f, 0, NULL, NULL), SP_OK);
    sp_object_annotation *a = NULL;
    size_t n = 0;
    assert_int_equal(sp_frame_annotations(f, &a, &n), SP_OK);
    assert_true(n >= 1);
    assert_int_equal(a[0].instance, 1);
    sp_object_annotations_free(a);
    sp_object_annotations_free(NULL);

    sp_frame_free(f);
    sp_scene_free(scene);
    sp_sampler_free(s);
    sp_renderer_free(r);
    sp_scenario_free(sc);
    sp_database_free(db);
    sp_diagnostics_free(diag);
}

/* A scene description read back through synthpipe/scene.h agrees with the
 * sampler's own values for it (sp_scene_param). */
static void test_scene_desc(void **state)
{
    (void)state;
    sp_diagnostics *diag;
    assert_int_equal(sp_diagnostics_new(&diag), SP_OK);
    sp_database *db = NULL;
    sp_scenario *sc = NULL;
    sp_sampler *s = NULL;
    assert_int_equal(sp_database_open(DB, diag, &db), SP_OK);
    assert_int_equal(sp_scenario_load(SCENARIO, diag, &sc), SP_OK);
    assert_int_equal(sp_sampler_new(sc, db, NULL, diag, &s), SP_OK);
    uint32_t dims = sp_sampler_dimensions(s);
    double *u = calloc(dims, sizeof *u);
    assert_non_null(u);
    for (uint64_t idx = 0; idx < 8; idx++) {
        sp_scene *scene = NULL;
        assert_int_equal(sp_sampler_resolve(s, idx, &scene), SP_OK);
        assert_int_equal(sp_sampler_vector(s, idx, u), SP_OK);
        const char *xml;
        size_t len;
        assert_int_equal(sp_scene_xml(scene, &xml, &len), SP_OK);
        sp_scene_desc *d = NULL;
        assert_int_equal(sp_scene_desc_read_memory(xml, len, "mem.xml", diag, &d), SP_OK);
        const sp_scene_desc_info *hd = sp_scene_desc_header(d);
        assert_int_equal(hd->index, idx);
        assert_string_equal(hd->scenario, "default");
        assert_string_equal(hd->path, "mem.xml");
        assert_string_equal(hd->sequence, "sobol-owen");
        assert_null(hd->split);
        assert_int_equal(hd->dimensions, dims);
        for (uint32_t k = 0; k < dims; k++)
            assert_true(hd->vector[k] == u[k]);
        assert_int_equal(hd->width, 320);
        assert_int_equal(hd->height, 240);
        assert_int_equal(sp_scene_desc_param_count(d), sp_scenario_param_count(sc));
        for (size_t i = 0; i < sp_scene_desc_param_count(d); i++) {
            const sp_scene_param_info *p = sp_scene_desc_param(d, i);
            double value;
            const char *id = NULL;
            assert_int_equal(sp_scene_param(scene, p->name, &value, &id), SP_OK);
            assert_true(p->u == u[p->coordinate]);
            if (!p->value) {
                /* a slot="*" rule: no single value */
                assert_null(p->numbers);
            } else if (id) {
                assert_string_equal(p->value, id);
                assert_null(p->numbers);
            } else {
                assert_int_equal(p->number_count, 1);
                assert_true(p->numbers[0] == value);
            }
        }
        assert_null(sp_scene_desc_param(d, sp_scene_desc_param_count(d)));
        const sp_scene_camera_info *cam = sp_scene_desc_camera(d);
        double fov;
        assert_int_equal(sp_scene_param(scene, "camera.fov", &fov, NULL), SP_OK);
        assert_int_equal(cam->intrinsics, 0);
        assert_true(cam->fov == fov);
        /* the camera matrix' translation column is the position */
        assert_true(cam->matrix[3] == cam->position[0]);
        assert_true(cam->matrix[7] == cam->position[1]);
        assert_true(cam->matrix[11] == cam->position[2]);
        const sp_scene_environment_info *env = sp_scene_desc_environment(d);
        assert_non_null(env);
        const char *env_id = NULL;
        double cand;
        assert_int_equal(sp_scene_param(scene, "environment", &cand, &env_id), SP_OK);
        assert_string_equal(env->id, env_id);
        double rot;
        assert_int_equal(sp_scene_param(scene, "environment.rotation", &rot, NULL), SP_OK);
        assert_true(env->rotation == rot);
        assert_int_equal(sp_scene_desc_object_count(d), 1);
        const sp_scene_object_info *o = sp_scene_desc_object(d, 0);
        const char *model = NULL;
        assert_int_equal(sp_scene_param(scene, "object.model", &cand, &model), SP_OK);
        assert_string_equal(o->model, model);
        assert_int_equal(o->instance, 1);
        size_t mi;
        assert_int_equal(sp_database_find_model(db, model, &mi), SP_OK);
        const sp_model_info *m = sp_database_model(db, mi);
        assert_int_equal(o->geometry, m->geometry);
        assert_string_equal(o->class_name, m->class_name);
        assert_int_equal(o->slot_count, m->slot_count);
        for (size_t k = 0; k < o->slot_count; k++) {
            const sp_scene_slot_info *sl = sp_scene_desc_slot(d, 0, k);
            assert_non_null(sl);
            assert_string_equal(sl->name, m->slots[k].name);
            size_t mat;
            assert_int_equal(sp_database_find_material(db, sl->material, &mat), SP_OK);
            assert_true(sp_material_fits_slot(sp_database_material(db, mat), &m->slots[k]) ||
                        m->slots[k].kind == SP_SLOT_FIXED);
            assert_non_null(sl->params);
        }
        assert_null(sp_scene_desc_slot(d, 0, o->slot_count));
        assert_null(sp_scene_desc_object(d, 1));
        sp_scene_desc_free(d);
        sp_scene_free(scene);
    }
    /* bad input: file:line diagnostics, NULL out */
    sp_diagnostics_clear(diag);
    sp_scene_desc *d = (sp_scene_desc *)diag;
    const char bad[] = "<scene format=\"1\"><bogus/></scene>";
    assert_int_equal(sp_scene_desc_read_memory(bad, sizeof bad - 1, "bad.xml", diag, &d),
                     SP_ERROR_INVALID_INPUT);
    assert_null(d);
    assert_true(sp_diagnostics_count(diag) > 0);
    assert_string_equal(sp_diagnostics_file(diag, 0), "bad.xml");
    sp_scene_desc_free(NULL);
    free(u);
    sp_sampler_free(s);
    sp_scenario_free(sc);
    sp_database_free(db);
    sp_diagnostics_free(diag);
}

/* Writing a folder with sp_manifest_* and reading it back (one file, the
 * folder), and the scene files through sp_scene_desc_read. */
static void test_manifest_roundtrip(void **state)
{
    (void)state;
    char *tmp = tu_mkdtemp();
    char *out = sp__path_join(tmp, "a/b");
    sp_diagnostics *diag;
    assert_int_equal(sp_diagnostics_new(&diag), SP_OK);
    sp_database *db = NULL;
    sp_scenario *sc = NULL;
    sp_sampler *s = NULL;
    assert_int_equal(sp_database_open(DB, diag, &db), SP_OK);
    assert_int_equal(sp_scenario_load(SCENARIO, diag, &sc), SP_OK);
    assert_int_equal(sp_sampler_new(sc, db, NULL, diag, &s), SP_OK);
    sp_manifest *m = NULL;
    assert_int_equal(sp_manifest_create(out, sp_scenario_name(sc), NULL, NULL,
                                        sp_sampler_count(s), sp_sampler_dimensions(s), diag, &m),
                     SP_OK);
    assert_int_equal(sp_manifest_set_range(m, 3, 9), SP_OK);
    assert_int_equal(sp_manifest_set_range(m, 9, 3), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_manifest_set_shard(m, 1, 2), SP_OK);
    assert_int_equal(sp_manifest_set_shard(m, 2, 2), SP_ERROR_INVALID_ARGUMENT);
    const uint64_t order[] = {7, 3, 5};
    for (size_t i = 0; i < 3; i++) {
        sp_scene *scene = NULL;
        assert_int_equal(sp_sampler_resolve(s, order[i], &scene), SP_OK);
        assert_int_equal(sp_manifest_add_scene(m, scene, diag), SP_OK);
        sp_scene_free(scene);
    }
    assert_int_equal(sp_manifest_write(m, "manifest.xml", diag), SP_OK);
    assert_int_equal(sp_manifest_write(m, "../x.xml", diag), SP_ERROR_INVALID_ARGUMENT);
    sp_manifest_free(m);

    /* what the command line writes for the same selection */
    char *cli_out = sp__path_join(tmp, "cli");
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s sample %s --db %s --out %s --range 3:9 --shard 1/2 --quiet",
             SP_CLI_PATH, SCENARIO, DB, cli_out);
    char *log = NULL;
    assert_int_equal(tu_run(cmd, &log), 0);
    free(log);

    char *mpath = sp__path_join(out, "manifest.xml");
    assert_int_equal(sp_manifest_read(mpath, diag, &m), SP_OK);
    assert_string_equal(sp_manifest_scenario(m), "default");
    assert_null(sp_manifest_split(m));
    assert_null(sp_manifest_variant(m));
    assert_int_equal(sp_manifest_samples(m), sp_sampler_count(s));
    assert_int_equal(sp_manifest_dimensions(m), sp_sampler_dimensions(s));
    uint64_t a, b;
    assert_int_equal(sp_manifest_range(m, &a, &b), 1);
    assert_int_equal(a, 3);
    assert_int_equal(b, 9);
    assert_int_equal(sp_manifest_shard(m, &a, &b), 1);
    assert_int_equal(a, 1);
    assert_int_equal(b, 2);
    assert_int_equal(sp_manifest_scene_count(m), 3);
    for (size_t i = 0; i < 3; i++) {
        assert_int_equal(sp_manifest_scene_index(m, i), order[i]);
        char name[40];
        snprintf(name, sizeof name, "scene_%08llu.xml", (unsigned long long)order[i]);
        assert_string_equal(sp_manifest_scene_file(m, i), name);
        char *p = sp__path_join(out, name);
        assert_string_equal(sp_manifest_scene_path(m, i), p);
        sp_scene_desc *d = NULL;
        assert_int_equal(sp_scene_desc_read(p, diag, &d), SP_OK);
        assert_int_equal(sp_scene_desc_header(d)->index, order[i]);
        /* byte-identical to the command line's file */
        char *q = sp__path_join(cli_out, name);
        char *x = tu_read(p, NULL), *y = tu_read(q, NULL);
        if (y) /* the shard may not hold this index; when it does, the same bytes */
            assert_string_equal(x, y);
        free(x);
        free(y);
        free(q);
        sp_scene_desc_free(d);
        free(p);
    }
    assert_null(sp_manifest_scene_file(m, 3));
    sp_manifest_free(m);

    /* the folder of the command line: its manifest-shard file */
    assert_int_equal(sp_manifest_read_folder(cli_out, diag, &m), SP_OK);
    assert_int_equal(sp_manifest_shard(m, &a, &b), 1);
    assert_true(sp_manifest_scene_count(m) >= 1);
    for (size_t i = 0; i < sp_manifest_scene_count(m); i++) {
        uint64_t idx = sp_manifest_scene_index(m, i);
        assert_true(idx >= 3 && idx < 9);
    }
    sp_manifest_free(m);

    /* a manifest whose scene leads out of the folder */
    char *evil = sp__path_join(out, "manifest-evil.xml");
    assert_int_equal(tu_write(evil, "<?xml version=\"1.0\"?>\n<manifest format=\"1\" "
                                    "scenario=\"x\" samples=\"1\" dimensions=\"1\">\n"
                                    "  <scene index=\"1\" file=\"scene_00000001.xml\"/>\n"
                                    "</manifest>\n"),
                     0);
    sp_diagnostics_clear(diag);
    assert_int_equal(sp_manifest_read(evil, diag, &m), SP_OK); /* inside, even if missing */
    sp_manifest_free(m);
    assert_int_equal(tu_write(evil, "<?xml version=\"1.0\"?>\n<manifest format=\"1\" "
                                    "scenario=\"x\" samples=\"1\" dimensions=\"1\">\n"
                                    "  <scene index=\"1\" file=\"../scene_00000001.xml\"/>\n"
                                    "</manifest>\n"),
                     0);
    m = (sp_manifest *)diag;
    assert_int_equal(sp_manifest_read(evil, diag, &m), SP_ERROR_INVALID_INPUT);
    assert_null(m);
    assert_true(sp_diagnostics_count(diag) > 0);
    assert_string_equal(sp_diagnostics_file(diag, 0), evil);
    assert_int_equal(sp_diagnostics_line(diag, 0), 3);

    /* a folder that cannot be created */
    sp_diagnostics_clear(diag);
    char *blocked = sp__path_join(evil, "sub");
    assert_int_equal(sp_manifest_create(blocked, "x", NULL, NULL, 1, 1, diag, &m), SP_ERROR_IO);
    assert_null(m);
    assert_int_equal(sp_diagnostics_count(diag), 1);
    assert_non_null(strstr(sp_diagnostics_message(diag, 0), "cannot create the folder"));

    free(blocked);
    free(evil);
    free(mpath);
    free(cli_out);
    sp_sampler_free(s);
    sp_scenario_free(sc);
    sp_database_free(db);
    sp_diagnostics_free(diag);
    tu_rmtree(tmp);
    free(out);
    free(tmp);
}

static void test_numbers(void **state)
{
    (void)state;
    char buf[SP_DOUBLE_BUFSIZE];
    static const double values[] = {0.1, 1.0 / 3.0, -2.5e-300, 123456789.0, 5e-324,
                                    1.7976931348623157e308, 0.30000000000000004, 100};
    for (size_t i = 0; i < sizeof values / sizeof *values; i++) {
        size_t n = sp_format_double(buf, values[i]);
        assert_int_equal(n, strlen(buf));
        assert_true(n < SP_DOUBLE_BUFSIZE);
        double back = 0;
        assert_int_equal(sp_parse_double(buf, &back), SP_OK);
        assert_true(back == values[i]);
    }
    sp_format_double(buf, 0.1);
    assert_string_equal(buf, "0.1");
    sp_format_double(buf, -0.0);
    assert_string_equal(buf, "0");
    sp_format_double(buf, 100);
    assert_string_equal(buf, "100");
    double v = 7;
    assert_int_equal(sp_parse_double(" 2.5 ", &v), SP_OK);
    assert_true(v == 2.5);
    v = 7;
    assert_int_equal(sp_parse_double("2,5", &v), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_parse_double("1e999", &v), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_parse_double("", &v), SP_ERROR_INVALID_ARGUMENT);
    assert_true(v == 7);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_status_values),
        cmocka_unit_test(test_options_versions),
        cmocka_unit_test(test_public_options),
        cmocka_unit_test(test_scene_desc),
        cmocka_unit_test(test_manifest_roundtrip),
        cmocka_unit_test(test_numbers),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    sp__xml_cleanup();
    return rc;
}
