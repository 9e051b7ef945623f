/*
 * test_bgcache.c - a background's files through the renderer's resource
 * cache (docs/renderer.md#resource-cache, docs/compositing.md): the photo,
 * its depth map and its labels (COCO or KITTI) are loaded once while the
 * cache holds them, so `<order by="background">` makes the frames of one
 * photo load it once.
 *
 * A database with two backgrounds (48 x 32 photos written here, each with
 * a depth map whose left half is a real wall in front of the objects, a
 * sun; 'a' with COCO labels (a polygon and a box), 'b' with KITTI labels)
 * and a scenario of 8 frames over both, colour matching on, ordered by
 * background.  Checked, with the cache statistics of the public API
 * (sp_renderer_cache_stats) as the oracle:
 *   - in the scenario's order, every file is loaded exactly once (loads:
 *     the cube plus three files per photo; bytes_read: the files' sizes;
 *     hits: every other request);
 *   - a cache that holds one photo's files but not two: the scenario's order
 *     still loads each photo once, the frames interleaved photo by photo
 *     load it again at every change of photo;
 *   - a budget too small for anything (1 byte): every frame loads its files;
 *   - the outputs (every file sp_frame_write_as writes) are byte-identical
 *     in all these runs, with 1 and 2 threads: frames never modify what the
 *     cache shares;
 *   - two frames on one photo alive at once share its pinned entries, and
 *     each keeps its own photo-label occlusion;
 *   - a photo changed on disk (a new modification time) is loaded again.
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "io/image_io.h"
#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "testutil.h"

#define W 48
#define H 32
#define FRAMES 8

static char *dir;
static sp_database *db;
static sp_sampler *sampler;
static sp_scenario *scenario;
static uint64_t order[FRAMES];
static int photo_of[FRAMES];   /* by scene index: 0 'a', 1 'b' */

static const char *const BG_FILES[] = {"photos/a.png", "photos/a_depth.exr",
                                       "labels/instances.json", "photos/b.png",
                                       "photos/b_depth.exr", "labels/b.txt"};

static void photo(const char *rel, int variant)
{
    float *px = malloc((size_t)W * H * 3 * sizeof *px);
    assert_non_null(px);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            float *p = &px[3 * ((size_t)y * W + x)];
            p[0] = variant == 1 ? 0.2f + 0.5f * x / W : 0.6f - 0.4f * y / H;
            p[1] = variant == 1 ? 0.3f + 0.4f * y / H : 0.25f + 0.3f * x / W;
            p[2] = variant == 2 ? 0.9f : 0.15f + 0.2f * ((x + y) % 7) / 7.0f;
        }
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, rel);
    char *err = NULL;
    assert_int_equal(sp__png_write(path, px, W, H, 3, 8, 1, &err), SP_OK);
    free(err);
    free(px);
}

/* A depth map in file units (the background's scale is 0.5 m per unit):
 * a wall 4 m away over the left half, 100 m elsewhere. */
static void depth(const char *rel)
{
    float *px = malloc((size_t)W * H * 3 * sizeof *px);
    assert_non_null(px);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            for (int k = 0; k < 3; k++)
                px[3 * ((size_t)y * W + x) + (size_t)k] = x < W / 2 ? 8.0f : 200.0f;
    tu_put_exr(dir, rel, W, H, px);
    free(px);
}

#define BG(ID, LABELS)                                                                     \
    "<background id=\"" ID "\" image=\"photos/" ID ".png\" width=\"48\" height=\"32\">\n"  \
    "  <camera convention=\"opencv\" fx=\"40\" fy=\"40\" cx=\"23.5\" cy=\"15.5\"/>\n"      \
    "  <ground height=\"1.5\" pitch=\"10\"/>\n"                                           \
    "  <depth file=\"photos/" ID "_depth.exr\" scale=\"0.5\"/>\n"                         \
    "  <lighting sun=\"1 -3 4\" strength=\"3\"/>\n" LABELS "</background>\n"

