/*
 * test_render.c - the batch renderer on scenes with known answers: depth of
 * a plane at a known distance, normals of a sphere, the id passes, the box
 * of a known object, furnace tests, determinism across thread counts and
 * sample splits, and bad resources.  The scenes go through the real
 * pipeline: a scenario is sampled into a scene description, which is
 * rendered.  Databases are written into temporary folders.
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
#include <sys/stat.h>
#include <pthread.h>
#include <time.h>

#include "render/bsdf.h"
#include "render/render_internal.h"
#include "io/cryptomatte.h"
#include "io/exr.h"
#include "synthpipe/sequence.h"
#include "base/internal.h"
#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "testutil.h"

/* A uniform RGB environment map of radiance v. */
static void write_env(const char *dir, const char *rel, float v)
{
    float px[16 * 8 * 3];
    for (size_t i = 0; i < sizeof px / sizeof *px; i++)
        px[i] = v;
    tu_put_exr(dir, rel, 16, 8, px);
}

/* A small database: white diffuse and white mirror materials, a sphere, a
 * large plane, a cube, an emitting sphere; a uniform white environment. */
static char *make_db(void)
{
    char *dir = tu_mkdtemp();
    assert_non_null(dir);
    tu_put(dir, "database.xml",
           "<database format=\"1\" name=\"render-test\">\n"
           "  <class name=\"ball\" id=\"3\"/>\n  <class name=\"wall\" id=\"7\"/>\n"
           "  <class name=\"box\" id=\"9\"/>\n</database>\n");
    tu_put(dir, "materials/white.xml",
           "<material id=\"white\" kind=\"universal\" tags=\"white\">\n"
           "  <base_color value=\"1 1 1\"/><specular value=\"0\"/><roughness value=\"1\"/>\n"
           "</material>\n");
    tu_put(dir, "materials/mirror.xml",
           "<material id=\"mirror\" kind=\"universal\" tags=\"mirror\">\n"
           "  <base_color value=\"1 1 1\"/><metallic value=\"1\"/><roughness value=\"0\"/>\n"
           "</material>\n");
    tu_put(dir, "materials/glow.xml",
           "<material id=\"glow\" kind=\"universal\" tags=\"glow\">\n"
           "  <base_color value=\"0 0 0\"/><specular value=\"0\"/>\n"
           "  <emission color=\"1 0.5 0.25\" strength=\"2\"/>\n"
           "</material>\n");
    tu_put(dir, "materials/ghost.xml",
           "<material id=\"ghost\" kind=\"universal\" tags=\"ghost\">\n"
           "  <alpha value=\"0.2\"/>\n</material>\n");
    tu_put(dir, "materials/flatmap.xml",
           "<material id=\"flatmap\" kind=\"universal\" tags=\"flatmap\">\n"
           "  <normal strength=\"1\"><texture file=\"textures/flat.exr\" colorspace=\"linear\"/></normal>\n"
           "</material>\n");
    tu_put(dir, "models/panel.xml",
           "<model id=\"panel\" class=\"wall\"><primitive shape=\"plane\" size=\"100\"/>\n"
           "  <slot name=\"surface\" tags=\"glow ghost flatmap white\"/></model>\n");
    tu_put(dir, "models/mesh.xml",
           "<model id=\"meshy\" class=\"box\"><mesh file=\"meshes/m.spm\"/>\n"
           "  <slot name=\"surface\" material=\"white\"/></model>\n");
    /* a valid mesh, for the database check (check reads mesh headers);
     * test_bad_mesh_and_texture corrupts it after the database is open */
    {
        char *src = tu_src("tests/fixtures/meshes/flat.spm");
        char cmd[2048];
        snprintf(cmd, sizeof cmd, "mkdir -p '%s/meshes' && cp '%s' '%s/meshes/m.spm'", dir, src, dir);
        assert_int_equal(tu_run(cmd, NULL), 0);
        free(src);
    }
    /* a flat normal map is (0.5, 0.5, 1) */
    {
        float px[16 * 8 * 3];
        for (int i = 0; i < 16 * 8; i++) {
            px[3 * i] = 0.5f;
            px[3 * i + 1] = 0.5f;
            px[3 * i + 2] = 1.0f;
        }
        tu_put_exr(dir, "textures/flat.exr", 16, 8, px);
    }
    tu_put(dir, "models/ball.xml",
           "<model id=\"ball\" class=\"ball\"><primitive shape=\"sphere\" size=\"2\"/>\n"
           "  <slot name=\"surface\" tags=\"white mirror\"/></model>\n");
    tu_put(dir, "models/globe.xml",
           "<model id=\"globe\" class=\"wall\"><primitive shape=\"sphere\" size=\"2\"/>\n"
           "  <slot name=\"surface\" material=\"glow\"/></model>\n");
    tu_put(dir, "models/wall.xml",
           "<model id=\"wall\" class=\"wall\"><primitive shape=\"plane\" size=\"100\"/>\n"
           "  <slot name=\"surface\" material=\"white\"/></model>\n");
    tu_put(dir, "models/box.xml",
           "<model id=\"box\" class=\"box\"><primitive shape=\"cube\" size=\"1\"/>\n"
           "  <slot name=\"surface\" material=\"white\"/></model>\n");
    tu_put(dir, "environments/white.xml",
           "<environment id=\"white\" file=\"hdri/white.exr\" intensity=\"1\"/>\n");
    write_env(dir, "hdri/white.exr", 1.0f);
    return dir;
}

typedef tu_ctx ctx;

static int setup(void **state)
{
    return tu_ctx_open(state, make_db());
}

#define SCENARIO_HEAD                                                                     \
    "<?xml version=\"1.0\"?>\n<scenario format=\"1\" name=\"t\">\n"                      \
    "  <sampling samples=\"1\"/>\n"

/* A wall (the plane, normal +z) 4 m below a camera looking straight down:
 * depth is 4 everywhere, the normal (0, 0, 1), ids those of the wall. */
