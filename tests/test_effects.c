/*
 * test_effects.c - procedural surface effects (effects.h, docs/effects.md):
 *   - masks stay in [0,1] and grow with the amount, pointwise and in mean,
 *     for every effect (0 everywhere at amount 0);
 *   - the extent band: dirt over 0..0.3 covers more at low heights and
 *     nothing above the band; icing only on upward-facing surfaces; rust
 *     mainly on metals; scratches are long along their angle and thin
 *     across it;
 *   - a zero mask leaves the material bit for bit; blending moves the
 *     parameters the documented way; tilted normals stay unit;
 *   - the scene reader: <effect> values and defaults, bad values as
 *     file:line errors, and exit status 2 from `synthpipe render`;
 *   - the renderer: a scene with effects against the same scene without,
 *     through the real renderer: the albedo and normal AOVs are identical
 *     wherever the effect coverage at the pixel centre is 0, and the beauty
 *     is identical wherever the coverage is 0 over the pixel's footprint
 *     (8x8 positions) and its 8 neighbours (the scene is one flat-shaded
 *     convex cube lit by the environment only: no path from an uncovered
 *     pixel can meet the cube again); and it differs where coverage is
 *     high; effects with amount 0 change no pass at all.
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

#include "render/effects.h"
#include "base/internal.h"
#include "render/noise.h"
#include "render/render_internal.h"
#include "render/scene_reader.h"
#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "testutil.h"

static const sp__xform identity = {{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}};

/* A point on a unit-ish object: position in [-0.5, 0.5]^3 of a box whose z
 * runs over [-0.5, 0.5], a random unit normal (or the given one). */
static void random_hit(uint32_t i, sp__effect_hit *h, const sp__v3 *normal)
{
    float u[6];
    for (int k = 0; k < 6; k++)
        u[k] = sp__noise_hash3_unit((int32_t)i, k, 77, 5);
    sp__v3 p = sp__v3_make(u[0] - 0.5f, u[1] - 0.5f, u[2] - 0.5f);
    sp__v3 n;
    if (normal) {
        n = *normal;
    } else {
        float z = 2 * u[3] - 1, phi = 2 * SP__PI * u[4], r = sqrtf(fmaxf(0, 1 - z * z));
        n = sp__v3_make(r * cosf(phi), r * sinf(phi), z);
    }
    memset(h, 0, sizeof *h);
    h->p_object = h->p_world = p;
    h->n_object = h->ng_world = h->ns_world = n;
    h->height_object = h->height_world = sp__effect_height(p.z, -0.5f, 0.5f);
    h->to_world = h->to_object = &identity;
}

static sp__bsdf_params material(float metallic)
{
    sp__bsdf_params b;
    b.base_color = sp__v3_make(0.8f, 0.8f, 0.8f);
    b.metallic = metallic;
    b.roughness = 0.2f;
    b.specular = 0.5f;
    b.ior = 1.45f;
    b.transmission = 0;
    return b;
}

static void masks_grow_with_amount(void **state)
{
    (void)state;
    enum { N = 4000, A = 11 };
    for (int t = 0; t < SP__EFFECT_COUNT; t++) {
        sp__effect_params e;
        sp__effect_params_default((sp__effect_type)t, &e);
        e.seed = 1234;
        double mean[A] = {0};
        for (uint32_t i = 0; i < N; i++) {
            sp__effect_hit h;
            random_hit(i, &h, NULL);
            sp__bsdf_params b = material(i % 2 ? 1.0f : 0.3f);
            float prev = -1;
            for (int a = 0; a < A; a++) {
                e.amount = (float)a / (A - 1);
                float m = sp__effect_mask(&e, &h, &b);
                assert_true(m >= 0.0f && m <= 1.0f);
                assert_true(m >= prev);          /* pointwise */
                if (a == 0)
                    assert_true(m == 0.0f);
                prev = m;
                mean[a] += m / N;
            }
        }
        for (int a = 1; a < A; a++)
            assert_true(mean[a] >= mean[a - 1]);
        /* and it does grow: from nothing to most of what it can cover */
        assert_true(mean[A - 1] > mean[A / 2] && mean[A / 2] > 0.0);
    }
    /* full dirt over the whole object covers everything */
    sp__effect_params e;
    sp__effect_params_default(SP__EFFECT_DIRT, &e);
    e.amount = 1;
    for (uint32_t i = 0; i < 1000; i++) {
        sp__effect_hit h;
        random_hit(i, &h, NULL);
        sp__bsdf_params b = material(0);
        assert_true(sp__effect_mask(&e, &h, &b) == 1.0f);
    }
}

