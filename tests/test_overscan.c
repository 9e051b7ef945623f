/*
 * test_overscan.c - rendering beyond the frame for the lens of <post>
 * (docs/post.md#overscan):
 *
 * - an object only in the overscan margin of the pinhole frame, which the
 *   barrel lens brings into the picture, is labelled: its pixels, box, COCO
 *   numbers and truncation are those of the warped instance pass;
 * - the up-front memory estimate of a frame with post effects and overscan
 *   is not below what the frame allocates: every malloc, calloc and realloc
 *   of the library is counted (the linker's --wrap, tests/overscan.cmake)
 *   from before the frame is loaded until after its outputs are written and
 *   it is freed, and the peak compared with sp__frame_memory_estimate();
 *   the same for a composite frame (a photo, its depth map, colour
 *   matching, its barrel lens's overscan);
 * - the film's pixels do not depend on the overscan: the display window of
 *   an overscanned render is the pinhole render, pass for pass.
 */
#define _GNU_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <dirent.h>
#include <malloc.h>
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "io/image_io.h"
#include "render/render_internal.h"
#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "testutil.h"

/* --- counting allocations (the linker's --wrap) ------------------------------ */

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t size);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t size);
void *__wrap_realloc(void *p, size_t n);
void __wrap_free(void *p);

static atomic_llong heap_now, heap_peak;

static void heap_add(long long d)
{
    long long v = atomic_fetch_add(&heap_now, d) + d;
    long long p = atomic_load(&heap_peak);
    while (v > p && !atomic_compare_exchange_weak(&heap_peak, &p, v))
        ;
}

void *__wrap_malloc(size_t n)
{
    void *p = __real_malloc(n);
    if (p)
        heap_add((long long)malloc_usable_size(p));
    return p;
}

void *__wrap_calloc(size_t n, size_t size)
{
    void *p = __real_calloc(n, size);
    if (p)
        heap_add((long long)malloc_usable_size(p));
    return p;
}

void *__wrap_realloc(void *q, size_t n)
{
    long long old = q ? (long long)malloc_usable_size(q) : 0;
    void *p = __real_realloc(q, n);
    if (p)
        heap_add((long long)malloc_usable_size(p) - old);
    else if (n == 0 && q)
        heap_add(-old);
    return p;
}

void __wrap_free(void *p)
{
    if (p)
        heap_add(-(long long)malloc_usable_size(p));
    __real_free(p);
}

/* --- fixtures ----------------------------------------------------------------- */

typedef tu_ctx ctx;

static int setup(void **state)
{
    char *dir = tu_mkdtemp();
    tu_put(dir, "database.xml",
           "<database format=\"1\" name=\"overscan-test\">\n"
           "  <class name=\"box\" id=\"9\"/>\n</database>\n");
    tu_put(dir, "materials/white.xml",
           "<material id=\"white\" kind=\"universal\" tags=\"white\">\n"
           "  <base_color value=\"1 1 1\"/><specular value=\"0\"/><roughness value=\"1\"/>\n"
           "</material>\n");
    tu_put(dir, "models/box.xml",
           "<model id=\"box\" class=\"box\"><primitive shape=\"cube\" size=\"1\"/>\n"
           "  <slot name=\"surface\" material=\"white\"/></model>\n");
    return tu_ctx_open(state, dir);
}

/* Sample 0 of a scenario (XML text): the scene XML (owned). */
static char *scene_of(ctx *c, const char *scenario_xml)
{
    return tu_scene_of(c, scenario_xml, 0);
}

#define HEAD                                                                        \
    "<?xml version=\"1.0\"?>\n<scenario format=\"1\" name=\"t\">\n"                 \
    "  <sampling samples=\"1\"/>\n"                                                  \
    "  <camera><elevation><fixed value=\"90\"/></elevation>"                         \
    "<distance><fixed value=\"6\"/></distance><fov><fixed value=\"60\"/></fov></camera>\n"
#define BOX_A "  <object name=\"a\"><model ids=\"box\"/><x><fixed value=\"1.3\"/></x></object>\n"
#define BOXES                                                                       \
    BOX_A "  <object name=\"b\"><model ids=\"box\"/><y><fixed value=\"-1.1\"/></y></object>\n"