static void test_depth_normal_ids_of_a_plane(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"32\" height=\"24\" spp=\"1\"/>\n"
        "  <object name=\"w\"><model ids=\"wall\"/></object>\n"
        "  <camera><elevation><fixed value=\"90\"/></elevation>"
        "<distance><fixed value=\"4\"/></distance><fov><fixed value=\"40\"/></fov></camera>\n"
        "</scenario>\n", 0);
    sp_renderer *r;
    sp_frame *f = tu_render(c, xml, 2, 1, &r);
    const float *depth, *normal, *inst, *cls, *mat;
    int ch;
    assert_int_equal(sp_frame_pass(f, SP_PASS_DEPTH, &depth, &ch), SP_OK);
    assert_int_equal(ch, 1);
    assert_int_equal(sp_frame_pass(f, SP_PASS_NORMAL, &normal, &ch), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_CLASS, &cls, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_MATERIAL, &mat, NULL), SP_OK);
    size_t white = 0;
    assert_int_equal(sp_database_find_material(c->db, "white", &white), SP_OK);
    for (int i = 0; i < 32 * 24; i++) {
        assert_true(fabsf(depth[i] - 4.0f) < 1e-4f);
        assert_true(fabsf(normal[3 * i + 2] - 1.0f) < 1e-5f);
        assert_true(fabsf(normal[3 * i]) < 1e-5f);
        assert_true(inst[i] == 1.0f);
        assert_true(cls[i] == 7.0f);
        assert_true(mat[i] == (float)(white + 1));
    }
    sp_frame_free(f);
    sp_renderer_free(r);
    free(xml);
}

/* A sphere of radius 1 seen from 5 m: the normal at each covered pixel is
 * the analytic one (within the tessellation), the depth at the centre is 4,
 * and the visible box is where the projection says. */
static void test_sphere_normals_and_box(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"64\" height=\"64\" spp=\"1\"/>\n"
        "  <object name=\"b\"><model ids=\"ball\"/><material slot=\"*\" ids=\"white\"/></object>\n"
        "  <camera><elevation><fixed value=\"0\"/></elevation>"
        "<distance><fixed value=\"5\"/></distance><fov><fixed value=\"40\"/></fov></camera>\n"
        "</scenario>\n", 0);
    sp_renderer *r;
    sp_frame *f = tu_render(c, xml, 2, 1, &r);
    const float *depth, *normal, *inst;
    assert_int_equal(sp_frame_pass(f, SP_PASS_DEPTH, &depth, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_NORMAL, &normal, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL), SP_OK);
    /* camera at (5, 0, 0) looking at the origin: image x is world -y... the
     * camera's right vector is cross(forward, up) = (0, -1, 0)? check with
     * the depth: the centre pixel's depth */
    double fpx = 32.0 / tan(20.0 * 3.14159265358979 / 180.0);
    float centre = depth[32 * 64 + 32];
    assert_true(fabsf(centre - 4.0f) < 0.01f);
    int covered = 0;
    for (int y = 0; y < 64; y++)
        for (int x = 0; x < 64; x++) {
            int i = y * 64 + x;
            if (inst[i] == 0)
                continue;
            covered++;
            /* the ray through the pixel centre hits the unit sphere at p; its
             * normal is p itself */
            double xc = (x + 0.5 - 32) / fpx, yc = (y + 0.5 - 32) / fpx;
            /* camera space dir (xc, -yc, -1); camera right = (0,1,0)? use the
             * camera matrix: right, up, back columns */
            double dcam[3] = {xc, -yc, -1};
            (void)dcam;
            double n2 = normal[3 * i] * normal[3 * i] + normal[3 * i + 1] * normal[3 * i + 1] +
                        normal[3 * i + 2] * normal[3 * i + 2];
            assert_true(fabs(n2 - 1) < 1e-3);
            /* seen from +x, every visible normal faces the camera */
            assert_true(normal[3 * i] > 0);
            /* the hit point is at depth d along the view axis: p.x = 5 - d,
             * and on a unit sphere n.x = p.x */
            double px = 5.0 - depth[i];
            assert_true(fabs(normal[3 * i] - px) < 0.02);
        }
    /* the projected disc: radius asin(1/5) seen at 5 m: tan = 1/sqrt(24) */
    double rpx = fpx / sqrt(24.0);
    double expected = 3.14159265358979 * rpx * rpx;
    assert_true(fabs(covered - expected) / expected < 0.05);
    sp_object_annotation *a;
    size_t n;
    assert_int_equal(sp_frame_annotations(f, &a, &n), SP_OK);
    assert_int_equal(n, 1);
    assert_int_equal(a[0].instance, 1);
    assert_int_equal(a[0].class_id, 3);
    assert_int_equal((int)a[0].pixels, covered);
    int lo = (int)floor(32 - rpx), hi = (int)ceil(32 + rpx);
    assert_true(abs((int)a[0].x - lo) <= 1 && abs((int)(a[0].x + a[0].width) - hi) <= 1);
    assert_true(abs((int)a[0].y - lo) <= 1 && abs((int)(a[0].y + a[0].height) - hi) <= 1);
    sp_object_annotations_free(a);
    sp_frame_free(f);
    sp_renderer_free(r);
    free(xml);
}

/* Furnace: in a uniform white world, a white smooth metal sphere reflects
 * exactly the world (1), and the background is 1. */
static void test_furnace_mirror(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"24\" height=\"24\" spp=\"4\" max_bounces=\"16\"/>\n"
        "  <object name=\"b\"><model ids=\"ball\"/><material slot=\"*\" ids=\"mirror\"/></object>\n"
        "  <environment ids=\"white\"/>\n"
        "  <camera><distance><fixed value=\"4\"/></distance></camera>\n"
        "</scenario>\n", 0);
    sp_renderer *r;
    sp_frame *f = tu_render(c, xml, 2, 4, &r);
    const float *px;
    assert_int_equal(sp_frame_pass(f, SP_PASS_BEAUTY, &px, NULL), SP_OK);
    for (int i = 0; i < 24 * 24; i++)
        for (int k = 0; k < 3; k++)
            assert_true(fabsf(px[4 * i + k] - 1.0f) < 1e-3f);
    sp_frame_free(f);
    sp_renderer_free(r);
    free(xml);
}

/* Furnace: a white diffuse sphere in a uniform white world returns, at
 * each pixel, the world's value times the BSDF's directional albedo for
 * that view (one bounce: the sphere is convex).  Cycles' principled diffuse
 * does not conserve energy exactly (docs/bsdf.md), so the expected value is
 * the albedo of our BSDF, integrated independently by Monte Carlo here.  A
 * far, narrow camera makes the view direction the same for every pixel. */
