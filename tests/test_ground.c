/*
 * test_ground.c - the scenario's <ground> (issue 11): a visible surface, a
 * shadow catcher and its pass.  Oracles: with no object the catcher leaves
 * the picture exactly as the bare environment render and its pass is 1
 * everywhere; a box under a sun darkens the catcher exactly inside the
 * box's analytic shadow (the box's corners projected along the sun onto
 * z = 0, their convex hull) and nowhere else; bad input is reported as
 * file:line.  (The agreement with Cycles' shadow catcher is tests/cycles.)
 * The scenes go through the real pipeline: scenario -> sampler -> scene
 * description -> renderer.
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
#include "io/exr.h"
#include "render/render_internal.h"
#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "synthpipe/scene.h"
#include "testutil.h"

/* An environment map that varies with direction (so that "the same
 * picture" means something): R with the longitude, G with the latitude. */
static void write_env(const char *dir, const char *rel)
{
    enum { W = 32, H = 16 };
    static float px[W * H * 3];
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            float *p = px + 3 * (y * W + x);
            p[0] = 0.2f + 1.5f * (float)x / W;
            p[1] = 0.3f + 1.0f * (float)(H - y) / H;
            p[2] = 0.6f;
        }
    tu_put_exr(dir, rel, W, H, px);
}

static char *make_db(void)
{
    char *dir = tu_mkdtemp();
    assert_non_null(dir);
    tu_put(dir, "database.xml",
           "<database format=\"1\" name=\"ground-test\">\n"
           "  <class name=\"box\" id=\"9\"/>\n</database>\n");
    /* black: no light leaves it, so a shadow on the catcher is exactly 0 */
    tu_put(dir, "materials/coal.xml",
           "<material id=\"coal\" kind=\"universal\" tags=\"coal\">\n"
           "  <base_color value=\"0 0 0\"/><specular value=\"0\"/><roughness value=\"1\"/>\n"
           "</material>\n");
    tu_put(dir, "materials/asphalt.xml",
           "<material id=\"asphalt\" kind=\"universal\" tags=\"asphalt ground\">\n"
           "  <base_color value=\"0.1 0.1 0.1\"/><roughness value=\"0.9\"/>\n"
           "</material>\n");
    tu_put(dir, "materials/grass.xml",
           "<material id=\"grass\" kind=\"universal\" tags=\"grass ground\">\n"
           "  <base_color value=\"0.1 0.3 0.05\"/><roughness value=\"1\"/>\n"
           "</material>\n");
    tu_put(dir, "models/box.xml",
           "<model id=\"box\" class=\"box\"><primitive shape=\"cube\" size=\"1\"/>\n"
           "  <slot name=\"surface\" tags=\"coal\"/></model>\n");
    tu_put(dir, "environments/sky.xml",
           "<environment id=\"sky\" file=\"hdri/sky.exr\" intensity=\"1\"/>\n");
    write_env(dir, "hdri/sky.exr");
    return dir;
}

typedef tu_ctx ctx;

static int setup(void **state)
{
    return tu_ctx_open(state, make_db());
}

/* A scenario: optional box, optional environment, a sun, the given ground
 * element (may be ""), a fixed camera looking down at the origin. */
static char *scenario(int box, int env, const char *ground)
{
    return sp__asprintf(
        "<scenario format=\"1\" name=\"g\">\n"
        "  <sampling samples=\"1\" seed=\"3\" sequence=\"sobol-owen\"/>\n"
        "  <image width=\"96\" height=\"72\" spp=\"16\" max_bounces=\"4\"/>\n"
        "%s%s%s\n"
        "  <light name=\"sun\" type=\"sun\"><azimuth><fixed value=\"30\"/></azimuth>"
        "<elevation><fixed value=\"40\"/></elevation><strength><fixed value=\"3\"/></strength>"
        "<angle><fixed value=\"0.1\"/></angle></light>\n"
        "  <camera><azimuth><fixed value=\"200\"/></azimuth><elevation><fixed value=\"55\"/>"
        "</elevation><distance><fixed value=\"7\"/></distance><fov><fixed value=\"50\"/></fov>"
        "</camera>\n"
        "</scenario>\n",
        box ? "  <object name=\"box\"><model ids=\"box\"/><z><fixed value=\"0.5\"/></z>"
              "<material slot=\"*\"/></object>\n"
            : "",
        env ? "  <environment ids=\"sky\"/>\n" : "", ground);
}

/* With no object, the catcher changes nothing: the picture (colour and
 * alpha) is byte for byte the bare environment render, the pass is 1
 * everywhere, the ids and depth see through it. */