static const char COCO[] =
    "{\"images\": [{\"id\": 1, \"file_name\": \"a.png\", \"width\": 48, \"height\": 32},\n"
    "             {\"id\": 2, \"file_name\": \"b.png\", \"width\": 48, \"height\": 32}],\n"
    " \"categories\": [{\"id\": 3, \"name\": \"car\"}, {\"id\": 4, \"name\": \"tree\"}],\n"
    " \"annotations\": [\n"
    "  {\"id\": 10, \"image_id\": 1, \"category_id\": 3, \"bbox\": [14, 14, 20, 12],\n"
    "   \"area\": 240, \"iscrowd\": 0, \"segmentation\": [[14, 14, 34, 14, 34, 26, 14, 26]]},\n"
    "  {\"id\": 11, \"image_id\": 1, \"category_id\": 3, \"bbox\": [2, 3, 6, 5], \"area\": 30},\n"
    "  {\"id\": 12, \"image_id\": 1, \"category_id\": 4, \"bbox\": [40, 2, 6, 20],\n"
    "   \"area\": 120},\n"
    "  {\"id\": 13, \"image_id\": 2, \"category_id\": 3, \"bbox\": [0, 0, 2, 2], \"area\": 4}\n"
    " ]}\n";

static const char SCENARIO[] =
    "<scenario format=\"1\" name=\"bgcache\">\n"
    "  <sampling samples=\"8\" seed=\"5\"/>\n"
    "  <image spp=\"4\" max_bounces=\"2\"/>\n"
    "  <background ids=\"a b\" colour_match=\"statistics\"/>\n"
    "  <order by=\"background\"/>\n"
    "  <object name=\"box\"><model ids=\"box\"/>\n"
    "    <x><uniform min=\"-0.6\" max=\"0.6\"/></x><y><uniform min=\"6\" max=\"7\"/></y>\n"
    "    <z><fixed value=\"0.5\"/></z><yaw><uniform min=\"0\" max=\"90\"/></yaw></object>\n"
    "</scenario>\n";

static int setup(void **state)
{
    (void)state;
    dir = tu_mkdtemp();
    if (!dir)
        return -1;
    tu_put(dir, "database.xml",
           "<database format=\"1\" name=\"bgcache\">\n  <class name=\"car\" id=\"1\"/>\n"
           "  <class name=\"box\" id=\"2\"/>\n</database>\n");
    tu_put(dir, "materials/red.xml",
           "<material id=\"red\" kind=\"universal\" tags=\"red\"><base_color value=\"0.7 0.2 0.1\"/>"
           "<roughness value=\"0.5\"/></material>\n");
    tu_put(dir, "models/box.xml", "<model id=\"box\" class=\"box\"><primitive shape=\"cube\" "
                                  "size=\"1\"/><slot name=\"surface\" material=\"red\"/></model>\n");
    tu_put(dir, "labels/instances.json", COCO);
    tu_put(dir, "labels/b.txt",
           "Car 0.00 0 -1.57 2.00 20.00 12.00 30.00 1.50 1.60 3.90 -4.00 1.60 12.00 -1.50\n");
    tu_put(dir, "backgrounds/a.xml",
           BG("a", "  <labels coco=\"labels/instances.json\" image=\"a.png\"/>\n"));
    tu_put(dir, "backgrounds/b.xml", BG("b", "  <labels kitti=\"labels/b.txt\"/>\n"));
    char photos[4200];
    snprintf(photos, sizeof photos, "%s/photos", dir);
    mkdir(photos, 0755);
    photo("photos/a.png", 1);
    photo("photos/b.png", 0);
    depth("photos/a_depth.exr");
    depth("photos/b_depth.exr");
    tu_put(dir, "scenario.xml", SCENARIO);
    db = tu_open_db(dir);
    sp_diagnostics *d = NULL;
    sp_diagnostics_new(&d);
    char path[4200];
    snprintf(path, sizeof path, "%s/scenario.xml", dir);
    if (sp_scenario_load(path, d, &scenario) != SP_OK ||
        sp_sampler_new(scenario, db, NULL, d, &sampler) != SP_OK) {
        sp_diagnostics_print(d, stderr);
        sp_diagnostics_free(d);
        return -1;
    }
    sp_diagnostics_free(d);
    if (sp_sampler_count(sampler) != FRAMES || sp_sampler_order(sampler, order) != SP_OK)
        return -1;
    for (uint64_t i = 0; i < FRAMES; i++) {
        sp_scene *scene = NULL;
        double pos = -1;
        if (sp_sampler_resolve(sampler, i, &scene) != SP_OK ||
            sp_scene_param(scene, "background", &pos, NULL) != SP_OK)
            return -1;
        photo_of[i] = (int)pos;
        sp_scene_free(scene);
    }
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    sp_sampler_free(sampler);
    sp_scenario_free(scenario);
    sp_database_free(db);
    tu_rmtree(dir);
    free(dir);
    return 0;
}

