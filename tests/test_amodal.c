/*
 * test_amodal.c - the instance-alone ("amodal") labels (render/amodal.h,
 * docs/format-outputs.md#amodal-labels) on constructed scenes whose pixel
 * counts are known analytically: a cube half hidden behind another, seen
 * straight from above (the occlusion fraction), a cube half outside the
 * frame (the truncation fraction), and random scenes (a visible pixel is
 * always an amodal one; the same labels for any thread count).
 *
 * The oracle: the silhouette of a box in front of a pinhole camera is the
 * convex hull of its eight projected corners; a pixel is covered when its
 * centre lies inside.  The scenes are chosen so that no pixel centre lies
 * within 1e-3 pixel of a silhouette edge (checked), so the counts are exact.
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
#include "render/render_internal.h"
#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "testutil.h"

typedef tu_ctx ctx;

static char *make_db(void)
{
    char *dir = tu_mkdtemp();
    tu_put(dir, "database.xml",
           "<database format=\"1\" name=\"amodal-test\">\n"
           "  <class name=\"box\" id=\"9\"/>\n  <class name=\"ball\" id=\"3\"/>\n</database>\n");
    tu_put(dir, "materials/white.xml",
           "<material id=\"white\" kind=\"universal\" tags=\"white\">\n"
           "  <base_color value=\"1 1 1\"/><specular value=\"0\"/><roughness value=\"1\"/>\n"
           "</material>\n");
    tu_put(dir, "materials/ghost.xml",
           "<material id=\"ghost\" kind=\"universal\" tags=\"ghost\">\n"
           "  <alpha value=\"0.2\"/>\n</material>\n");
    tu_put(dir, "models/box.xml",
           "<model id=\"box\" class=\"box\"><primitive shape=\"cube\" size=\"1\"/>\n"
           "  <slot name=\"surface\" material=\"white\"/></model>\n");
    tu_put(dir, "models/ball.xml",
           "<model id=\"ball\" class=\"ball\"><primitive shape=\"sphere\" size=\"1\"/>\n"
           "  <slot name=\"surface\" tags=\"white ghost\"/></model>\n");
    return dir;
}

static int setup(void **state)
{
    return tu_ctx_open(state, make_db());
}

static sp_frame *render(ctx *c, const char *scene_xml, uint32_t threads, sp_renderer **r_out)
{
    sp_frame *f = tu_render(c, scene_xml, threads, 0, r_out);
    /* the labels are computed by the render; computing again keeps them */
    assert_non_null(f->amodal);
    assert_int_equal(sp__frame_amodal(f), SP_OK);
    return f;
}

static void done(sp_frame *f, sp_renderer *r, char *xml)
{
    sp_frame_free(f);
    sp_renderer_free(r);
    free(xml);
}

/* --- the oracle ------------------------------------------------------------ */

typedef struct pt {
    double x, y;
} pt;

static double cross(pt o, pt a, pt b)
{
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

static int cmp_pt(const void *a, const void *b)
{
    const pt *p = a, *q = b;
    if (p->x != q->x)
        return p->x < q->x ? -1 : 1;
    return p->y < q->y ? -1 : p->y > q->y;
}

/* Convex hull (Andrew's monotone chain), counter-clockwise in (x, y). */
static int hull(pt *p, int n, pt *h)
{
    qsort(p, (size_t)n, sizeof *p, cmp_pt);
    int k = 0;
    for (int i = 0; i < n; i++) {
        while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0)
            k--;
        h[k++] = p[i];
    }
    for (int i = n - 2, t = k + 1; i >= 0; i--) {
        while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0)
            k--;
        h[k++] = p[i];
    }
    return k - 1;
}

/* The silhouette of object i (a cube of half-size `half`) in pixels: the
 * hull of its corners through the scene's camera.  Returns the vertex count. */
static int silhouette(const sp_frame *f, size_t i, double half, pt *h)
{
    const double *m = f->desc.objects[i].transform; /* object to world, row-major */
    const double *c = f->desc.cam_matrix;           /* camera to world */
    pt p[8];
    for (int k = 0; k < 8; k++) {
        double o[3] = {k & 1 ? half : -half, k & 2 ? half : -half, k & 4 ? half : -half};
        double w[3], d[3];
        for (int r = 0; r < 3; r++)
            w[r] = m[4 * r] * o[0] + m[4 * r + 1] * o[1] + m[4 * r + 2] * o[2] + m[4 * r + 3];
        for (int r = 0; r < 3; r++)
            d[r] = w[r] - c[4 * r + 3];
        /* camera axes: the columns of the rotation (orthonormal) */
        double xc = c[0] * d[0] + c[4] * d[1] + c[8] * d[2];
        double yc = c[1] * d[0] + c[5] * d[1] + c[9] * d[2];
        double zc = c[2] * d[0] + c[6] * d[1] + c[10] * d[2];
        double z = -zc;
        assert_true(z > 0);
        p[k].x = f->cx + (f->fx * xc - f->skew * yc) / z;
        p[k].y = f->cy - f->fy * yc / z;
    }
    return hull(p, 8, h);
}