static void dirt_band_lower_part(void **state)
{
    (void)state;
    sp__effect_params e;
    sp__effect_params_default(SP__EFFECT_DIRT, &e);
    e.extent[0] = 0.0f;
    e.extent[1] = 0.3f;
    e.amount = 0.5f;
    double low = 0, mid = 0;
    int nlow = 0, nmid = 0;
    for (uint32_t i = 0; i < 20000; i++) {
        sp__effect_hit h;
        random_hit(i, &h, NULL);
        sp__bsdf_params b = material(0);
        float m = sp__effect_mask(&e, &h, &b);
        if (h.height_object > 0.3f)
            assert_true(m == 0.0f);    /* nothing above the band */
        else if (h.height_object < 0.1f)
            low += m, nlow++;
        else if (h.height_object > 0.2f)
            mid += m, nmid++;
    }
    low /= nlow;
    mid /= nmid;
    assert_true(low > mid);            /* it gathers at the bottom */
    assert_true(low > 0.2);
    /* a world-space band reads the world height */
    e.space = SP__EFFECT_SPACE_WORLD;
    sp__effect_hit h;
    random_hit(3, &h, NULL);
    h.height_object = 0.1f;
    h.height_world = 0.9f;
    sp__bsdf_params b = material(0);
    assert_true(sp__effect_mask(&e, &h, &b) == 0.0f);
    /* an empty band covers nothing */
    e.space = SP__EFFECT_SPACE_OBJECT;
    e.extent[0] = e.extent[1] = 0.2f;
    e.amount = 1;
    h.height_object = 0.2f;
    assert_true(sp__effect_mask(&e, &h, &b) == 0.0f);
}

static void icing_up_rust_metal(void **state)
{
    (void)state;
    sp__effect_params ice, rust;
    sp__effect_params_default(SP__EFFECT_ICING, &ice);
    sp__effect_params_default(SP__EFFECT_RUST, &rust);
    ice.amount = rust.amount = 0.6f;
    sp__v3 up = sp__v3_make(0, 0, 1), side = sp__v3_make(1, 0, 0), down = sp__v3_make(0, 0, -1);
    double mu = 0, ms = 0, metal = 0, plastic = 0;
    for (uint32_t i = 0; i < 5000; i++) {
        sp__effect_hit h;
        sp__bsdf_params b = material(0);
        random_hit(i, &h, &up);
        mu += sp__effect_mask(&ice, &h, &b);
        random_hit(i, &h, &side);
        ms += sp__effect_mask(&ice, &h, &b);
        random_hit(i, &h, &down);
        assert_true(sp__effect_mask(&ice, &h, &b) == 0.0f);
        random_hit(i, &h, NULL);
        plastic += sp__effect_mask(&rust, &h, &b);
        sp__bsdf_params m = material(1);
        metal += sp__effect_mask(&rust, &h, &m);
    }
    assert_true(mu > ms && ms > 0);
    assert_true(metal > 2 * plastic && plastic > 0);
}