static char *scene_xml(uint64_t index)
{
    sp_scene *scene = NULL;
    assert_int_equal(sp_sampler_resolve(sampler, index, &scene), SP_OK);
    const char *xml;
    size_t len;
    assert_int_equal(sp_scene_xml(scene, &xml, &len), SP_OK);
    char *copy = malloc(len + 1);
    assert_non_null(copy);
    memcpy(copy, xml, len);
    copy[len] = '\0';
    sp_scene_free(scene);
    return copy;
}

static sp_frame *load(sp_renderer *r, uint64_t index)
{
    char *xml = scene_xml(index);
    sp_diagnostics *d = NULL;
    sp_diagnostics_new(&d);
    sp_frame *f = NULL;
    sp_status st = sp_frame_load_memory(r, xml, strlen(xml), "scene.xml", d, &f);
    if (st != SP_OK)
        sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    sp_diagnostics_free(d);
    free(xml);
    return f;
}

static void write_frame(const sp_frame *f, const char *out, uint64_t index)
{
    char name[32];
    snprintf(name, sizeof name, "f%llu", (unsigned long long)index);
    sp_diagnostics *d = NULL;
    sp_diagnostics_new(&d);
    sp_status st = sp_frame_write_as(f, out, name, d);
    if (st != SP_OK)
        sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    sp_diagnostics_free(d);
}

/* Render the frames of seq (scene indices) one after another, each freed
 * before the next is loaded, into dir/out; the renderer's statistics. */
static void run(const char *out, const uint64_t *seq, size_t n, uint64_t budget,
                uint32_t threads, sp_cache_stats *cs)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, out);
    assert_int_equal(mkdir(path, 0755), 0);
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    opt.threads = threads;
    opt.cache_bytes = budget;
    sp_renderer *r = NULL;
    assert_int_equal(sp_renderer_new(db, &opt, &r), SP_OK);
    for (size_t k = 0; k < n; k++) {
        sp_frame *f = load(r, seq[k]);
        assert_int_equal(sp_frame_render(f, 0, NULL, NULL), SP_OK);
        write_frame(f, path, seq[k]);
        sp_frame_free(f);
    }
    sp_renderer_cache_stats(r, cs);
    sp_renderer_free(r);
}

/* Every file of dir/a is in dir/b with the same bytes, and the other way. */
static void same_outputs(const char *a, const char *b)
{
    char cmd[9000];
    snprintf(cmd, sizeof cmd, "diff -r '%s/%s' '%s/%s'", dir, a, dir, b);
    char *out = NULL;
    int rc = tu_run(cmd, &out);
    if (rc != 0)
        fprintf(stderr, "%s:\n%s\n", cmd, out ? out : "");
    free(out);
    assert_int_equal(rc, 0);
}

static uint64_t file_bytes(const char *rel)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, rel);
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    return (uint64_t)sb.st_size;
}

/* Frames at which the photo differs from the previous frame's (the first
 * included): with a cache of one photo's files, the loads of photos. */
static unsigned photo_changes(const uint64_t *seq, size_t n)
{
    unsigned c = 0;
    for (size_t k = 0; k < n; k++)
        c += k == 0 || photo_of[seq[k]] != photo_of[seq[k - 1]];
    return c;
}

/* The memory the cache holds after one frame of photo p (the cube and the
 * photo's three files). */
static uint64_t held_after_one(int p)
{
    size_t i = 0;
    while (photo_of[i] != p)
        i++;
    sp_renderer *r = NULL;
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    assert_int_equal(sp_renderer_new(db, &opt, &r), SP_OK);
    sp_frame *f = load(r, i);
    sp_frame_free(f);
    sp_cache_stats cs;
    sp_renderer_cache_stats(r, &cs);
    assert_int_equal(cs.loads, 4);
    sp_renderer_free(r);
    return cs.bytes_held;
}

