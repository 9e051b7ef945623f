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
 * element (may be ""), a fixed camera looking down at the origin from the
 * given elevation (degrees). */
static char *scenario_el(int box, int env, const char *ground, int elevation)
{
    return sp__asprintf(
        "<scenario format=\"1\" name=\"g\">\n"
        "  <sampling samples=\"1\" seed=\"3\" sequence=\"sobol-owen\"/>\n"
        "  <image width=\"96\" height=\"72\" spp=\"16\" max_bounces=\"4\"/>\n"
        "%s%s%s\n"
        "  <light name=\"sun\" type=\"sun\"><azimuth><fixed value=\"30\"/></azimuth>"
        "<elevation><fixed value=\"40\"/></elevation><strength><fixed value=\"3\"/></strength>"
        "<angle><fixed value=\"0.1\"/></angle></light>\n"
        "  <camera><azimuth><fixed value=\"200\"/></azimuth><elevation><fixed value=\"%d\"/>"
        "</elevation><distance><fixed value=\"7\"/></distance><fov><fixed value=\"50\"/></fov>"
        "</camera>\n"
        "</scenario>\n",
        box ? "  <object name=\"box\"><model ids=\"box\"/><z><fixed value=\"0.5\"/></z>"
              "<material slot=\"*\"/></object>\n"
            : "",
        env ? "  <environment ids=\"sky\"/>\n" : "", ground, elevation);
}