static void scratches_are_directional(void **state)
{
    (void)state;
    sp__effect_params e;
    sp__effect_params_default(SP__EFFECT_SCRATCHES, &e);
    e.amount = 1.0f;
    e.angle = 30.0f;
    e.scale = 0.05f;
    sp__v3 up = sp__v3_make(0, 0, 1);
    float c = cosf(30.0f * SP__PI / 180.0f), s = sinf(30.0f * SP__PI / 180.0f);
    sp__v3 along = sp__v3_make(c, s, 0), across = sp__v3_make(-s, c, 0);
    int hits = 0, kept_along = 0, kept_across = 0;
    for (uint32_t i = 0; i < 40000 && hits < 300; i++) {
        sp__effect_hit h;
        random_hit(i, &h, &up);
        sp__bsdf_params b = material(0);
        if (sp__effect_mask(&e, &h, &b) < 0.3f)
            continue;
        hits++;
        sp__effect_hit g = h;
        g.p_object = g.p_world = sp__v3_add(h.p_object, sp__v3_scale(along, 0.2f * e.scale));
        kept_along += sp__effect_mask(&e, &g, &b) > 0;
        g.p_object = g.p_world = sp__v3_add(h.p_object, sp__v3_scale(across, 0.2f * e.scale));
        kept_across += sp__effect_mask(&e, &g, &b) > 0;
    }
    assert_true(hits >= 100);
    assert_true(kept_along > hits * 8 / 10);
    assert_true(kept_across < hits * 3 / 10);
}

static void blending(void **state)
{
    (void)state;
    for (int t = 0; t < SP__EFFECT_COUNT; t++) {
        sp__effect_params e;
        sp__effect_params_default((sp__effect_type)t, &e);
        e.amount = 0.7f;
        e.contrast = 0.9f;
        int zero = 0, some = 0, tilted = 0;
        for (uint32_t i = 0; i < 3000; i++) {
            sp__effect_hit h;
            random_hit(i, &h, NULL);
            sp__bsdf_params b0 = material(1.0f), b = b0;
            sp__v3 ns = h.ns_world;
            int changed = 0;
            float m = sp__effect_apply(&e, &h, &b, &ns, &changed);
            assert_true(m == sp__effect_mask(&e, &h, &b0));
            if (m == 0) {
                zero++;
                assert_memory_equal(&b, &b0, sizeof b);
                assert_true(ns.x == h.ns_world.x && ns.y == h.ns_world.y && ns.z == h.ns_world.z);
                assert_int_equal(changed, 0);
                continue;
            }
            some++;
            assert_true(fabsf(sp__v3_length(ns) - 1.0f) < 1e-4f);
            tilted += changed;
            assert_true(b.roughness >= b0.roughness - 1e-6f || t == SP__EFFECT_ICING);
            assert_true(b.metallic <= b0.metallic + 1e-6f);
            if ((t == SP__EFFECT_DIRT || t == SP__EFFECT_RUST) && m > 0.05f)
                assert_true(sp__luminance(b.base_color) < sp__luminance(b0.base_color));
            if (t == SP__EFFECT_ICING)
                assert_true(b.base_color.z > 0.8f * m);   /* whitish */
        }
        assert_true(zero > 0 && some > 0);
        if (t == SP__EFFECT_SCRATCHES || t == SP__EFFECT_ICING)
            assert_true(tilted > some / 2);
        else
            assert_int_equal(tilted, 0);
    }
    /* several in order: the combined coverage is 0 exactly when nothing changed */
    sp__effect_params two[2];
    sp__effect_params_default(SP__EFFECT_DIRT, &two[0]);
    sp__effect_params_default(SP__EFFECT_ICING, &two[1]);
    for (uint32_t i = 0; i < 2000; i++) {
        sp__effect_hit h;
        random_hit(i, &h, NULL);
        sp__bsdf_params b0 = material(0), b = b0;
        sp__v3 ns = h.ns_world;
        int changed = 0;
        float m = sp__effects_apply(two, 2, &h, &b, &ns, &changed);
        assert_true(m >= 0 && m <= 1);
        if (m == 0)
            assert_memory_equal(&b, &b0, sizeof b);
        else
            assert_true(memcmp(&b, &b0, sizeof b) != 0);
    }
}

/* --- scene descriptions ------------------------------------------------------ */

/* A scene of one primitive with the plastic_white material and `effects`
 * (XML elements) in its slot. */