static void test_catcher_no_object(void **state)
{
    ctx *c = *state;
    char *a = scenario(0, 1, "");
    char *b = scenario(0, 1, "  <ground mode=\"catcher\" size=\"40\"/>\n");
    char *sa = tu_scene_of(c, a, 0), *sb = tu_scene_of(c, b, 0);
    assert_non_null(strstr(sb, "<ground mode=\"catcher\" size=\"40\"/>"));
    sp_renderer *ra, *rb;
    sp_frame *fa = tu_render(c, sa, 2, 0, &ra), *fb = tu_render(c, sb, 2, 0, &rb);
    size_t n = 96 * 72;
    const float *pa, *pb, *sh;
    int ch;
    assert_int_equal(sp_frame_pass(fa, SP_PASS_BEAUTY, &pa, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(fb, SP_PASS_BEAUTY, &pb, NULL), SP_OK);
    assert_memory_equal(pa, pb, n * 4 * sizeof(float));
    assert_int_equal(sp_frame_pass(fb, SP_PASS_SHADOW_CATCHER, &sh, &ch), SP_OK);
    assert_int_equal(ch, 3);
    size_t on_catcher = 0;
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++)
            assert_true(sh[3 * i + (size_t)k] == 1.0f);
        on_catcher += fb->catcher_sum[9 * i + 3] > 0;
    }
    /* the camera looks down at 55 degrees: most pixels see the catcher */
    assert_true(on_catcher > n / 2);
    for (int p = SP_PASS_DEPTH; p <= SP_PASS_MATERIAL; p++) {
        const float *qa, *qb;
        int c1;
        assert_int_equal(sp_frame_pass(fa, (sp_pass)p, &qa, &c1), SP_OK);
        assert_int_equal(sp_frame_pass(fb, (sp_pass)p, &qb, NULL), SP_OK);
        assert_memory_equal(qa, qb, n * (size_t)c1 * sizeof(float));
    }
    sp_frame_free(fa);
    sp_frame_free(fb);
    sp_renderer_free(ra);
    sp_renderer_free(rb);
    free(sa);
    free(sb);
    free(a);
    free(b);
}

typedef struct v2 {
    double x, y;
} v2;