static double directional_albedo(const sp__bsdf *b, double cos_theta)
{
    sp__v3 wo = sp__v3_make((float)sqrt(fmax(0.0, 1 - cos_theta * cos_theta)), 0,
                            (float)cos_theta);
    sp_sequence *seq;
    assert_int_equal(sp_sequence_new(SP_SEQUENCE_SOBOL_OWEN, 3, 7, &seq), SP_OK);
    double sum = 0;
    const int n = 1 << 14;
    for (int i = 0; i < n; i++) {
        double u[3];
        sp_sequence_point(seq, (uint64_t)i, u);
        float uf[3] = {(float)u[0], (float)u[1], (float)u[2]};
        sp__v3 wi;
        float pdf;
        unsigned flags;
        sp__v3 w = sp__bsdf_sample(b, wo, uf, &wi, &pdf, &flags);
        sum += (w.x + w.y + w.z) / 3.0;
    }
    sp_sequence_free(seq);
    return sum / n;
}

static void test_furnace_diffuse(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"32\" height=\"32\" spp=\"256\"/>\n"
        "  <object name=\"b\"><model ids=\"ball\"/><material slot=\"*\" ids=\"white\"/></object>\n"
        "  <environment ids=\"white\"/>\n"
        "  <camera><distance><fixed value=\"400\"/></distance>"
        "<elevation><fixed value=\"15\"/></elevation><fov><fixed value=\"0.32\"/></fov></camera>\n"
        "</scenario>\n", 0);
    sp_renderer *r;
    sp_frame *f = tu_render(c, xml, 2, 256, &r);
    const float *px, *inst, *normal;
    assert_int_equal(sp_frame_pass(f, SP_PASS_BEAUTY, &px, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_NORMAL, &normal, NULL), SP_OK);
    sp__bsdf_params bp = {sp__v3_make(1, 1, 1), 0, 1, 0, 1.45f, 0};
    sp__bsdf b;
    sp__bsdf_init(&b, &bp);
    double view[3] = {cos(15 * 3.14159265358979 / 180), 0, sin(15 * 3.14159265358979 / 180)};
    double got = 0, want = 0;
    int n = 0;
    for (int i = 0; i < 32 * 32; i++) {
        if (inst[i] != 1 || px[4 * i + 3] != 1.0f)
            continue;
        double ct = normal[3 * i] * view[0] + normal[3 * i + 1] * view[1] +
                    normal[3 * i + 2] * view[2];
        if (ct < 0.05) /* the silhouette: mixed pixels */
            continue;
        got += (px[4 * i] + px[4 * i + 1] + px[4 * i + 2]) / 3.0;
        want += directional_albedo(&b, ct);
        n++;
    }
    assert_true(n > 100);
    double ratio = got / want;
    if (fabs(ratio - 1.0) >= 0.01)
        fprintf(stderr, "furnace: rendered %.4f, expected %.4f over %d pixels\n", got / n,
                want / n, n);
    assert_true(fabs(ratio - 1.0) < 0.01);
    sp_frame_free(f);
    sp_renderer_free(r);
    free(xml);
}

/* The same scene, 1 or 2 threads, 8 samples at once or 3 + 5: the same
 * bytes; a sampler seed other than 0: other numbers, the same bytes for 1 and
 * 2 threads. */
static void test_determinism(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"40\" height=\"30\" spp=\"8\"/>\n"
        "  <object name=\"b\"><model ids=\"ball\"/><material slot=\"*\" ids=\"white\"/></object>\n"
        "  <object name=\"w\"><model ids=\"wall\"/><z><fixed value=\"-1\"/></z></object>\n"
        "  <environment ids=\"white\"/>\n"
        "  <light name=\"sun\" type=\"sun\"/>\n"
        "  <camera><distance><fixed value=\"5\"/></distance><elevation><fixed value=\"30\"/></elevation></camera>\n"
        "</scenario>\n", 0);
    sp_renderer *r1, *r2;
    sp_frame *a = tu_render(c, xml, 1, 8, &r1);
    sp_frame *b = tu_render(c, xml, 2, 8, &r2);
    const float *pa, *pb;
    sp_frame_pass(a, SP_PASS_BEAUTY, &pa, NULL);
    sp_frame_pass(b, SP_PASS_BEAUTY, &pb, NULL);
    assert_memory_equal(pa, pb, 40 * 30 * 4 * sizeof(float));
    /* 3 + 5 samples */
    sp_frame *c2;
    sp_diagnostics_clear(c->diag);
    assert_int_equal(sp_frame_load_memory(r2, xml, strlen(xml), "s.xml", c->diag, &c2), SP_OK);
    assert_int_equal(sp_frame_render(c2, 3, NULL, NULL), SP_OK);
    assert_int_equal(sp_frame_render(c2, 5, NULL, NULL), SP_OK);
    assert_int_equal(sp_frame_samples(c2), 8);
    const float *pc;
    sp_frame_pass(c2, SP_PASS_BEAUTY, &pc, NULL);
    assert_memory_equal(pa, pc, 40 * 30 * 4 * sizeof(float));
    /* the sampler's seed (sp_frame_settings.seed): 0 the default numbers;
     * another seed other numbers, the same for 1 and 2 threads, and an image
     * of the same expectation */
    sp_frame *s[3];
    sp_renderer *sr[3] = {r1, r1, r2};
    const uint64_t seeds[3] = {0, 5, 5};
    const float *ps[3];
    for (int k = 0; k < 3; k++) {
        assert_int_equal(sp_frame_load_memory(sr[k], xml, strlen(xml), "s.xml", c->diag, &s[k]),
                         SP_OK);
        sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
        fs.seed = seeds[k];
        assert_int_equal(sp_frame_configure(s[k], &fs), SP_OK);
        assert_int_equal(sp_frame_render(s[k], 0, NULL, NULL), SP_OK);
        sp_frame_pass(s[k], SP_PASS_BEAUTY, &ps[k], NULL);
    }
    assert_memory_equal(pa, ps[0], 40 * 30 * 4 * sizeof(float));
    assert_memory_equal(ps[1], ps[2], 40 * 30 * 4 * sizeof(float));
    double ma = 0, m5 = 0;
    size_t differ = 0;
    for (size_t i = 0; i < 40 * 30 * 4; i++) {
        ma += pa[i];
        m5 += ps[1][i];
        differ += pa[i] != ps[1][i];
    }
    assert_true(differ > 40 * 30); /* other numbers: most pixels differ */
    if (!(fabs(m5 / ma - 1) < 0.02))
        fail_msg("seed 5: mean %g against %g with the default seed", m5, ma);
    for (int k = 0; k < 3; k++)
        sp_frame_free(s[k]);
    /* the cache served the second load */
    sp_cache_stats cs;
    sp_renderer_cache_stats(r2, &cs);
    assert_true(cs.hits >= 2);
    sp_frame_free(a);
    sp_frame_free(b);
    sp_frame_free(c2);
    sp_renderer_free(r1);
    sp_renderer_free(r2);
    free(xml);
}