/* 1 inside, 0 outside; *near when within 1e-3 of an edge. */
static int inside(const pt *h, int n, double x, double y, int *near)
{
    int in = 1;
    for (int k = 0; k < n; k++) {
        pt a = h[k], b = h[(k + 1) % n];
        double len = hypot(b.x - a.x, b.y - a.y);
        double s = cross(a, b, (pt){x, y}) / len; /* signed distance, > 0 inside (ccw) */
        if (fabs(s) < 1e-3)
            *near = 1;
        if (s < 0)
            in = 0;
    }
    return in;
}

/* --- tests ----------------------------------------------------------------- */

#define HEAD                                                                        \
    "<?xml version=\"1.0\"?>\n<scenario format=\"1\" name=\"t\">\n"                 \
    "  <sampling samples=\"1\"/>\n"
#define TOP_CAMERA                                                                  \
    "  <camera><elevation><fixed value=\"90\"/></elevation>"                         \
    "<distance><fixed value=\"6\"/></distance><fov><fixed value=\"40\"/></fov></camera>\n"

/* A cube at the origin and a second one above it, shifted by a quarter of
 * its size, seen straight from above: the upper cube hides a known part of
 * the lower one.  The occlusion fraction is exact. */
static void test_occlusion_of_a_box_behind_a_box(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, HEAD
        "  <image width=\"96\" height=\"72\" spp=\"1\"/>\n"
        "  <object name=\"low\"><model ids=\"box\"/></object>\n"
        "  <object name=\"high\"><model ids=\"box\"/><x><fixed value=\"0.5537\"/></x>"
        "<y><fixed value=\"0.1\"/></y><z><fixed value=\"2\"/></z></object>\n"
        TOP_CAMERA "</scenario>\n", 0);
    sp_renderer *r;
    sp_frame *f = render(c, xml, 2, &r);
    pt lo[9], hi[9];
    int nlo = silhouette(f, 0, 0.5, lo), nhi = silhouette(f, 1, 0.5, hi);
    uint64_t amodal = 0, visible = 0, amodal_hi = 0;
    int near = 0;
    for (uint32_t y = 0; y < f->height; y++)
        for (uint32_t x = 0; x < f->width; x++) {
            int a = inside(lo, nlo, x + 0.5, y + 0.5, &near);
            int b = inside(hi, nhi, x + 0.5, y + 0.5, &near);
            amodal += a;
            visible += a && !b;
            amodal_hi += b;
        }
    assert_false(near);                 /* no pixel centre on an edge: exact counts */
    assert_true(visible > 100 && amodal - visible > 100);
    assert_true(amodal_hi < (uint64_t)f->width * f->height); /* inside the frame */

    sp_object_annotation *a;
    size_t n;
    assert_int_equal(sp_frame_annotations(f, &a, &n), SP_OK);
    assert_int_equal(n, 2);
    assert_int_equal(a[0].pixels, visible);
    assert_int_equal(a[0].amodal, 1);
    assert_int_equal(a[0].amodal_pixels, amodal);
    assert_true(a[0].occlusion == 1.0 - (double)visible / (double)amodal);
    assert_int_equal(a[0].projection_pixels, amodal);   /* wholly in the frame */
    assert_true(a[0].truncation == 0.0);
    assert_int_equal(a[0].projection_clipped, 0);
    assert_int_equal(a[0].kitti_occluded, 1);
    /* the upper cube: nothing hides it */
    assert_int_equal(a[1].pixels, amodal_hi);
    assert_int_equal(a[1].amodal_pixels, amodal_hi);
    assert_true(a[1].occlusion == 0.0);
    assert_int_equal(a[1].kitti_occluded, 0);
    /* the amodal box of the lower cube: that of its whole silhouette */
    uint32_t bx0 = UINT32_MAX, by0 = UINT32_MAX, bx1 = 0, by1 = 0;
    for (uint32_t y = 0; y < f->height; y++)
        for (uint32_t x = 0; x < f->width; x++)
            if (inside(lo, nlo, x + 0.5, y + 0.5, &near)) {
                bx0 = x < bx0 ? x : bx0;
                by0 = y < by0 ? y : by0;
                bx1 = x > bx1 ? x : bx1;
                by1 = y > by1 ? y : by1;
            }
    assert_int_equal(a[0].amodal_x, bx0);
    assert_int_equal(a[0].amodal_y, by0);
    assert_int_equal(a[0].amodal_width, bx1 - bx0 + 1);
    assert_int_equal(a[0].amodal_height, by1 - by0 + 1);
    /* its visible box is smaller */
    assert_true(a[0].width * a[0].height < a[0].amodal_width * a[0].amodal_height);
    sp_object_annotations_free(a);
    done(f, r, xml);
}