static double cross2(v2 o, v2 a, v2 b)
{
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

static int cmp_v2(const void *pa, const void *pb)
{
    const v2 *a = pa, *b = pb;
    if (a->x != b->x)
        return a->x < b->x ? -1 : 1;
    return a->y < b->y ? -1 : a->y > b->y;
}

/* Counter-clockwise convex hull (Andrew's monotone chain); returns its size. */
static int hull(v2 *p, int n, v2 *out)
{
    qsort(p, (size_t)n, sizeof *p, cmp_v2);
    int k = 0;
    for (int i = 0; i < n; i++) {
        while (k >= 2 && cross2(out[k - 2], out[k - 1], p[i]) <= 0)
            k--;
        out[k++] = p[i];
    }
    for (int i = n - 2, t = k + 1; i >= 0; i--) {
        while (k >= t && cross2(out[k - 2], out[k - 1], p[i]) <= 0)
            k--;
        out[k++] = p[i];
    }
    return k - 1;
}

/* The signed distance of q to the convex polygon's boundary: > 0 inside
 * (the smallest distance to an edge line), < 0 outside (minus the largest
 * distance beyond an edge line: a lower bound of the true distance). */
static double poly_depth(const v2 *h, int n, v2 q)
{
    double in = INFINITY, out = 0;
    for (int i = 0; i < n; i++) {
        v2 a = h[i], b = h[(i + 1) % n];
        double len = hypot(b.x - a.x, b.y - a.y);
        double d = cross2(a, b, q) / len; /* > 0: left of a->b, inside */
        if (d < in)
            in = d;
        if (-d > out)
            out = -d;
    }
    return out > 0 ? -out : in;
}

/* Where the ray through image point (px, py) meets z = 0. */
static int ground_point(const sp_frame *f, double px, double py, v2 *q)
{
    double yc = (py - f->cy) / f->fy, xc = (px - f->cx) / f->fx;
    double d[3] = {xc, -yc, -1}, w[3];
    const float *m = f->cam_to_world.m;
    for (int r = 0; r < 3; r++)
        w[r] = m[4 * r] * d[0] + m[4 * r + 1] * d[1] + m[4 * r + 2] * d[2];
    if (!(w[2] < 0))
        return 0;
    double t = -m[11] / w[2];
    q->x = m[3] + t * w[0];
    q->y = m[7] + t * w[1];
    return 1;
}

/* A black box of 1 m resting on the catcher under a sun (no environment):
 * the pass is 0 inside the analytic shadow and 1 outside it, pixel by
 * pixel, away from the shadow's edges (the sun's penumbra and the pixel's
 * footprint). */
static void test_catcher_box_shadow(void **state)
{
    ctx *c = *state;
    char *a = scenario(1, 0, "  <ground mode=\"catcher\" size=\"40\"/>\n");
    char *s = tu_scene_of(c, a, 0);
    sp_renderer *r;
    sp_frame *f = tu_render(c, s, 2, 0, &r);
    /* the sun as the scene has it, and the box's shadow */
    const double az = 30 * SP__PI_D / 180, el = 40 * SP__PI_D / 180;
    const double sd[3] = {cos(el) * cos(az), cos(el) * sin(az), sin(el)};
    v2 pts[8], h[9];
    for (int k = 0; k < 8; k++) {
        double p[3] = {k & 1 ? 0.5 : -0.5, k & 2 ? 0.5 : -0.5, k & 4 ? 1.0 : 0.0};
        pts[k] = (v2){p[0] - p[2] / sd[2] * sd[0], p[1] - p[2] / sd[2] * sd[1]};
    }
    int nh = hull(pts, 8, h);
    assert_true(nh >= 4);
    const float *sh, *beauty, *inst;
    assert_int_equal(sp_frame_pass(f, SP_PASS_SHADOW_CATCHER, &sh, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_BEAUTY, &beauty, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL), SP_OK);
    const double margin = 0.03; /* m: the penumbra is ~5 mm at 3 m */
    size_t inside = 0, outside = 0, wrong = 0;
    for (uint32_t y = 0; y < f->height; y++)
        for (uint32_t x = 0; x < f->width; x++) {
            size_t i = (size_t)y * f->width + x;
            if (inst[i] != 0 || beauty[4 * i + 3] != 0)
                continue; /* the box itself */
            /* the pixel's corners and centre: all well inside or outside */
            static const double off[5][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {0.5, 0.5}};
            int cls = 0;
            for (int k = 0; k < 5 && cls != 2; k++) {
                v2 q;
                if (!ground_point(f, x + off[k][0], y + off[k][1], &q)) {
                    cls = 2;
                    break;
                }
                double dpt = poly_depth(h, nh, q);
                int ck = dpt > margin ? 1 : dpt < -margin ? -1 : 2;
                cls = k == 0 ? ck : (ck == cls ? cls : 2);
            }
            if (cls == 2)
                continue;
            for (int k = 0; k < 3; k++) {
                float v = sh[3 * i + (size_t)k];
                if (cls == 1 ? !(v <= 1e-6f) : !(fabsf(v - 1.0f) <= 1e-5f)) {
                    if (wrong < 5)
                        fprintf(stderr, "pixel %u %u (%s the shadow): %g\n", x, y,
                                cls == 1 ? "inside" : "outside", v);
                    wrong++;
                }
            }
            if (cls == 1)
                inside++;
            else
                outside++;
        }
    fprintf(stderr, "shadow test: %zu pixels inside, %zu outside the analytic shadow\n", inside,
            outside);
    assert_true(inside >= 100);
    assert_true(outside >= 1000);
    assert_int_equal(wrong, 0);
    sp_frame_free(f);
    sp_renderer_free(r);
    free(s);
    free(a);
}

/* A visible ground: its material drawn by the tag rule, written into the
 * scene, seen in the passes (material id, depth; instance and class 0). */
static void test_surface_ground(void **state)
{
    ctx *c = *state;
    char *a = scenario(1, 1, "  <ground mode=\"surface\" size=\"40\"><material tags=\"grass\"/>"
                             "</ground>\n");
    char *s = tu_scene_of(c, a, 0);
    assert_non_null(strstr(s, "<slot name=\"ground\" material=\"grass\" rule=\"ground.material\""));
    sp_diagnostics_clear(c->diag);
    sp_scene_desc *d;
    assert_int_equal(sp_scene_desc_read_memory(s, strlen(s), "s.xml", c->diag, &d), SP_OK);
    const sp_scene_ground_info *g = sp_scene_desc_ground(d);
    assert_non_null(g);
    assert_int_equal(g->mode, SP_GROUND_SURFACE);
    assert_string_equal(g->mode_name, "surface");
    assert_true(g->size == 40);
    assert_non_null(g->slot);
    assert_string_equal(g->slot->material, "grass");
    sp_scene_desc_free(d);
    sp_renderer *r;
    sp_frame *f = tu_render(c, s, 2, 0, &r);
    size_t grass = 0;
    assert_int_equal(sp_database_find_material(c->db, "grass", &grass), SP_OK);
    const float *mat, *inst, *depth, *beauty;
    sp_frame_pass(f, SP_PASS_MATERIAL, &mat, NULL);
    sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL);
    sp_frame_pass(f, SP_PASS_DEPTH, &depth, NULL);
    sp_frame_pass(f, SP_PASS_BEAUTY, &beauty, NULL);
    size_t on_ground = 0, n = (size_t)f->width * f->height;
    for (size_t i = 0; i < n; i++)
        if (mat[i] == (float)(grass + 1)) {
            on_ground++;
            assert_true(inst[i] == 0);
            assert_true(isfinite(depth[i]) && depth[i] > 0);
            assert_true(beauty[4 * i + 3] > 0); /* a visible surface covers */
        }
    assert_true(on_ground > n / 2);
    sp_frame_free(f);
    sp_renderer_free(r);
    free(s);
    /* no ground: today's scene, without a <ground> element */
    free(a);
    a = scenario(1, 1, "  <ground mode=\"none\"/>\n");
    s = tu_scene_of(c, a, 0);
    assert_null(strstr(s, "<ground"));
    free(s);
    free(a);
}