static char *scenario(int box, int env, const char *ground)
{
    return scenario_el(box, env, ground, 55);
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

/* The test environment (write_env) as the renderer looks it up, computed
 * from its definition: Blender's equirectangular (u, v) of the world
 * direction (envmap.h, rotation 0), then the bilinear lookup of texels that
 * are linear in x and in y, hence exact wherever the lookup does not wrap
 * (away from the -X seam and the poles: 0 there, the caller skips it). */
static int env_analytic(const double d[3], double rgb[3])
{
    enum { W = 32, H = 16 };
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double u = (atan2(d[1], d[0]) - SP__PI_D) / (-2 * SP__PI_D);
    double v = (acos(d[2] / len) - SP__PI_D) / (-SP__PI_D);
    double xc = u * W - 0.5, yc = v * H - 0.5; /* texel coordinates, row 0 the bottom */
    if (!(xc > 0.05 && xc < W - 1 - 0.05 && yc > 0.05 && yc < H - 1 - 0.05))
        return 0;
    rgb[0] = 0.2 + 1.5 * xc / W;
    rgb[1] = 0.3 + (yc + 1) / H;
    rgb[2] = 0.6;
    return 1;
}

/* The world direction of the ray through image point (px, py). */
static void ray_dir(const sp_frame *f, double px, double py, double w[3])
{
    double yc = (py - f->cy) / f->fy, xc = (px - f->cx) / f->fx;
    double d[3] = {xc, -yc, -1};
    const float *m = f->cam_to_world.m;
    for (int r = 0; r < 3; r++)
        w[r] = m[4 * r] * d[0] + m[4 * r + 1] * d[1] + m[4 * r + 2] * d[2];
}

enum { DOME_PROJECTED = 1, DOME_PLAIN = 2 };

/* What the dome scene shows at image point (px, py), analytically: where
 * the ray meets z = 0 within the radius R (and on the square of edge S),
 * the environment in the direction from (0, 0, Hc) to that point;
 * elsewhere the environment in the ray's direction.  Returns the kind, or
 * 0 where the analytic value is not defined (the map's seam or poles). */
static int dome_expected(const sp_frame *f, double px, double py, double R, double S, double Hc,
                         double rgb[3])
{
    double w[3];
    ray_dir(f, px, py, w);
    v2 q;
    if (ground_point(f, px, py, &q) && hypot(q.x, q.y) <= R && fabs(q.x) <= S / 2 &&
        fabs(q.y) <= S / 2) {
        double d[3] = {q.x, q.y, -Hc};
        return env_analytic(d, rgb) ? DOME_PROJECTED : 0;
    }
    return env_analytic(w, rgb) ? DOME_PLAIN : 0;
}

/* The dome without objects: on the ground within the radius the picture is
 * the environment seen from the capture point (0, 0, dome_height), beyond
 * the radius and above the horizon the plain environment, pixel by pixel
 * against the analytic lookup; the Shadow Catcher pass is 1 everywhere. */
static void test_dome_no_object(void **state)
{
    ctx *c = *state;
    const double R = 6, S = 40, Hc = 2;
    char *a = scenario_el(0, 1, "  <ground mode=\"catcher\" size=\"40\" dome=\"6\" "
                                "dome_height=\"2\"/>\n", 10);
    char *sc = tu_scene_of(c, a, 0);
    assert_non_null(strstr(sc, "<ground mode=\"catcher\" size=\"40\" dome=\"6\" dome_height=\"2\"/>"));
    sp_diagnostics_clear(c->diag);
    sp_scene_desc *d;
    assert_int_equal(sp_scene_desc_read_memory(sc, strlen(sc), "s.xml", c->diag, &d), SP_OK);
    assert_true(sp_scene_desc_ground(d)->dome_radius == 6);
    assert_true(sp_scene_desc_ground(d)->dome_height == 2);
    sp_scene_desc_free(d);
    sp_renderer *r;
    sp_frame *f = tu_render(c, sc, 2, 0, &r);
    const float *beauty, *sh;
    assert_int_equal(sp_frame_pass(f, SP_PASS_BEAUTY, &beauty, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_SHADOW_CATCHER, &sh, NULL), SP_OK);
    size_t count[3] = {0, 0, 0}, distinct = 0, wrong = 0;
    double worst = 0;
    for (uint32_t y = 0; y < f->height; y++)
        for (uint32_t x = 0; x < f->width; x++) {
            size_t i = (size_t)y * f->width + x;
            for (int k = 0; k < 3; k++)
                assert_true(sh[3 * i + (size_t)k] == 1.0f);
            assert_true(beauty[4 * i + 3] == 0.0f); /* nothing covers */
            /* the centre's value; the pixel's corners bound how much the
             * mean over the pixel's samples may differ from it */
            static const double off[5][2] = {{0.5, 0.5}, {0, 0}, {1, 0}, {0, 1}, {1, 1}};
            double e[5][3];
            int kind = dome_expected(f, x + 0.5, y + 0.5, R, S, Hc, e[0]);
            for (int k = 1; k < 5 && kind; k++)
                if (dome_expected(f, x + off[k][0], y + off[k][1], R, S, Hc, e[k]) != kind)
                    kind = 0; /* the pixel straddles the rim, the horizon or a seam */
            if (!kind)
                continue;
            count[kind]++;
            double plain[3], w[3];
            ray_dir(f, x + 0.5, y + 0.5, w);
            int has_plain = env_analytic(w, plain);
            for (int ch = 0; ch < 3; ch++) {
                double tol = 2e-3 * e[0][ch];
                for (int k = 1; k < 5; k++)
                    tol = fmax(tol, fabs(e[k][ch] - e[0][ch]) + 2e-3 * e[0][ch]);
                double err = fabs(beauty[4 * i + (size_t)ch] - e[0][ch]);
                worst = fmax(worst, err / e[0][ch]);
                if (!(err <= tol)) {
                    if (wrong < 5)
                        fprintf(stderr, "pixel %u %u (%s) channel %d: %g, expected %g +- %g\n",
                                x, y, kind == DOME_PROJECTED ? "dome" : "plain", ch,
                                beauty[4 * i + (size_t)ch], e[0][ch], tol);
                    wrong++;
                }
                /* the projection shows something else than the plain map */
                if (kind == DOME_PROJECTED && ch == 1 && has_plain &&
                    fabs(plain[1] - e[0][1]) > 10 * tol)
                    distinct++;
            }
        }
    fprintf(stderr, "dome: %zu projected, %zu plain pixels checked (%zu where the projection "
            "differs from the plain map), largest relative error %.2g\n",
            count[DOME_PROJECTED], count[DOME_PLAIN], distinct, worst);
    assert_int_equal(wrong, 0);
    assert_true(count[DOME_PROJECTED] > 1000);
    assert_true(count[DOME_PLAIN] > 500);
    assert_true(distinct > 500);
    /* plain pixels both beyond the radius on the ground and above the horizon */
    size_t beyond = 0, sky = 0;
    for (uint32_t y = 0; y < f->height; y++)
        for (uint32_t x = 0; x < f->width; x++) {
            double rgb[3];
            v2 q;
            if (dome_expected(f, x + 0.5, y + 0.5, R, S, Hc, rgb) != DOME_PLAIN)
                continue;
            if (ground_point(f, x + 0.5, y + 0.5, &q))
                beyond++;
            else
                sky++;
        }
    assert_true(beyond > 100);
    assert_true(sky > 100);
    sp_frame_free(f);
    sp_renderer_free(r);
    free(sc);
    free(a);
}

/* A box on the dome under the sun: the projected floor is multiplied by
 * the Shadow Catcher pass (beauty = pass x the render without the box,
 * wherever every sample of the pixel meets the dome), and inside the box's
 * analytic sun shadow the pass, and the picture, are darker. */
static void test_dome_shadow(void **state)
{
    ctx *c = *state;
    const char *g = "  <ground mode=\"catcher\" size=\"40\" dome=\"6\" dome_height=\"2\"/>\n";
    char *a0 = scenario_el(0, 1, g, 35), *a1 = scenario_el(1, 1, g, 35);
    char *s0 = tu_scene_of(c, a0, 0), *s1 = tu_scene_of(c, a1, 0);
    sp_renderer *r0, *r1;
    sp_frame *f0 = tu_render(c, s0, 2, 0, &r0), *f1 = tu_render(c, s1, 2, 0, &r1);
    const double az = 30 * SP__PI_D / 180, el = 40 * SP__PI_D / 180;
    const double sd[3] = {cos(el) * cos(az), cos(el) * sin(az), sin(el)};
    v2 pts[8], h[9];
    for (int k = 0; k < 8; k++) {
        double p[3] = {k & 1 ? 0.5 : -0.5, k & 2 ? 0.5 : -0.5, k & 4 ? 1.0 : 0.0};
        pts[k] = (v2){p[0] - p[2] / sd[2] * sd[0], p[1] - p[2] / sd[2] * sd[1]};
    }
    int nh = hull(pts, 8, h);
    const float *b0, *b1, *sh, *inst;
    sp_frame_pass(f0, SP_PASS_BEAUTY, &b0, NULL);
    sp_frame_pass(f1, SP_PASS_BEAUTY, &b1, NULL);
    sp_frame_pass(f1, SP_PASS_SHADOW_CATCHER, &sh, NULL);
    sp_frame_pass(f1, SP_PASS_INSTANCE, &inst, NULL);
    size_t checked = 0, shadowed = 0, wrong = 0;
    for (uint32_t y = 0; y < f1->height; y++)
        for (uint32_t x = 0; x < f1->width; x++) {
            size_t i = (size_t)y * f1->width + x;
            if (inst[i] != 0 || b1[4 * i + 3] != 0)
                continue; /* the box */
            static const double off[5][2] = {{0.5, 0.5}, {0, 0}, {1, 0}, {0, 1}, {1, 1}};
            int on_dome = 1, cls = 0;
            for (int k = 0; k < 5 && on_dome; k++) {
                v2 q;
                if (!ground_point(f1, x + off[k][0], y + off[k][1], &q) ||
                    !(hypot(q.x, q.y) < 6)) {
                    on_dome = 0;
                    break;
                }
                double dpt = poly_depth(h, nh, q);
                int ck = dpt > 0.03 ? 1 : dpt < -0.03 ? -1 : 2;
                cls = k == 0 ? ck : (ck == cls ? cls : 2);
            }
            if (!on_dome)
                continue;
            checked++;
            for (int k = 0; k < 3; k++) {
                double want = (double)sh[3 * i + (size_t)k] * b0[4 * i + (size_t)k];
                if (!(fabs(b1[4 * i + (size_t)k] - want) <= 1e-5 * want + 1e-7)) {
                    if (wrong < 5)
                        fprintf(stderr, "pixel %u %u: %g, pass x bare %g\n", x, y,
                                b1[4 * i + (size_t)k], want);
                    wrong++;
                }
            }
            if (cls == 1) {
                shadowed++;
                for (int k = 0; k < 3; k++) {
                    assert_true(sh[3 * i + (size_t)k] < 0.8f);
                    assert_true(b1[4 * i + (size_t)k] < 0.8f * b0[4 * i + (size_t)k]);
                }
            }
        }
    fprintf(stderr, "dome shadow: %zu pixels on the dome, %zu in the sun shadow\n", checked,
            shadowed);
    assert_int_equal(wrong, 0);
    assert_true(checked > 1000);
    assert_true(shadowed > 50);
    sp_frame_free(f0);
    sp_frame_free(f1);
    sp_renderer_free(r0);
    sp_renderer_free(r1);
    free(s0);
    free(s1);
    free(a0);
    free(a1);
}

/* The ground's size as a parameter: <size> binds a coordinate, the scene's
 * size is the distribution's value of it, listed in the parameters. */
static void test_ground_size_param(void **state)
{
    ctx *c = *state;
    char *a = scenario(0, 0, "  <ground mode=\"surface\"><size><uniform min=\"10\" max=\"60\"/>"
                             "</size><material tags=\"grass\"/></ground>\n");
    char *s = tu_scene_of(c, a, 0);
    sp_diagnostics_clear(c->diag);
    sp_scene_desc *d;
    if (sp_scene_desc_read_memory(s, strlen(s), "s.xml", c->diag, &d) != SP_OK) {
        sp_diagnostics_print(c->diag, stderr);
        fail();
    }
    const sp_scene_param_info *p = NULL;
    for (size_t i = 0; i < sp_scene_desc_param_count(d); i++)
        if (strcmp(sp_scene_desc_param(d, i)->name, "ground.size") == 0)
            p = sp_scene_desc_param(d, i);
    assert_non_null(p);
    /* the first coordinate (document order: <size> before <material>) */
    assert_int_equal(p->coordinate, 0);
    double want = 10 + p->u * 50;
    const sp_scene_ground_info *g = sp_scene_desc_ground(d);
    assert_non_null(g);
    assert_true(fabs(g->size - want) <= 1e-12 * want);
    assert_true(g->size >= 10 && g->size <= 60);
    assert_non_null(p->numbers);
    assert_true(fabs(p->numbers[0] - g->size) <= 1e-12 * want);
    assert_true(g->dome_radius == 0 && g->dome_height == 0);
    sp_scene_desc_free(d);
    free(s);
    free(a);
}

/* The bytes per pixel of the frame's buffers, as the up-front memory check
 * reports them for an image of 65536 x 65536 (4 Gi pixels: over 500 GiB,
 * more than the machines this runs on). */
static double frame_bytes_reported(ctx *c, const char *ground)
{
    char *a = scenario(0, 1, ground);
    char *s = tu_scene_of(c, a, 0);
    const char *from = "<image width=\"96\" height=\"72\"";
    char *at = strstr(s, from);
    assert_non_null(at);
    *at = '\0';
    char *big = sp__asprintf("%s<image width=\"65536\" height=\"65536\"%s", s,
                             at + strlen(from));
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    sp_renderer *r;
    assert_int_equal(sp_renderer_new(c->db, &opt, &r), SP_OK);
    sp_frame *f = NULL;
    sp_diagnostics_clear(c->diag);
    sp_status st = sp_frame_load_memory(r, big, strlen(big), "big.xml", c->diag, &f);
    if (st != SP_ERROR_OUT_OF_MEMORY)
        sp_diagnostics_print(c->diag, stderr);
    assert_int_equal(st, SP_ERROR_OUT_OF_MEMORY);
    assert_null(f);
    double gib = 0;
    for (size_t i = 0; i < sp_diagnostics_count(c->diag); i++) {
        const char *m = sp_diagnostics_message(c->diag, i);
        const char *p = strstr(m, " needs ");
        if (p && strstr(m, "GiB of frame buffers"))
            assert_int_equal(sscanf(p, " needs %lf GiB", &gib), 1);
    }
    sp_renderer_free(r);
    free(big);
    free(s);
    free(a);
    return gib;
}

/* The up-front estimate (sp__frame_memory_estimate, as the refusal reports
 * it for a 65536 x 65536 image: 2^32 pixels) counts the shadow catcher's 9
 * sums (9 doubles per pixel, 288 GiB here) when the scene has a catcher, and
 * only then. */
static void test_catcher_memory_estimate(void **state)
{
    ctx *c = *state;
    double none = frame_bytes_reported(c, "");
    double surface = frame_bytes_reported(c, "  <ground mode=\"surface\"><material tags=\"grass\"/>"
                                             "</ground>\n");
    double catcher = frame_bytes_reported(c, "  <ground mode=\"catcher\"/>\n");
    fprintf(stderr, "frame buffers: %.1f GiB without a catcher, %.1f GiB with\n", none, catcher);
    assert_true(none > 0);
    assert_true(fabs(surface - none) < 0.051);
    assert_true(fabs(catcher - none - 9.0 * sizeof(double) * 4294967296.0 / 1073741824.0) < 0.11);
}

/* Scene i of the scenario file at path under a variant (NULL: the base),
 * read back as a description (owned). */
static sp_scene_desc *variant_scene(ctx *c, const char *path, const char *variant, uint64_t i)
{
    sp_scenario *sc;
    sp_diagnostics_clear(c->diag);
    if (sp_scenario_load(path, c->diag, &sc) != SP_OK) {
        sp_diagnostics_print(c->diag, stderr);
        fail();
    }
    sp_sampler_options opt = SP_SAMPLER_OPTIONS_DEFAULT;
    opt.variant = variant;
    sp_sampler *s;
    if (sp_sampler_new(sc, c->db, &opt, c->diag, &s) != SP_OK) {
        sp_diagnostics_print(c->diag, stderr);
        fail();
    }
    sp_scene *scene;
    assert_int_equal(sp_sampler_resolve(s, i, &scene), SP_OK);
    const char *xml;
    size_t len;
    assert_int_equal(sp_scene_xml(scene, &xml, &len), SP_OK);
    sp_scene_desc *d;
    if (sp_scene_desc_read_memory(xml, len, "v.xml", c->diag, &d) != SP_OK) {
        sp_diagnostics_print(c->diag, stderr);
        fail();
    }
    sp_scene_free(scene);
    sp_sampler_free(s);
    sp_scenario_free(sc);
    return d;
}

/* Variants that change only the ground (its mode, material rule or size)
 * or only the count: every other parameter of every scene keeps its
 * coordinate, u and value; the ground is what the variant says. */
static void test_variants_keep_the_rest(void **state)
{
    ctx *c = *state;
    char path[1024];
    snprintf(path, sizeof path, "%s/variants.xml", c->dir);
    assert_int_equal(
        tu_write(path,
                 "<scenario format=\"1\" name=\"v\">\n"
                 "  <sampling samples=\"16\" seed=\"7\"/>\n"
                 "  <image width=\"32\" height=\"24\" spp=\"1\"/>\n"
                 "  <object name=\"box\" max=\"3\"><model ids=\"box\"/>\n"
                 "    <count><choice values=\"1 2 3\"/></count>\n"
                 "    <place spacing=\"0.3\"><disk radius=\"6\"/></place>\n"
                 "    <yaw><uniform min=\"0\" max=\"360\"/></yaw><material slot=\"*\"/></object>\n"
                 "  <environment ids=\"sky\"><rotation><uniform min=\"0\" max=\"360\"/>"
                 "</rotation></environment>\n"
                 "  <ground mode=\"surface\">\n"
                 "    <size><uniform min=\"20\" max=\"60\"/></size>\n"
                 "    <material tags=\"ground\"/>\n"
                 "  </ground>\n"
                 "  <light name=\"sun\" type=\"sun\"><elevation><uniform min=\"20\" max=\"70\"/>"
                 "</elevation></light>\n"
                 "  <camera><azimuth><uniform min=\"0\" max=\"360\"/></azimuth></camera>\n"
                 "  <variant name=\"catcher\"><ground mode=\"catcher\"/></variant>\n"
                 "  <variant name=\"bare\"><ground mode=\"none\"/></variant>\n"
                 "  <variant name=\"grass\"><override param=\"ground.material\" ids=\"grass\"/>"
                 "</variant>\n"
                 "  <variant name=\"big\"><set param=\"ground.size\" value=\"80\"/></variant>\n"
                 "  <variant name=\"two\"><set param=\"box.count\" value=\"2\"/></variant>\n"
                 "</scenario>\n"),
        0);
    static const struct {
        const char *variant, *changed;
    } cases[] = {
        {"catcher", NULL}, {"bare", NULL}, {"grass", "ground.material"},
        {"big", "ground.size"}, {"two", "box.count"},
    };
    size_t compared = 0, count_changes = 0, material_changes = 0;
    for (uint64_t i = 0; i < 16; i++) {
        sp_scene_desc *base = variant_scene(c, path, NULL, i);
        const sp_scene_ground_info *gb = sp_scene_desc_ground(base);
        assert_non_null(gb);
        assert_int_equal(gb->mode, SP_GROUND_SURFACE);
        for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
            sp_scene_desc *v = variant_scene(c, path, cases[k].variant, i);
            assert_int_equal(sp_scene_desc_param_count(v), sp_scene_desc_param_count(base));
            /* the instances present in both: the first min(count) slots */
            size_t both = sp_scene_desc_object_count(base) < sp_scene_desc_object_count(v)
                              ? sp_scene_desc_object_count(base)
                              : sp_scene_desc_object_count(v);
            for (size_t q = 0; q < sp_scene_desc_param_count(base); q++) {
                const sp_scene_param_info *a = sp_scene_desc_param(base, q);
                const sp_scene_param_info *b = sp_scene_desc_param(v, q);
                assert_string_equal(a->name, b->name);
                assert_int_equal(a->coordinate, b->coordinate);
                /* the slot of an instance parameter: the parameters of that
                 * name before it */
                size_t slot = 0;
                for (size_t r = 0; r < q; r++)
                    slot += strcmp(sp_scene_desc_param(base, r)->name, a->name) == 0;
                /* a slot present in one scene only takes its place from its
                 * own tries of the rejection sequence, against other
                 * obstacles (docs/format-scenario.md#counts-and-instances) */
                if (strncmp(a->name, "box.place.", 10) == 0 && slot >= both)
                    continue;
                assert_memory_equal(&a->u, &b->u, sizeof a->u);
                int changed = cases[k].changed && strcmp(a->name, cases[k].changed) == 0;
                if (!changed) {
                    if (a->value || b->value)
                        assert_string_equal(a->value ? a->value : "-", b->value ? b->value : "-");
                    compared++;
                } else if (a->value && b->value && strcmp(a->value, b->value) != 0) {
                    count_changes++;
                }
            }
            /* the objects of the base are in the variant with the same
             * transforms (fewer or more instances with "two") */
            size_t no = sp_scene_desc_object_count(base), nv = sp_scene_desc_object_count(v);
            if (strcmp(cases[k].variant, "two") != 0)
                assert_int_equal(no, nv);
            for (size_t o = 0; o < no && o < nv; o++)
                assert_memory_equal(sp_scene_desc_object(base, o)->transform,
                                    sp_scene_desc_object(v, o)->transform, 16 * sizeof(double));
            const sp_scene_ground_info *gv = sp_scene_desc_ground(v);
            if (strcmp(cases[k].variant, "bare") == 0) {
                assert_null(gv);
            } else {
                assert_non_null(gv);
                assert_int_equal(gv->mode, strcmp(cases[k].variant, "catcher") == 0
                                               ? SP_GROUND_CATCHER : SP_GROUND_SURFACE);
                if (strcmp(cases[k].variant, "big") == 0)
                    assert_true(gv->size == 80);
                else
                    assert_true(gv->size == gb->size);
                if (strcmp(cases[k].variant, "grass") == 0) {
                    assert_string_equal(gv->slot->material, "grass");
                    material_changes += strcmp(gb->slot->material, "grass") != 0;
                } else {
                    assert_string_equal(gv->slot->material, gb->slot->material);
                }
            }
            sp_scene_desc_free(v);
        }
        sp_scene_desc_free(base);
    }
    fprintf(stderr, "variants: %zu parameter values compared, %zu changed counts or sizes, "
            "%zu changed ground materials\n", compared, count_changes, material_changes);
    assert_true(count_changes > 16);   /* ground.size in every scene, the count in some */
    assert_true(material_changes > 0);
}