/* A distractor (annotated="false" in the scenario, in the scene file): its
 * pixels are counted, but it has no amodal labels, the JSON marks it and
 * COCO leaves it out. */
static void test_distractor_not_labelled(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, HEAD
        "  <image width=\"96\" height=\"72\" spp=\"1\"/>\n"
        "  <object name=\"low\"><model ids=\"box\"/></object>\n"
        "  <object name=\"high\" annotated=\"false\"><model ids=\"box\"/><x><fixed "
        "value=\"0.5537\"/></x><y><fixed value=\"0.1\"/></y><z><fixed value=\"2\"/></z>"
        "</object>\n"
        TOP_CAMERA "</scenario>\n", 0);
    assert_non_null(strstr(xml, "annotated=\"false\""));
    sp_renderer *r;
    sp_frame *f = render(c, xml, 2, &r);
    sp_object_annotation *a;
    size_t n;
    assert_int_equal(sp_frame_annotations(f, &a, &n), SP_OK);
    assert_int_equal(n, 2);
    assert_true(a[0].annotated && a[0].amodal && a[0].pixels > 0);
    assert_true(!a[1].annotated && !a[1].amodal && a[1].pixels > 0);
    sp_object_annotations_free(a);
    sp_coco *coco;
    assert_int_equal(sp_coco_new(c->db, &coco), SP_OK);
    assert_int_equal(sp_coco_add(coco, f, "x.png"), SP_OK);
    char path[4096];
    snprintf(path, sizeof path, "%s/coco.json", c->dir);
    assert_int_equal(sp_coco_write(coco, path), SP_OK);
    sp_coco_free(coco);
    char *text = tu_read(path, NULL);
    assert_non_null(text);
    int count = 0;
    for (const char *p = text; (p = strstr(p, "\"category_id\"")); p++)
        count++;
    assert_int_equal(count, 1);          /* the annotated cube only */
    assert_null(strstr(text, "\"instance\": 2"));
    free(text);
    assert_int_equal(sp_frame_write(f, c->dir, c->diag), SP_OK);
    done(f, r, xml);
}

/* A cube whose silhouette straddles the right edge of the frame: the
 * truncation fraction is the part of the silhouette's pixel centres (on the
 * frame's pixel grid extended) outside the frame. */
static void test_truncation_of_a_box_half_outside(void **state)
{
    ctx *c = *state;
    char *xml = tu_scene_of(c, HEAD
        "  <image width=\"80\" height=\"60\" spp=\"1\"/>\n"
        "  <object name=\"edge\"><model ids=\"box\"/><x><fixed value=\"2.0313\"/></x>"
        "<y><fixed value=\"-0.3071\"/></y></object>\n"
        TOP_CAMERA "</scenario>\n", 0);
    sp_renderer *r;
    sp_frame *f = render(c, xml, 3, &r);
    pt h[9];
    int nh = silhouette(f, 0, 0.5, h);
    int64_t W = f->width, H = f->height;
    uint64_t in = 0, all = 0;
    int near = 0;
    for (int64_t y = -H; y < 2 * H; y++)
        for (int64_t x = -W; x < 2 * W; x++) {
            if (!inside(h, nh, x + 0.5, y + 0.5, &near))
                continue;
            all++;
            in += x >= 0 && x < W && y >= 0 && y < H;
        }
    assert_false(near);
    assert_true(in > 50 && all - in > 50);   /* really across the edge */
    sp_object_annotation *a;
    size_t n;
    assert_int_equal(sp_frame_annotations(f, &a, &n), SP_OK);
    assert_int_equal(n, 1);
    assert_int_equal(a[0].pixels, in);
    assert_int_equal(a[0].amodal_pixels, in);
    assert_int_equal(a[0].projection_pixels, all);
    assert_int_equal(a[0].projection_clipped, 0);
    assert_true(a[0].truncation == 1.0 - (double)in / (double)all);
    assert_true(a[0].kitti_truncated == a[0].truncation);
    assert_true(a[0].occlusion == 0.0);
    /* the amodal box is clipped to the frame: it ends at the last column */
    assert_true(a[0].amodal_x + a[0].amodal_width == f->width ||
                a[0].amodal_x == 0 || a[0].amodal_y == 0 ||
                a[0].amodal_y + a[0].amodal_height == f->height);
    sp_object_annotations_free(a);
    done(f, r, xml);
}