#define SUN                                                                         \
    "  <light name=\"sun\" type=\"sun\"><strength><fixed value=\"3\"/></strength></light>\n"
#define LENS                                                                        \
    "  <post name=\"lens\" type=\"distortion\" model=\"brown\">"                     \
    "<k1><fixed value=\"-0.25\"/></k1></post>\n"

/* The channel names of an EXR's header (the OpenEXR file layout: magic and
 * version, then attributes name\0 type\0 size value up to an empty name;
 * the "channels" chlist holds name\0 and 16 bytes per channel up to an
 * empty name): their count, or -1 when the file is not such an EXR.  With
 * `want`, 1 when a channel of that name is there is added to *found. */
static int exr_channel_count(const char *path, const char *want, int *found)
{
    size_t n;
    unsigned char *b = (unsigned char *)tu_read(path, &n);
    int count = -1;
    if (!b || n < 8 || b[0] != 0x76 || b[1] != 0x2f || b[2] != 0x31 || b[3] != 0x01)
        goto done;
    size_t at = 8;
    while (at < n && b[at]) {
        const char *name = (const char *)b + at;
        at += strnlen(name, n - at) + 1;
        if (at >= n)
            goto done;
        const char *type = (const char *)b + at;
        at += strnlen(type, n - at) + 1;
        if (at + 4 > n)
            goto done;
        uint32_t size = b[at] | b[at + 1] << 8 | b[at + 2] << 16 | (uint32_t)b[at + 3] << 24;
        at += 4;
        if (size > n - at)
            goto done;
        if (!strcmp(name, "channels") && !strcmp(type, "chlist")) {
            size_t c = at, end = at + size;
            count = 0;
            while (c < end && b[c]) {
                const char *ch = (const char *)b + c;
                if (want && found && !strcmp(ch, want))
                    ++*found;
                c += strnlen(ch, end - c) + 1 + 16;
                count++;
            }
        }
        at += size;
    }
done:
    free(b);
    return count;
}

/* The raw EXR a frame wrote into dir (not its _composite.exr or _post.exr). */
static char *raw_exr(const char *dir)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    char *path = NULL;
    for (struct dirent *e; (e = readdir(d));) {
        size_t n = strlen(e->d_name);
        if (n > 4 && !strcmp(e->d_name + n - 4, ".exr") && !strstr(e->d_name, "_composite.") &&
            !strstr(e->d_name, "_post.")) {
            assert_null(path);
            path = sp__asprintf("%s/%s", dir, e->d_name);
        }
    }
    closedir(d);
    assert_non_null(path);
    return path;
}

/* The scenario elements `body` (after HEAD) without and with the barrel
 * LENS: sample 0 of each loaded on r and rendered (*pinhole, *lens owned). */
static void pinhole_and_lens(ctx *c, sp_renderer *r, const char *body, sp_frame **pinhole,
                             sp_frame **lens)
{
    for (int k = 0; k < 2; k++) {
        char *scenario = sp__asprintf(HEAD "%s%s</scenario>\n", body, k ? LENS : "");
        assert_non_null(scenario);
        char *xml = scene_of(c, scenario);
        sp_frame *f = tu_load(c, r, xml);
        assert_int_equal(sp_frame_render(f, 0, NULL, NULL), SP_OK);
        *(k ? lens : pinhole) = f;
        free(xml);
        free(scenario);
    }
}

/* --- tests --------------------------------------------------------------------- */

/* A small box moved out of the pinhole frame step by step: where the pinhole
 * render does not see it but the barrel lens does (its image lies in the
 * overscan margin), the lens's labels hold it. */