static void order_loads_once(void **state)
{
    (void)state;
    /* the scenario's order groups the photos: two runs */
    assert_int_equal(photo_changes(order, FRAMES), 2);
    int seen[2] = {0, 0};
    for (int i = 0; i < FRAMES; i++)
        seen[photo_of[i]]++;
    assert_true(seen[0] >= 2 && seen[1] >= 2);
    uint64_t files = 0;
    for (size_t i = 0; i < sizeof BG_FILES / sizeof *BG_FILES; i++)
        files += file_bytes(BG_FILES[i]);

    /* the default cache, 1 thread: each file once (the cube is a primitive,
     * built once, nothing read); every other request a hit */
    sp_cache_stats cs;
    run("ordered", order, FRAMES, 0, 1, &cs);
    assert_int_equal(cs.loads, 1 + 3 * 2);
    assert_int_equal(cs.bytes_read, files);
    assert_int_equal(cs.hits, 4 * FRAMES - cs.loads);
    assert_int_equal(cs.evictions, 0);

    /* frames interleaved photo by photo: the default cache holds both */
    uint64_t inter[FRAMES];
    size_t n = 0, ia = 0, ib = 0;
    while (n < FRAMES) {
        while (ia < FRAMES && photo_of[order[ia]] != 0)
            ia++;
        if (ia < FRAMES)
            inter[n++] = order[ia++];
        while (ib < FRAMES && photo_of[order[ib]] != 1)
            ib++;
        if (ib < FRAMES && n < FRAMES)
            inter[n++] = order[ib++];
    }
    unsigned changes = photo_changes(inter, FRAMES);
    assert_true(changes >= 4);
    run("interleaved", inter, FRAMES, 0, 2, &cs);
    assert_int_equal(cs.loads, 7);
    assert_int_equal(cs.bytes_read, files);
    same_outputs("ordered", "interleaved");

    /* a cache of one photo's files (and the cube) but not of two */
    uint64_t ha = held_after_one(0), hb = held_after_one(1);
    uint64_t one = ha > hb ? ha : hb;
    run("ordered_one", order, FRAMES, one, 2, &cs);
    assert_int_equal(cs.loads, 7);
    assert_int_equal(cs.bytes_read, files);
    same_outputs("ordered", "ordered_one");
    run("interleaved_one", inter, FRAMES, one, 1, &cs);
    assert_int_equal(cs.loads, 1 + 3 * changes);
    assert_true(cs.bytes_read > files);
    same_outputs("ordered", "interleaved_one");

    /* a budget too small for anything: every frame loads its four */
    run("ordered_none", order, FRAMES, 1, 2, &cs);
    assert_int_equal(cs.loads, 4 * FRAMES);
    assert_int_equal(cs.hits, 0);
    assert_int_equal(cs.bytes_held, 0);
    same_outputs("ordered", "ordered_none");
}

/* Two frames of one photo alive at once (a budget of 1 byte: only the pins
 * keep the entries): the second is served from the first's pinned entries;
 * each frame's photo labels (which COCO objects its box hides) are its own
 * although the objects are shared. */