/* The Cryptomatte counts: per pixel, the samples counted over the items are
 * the samples whose camera ray hit (the beauty's alpha x spp); the EXR is the
 * same bytes for 1 and 2 threads and for 3 + 5 samples; MurmurHash3 gives the
 * published values and the ids Blender 3.4 writes. */
static void test_cryptomatte(void **state)
{
    ctx *c = *state;
    assert_int_equal(sp__murmur3_32("", 0, 0), 0u);
    assert_int_equal(sp__murmur3_32("hello", 5, 0), 0x248bfa47u);
    assert_int_equal(sp__murmur3_32("The quick brown fox jumps over the lazy dog", 43, 0),
                     0x2e4ff723u);
    uint32_t bits;
    sp__cryptomatte_id("Cube", &bits); /* Blender 3.4's manifest: "Cube":"a8fce865" */
    assert_int_equal(bits, 0xa8fce865u);
    /* the exponent clamped to 1..254 */
    assert_int_equal(sp__cryptomatte_bits(0x00000001u), 0x00800001u);
    assert_int_equal(sp__cryptomatte_bits(0xff812345u), 0xff012345u);
    assert_int_equal(sp__cryptomatte_bits(0x7f800000u), 0x7f000000u);
    assert_int_equal(sp__cryptomatte_bits(0x3f800000u), 0x3f800000u);

    char *xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"40\" height=\"30\" spp=\"8\"/>\n"
        "  <object name=\"b\"><model ids=\"ball\"/><material slot=\"*\" ids=\"white\"/></object>\n"
        "  <object name=\"x\"><model ids=\"box\"/><y><fixed value=\"1.2\"/></y></object>\n"
        "  <camera><distance><fixed value=\"5\"/></distance><elevation><fixed value=\"30\"/></elevation></camera>\n"
        "</scenario>\n", 0);
    sp_renderer *r1, *r2;
    sp_frame *a = tu_render(c, xml, 1, 8, &r1);
    sp_frame *b = tu_render(c, xml, 2, 8, &r2);
    const float *beauty;
    sp_frame_pass(a, SP_PASS_BEAUTY, &beauty, NULL);
    size_t partial = 0, hit = 0;
    for (size_t p = 0; p < 40 * 30; p++) {
        uint32_t sum = 0;
        const sp__crypto_entry *e = &a->crypto[p * SP__CRYPTO_ENTRIES];
        for (int k = 0; k < SP__CRYPTO_ENTRIES && e[k].item; k++) {
            assert_true(e[k].item >= 1 && e[k].item <= 2); /* one slot each */
            assert_true(e[k].count > 0);
            sum += e[k].count;
        }
        assert_int_equal(sum, (uint32_t)lrintf(beauty[4 * p + 3] * 8));
        partial += sum > 0 && sum < 8;
        hit += sum > 0;
    }
    assert_true(hit > 100);
    assert_true(partial > 10); /* edges: samples on and off the objects */
    assert_memory_equal(a->crypto, b->crypto, 40 * 30 * SP__CRYPTO_ENTRIES * sizeof *a->crypto);
    /* 3 + 5 samples count as 8 */
    sp_frame *c2;
    sp_diagnostics_clear(c->diag);
    assert_int_equal(sp_frame_load_memory(r2, xml, strlen(xml), "s.xml", c->diag, &c2), SP_OK);
    assert_int_equal(sp_frame_render(c2, 3, NULL, NULL), SP_OK);
    assert_int_equal(sp_frame_render(c2, 5, NULL, NULL), SP_OK);
    assert_memory_equal(a->crypto, c2->crypto, 40 * 30 * SP__CRYPTO_ENTRIES * sizeof *a->crypto);
    /* the files: byte-identical EXRs */
    char *dir = tu_mkdtemp();
    char da[1100], db[1100];
    snprintf(da, sizeof da, "%s/a", dir);
    snprintf(db, sizeof db, "%s/b", dir);
    sp_diagnostics_clear(c->diag);
    assert_int_equal(sp_frame_write(a, da, c->diag), SP_OK);
    assert_int_equal(sp_frame_write(c2, db, c->diag), SP_OK);
    char cmd[2600];
    snprintf(cmd, sizeof cmd, "cmp %s/scene_00000000.exr %s/scene_00000000.exr", da, db);
    char *out = NULL;
    assert_int_equal(tu_run(cmd, &out), 0);
    free(out);
    tu_rmtree(dir);
    free(dir);
    sp_frame_free(a);
    sp_frame_free(b);
    sp_frame_free(c2);
    sp_renderer_free(r1);
    sp_renderer_free(r2);
    free(xml);
}

static int cancel_at_half(void *user, double fraction)
{
    (void)user;
    return fraction >= 0.5;
}

static void test_cancel(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"16\" height=\"16\" spp=\"16\"/>\n"
        "  <object name=\"b\"><model ids=\"ball\"/><material slot=\"*\" ids=\"white\"/></object>\n"
        "</scenario>\n", 0);
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    sp_renderer *r;
    assert_int_equal(sp_renderer_new(c->db, &opt, &r), SP_OK);
    sp_frame *f;
    assert_int_equal(sp_frame_load_memory(r, xml, strlen(xml), "s.xml", c->diag, &f), SP_OK);
    assert_int_equal(sp_frame_render(f, 0, cancel_at_half, NULL), SP_ERROR_CANCELLED);
    assert_true(sp_frame_samples(f) >= 8 && sp_frame_samples(f) < 16);
    sp_frame_free(f);
    sp_renderer_free(r);
    free(xml);
}

typedef struct render_job {
    sp_frame *f;
    uint32_t samples;
    sp_status st;
} render_job;

static void *render_thread(void *arg)
{
    render_job *j = arg;
    j->st = sp_frame_render(j->f, j->samples, NULL, NULL);
    return NULL;
}

/* sp_frame_cancel() from another thread: the render stops (it returns
 * SP_ERROR_CANCELLED having taken fewer samples than asked; no bound on the
 * time it takes, which a loaded machine could miss), interrupted passes are
 * completed by the next render, and the final pixels (every pass) are those
 * of an uninterrupted render, wherever the cancellations landed. */