static void test_object_in_the_margin_is_labelled(void **state)
{
    ctx *c = *state;
    sp_renderer *r = tu_renderer(c->db, 2);
    int found = 0;
    for (int step = 0; step < 40 && found < 2; step++) {
        char obj[512];
        double x = -3.3 - 0.025 * step;
        snprintf(obj, sizeof obj,
                 "  <image width=\"96\" height=\"72\" spp=\"1\"/>\n"
                 "  <object name=\"m\"><model ids=\"box\"/><x><fixed value=\"%.4f\"/></x>"
                 "<scale><fixed value=\"0.25\"/></scale></object>\n", x);
        sp_frame *fp, *fl;
        pinhole_and_lens(c, r, obj, &fp, &fl);
        assert_true(fl->os_left > 0 && fl->width > fl->out_width);
        sp_object_annotation *a, *b;
        size_t na, nb;
        assert_int_equal(sp_frame_annotations(fp, &a, &na), SP_OK);
        assert_int_equal(sp_frame_annotations(fl, &b, &nb), SP_OK);
        assert_int_equal(na, 1);
        assert_int_equal(nb, 1);
        /* the same projection (the pinhole's) either way */
        assert_int_equal(a[0].projection_pixels, b[0].projection_pixels);
        if (a[0].pixels == 0 && b[0].pixels > 0) {
            found++;
            /* the picture's pixels: the warped instance pass */
            const float *inst = sp__frame_label_pass(fl, 0);
            uint64_t n = 0;
            uint32_t x0 = UINT32_MAX, x1 = 0, y0 = UINT32_MAX, y1 = 0;
            for (uint32_t y = 0; y < fl->out_height; y++)
                for (uint32_t xx = 0; xx < fl->out_width; xx++)
                    if ((uint32_t)inst[(size_t)y * fl->out_width + xx] == b[0].instance) {
                        n++;
                        x0 = xx < x0 ? xx : x0;
                        x1 = xx > x1 ? xx : x1;
                        y0 = y < y0 ? y : y0;
                        y1 = y > y1 ? y : y1;
                    }
            assert_int_equal(b[0].pixels, n);
            assert_int_equal(b[0].x, x0);
            assert_int_equal(b[0].y, y0);
            assert_int_equal(b[0].width, x1 - x0 + 1);
            assert_int_equal(b[0].height, y1 - y0 + 1);
            assert_int_equal(b[0].x, 0);   /* at the left edge of the picture */
            /* in the pinhole render: wholly outside its frame, and so
             * wholly truncated; through the lens partly shown */
            assert_true(a[0].projection_pixels > 0 && a[0].truncation == 1.0);
            assert_int_equal(a[0].kitti_occluded, 3);
            assert_true(b[0].truncation >= 0.0 && b[0].truncation < 1.0);
            assert_true(b[0].amodal_pixels >= b[0].pixels);
            assert_true(b[0].kitti_occluded != 3);
            /* its film pixels: in the overscan margin, left of the frame */
            const float *film;
            assert_int_equal(sp_frame_pass(fl, SP_PASS_INSTANCE, &film, NULL), SP_OK);
            uint64_t margin = 0, inside = 0;
            for (uint32_t y = 0; y < fl->height; y++)
                for (uint32_t xx = 0; xx < fl->width; xx++) {
                    if ((uint32_t)film[(size_t)y * fl->width + xx] != b[0].instance)
                        continue;
                    int in = xx >= fl->os_left && xx < fl->os_left + fl->out_width &&
                             y >= fl->os_top && y < fl->os_top + fl->out_height;
                    inside += in;
                    margin += !in;
                }
            assert_true(margin > 0);
            assert_int_equal(inside, 0);
            printf("box at x = %.3f m: %llu pixels in the overscan margin of the render, "
                   "%llu in the picture (box %u %u %u %u), truncation %.3f (pinhole %.3f)\n",
                   x, (unsigned long long)margin, (unsigned long long)b[0].pixels, b[0].x,
                   b[0].y, b[0].width, b[0].height, b[0].truncation, a[0].truncation);
        }
        sp_object_annotations_free(a);
        sp_object_annotations_free(b);
        sp_frame_free(fp);
        sp_frame_free(fl);
    }
    assert_true(found > 0);
    sp_renderer_free(r);
}

/* The display window of an overscanned render equals the render without
 * the lens, every pass (the same rays and sample numbers per pixel). */