static char *scene_xml(const char *shape, const char *effects, int size, int spp)
{
    return sp__asprintf(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        "<scene format=\"1\" scenario=\"fx\" database=\"synthpipe default\" index=\"0\">\n"
        "  <sample sequence=\"sobol\" seed=\"0\" point=\"0\" dimensions=\"1\">0</sample>\n"
        "  <parameters/>\n"
        "  <image width=\"%d\" height=\"%d\" spp=\"%d\" max_bounces=\"4\"/>\n"
        "  <camera projection=\"perspective\" fov=\"40\">\n"
        "    <position>2 -1.6 1.2</position>\n    <target>0 0 0</target>\n"
        "    <up>0 0 1</up>\n"
        "    <matrix>0.62469504755442429 -0.27056395893073226 0.73250357001060138 2 "
        "0.78086880944303036 0.21645116714458582 -0.58600285600848116 -1.6 "
        "0 0.93804003689924883 0.34649052998999349 1.2 0 0 0 1</matrix>\n"
        "  </camera>\n"
        "  <environment id=\"studio\" file=\"hdri/studio.exr\" rotation=\"0\" intensity=\"1\"/>\n"
        "  <object name=\"thing\" instance=\"1\" model=\"crate\" class=\"crate\" class_id=\"9\">\n"
        "    <primitive shape=\"%s\" size=\"1\"/>\n"
        "    <transform>1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1</transform>\n"
        "    <slot name=\"body\" material=\"plastic_white\" rule=\"fixed\">\n"
        "      <base_color value=\"0.8 0.8 0.78\"/>\n      <metallic value=\"0\"/>\n"
        "      <roughness value=\"0.35\"/>\n      <specular value=\"0.5\"/>\n"
        "      <ior value=\"1.46\"/>\n      <transmission value=\"0\"/>\n"
        "      <emission color=\"0 0 0\" strength=\"0\"/>\n      <alpha value=\"1\"/>\n"
        "      <normal strength=\"1\"/>\n"
        "%s"
        "    </slot>\n  </object>\n</scene>\n",
        size, size, spp, shape, effects);
}

/* Line of the first slot child after <normal/>: the effects start there. */
#define EFFECT_LINE 26

static void reader_values_and_defaults(void **state)
{
    (void)state;
    char *xml = scene_xml("cube",
                          "      <effect type=\"rust\" amount=\"0.4\" scale=\"0.25\" contrast=\"0.7\" "
                          "seed=\"4294967295\" color-variation=\"0.2\" space=\"world\" "
                          "extent-min=\"0\" extent-max=\"0.3\" color=\"0.12 0.09 0.06\" angle=\"15\"/>\n"
                          "      <effect type=\"icing\"/>\n",
                          16, 1);
    sp_diagnostics *d;
    sp_diagnostics_new(&d);
    sp__scene_desc desc;
    sp_status st = sp__scene_desc_read_memory(xml, strlen(xml), "fx.xml", d, &desc);
    if (st != SP_OK)
        sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    const sp__desc_slot *s = &desc.objects[0].slots[0];
    assert_int_equal(s->effect_count, 2);
    const sp__effect_params *e = &s->effects[0];
    assert_int_equal(e->type, SP__EFFECT_RUST);
    assert_true(e->amount == 0.4f && e->scale == 0.25f && e->contrast == 0.7f);
    assert_int_equal(e->seed, 4294967295u);
    assert_true(e->color_variation == 0.2f && e->space == SP__EFFECT_SPACE_WORLD);
    assert_true(e->extent[0] == 0.0f && e->extent[1] == 0.3f);
    assert_true(e->color[0] == 0.12f && e->color[1] == 0.09f && e->color[2] == 0.06f);
    assert_true(e->angle == 15.0f);
    sp__effect_params def;
    sp__effect_params_default(SP__EFFECT_ICING, &def);
    assert_memory_equal(&s->effects[1], &def, sizeof def);
    sp__scene_desc_free(&desc);
    free(xml);
    /* without effects: none */
    xml = scene_xml("cube", "", 16, 1);
    assert_int_equal(sp__scene_desc_read_memory(xml, strlen(xml), "fx.xml", d, &desc), SP_OK);
    assert_int_equal(desc.objects[0].slots[0].effect_count, 0);
    assert_null(desc.objects[0].slots[0].effects);
    sp__scene_desc_free(&desc);
    free(xml);
    sp_diagnostics_free(d);
}