static void test_cancel_from_thread(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"96\" height=\"64\" spp=\"12\"/>\n"
        "  <object name=\"b\"><model ids=\"ball\"/><material slot=\"*\" ids=\"white\"/></object>\n"
        "  <object name=\"w\"><model ids=\"wall\"/><z><fixed value=\"-1\"/></z></object>\n"
        "  <environment ids=\"white\"/>\n"
        "  <camera><distance><fixed value=\"5\"/></distance><elevation><fixed value=\"30\"/></elevation></camera>\n"
        "</scenario>\n", 0);
    sp_renderer *r;
    sp_frame *ref = tu_render(c, xml, 2, 12, &r);
    /* a long render, cancelled after 50 ms */
    sp_frame *f;
    sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
    assert_int_equal(sp_frame_load_memory(r, xml, strlen(xml), "s.xml", c->diag, &f), SP_OK);
    fs.spp = 1u << 20;
    assert_int_equal(sp_frame_configure(f, &fs), SP_OK);
    render_job j = {f, 0, SP_OK};
    pthread_t th;
    assert_int_equal(pthread_create(&th, NULL, render_thread, &j), 0);
    struct timespec wait = {0, 50 * 1000000};
    nanosleep(&wait, NULL);
    sp_frame_cancel(f);
    pthread_join(th, NULL);
    assert_int_equal(j.st, SP_ERROR_CANCELLED);
    assert_true(sp_frame_samples(f) < fs.spp);
    sp_frame_free(f);
    /* a request made before a render stops it at once, taking no sample */
    assert_int_equal(sp_frame_load_memory(r, xml, strlen(xml), "s.xml", c->diag, &f), SP_OK);
    fs.spp = 12;
    assert_int_equal(sp_frame_configure(f, &fs), SP_OK);
    sp_frame_cancel(f);
    assert_int_equal(sp_frame_render(f, 0, NULL, NULL), SP_ERROR_CANCELLED);
    assert_int_equal(sp_frame_samples(f), 0);
    /* cancellations at varying moments, then the rest: the same pixels */
    for (int k = 0; k < 20 && sp_frame_samples(f) < 12; k++) {
        j.f = f;
        j.samples = 0;
        assert_int_equal(pthread_create(&th, NULL, render_thread, &j), 0);
        struct timespec w = {0, (k % 5) * 2 * 1000000};
        nanosleep(&w, NULL);
        sp_frame_cancel(f);
        pthread_join(th, NULL);
        assert_true(j.st == SP_OK || j.st == SP_ERROR_CANCELLED);
    }
    /* a request that came after a render's last row stops the next one */
    int stopped = 0;
    while (sp_frame_samples(f) < 12) {
        sp_status st = sp_frame_render(f, 0, NULL, NULL);
        assert_true(st == SP_OK || (st == SP_ERROR_CANCELLED && !stopped++));
    }
    assert_int_equal(sp_frame_render(f, 0, NULL, NULL), SP_OK);
    static const size_t ch[SP_PASS_COUNT] = {4, 1, 3, 3, 1, 1, 1};
    for (int p = 0; p < SP_PASS_COUNT; p++) {
        const float *pa, *pb;
        assert_int_equal(sp_frame_pass(ref, (sp_pass)p, &pa, NULL), SP_OK);
        assert_int_equal(sp_frame_pass(f, (sp_pass)p, &pb, NULL), SP_OK);
        assert_memory_equal(pa, pb, 96 * 64 * ch[p] * sizeof(float));
    }
    /* a request after a render is not lost: the next render stops at once,
     * taking nothing, and the one after completes its pass */
    sp_frame_cancel(f);
    assert_int_equal(sp_frame_render(f, 4, NULL, NULL), SP_ERROR_CANCELLED);
    assert_int_equal(sp_frame_samples(f), 12);
    assert_int_equal(sp_frame_render(f, 0, NULL, NULL), SP_OK);
    assert_true(sp_frame_samples(f) > 12 && sp_frame_samples(f) <= 16); /* its first pass */
    sp_frame_free(f);
    sp_frame_free(ref);
    sp_renderer_free(r);
    free(xml);
}

/* A missing environment map, a corrupt one, a missing mesh: a clear
 * file: message and SP_ERROR_INVALID_INPUT. */
static void test_bad_resources(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"8\" height=\"8\" spp=\"1\"/>\n"
        "  <object name=\"b\"><model ids=\"box\"/></object>\n"
        "  <environment ids=\"white\"/>\n"
        "</scenario>\n", 0);
    char path[1024];
    snprintf(path, sizeof path, "%s/hdri/white.exr", c->dir);
    /* corrupt: a truncated copy */
    char *data = tu_read(path, NULL);
    assert_non_null(data);
    assert_int_equal(tu_write(path, "v/1\001not an exr"), 0);
    sp_renderer *r;
    assert_int_equal(sp_renderer_new(c->db, NULL, &r), SP_OK);
    sp_frame *f = NULL;
    sp_diagnostics_clear(c->diag);
    assert_int_equal(sp_frame_load_memory(r, xml, strlen(xml), "s.xml", c->diag, &f),
                     SP_ERROR_INVALID_INPUT);
    assert_null(f);
    assert_true(sp_diagnostics_count(c->diag) >= 1);
    assert_non_null(strstr(sp_diagnostics_file(c->diag, 0), "hdri/white.exr"));
    /* missing */
    remove(path);
    sp_diagnostics_clear(c->diag);
    assert_int_equal(sp_frame_load_memory(r, xml, strlen(xml), "s.xml", c->diag, &f),
                     SP_ERROR_INVALID_INPUT);
    assert_non_null(strstr(sp_diagnostics_message(c->diag, 0), "does not exist"));
    write_env(c->dir, "hdri/white.exr", 1.0f);
    free(data);
    /* a scene that is not a scene */
    sp_diagnostics_clear(c->diag);
    assert_int_equal(sp_frame_load_memory(r, "<scene/>", 8, "bad.xml", c->diag, &f),
                     SP_ERROR_INVALID_INPUT);
    assert_string_equal(sp_diagnostics_file(c->diag, 0), "bad.xml");
    sp_renderer_free(r);
    free(xml);
}