static void test_film_does_not_depend_on_the_overscan(void **state)
{
    ctx *c = *state;
    sp_renderer *r = tu_renderer(c->db, 2);
    const char *body = "  <image width=\"80\" height=\"60\" spp=\"4\"/>\n" BOXES SUN;
    sp_frame *fa, *fb;
    pinhole_and_lens(c, r, body, &fa, &fb);
    assert_int_equal(fa->width, 80);
    assert_true(fb->width > 80 && fb->height > 60 && fb->os_left > 0 && fb->os_top > 0);
    for (int p = 0; p < SP_PASS_COUNT; p++) {
        const float *qa, *qb;
        int ch;
        assert_int_equal(sp_frame_pass(fa, (sp_pass)p, &qa, &ch), SP_OK);
        assert_int_equal(sp_frame_pass(fb, (sp_pass)p, &qb, NULL), SP_OK);
        for (uint32_t y = 0; y < 60; y++)
            assert_memory_equal(qa + (size_t)y * 80 * ch,
                                qb + (((size_t)y + fb->os_top) * fb->width + fb->os_left) * ch,
                                (size_t)80 * ch * sizeof(float));
    }
    sp_frame_free(fa);
    sp_frame_free(fb);
    sp_renderer_free(r);
}

/* What a frame allocated and what its estimate said (measure). */
typedef struct measured {
    long long peak;              /* the allocation peak, load to free */
    uint64_t estimate;           /* sp__frame_memory_estimate */
    uint32_t fw, fh, ow, oh;     /* the film (overscanned) and the picture */
    uint32_t counted;            /* the raw EXR's channels the estimate counts */
    int exr_channels;            /* the channels in the raw EXR's header */
    int objects;                 /* 1 when the raw EXR has ViewLayer.Objects.A */
} measured;

/* Load the frame of scene xml, render it, write its outputs and free it,
 * counting every allocation from before the load to after the free: the
 * peak against the frame's estimate, and the channels of the raw EXR
 * written.  The frame must be overscanned; composite: it has a
 * <background>. */
static measured measure(ctx *c, const char *xml, int composite, const char *what)
{
    char *out = tu_mkdtemp();
    sp_renderer *r = tu_renderer(c->db, 2);
    measured m;
    long long before = atomic_load(&heap_now);
    atomic_store(&heap_peak, before);
    sp_frame *f = tu_load(c, r, xml);
    assert_true((f->composite != NULL) == (composite != 0));
    assert_true(f->width > f->out_width && f->height > f->out_height);   /* the lens's overscan */
    m.estimate = sp__frame_memory_estimate(&f->desc, f->width, f->height, f->out_width,
                                           f->out_height);
    assert_int_equal(sp_frame_render(f, 0, NULL, NULL), SP_OK);
    sp_diagnostics_clear(c->diag);
    assert_int_equal(sp_frame_write(f, out, c->diag), SP_OK);
    m.fw = f->width, m.fh = f->height, m.ow = f->out_width, m.oh = f->out_height;
    m.counted = sp__frame_exr_channel_count(&f->desc);
    sp_frame_free(f);
    m.peak = atomic_load(&heap_peak) - before;
    char *raw = raw_exr(out);
    m.objects = 0;
    m.exr_channels = exr_channel_count(raw, "ViewLayer.Objects.A", &m.objects);
    free(raw);
    printf("%s %ux%u rendered %ux%u: peak allocations %.2f MiB, estimate %.2f MiB (%.2f of it); "
           "raw EXR %d channels (%u counted), ViewLayer.Objects %s\n", what, m.ow, m.oh, m.fw,
           m.fh, m.peak / 1048576.0, m.estimate / 1048576.0, (double)m.peak / (double)m.estimate,
           m.exr_channels, m.counted, m.objects ? "present" : "absent");
    sp_renderer_free(r);
    tu_rmtree(out);
    free(out);
    return m;
}

/* The estimate of a frame with every buffer-hungry effect and an overscan
 * against the peak of what is allocated while it is loaded, rendered,
 * processed, written and freed. */