static void reader_bad_values(void **state)
{
    (void)state;
    static const struct { const char *attrs, *needle; } bad[] = {
        {"type=\"dirt\" amount=\"1.5\"", "amount"},
        {"type=\"dirt\" amount=\"-0.1\"", "amount"},
        {"type=\"dirt\" amount=\"NaN\"", "amount"},
        {"type=\"rust\" scale=\"0\"", "scale"},
        {"type=\"rust\" scale=\"-2\"", "scale"},
        {"type=\"rust\" contrast=\"2\"", "contrast"},
        {"type=\"icing\" color-variation=\"1.01\"", "color-variation"},
        {"type=\"icing\" extent-min=\"0.6\" extent-max=\"0.3\"", "extent-min"},
        {"type=\"icing\" extent-max=\"1.2\"", "extent-max"},
        {"type=\"scratches\" seed=\"4294967296\"", "seed"},
        {"type=\"scratches\" color=\"0.1 -0.2 0.3\"", "color"},
        {"type=\"scratches\" angle=\"INF\"", "angle"},
    };
    sp_diagnostics *d;
    sp_diagnostics_new(&d);
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
        char *el = sp__asprintf("      <effect %s/>\n", bad[k].attrs);
        char *xml = scene_xml("cube", el, 16, 1);
        sp_diagnostics_clear(d);
        sp__scene_desc desc;
        sp_status st = sp__scene_desc_read_memory(xml, strlen(xml), "fx.xml", d, &desc);
        assert_int_equal(st, SP_ERROR_INVALID_INPUT);
        assert_true(sp_diagnostics_count(d) >= 1);
        assert_string_equal(sp_diagnostics_file(d, 0), "fx.xml");
        assert_int_equal(sp_diagnostics_line(d, 0), EFFECT_LINE);
        if (!strstr(sp_diagnostics_message(d, 0), bad[k].needle)) {
            sp_diagnostics_print(d, stderr);
            fail();
        }
        free(el);
        free(xml);
    }
    /* schema: an unknown type or space, a bad seed lexical, a stray attribute */
    static const char *const schema_bad[] = {
        "type=\"mud\"", "type=\"dirt\" space=\"camera\"", "type=\"dirt\" seed=\"1.5\"",
        "type=\"dirt\" wetness=\"1\"", "amount=\"0.5\"",
    };
    for (size_t k = 0; k < sizeof schema_bad / sizeof *schema_bad; k++) {
        char *el = sp__asprintf("      <effect %s/>\n", schema_bad[k]);
        char *xml = scene_xml("cube", el, 16, 1);
        sp_diagnostics_clear(d);
        sp__scene_desc desc;
        assert_int_equal(sp__scene_desc_read_memory(xml, strlen(xml), "fx.xml", d, &desc),
                         SP_ERROR_INVALID_INPUT);
        assert_true(sp_diagnostics_count(d) >= 1);
        int line_found = 0;
        for (size_t i = 0; i < sp_diagnostics_count(d); i++)
            line_found |= sp_diagnostics_line(d, i) == EFFECT_LINE;
        if (!line_found) {
            fprintf(stderr, "%s:\n", schema_bad[k]);
            sp_diagnostics_print(d, stderr);
        }
        assert_true(line_found);
        free(el);
        free(xml);
    }
    sp_diagnostics_free(d);
}