/* The panel seen straight down with one material: returns the frame. */
static sp_frame *panel(ctx *c, const char *material, const char *extra, uint32_t spp,
                       sp_renderer **r)
{
    char *scen = sp__asprintf(SCENARIO_HEAD
        "  <image width=\"16\" height=\"16\" spp=\"%u\"/>\n"
        "  <object name=\"p\"><model ids=\"panel\"/><material slot=\"*\" ids=\"%s\"/></object>\n"
        "  %s\n"
        "  <camera><elevation><fixed value=\"90\"/></elevation>"
        "<distance><fixed value=\"3\"/></distance><fov><fixed value=\"30\"/></fov></camera>\n"
        "</scenario>\n", spp, material, extra);
    char *xml = tu_scene_of(c, scen, 0);
    free(scen);
    sp_frame *f = tu_render(c, xml, 2, spp, r);
    free(xml);
    return f;
}

/* Emission is seen directly: radiance = color x strength. */
static void test_emission(void **state)
{
    ctx *c = *state;
    sp_renderer *r;
    sp_frame *f = panel(c, "glow", "", 4, &r);
    const float *px;
    sp_frame_pass(f, SP_PASS_BEAUTY, &px, NULL);
    for (int i = 0; i < 256; i++) {
        assert_true(fabsf(px[4 * i] - 2.0f) < 1e-4f);
        assert_true(fabsf(px[4 * i + 1] - 1.0f) < 1e-4f);
        assert_true(fabsf(px[4 * i + 2] - 0.5f) < 1e-4f);
    }
    sp_frame_free(f);
    sp_renderer_free(r);
}

/* A furnace lit by an emitting surface instead of an environment: the
 * white ball inside a large sphere of the "glow" material (black, emission
 * (1, 0.5, 0.25) x 2, two-sided) reflects E x its directional albedo.  The
 * direct light comes from emitter sampling and BSDF rays hitting the
 * sphere, combined by MIS: a wrong light density or MIS weight, or shadow
 * rays stopped by the emitter itself, show as a wrong mean. */
static void test_emitter_furnace(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"32\" height=\"32\" spp=\"128\"/>\n"
        "  <object name=\"b\"><model ids=\"ball\"/><material slot=\"*\" ids=\"white\"/></object>\n"
        "  <object name=\"g\"><model ids=\"globe\"/>"
        "<scale><fixed value=\"1000\"/></scale></object>\n"
        "  <camera><distance><fixed value=\"400\"/></distance>"
        "<elevation><fixed value=\"15\"/></elevation><fov><fixed value=\"0.32\"/></fov></camera>\n"
        "</scenario>\n", 0);
    sp_renderer *r;
    sp_frame *f = tu_render(c, xml, 2, 128, &r);
    free(xml);
    const float *px, *inst, *normal;
    assert_int_equal(sp_frame_pass(f, SP_PASS_BEAUTY, &px, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_NORMAL, &normal, NULL), SP_OK);
    sp__bsdf_params bp = {sp__v3_make(1, 1, 1), 0, 1, 0, 1.45f, 0};
    sp__bsdf b;
    sp__bsdf_init(&b, &bp);
    double view[3] = {cos(15 * 3.14159265358979 / 180), 0, sin(15 * 3.14159265358979 / 180)};
    const double E[3] = {2.0, 1.0, 0.5};
    double got[3] = {0, 0, 0}, want = 0;
    int n = 0;
    for (int i = 0; i < 32 * 32; i++) {
        if (inst[i] != 1 || px[4 * i + 3] != 1.0f)
            continue;
        double ct = normal[3 * i] * view[0] + normal[3 * i + 1] * view[1] +
                    normal[3 * i + 2] * view[2];
        if (ct < 0.05) /* the silhouette: mixed pixels */
            continue;
        for (int k = 0; k < 3; k++)
            got[k] += px[4 * i + k];
        want += directional_albedo(&b, ct);
        n++;
    }
    assert_true(n > 100);
    for (int k = 0; k < 3; k++) {
        double ratio = got[k] / (E[k] * want);
        if (fabs(ratio - 1.0) >= 0.01)
            fprintf(stderr, "emitter furnace, channel %d: rendered %.4f, expected %.4f\n", k,
                    got[k] / n, E[k] * want / n);
        assert_true(fabs(ratio - 1.0) < 0.01);
    }
    sp_frame_free(f);
    sp_renderer_free(r);
}

/* Alpha below 0.5 is a hole in every pass. */
static void test_alpha_cutout(void **state)
{
    ctx *c = *state;
    sp_renderer *r;
    sp_frame *f = panel(c, "ghost", "<environment ids=\"white\"/>", 2, &r);
    const float *px, *inst, *depth;
    sp_frame_pass(f, SP_PASS_BEAUTY, &px, NULL);
    sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL);
    sp_frame_pass(f, SP_PASS_DEPTH, &depth, NULL);
    for (int i = 0; i < 256; i++) {
        assert_true(inst[i] == 0.0f);
        assert_true(isinf(depth[i]));
        assert_true(px[4 * i + 3] == 0.0f);
        assert_true(fabsf(px[4 * i] - 1.0f) < 1e-4f); /* the white world behind */
    }
    sp_frame_free(f);
    sp_renderer_free(r);
}

/* A flat normal map leaves the normal as it is. */
static void test_flat_normal_map(void **state)
{
    ctx *c = *state;
    sp_renderer *r;
    sp_frame *f = panel(c, "flatmap", "", 1, &r);
    const float *n;
    sp_frame_pass(f, SP_PASS_NORMAL, &n, NULL);
    for (int i = 0; i < 256; i++)
        assert_true(fabsf(n[3 * i + 2] - 1.0f) < 1e-3f);
    sp_frame_free(f);
    sp_renderer_free(r);
}

/* The BSDF value of the test database's "white" material for light and
 * view along the normal. */
static sp__v3 white_f_normal(void)
{
    sp__bsdf_params bp = {sp__v3_make(1, 1, 1), 0, 1, 0, 1.45f, 0};
    sp__bsdf b;
    sp__bsdf_init(&b, &bp);
    float pdf;
    return sp__bsdf_eval(&b, sp__v3_make(0, 0, 1), sp__v3_make(0, 0, 1), &pdf);
}

/* The mean beauty (red) of the four centre pixels of a 16x16 frame. */
static double centre_red(const float *px)
{
    return (px[4 * (7 * 16 + 7)] + px[4 * (8 * 16 + 8)] + px[4 * (7 * 16 + 8)] +
            px[4 * (8 * 16 + 7)]) / 4.0;
}

/* A sun straight above a white diffuse panel seen straight down: the
 * radiance is f(n, n) * strength (Blender: strength = irradiance). */