static void test_memory_estimate_covers_the_allocations(void **state)
{
    ctx *c = *state;
    const char *scenario =
        HEAD
        "  <image width=\"240\" height=\"180\" spp=\"2\"/>\n"
        BOXES SUN
        "  <post name=\"lens\" type=\"distortion\" model=\"brown\">"
        "<k1><fixed value=\"-0.3\"/></k1><k2><fixed value=\"0.02\"/></k2></post>\n"
        "  <post name=\"ca\" type=\"chromatic-aberration\"><red-scale><fixed value=\"0.99\"/>"
        "</red-scale><blue-scale><fixed value=\"1.01\"/></blue-scale></post>\n"
        "  <post name=\"dof\" type=\"defocus\"><radius><fixed value=\"3\"/></radius></post>\n"
        "  <post name=\"mb\" type=\"motion-blur\"><length><fixed value=\"7\"/></length></post>\n"
        "  <post name=\"soft\" type=\"blur\"><sigma><fixed value=\"1.2\"/></sigma></post>\n"
        "  <post name=\"lca\" type=\"longitudinal-ca\"/>\n"
        "  <post name=\"sensor\" type=\"noise\"/>\n"
        "  <post name=\"raw\" type=\"bayer\"/>\n"
        "  <post name=\"curve\" type=\"tone\"/>\n"
        "</scenario>\n";
    char *xml = scene_of(c, scenario);
    measured m = measure(c, xml, 0, "picture");
    long long film_only = (long long)m.fw * m.fh * (4 * 8 + 17 * 4);   /* sums and passes */
    assert_true(m.peak > film_only);          /* the counting sees the buffers */
    assert_true((uint64_t)m.peak <= m.estimate);
    assert_int_equal(m.exr_channels, (int)m.counted);   /* the writer's block */
    free(xml);
}

/* The same for a composite frame (docs/compositing.md): a photo, its depth
 * map and colour matching, its barrel lens giving the film an overscan. */
static void test_memory_estimate_covers_a_composite(void **state)
{
    ctx *c = *state;
    const uint32_t W = 240, H = 180;
    const char *scenario =
        HEAD
        "  <image width=\"240\" height=\"180\" spp=\"2\"/>\n"
        "  <ground mode=\"catcher\" size=\"20\"/>\n"
        BOX_A SUN
        "</scenario>\n";
    char *xml = scene_of(c, scenario);
    /* the photo and its depth map, written into the database folder */
    float *px = malloc((size_t)W * H * 3 * sizeof *px);
    assert_non_null(px);
    for (size_t i = 0; i < (size_t)W * H * 3; i++)
        px[i] = (float)(i % 7) / 7.0f;
    char *photo = sp__asprintf("%s/photo.png", c->dir), *depth = sp__asprintf("%s/depth.png",
                                                                              c->dir);
    char *err = NULL;
    assert_int_equal(sp__png_write(photo, px, (int)W, (int)H, 3, 8, 1, &err), SP_OK);
    assert_int_equal(sp__png_write(depth, px, (int)W, (int)H, 1, 8, 0, &err), SP_OK);
    free(px);
    const char *ground = strstr(xml, "<ground ");
    assert_non_null(ground);
    const char *end = strstr(ground, "/>") + 2;
    char *scene = sp__asprintf("%.*s\n  <background id=\"photo\" image=\"photo.png\" width=\"240\" "
                               "height=\"180\" depth=\"depth.png\" depth_scale=\"20\" "
                               "distortion=\"-0.3 0.02 0 0 0\" colour_match=\"statistics\"/>%s",
                               (int)(end - xml), xml, end);
    measured m = measure(c, scene, 1, "composite");
    assert_true(m.peak > (long long)m.fw * m.fh * (4 * 8 + 17 * 4));
    assert_true((uint64_t)m.peak <= m.estimate);
    /* the raw EXR carries the objects over the transparent film (what
     * `post` composites again from), and the estimate's writer block counts
     * every channel it has */
    assert_int_equal(m.objects, 1);
    assert_int_equal(m.exr_channels, (int)m.counted);
    free(scene);
    free(photo);
    free(depth);
    free(err);
    free(xml);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_object_in_the_margin_is_labelled),
        cmocka_unit_test(test_film_does_not_depend_on_the_overscan),
        cmocka_unit_test(test_memory_estimate_covers_the_allocations),
        cmocka_unit_test(test_memory_estimate_covers_a_composite),
    };
    return cmocka_run_group_tests(tests, setup, tu_ctx_close);
}