static void cli_exit_status(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    assert_non_null(dir);
    char *xml = scene_xml("cube", "      <effect type=\"dirt\" extent-min=\"0.8\" extent-max=\"0.2\"/>\n",
                          16, 1);
    char *path = sp__asprintf("%s/scene_00000000.xml", dir);
    assert_int_equal(tu_write(path, xml), 0);
    char *db = tu_src("materials_db");
    char *cmd = sp__asprintf("'%s' render '%s' --db '%s' --out '%s/out' --quiet", SP_CLI_PATH, path,
                             db, dir);
    char *out = NULL;
    int rc = tu_run(cmd, &out);
    char *want = sp__asprintf("%s:%d:", path, EFFECT_LINE);
    if (rc != 2 || !out || !strstr(out, want) || !strstr(out, "extent-min"))
        fprintf(stderr, "rc %d, output:\n%s\n(wanted %s)\n", rc, out ? out : "", want);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, want));
    free(out);
    free(want);
    free(cmd);
    free(db);
    free(path);
    free(xml);
    tu_rmtree(dir);
    free(dir);
}

/* --- the renderer ------------------------------------------------------------ */

typedef struct images {
    float *beauty, *albedo, *normal;
} images;

static sp_frame *render_scene(sp_renderer *r, const char *xml, images *im, int size)
{
    sp_diagnostics *d;
    sp_diagnostics_new(&d);
    sp_frame *f;
    sp_status st = sp_frame_load_memory(r, xml, strlen(xml), "fx.xml", d, &f);
    if (st != SP_OK)
        sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    sp_diagnostics_free(d);
    assert_int_equal(sp_frame_render(f, 0, NULL, NULL), SP_OK);
    const float *p;
    size_t n = (size_t)size * size;
    im->beauty = malloc(n * 4 * sizeof(float));
    im->albedo = malloc(n * 3 * sizeof(float));
    im->normal = malloc(n * 3 * sizeof(float));
    assert_int_equal(sp_frame_pass(f, SP_PASS_BEAUTY, &p, NULL), SP_OK);
    memcpy(im->beauty, p, n * 4 * sizeof(float));
    assert_int_equal(sp_frame_pass(f, SP_PASS_ALBEDO, &p, NULL), SP_OK);
    memcpy(im->albedo, p, n * 3 * sizeof(float));
    assert_int_equal(sp_frame_pass(f, SP_PASS_NORMAL, &p, NULL), SP_OK);
    memcpy(im->normal, p, n * 3 * sizeof(float));
    return f;
}

static void images_free(images *im)
{
    free(im->beauty);
    free(im->albedo);
    free(im->normal);
}