/* Bad input: reported as file:line, and the command line exits with 2. */
static void test_bad_ground(void **state)
{
    ctx *c = *state;
    static const struct {
        const char *ground;
        const char *message;
        int at_binding;
    } cases[] = {
        {"  <ground mode=\"floating\" size=\"40\"/>\n",
         ": <ground mode=\"floating\">: unknown mode (the modes are none, surface, catcher)", 0},
        {"  <ground mode=\"surface\" size=\"40\"/>\n", ": <ground mode=\"surface\"> needs a <material>",
         0},
        {"  <ground mode=\"catcher\" size=\"-2\"/>\n", ": <ground size=\"-2\">: the size must be",
         0},
        {"  <ground mode=\"surface\"><material tags=\"lava\"/></ground>\n",
         ": ground.material: no universal material of the database has any of the tags lava "
         "(ground material not found)",
         1},
        {"  <ground mode=\"surface\"><material ids=\"coal\" tags=\"asphalt\"/></ground>\n",
         ": ground.material: no ground material matches tags=asphalt ids=coal", 1},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        char *a = scenario(0, 0, cases[k].ground);
        char path[1024];
        snprintf(path, sizeof path, "%s/bad.xml", c->dir);
        assert_int_equal(tu_write(path, a), 0);
        sp_diagnostics_clear(c->diag);
        sp_scenario *sc = NULL;
        sp_status st = sp_scenario_load(path, c->diag, &sc);
        if (cases[k].at_binding) {
            assert_int_equal(st, SP_OK);
            sp_sampler *s = NULL;
            assert_int_equal(sp_sampler_new(sc, c->db, NULL, c->diag, &s), SP_ERROR_INVALID_INPUT);
            sp_scenario_free(sc);
        } else {
            assert_int_equal(st, SP_ERROR_INVALID_INPUT);
        }
        /* the message, at the ground's line (4: after the image) */
        char want[2048];
        snprintf(want, sizeof want, "%s:4%s", path, cases[k].message);
        int found = 0;
        for (size_t i = 0; i < sp_diagnostics_count(c->diag); i++) {
            char *line = sp__asprintf("%s:%d: %s", sp_diagnostics_file(c->diag, i),
                                      sp_diagnostics_line(c->diag, i),
                                      sp_diagnostics_message(c->diag, i));
            if (line && strncmp(line, want, strlen(want)) == 0)
                found = 1;
            free(line);
        }
        if (!found) {
            fprintf(stderr, "expected: %s\n", want);
            sp_diagnostics_print(c->diag, stderr);
        }
        assert_true(found);
        char cmd[4096];
        snprintf(cmd, sizeof cmd, "'%s' check --db '%s' --scenario '%s' 2>/dev/null",
                 SP_CLI_PATH, c->dir, path);
        assert_int_equal(tu_run(cmd, NULL), 2);
        free(a);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_catcher_no_object),
        cmocka_unit_test(test_catcher_box_shadow),
        cmocka_unit_test(test_surface_ground),
        cmocka_unit_test(test_bad_ground),
    };
    return cmocka_run_group_tests(tests, setup, tu_ctx_close);
}