/* Random boxes and balls (some with alpha cut-outs): every pixel the
 * instance pass gives an object is covered by its instance-alone mask, the
 * counts match the masks, and 1 and 4 threads give the same labels. */
static void test_visible_within_amodal_random(void **state)
{
    ctx *c = *state;
    const char *scenario =
        "<?xml version=\"1.0\"?>\n<scenario format=\"1\" name=\"t\">\n"
        "  <sampling samples=\"12\" seed=\"3\" sequence=\"sobol-owen\"/>\n"
        "  <image width=\"64\" height=\"48\" spp=\"1\"/>\n"
        "  <object name=\"a\"><model ids=\"box\"/><x><uniform min=\"-1.5\" max=\"1.5\"/></x>"
        "<y><uniform min=\"-1\" max=\"1\"/></y><z><uniform min=\"-1\" max=\"1\"/></z>"
        "<yaw><uniform min=\"0\" max=\"360\"/></yaw><pitch><uniform min=\"0\" max=\"90\"/></pitch></object>\n"
        "  <object name=\"b\"><model ids=\"ball\"/><material slot=\"*\" ids=\"white ghost\"/>"
        "<x><uniform min=\"-1.5\" max=\"1.5\"/></x><y><uniform min=\"-1\" max=\"1\"/></y>"
        "<z><uniform min=\"-1\" max=\"1\"/></z></object>\n"
        "  <object name=\"c\"><model ids=\"box\"/><x><uniform min=\"-2.5\" max=\"2.5\"/></x>"
        "<y><uniform min=\"-2\" max=\"2\"/></y><z><uniform min=\"-1\" max=\"1.5\"/></z>"
        "<roll><uniform min=\"0\" max=\"90\"/></roll><scale><uniform min=\"0.5\" max=\"2\"/></scale></object>\n"
        "  <camera><elevation><uniform min=\"20\" max=\"90\"/></elevation>"
        "<azimuth><uniform min=\"0\" max=\"360\"/></azimuth>"
        "<distance><uniform min=\"3\" max=\"7\"/></distance></camera>\n"
        "</scenario>\n";
    uint64_t occluded_total = 0, truncated_total = 0;
    int ghosts = 0;
    for (uint64_t s = 0; s < 12; s++) {
        char *xml = tu_scene_of(c, scenario, s);
        sp_renderer *r1, *r4;
        sp_frame *f = render(c, xml, 1, &r1);
        sp_frame *g = render(c, xml, 4, &r4);
        assert_memory_equal(f->amodal, g->amodal, f->object_count * sizeof *f->amodal);
        const float *inst;
        assert_int_equal(sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL), SP_OK);
        sp_object_annotation *a;
        size_t n;
        assert_int_equal(sp_frame_annotations(f, &a, &n), SP_OK);
        size_t np = (size_t)f->width * f->height;
        uint8_t *mask = malloc(np);
        for (size_t i = 0; i < n; i++) {
            assert_int_equal(a[i].amodal, 1);
            assert_int_equal(sp__frame_amodal_mask(f, i, mask), SP_OK);
            uint64_t m = 0;
            for (size_t p = 0; p < np; p++) {
                m += mask[p];
                if ((uint32_t)inst[p] == a[i].instance)
                    assert_int_equal(mask[p], 1);
            }
            assert_int_equal(m, a[i].amodal_pixels);
            assert_true(a[i].amodal_pixels >= a[i].pixels);
            assert_true(a[i].projection_pixels >= a[i].amodal_pixels);
            occluded_total += a[i].amodal_pixels - a[i].pixels;
            truncated_total += a[i].projection_pixels - a[i].amodal_pixels;
        }
        /* a ghost ball (alpha 0.2: cut out everywhere) is not there alone either */
        if (strcmp(f->desc.objects[1].slots[0].material, "ghost") == 0) {
            ghosts++;
            assert_int_equal(a[1].amodal_pixels, 0);
            assert_int_equal(a[1].kitti_occluded, 3);
        }
        free(mask);
        sp_object_annotations_free(a);
        sp_frame_free(g);
        sp_renderer_free(r4);
        done(f, r1, xml);
    }
    /* the samples do exercise both */
    assert_true(occluded_total > 0);
    assert_true(truncated_total > 0);
    assert_true(ghosts > 0 && ghosts < 12);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_occlusion_of_a_box_behind_a_box),
        cmocka_unit_test(test_truncation_of_a_box_half_outside),
        cmocka_unit_test(test_distractor_not_labelled),
        cmocka_unit_test(test_visible_within_amodal_random),
    };
    return cmocka_run_group_tests(tests, setup, tu_ctx_close);
}