static void test_sun_units(void **state)
{
    ctx *c = *state;
    sp_renderer *r;
    sp_frame *f = panel(c, "white",
                        "<light name=\"sun\" type=\"sun\"><elevation><fixed value=\"90\"/></elevation>"
                        "<strength><fixed value=\"3\"/></strength><angle><fixed value=\"0.01\"/></angle></light>",
                        16, &r);
    const float *px;
    sp_frame_pass(f, SP_PASS_BEAUTY, &px, NULL);
    sp__v3 fv = white_f_normal();
    /* the centre pixels see the panel at (almost) normal incidence */
    assert_true(fabs(centre_red(px) - fv.x * 3.0) / (fv.x * 3.0) < 0.01);
    sp_frame_free(f);
    sp_renderer_free(r);
}

/* A point light of power P at height h above the panel's centre: the
 * radiance there is f(n, n) * P / (4 pi) / h^2 (Blender's convention, as
 * measured against Cycles 3.4: docs/cycles-agreement.md). */
static void test_point_units(void **state)
{
    ctx *c = *state;
    sp_renderer *r;
    sp_frame *f = panel(c, "white",
                        "<light name=\"bulb\" type=\"point\"><z><fixed value=\"2\"/></z>"
                        "<power><fixed value=\"100\"/></power></light>",
                        4, &r);
    const float *px;
    sp_frame_pass(f, SP_PASS_BEAUTY, &px, NULL);
    sp__v3 fv = white_f_normal();
    double want = fv.x * 100.0 / (4 * 3.14159265358979) / 4.0;
    assert_true(fabs(centre_red(px) - want) / want < 0.02);
    sp_frame_free(f);
    sp_renderer_free(r);
}

/* A point light of radius r = 3 at height h = 4 above the panel's centre is
 * a disc of radiance P / (4 pi) / (pi r^2) facing the shading point (Cycles
 * 3.4's point light with a radius), found by light sampling and BSDF rays
 * combined by MIS.  The oracle integrates f(n, w) L cos over that disc by
 * quadrature; a point light of the same power gives 1.56 times as much here
 * (P / (4 pi h^2) against P / (4 pi (h^2 + r^2)) for a Lambertian panel). */
static void test_point_radius_disc(void **state)
{
    ctx *c = *state;
    sp_renderer *r;
    sp_frame *f = panel(c, "white",
                        "<light name=\"bulb\" type=\"point\"><z><fixed value=\"4\"/></z>"
                        "<power><fixed value=\"100\"/></power><radius><fixed value=\"3\"/></radius>"
                        "</light>",
                        1024, &r);
    const float *px;
    sp_frame_pass(f, SP_PASS_BEAUTY, &px, NULL);
    sp__bsdf_params bp = {sp__v3_make(1, 1, 1), 0, 1, 0, 1.45f, 0};
    sp__bsdf b;
    sp__bsdf_init(&b, &bp);
    const double h = 4, rad = 3, P = 100, pi = 3.14159265358979;
    const double L = P / (4 * pi) / (pi * rad * rad);
    double want = 0;
    const int n = 4000;
    for (int i = 0; i < n; i++) { /* rings of the disc (f is isotropic about n) */
        double rho = (i + 0.5) * rad / n, d2 = h * h + rho * rho, d = sqrt(d2);
        float pdf;
        sp__v3 fv = sp__bsdf_eval(&b, sp__v3_make(0, 0, 1),
                                  sp__v3_make((float)(rho / d), 0, (float)(h / d)), &pdf);
        /* dw = dA cos_l / d^2, cos_l = cos theta = h / d */
        want += fv.x * L * (h / d) * (h / d) / d2 * 2 * pi * rho * (rad / n);
    }
    double got = centre_red(px);
    if (fabs(got - want) / want >= 0.02)
        fprintf(stderr, "point light of radius 3: rendered %.5f, disc oracle %.5f\n", got, want);
    assert_true(fabs(got - want) / want < 0.02);
    sp_frame_free(f);
    sp_renderer_free(r);
}

/* Intrinsics: moving the principal point moves the image of the origin. */
static void test_intrinsics(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"64\" height=\"48\" spp=\"1\"/>\n"
        "  <object name=\"b\"><model ids=\"ball\"/><material slot=\"*\" ids=\"white\"/>"
        "<scale><fixed value=\"0.05\"/></scale></object>\n"
        "  <camera><distance><fixed value=\"5\"/></distance><elevation><fixed value=\"0\"/></elevation>"
        "<intrinsics fx=\"60\" fy=\"60\" cx=\"20.5\" cy=\"30.5\"/></camera>\n"
        "</scenario>\n", 0);
    sp_renderer *r;
    sp_frame *f = tu_render(c, xml, 2, 1, &r);
    sp_object_annotation *a;
    size_t n;
    assert_int_equal(sp_frame_annotations(f, &a, &n), SP_OK);
    /* the ball (radius 0.05 m at 5 m: 0.6 px) covers the pixel (20, 30) */
    assert_true(a[0].pixels >= 1);
    assert_true(a[0].x <= 20 && a[0].x + a[0].width > 20);
    assert_true(a[0].y <= 30 && a[0].y + a[0].height > 30);
    sp_object_annotations_free(a);
    sp_frame_free(f);
    sp_renderer_free(r);
    free(xml);
}

/* A missing or corrupt mesh and a missing texture: file: message. */
static void test_bad_mesh_and_texture(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"8\" height=\"8\" spp=\"1\"/>\n"
        "  <object name=\"m\"><model ids=\"meshy\"/></object>\n"
        "</scenario>\n", 0);
    sp_renderer *r;
    assert_int_equal(sp_renderer_new(c->db, NULL, &r), SP_OK);
    sp_frame *f = NULL;
    sp_diagnostics_clear(c->diag);
    /* the mesh is corrupted after the database was checked */
    tu_put(c->dir, "meshes/m.spm", "not a mesh");
    assert_int_equal(sp_frame_load_memory(r, xml, strlen(xml), "s.xml", c->diag, &f),
                     SP_ERROR_INVALID_INPUT);
    assert_null(f);
    assert_non_null(strstr(sp_diagnostics_file(c->diag, 0), "meshes/m.spm"));
    free(xml);
    xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"8\" height=\"8\" spp=\"1\"/>\n"
        "  <object name=\"p\"><model ids=\"panel\"/><material slot=\"*\" ids=\"flatmap\"/></object>\n"
        "</scenario>\n", 0);
    char path[1024];
    snprintf(path, sizeof path, "%s/textures/flat.exr", c->dir);
    remove(path);
    sp_diagnostics_clear(c->diag);
    assert_int_equal(sp_frame_load_memory(r, xml, strlen(xml), "s.xml", c->diag, &f),
                     SP_ERROR_INVALID_INPUT);
    assert_non_null(strstr(sp_diagnostics_message(c->diag, 0), "does not exist"));
    assert_non_null(strstr(sp_diagnostics_file(c->diag, 0), "textures/flat.exr"));
    sp_renderer_free(r);
    free(xml);
}