static void render_differs_only_under_the_mask(void **state)
{
    (void)state;
    enum { S = 48 };
    char *root = tu_src("materials_db");
    sp_diagnostics *d;
    sp_diagnostics_new(&d);
    sp_database *db;
    if (sp_database_open(root, d, &db) != SP_OK) {
        sp_diagnostics_print(d, stderr);
        fail();
    }
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    opt.threads = 2;
    sp_renderer *r;
    assert_int_equal(sp_renderer_new(db, &opt, &r), SP_OK);
    static const char *const effects[] = {
        "      <effect type=\"dirt\" amount=\"0.8\" extent-min=\"0\" extent-max=\"0.3\" seed=\"3\"/>\n",
        "      <effect type=\"icing\" amount=\"0.5\" scale=\"0.1\" seed=\"8\"/>\n",
        "      <effect type=\"scratches\" amount=\"0.6\" scale=\"0.3\" angle=\"20\"/>\n",
    };
    char *plain_xml = scene_xml("cube", "", S, 8);
    images plain;
    sp_frame *fp = render_scene(r, plain_xml, &plain, S);
    {   /* effects with amount 0: every pass bit for bit as without */
        char *xml = scene_xml("cube",
                              "      <effect type=\"dirt\" amount=\"0\"/>\n"
                              "      <effect type=\"scratches\" amount=\"0\"/>\n"
                              "      <effect type=\"icing\" amount=\"0\"/>\n", S, 8);
        images zero;
        sp_frame *f = render_scene(r, xml, &zero, S);
        assert_memory_equal(zero.beauty, plain.beauty, (size_t)S * S * 4 * sizeof(float));
        assert_memory_equal(zero.albedo, plain.albedo, (size_t)S * S * 3 * sizeof(float));
        assert_memory_equal(zero.normal, plain.normal, (size_t)S * S * 3 * sizeof(float));
        sp_frame_free(f);
        images_free(&zero);
        free(xml);
    }
    for (size_t k = 0; k < sizeof effects / sizeof *effects; k++) {
        char *xml = scene_xml("cube", effects[k], S, 8);
        images fx;
        sp_frame *f = render_scene(r, xml, &fx, S);
        /* coverage at the pixel centre, and over the footprint */
        static float centre[S * S], foot[S * S];
        for (int y = 0; y < S; y++)
            for (int x = 0; x < S; x++) {
                centre[y * S + x] = sp__frame_effect_coverage(f, x + 0.5, y + 0.5);
                float m = 0;
                for (int j = 0; j < 8; j++)
                    for (int i = 0; i < 8; i++)
                        m = fmaxf(m, sp__frame_effect_coverage(f, x + (i + 0.5) / 8, y + (j + 0.5) / 8));
                foot[y * S + x] = m;
            }
        int aov_checked = 0, aov_differs = 0, beauty_checked = 0, beauty_differs = 0;
        for (int y = 0; y < S; y++)
            for (int x = 0; x < S; x++) {
                int i = y * S + x;
                if (centre[i] == 0) {
                    aov_checked++;
                    assert_memory_equal(&fx.albedo[3 * i], &plain.albedo[3 * i], 3 * sizeof(float));
                    assert_memory_equal(&fx.normal[3 * i], &plain.normal[3 * i], 3 * sizeof(float));
                } else if (centre[i] > 0.5f) {
                    aov_differs += memcmp(&fx.albedo[3 * i], &plain.albedo[3 * i],
                                          3 * sizeof(float)) != 0;
                }
                float near = 0;
                for (int dy = -1; dy <= 1; dy++)
                    for (int dx = -1; dx <= 1; dx++) {
                        int xx = x + dx, yy = y + dy;
                        if (xx >= 0 && yy >= 0 && xx < S && yy < S)
                            near = fmaxf(near, foot[yy * S + xx]);
                    }
                if (near == 0) {
                    beauty_checked++;
                    assert_memory_equal(&fx.beauty[4 * i], &plain.beauty[4 * i], 4 * sizeof(float));
                } else if (centre[i] > 0.5f) {
                    beauty_differs += memcmp(&fx.beauty[4 * i], &plain.beauty[4 * i],
                                             4 * sizeof(float)) != 0;
                }
            }
        /* the checks cover both kinds of pixels: effect and no effect, on
         * the cube and off it */
        int covered = 0;
        for (int i = 0; i < S * S; i++)
            covered += centre[i] > 0.5f;
        if (!(covered > 10 && aov_checked > S * S / 2 && beauty_checked > S * S / 3))
            fprintf(stderr, "effect %zu: covered %d, aov checked %d, beauty checked %d\n", k,
                    covered, aov_checked, beauty_checked);
        assert_true(covered > 10);
        assert_true(aov_checked > S * S / 2 && beauty_checked > S * S / 3);
        assert_true(aov_differs > covered / 2 || k == 2);  /* scratches: normal more than albedo */
        assert_true(beauty_differs > covered / 2);
        sp_frame_free(f);
        images_free(&fx);
        free(xml);
    }
    sp_frame_free(fp);
    images_free(&plain);
    free(plain_xml);
    sp_renderer_free(r);
    sp_database_free(db);
    sp_diagnostics_free(d);
    free(root);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(masks_grow_with_amount),
        cmocka_unit_test(dirt_band_lower_part),
        cmocka_unit_test(icing_up_rust_metal),
        cmocka_unit_test(scratches_are_directional),
        cmocka_unit_test(blending),
        cmocka_unit_test(reader_values_and_defaults),
        cmocka_unit_test(reader_bad_values),
        cmocka_unit_test(cli_exit_status),
        cmocka_unit_test(render_differs_only_under_the_mask),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