static void frames_share_pins(void **state)
{
    (void)state;
    size_t i0 = 0, i1;
    while (photo_of[order[i0]] != 0)
        i0++;
    i1 = i0 + 1;
    assert_true(i1 < FRAMES && photo_of[order[i1]] == 0);
    uint64_t a = order[i0], b = order[i1];
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    opt.cache_bytes = 1;
    opt.threads = 2;
    sp_renderer *r = NULL;
    assert_int_equal(sp_renderer_new(db, &opt, &r), SP_OK);
    sp_frame *fa = load(r, a), *fb = load(r, b);
    sp_cache_stats cs;
    sp_renderer_cache_stats(r, &cs);
    assert_int_equal(cs.loads, 4);
    assert_int_equal(cs.hits, 4);
    assert_int_equal(sp_frame_render(fa, 0, NULL, NULL), SP_OK);
    assert_int_equal(sp_frame_render(fb, 0, NULL, NULL), SP_OK);
    /* a's labels (its composite, with the photo objects' occlusion) first,
     * then b's written, then a's: a must not see b's occlusion */
    sp_object_annotation *ann = NULL;
    size_t na = 0;
    assert_int_equal(sp_frame_annotations(fa, &ann, &na), SP_OK);
    free(ann);
    char path[4200];
    snprintf(path, sizeof path, "%s/shared", dir);
    assert_int_equal(mkdir(path, 0755), 0);
    write_frame(fb, path, b);
    sp_frame_free(fb);   /* a still holds the pins: nothing is evicted */
    sp_renderer_cache_stats(r, &cs);
    assert_int_equal(cs.evictions, 0);
    write_frame(fa, path, a);
    sp_frame_free(fa);
    sp_renderer_cache_stats(r, &cs);
    assert_int_equal(cs.bytes_held, 0);
    sp_renderer_free(r);
    /* the same files as when each frame ran alone */
    for (int k = 0; k < 2; k++) {
        uint64_t idx = k ? b : a;
        const char *suffix[] = {".json", ".png", "_composite.exr", "_kitti.txt"};
        for (size_t s = 0; s < sizeof suffix / sizeof *suffix; s++) {
            char p1[4300], p2[4300];
            snprintf(p1, sizeof p1, "%s/shared/f%llu%s", dir, (unsigned long long)idx,
                     suffix[s]);
            snprintf(p2, sizeof p2, "%s/ordered/f%llu%s", dir, (unsigned long long)idx,
                     suffix[s]);
            size_t l1 = 0, l2 = 0;
            char *t1 = tu_read(p1, &l1), *t2 = tu_read(p2, &l2);
            assert_non_null(t1);
            assert_non_null(t2);
            assert_true(l1 == l2 && memcmp(t1, t2, l1) == 0);
            free(t1);
            free(t2);
        }
    }
}

/* A photo changed on disk is another resource: a renderer that has it
 * loads it again, and the frame shows the new pixels. */
static void changed_file_reloaded(void **state)
{
    (void)state;
    size_t i = 0;
    while (photo_of[order[i]] != 1)
        i++;
    uint64_t idx = order[i];
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    sp_renderer *r = NULL;
    assert_int_equal(sp_renderer_new(db, &opt, &r), SP_OK);
    sp_frame *f = load(r, idx);
    sp_frame_free(f);
    f = load(r, idx);
    sp_frame_free(f);
    sp_cache_stats cs;
    sp_renderer_cache_stats(r, &cs);
    assert_int_equal(cs.loads, 4);
    /* the new photo: other pixels, a later modification time */
    photo("photos/b.png", 2);
    char path[4200];
    snprintf(path, sizeof path, "%s/photos/b.png", dir);
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    struct timespec times[2] = {sb.st_atim, sb.st_mtim};
    times[1].tv_sec += 10;
    assert_int_equal(utimensat(AT_FDCWD, path, times, 0), 0);
    f = load(r, idx);
    assert_int_equal(sp_frame_render(f, 0, NULL, NULL), SP_OK);
    snprintf(path, sizeof path, "%s/changed", dir);
    assert_int_equal(mkdir(path, 0755), 0);
    write_frame(f, path, idx);
    sp_frame_free(f);
    sp_renderer_cache_stats(r, &cs);
    assert_int_equal(cs.loads, 5);   /* the photo again; depth and labels are the same */
    sp_renderer_free(r);
    char p1[4300], p2[4300];
    snprintf(p1, sizeof p1, "%s/changed/f%llu.png", dir, (unsigned long long)idx);
    snprintf(p2, sizeof p2, "%s/ordered/f%llu.png", dir, (unsigned long long)idx);
    size_t l1 = 0, l2 = 0;
    char *t1 = tu_read(p1, &l1), *t2 = tu_read(p2, &l2);
    assert_non_null(t1);
    assert_non_null(t2);
    assert_false(l1 == l2 && memcmp(t1, t2, l1) == 0);
    free(t1);
    free(t2);
    photo("photos/b.png", 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(order_loads_once),
        cmocka_unit_test(frames_share_pins),
        cmocka_unit_test(changed_file_reloaded),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