/* Progress callback that cancels after the first chunk of a render. */
static int cancel_after_first(void *user, double fraction)
{
    (void)fraction;
    return ++*(int *)user >= 1;
}

static int same_file(const char *a, const char *b)
{
    size_t na = 0, nb = 0;
    char *da = tu_read(a, &na), *db = tu_read(b, &nb);
    int same = da && db && na == nb && memcmp(da, db, na) == 0;
    free(da);
    free(db);
    return same;
}

/* The image processing runs when a frame is written, on the film as it is
 * then: a frame written at 8 samples, refined by a render cancelled after
 * its first chunk (10 samples), writes what a frame rendered to 10 samples
 * at once writes (the picture, labels and JSON of its own film, not of an
 * earlier pass).  A frame made from the EXR (sp_frame_load_rendered) writes
 * the same picture and refuses to render or be configured. */
static void test_post_at_write_time(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, SCENARIO_HEAD
        "  <image width=\"40\" height=\"30\" spp=\"8\"/>\n"
        "  <object name=\"b\"><model ids=\"ball\"/><material slot=\"*\" ids=\"white\"/></object>\n"
        "  <environment ids=\"white\"/>\n"
        "  <camera><distance><fixed value=\"3\"/></distance></camera>\n"
        "  <post name=\"lens\" type=\"distortion\"><k1><fixed value=\"-0.3\"/></k1></post>\n"
        "  <post name=\"soft\" type=\"blur\"><sigma><fixed value=\"0.7\"/></sigma></post>\n"
        "  <post name=\"sensor\" type=\"noise\"><iso><fixed value=\"1600\"/></iso></post>\n"
        "</scenario>\n", 0);
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    opt.threads = 2;
    sp_renderer *r;
    assert_int_equal(sp_renderer_new(c->db, &opt, &r), SP_OK);
    sp_frame *a, *b;
    sp_diagnostics_clear(c->diag);
    assert_int_equal(sp_frame_load_memory(r, xml, strlen(xml), "scene.xml", c->diag, &a), SP_OK);
    assert_int_equal(sp_frame_load_memory(r, xml, strlen(xml), "scene.xml", c->diag, &b), SP_OK);
    char d8[1024], da[1024], dbb[1024];
    snprintf(d8, sizeof d8, "%s/out8", c->dir);
    snprintf(da, sizeof da, "%s/outA", c->dir);
    snprintf(dbb, sizeof dbb, "%s/outB", c->dir);
    assert_int_equal(sp_frame_render(a, 8, NULL, NULL), SP_OK);
    assert_int_equal(sp_frame_write(a, d8, c->diag), SP_OK);
    int calls = 0;
    assert_int_equal(sp_frame_render(a, 16, cancel_after_first, &calls), SP_ERROR_CANCELLED);
    assert_int_equal(sp_frame_samples(a), 10);
    assert_int_equal(sp_frame_write(a, da, c->diag), SP_OK);
    assert_int_equal(sp_frame_render(b, 10, NULL, NULL), SP_OK);
    assert_int_equal(sp_frame_write(b, dbb, c->diag), SP_OK);
    static const char *const files[] = {"scene_00000000.png", "scene_00000000_instance.png",
                                        "scene_00000000_post.exr", "scene_00000000.json",
                                        "scene_00000000.exr"};
    char pa[1200], pb[1200], p8[1200];
    for (size_t i = 0; i < sizeof files / sizeof *files; i++) {
        snprintf(pa, sizeof pa, "%s/%s", da, files[i]);
        snprintf(pb, sizeof pb, "%s/%s", dbb, files[i]);
        if (!same_file(pa, pb))
            fail_msg("%s: a frame refined to 10 samples writes another file than one "
                     "rendered to 10 at once", files[i]);
    }
    snprintf(pa, sizeof pa, "%s/scene_00000000.png", da);
    snprintf(p8, sizeof p8, "%s/scene_00000000.png", d8);
    assert_false(same_file(pa, p8)); /* the 8-sample picture is another one */
    /* from the EXR: the same picture; no rendering */
    char scene[1024], exr[1200], dc[1024];
    snprintf(scene, sizeof scene, "%s/scene.xml", c->dir);
    assert_int_equal(tu_write(scene, xml), 0);
    snprintf(exr, sizeof exr, "%s/scene_00000000.exr", dbb);
    snprintf(dc, sizeof dc, "%s/outC", c->dir);
    sp_frame *e;
    assert_int_equal(sp_frame_load_rendered(r, scene, exr, c->diag, &e), SP_OK);
    assert_int_equal(sp_frame_samples(e), 10);
    assert_int_equal(sp_frame_render(e, 1, NULL, NULL), SP_ERROR_INVALID_ARGUMENT);
    sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
    assert_int_equal(sp_frame_configure(e, &fs), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_frame_write(e, dc, c->diag), SP_OK);
    for (size_t i = 0; i < 3; i++) {
        snprintf(pa, sizeof pa, "%s/%s", dc, files[i]);
        snprintf(pb, sizeof pb, "%s/%s", dbb, files[i]);
        if (!same_file(pa, pb))
            fail_msg("%s: the frame made from the EXR writes another file", files[i]);
    }
    sp_frame_free(e);
    sp_frame_free(a);
    sp_frame_free(b);
    sp_renderer_free(r);
    free(xml);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_depth_normal_ids_of_a_plane, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_sphere_normals_and_box, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_furnace_mirror, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_furnace_diffuse, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_determinism, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_cryptomatte, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_cancel, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_post_at_write_time, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_cancel_from_thread, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_bad_resources, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_emission, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_emitter_furnace, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_alpha_cutout, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_flat_normal_map, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_sun_units, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_point_units, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_point_radius_disc, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_intrinsics, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_bad_mesh_and_texture, setup, tu_ctx_close),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