/* A variant's <ground mode> needs a <ground> to change, with a material for
 * a surface. */
static void test_variant_ground_bad(void **state)
{
    ctx *c = *state;
    static const struct {
        const char *ground, *message;
    } cases[] = {
        {"", "variant 'g': <ground mode>: the scenario has no <ground> to change"},
        {"  <ground mode=\"catcher\"/>\n",
         "variant 'g': <ground mode=\"surface\"> needs the scenario's <ground> to have a "
         "<material>"},
    };
    for (size_t k = 0; k < 2; k++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/vbad.xml", c->dir);
        char *text = sp__asprintf("<scenario format=\"1\" name=\"v\">\n"
                                  "  <sampling samples=\"1\"/>\n%s"
                                  "  <variant name=\"g\"><ground mode=\"surface\"/></variant>\n"
                                  "</scenario>\n",
                                  cases[k].ground);
        assert_int_equal(tu_write(path, text), 0);
        sp_scenario *sc = NULL;
        sp_diagnostics_clear(c->diag);
        assert_int_equal(sp_scenario_load(path, c->diag, &sc), SP_ERROR_INVALID_INPUT);
        int found = 0;
        for (size_t i = 0; i < sp_diagnostics_count(c->diag); i++)
            found |= strstr(sp_diagnostics_message(c->diag, i), cases[k].message) != NULL &&
                     sp_diagnostics_line(c->diag, i) == (k == 0 ? 3 : 4);
        if (!found)
            sp_diagnostics_print(c->diag, stderr);
        assert_true(found);
        free(text);
    }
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
        {"  <ground mode=\"catcher\" size=\"9\"><size><fixed value=\"3\"/></size></ground>\n",
         ": <ground>: give the size as the attribute or as <size>, not both", 0},
        {"  <ground mode=\"catcher\"><size><uniform min=\"-1\" max=\"3\"/></size></ground>\n",
         ": ground.size must be a size > 0 (metres, the ground's edge), but its distribution "
         "reaches [-1, 3]", 0},
        {"  <ground mode=\"none\"><size><fixed value=\"3\"/></size></ground>\n",
         ": <ground mode=\"none\"> has no size", 0},
        {"  <ground mode=\"surface\" dome=\"5\"><material tags=\"grass\"/></ground>\n",
         ": <ground dome>: the environment is projected onto a shadow catcher: give "
         "mode=\"catcher\"", 0},
        {"  <ground mode=\"catcher\" dome=\"0\"/>\n",
         ": <ground dome=\"0\">: the dome radius must be a positive number of metres", 0},
        {"  <ground mode=\"catcher\" dome_height=\"2\"/>\n",
         ": <ground dome_height>: give the dome radius too (dome=\"R\")", 0},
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
        cmocka_unit_test(test_dome_no_object),
        cmocka_unit_test(test_ground_size_param),
        cmocka_unit_test(test_catcher_memory_estimate),
        cmocka_unit_test(test_variants_keep_the_rest),
        cmocka_unit_test(test_variant_ground_bad),
        cmocka_unit_test(test_dome_shadow),
        cmocka_unit_test(test_bad_ground),
    };
    return cmocka_run_group_tests(tests, setup, tu_ctx_close);
}
