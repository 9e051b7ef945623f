/*
 * test_bgscene.c - the scenario <background> and placement on a photo's
 * real geometry (docs/format-scenario.md#background,
 * #place-on-real-geometry), on a copy of the bundled materials_db with four
 * backgrounds built here:
 *   road_a, road_b (pool train), road_c (pool test): 1242 x 375 KITTI
 *     cameras (the published P2 intrinsics) 1.65 m above a level ground,
 *     with lanes marked in pixels; road_a lit by a sun, road_b by the
 *     environment 'city', road_b with an occupancy map whose right half is
 *     not free;
 *   road_fold (pool val): road_a's camera through a lens that folds, with
 *     a lane ending just inside what the lens records and one beyond it;
 *   room: a 320 x 240 RGB-D photo of a room (camera 1.5 m up, pitched down
 *     20 degrees) whose depth map is computed analytically here: a floor
 *     z = 0, a back wall y = 5, a side wall x = -2 and a table top z = 0.75.
 * Checked: the background follows its coordinate; splits through pools keep
 * train and test photos apart; restart and order by background; the scene's
 * camera reproduces the photo's K and pose (a ground point of a trajectory
 * projects back onto its pixel within 1e-6 px through sp_camera_*); lighting
 * from the background; objects placed along a lane stand on the ground on
 * the lane with the lane's heading; objects on the depth map's planes touch
 * them within 1 cm (standing on horizontal planes, hanging on vertical
 * ones); the occupancy map is respected over many samples (an independent
 * grid of footprint points); objects stay inside the photo; byte-identical
 * scenes; a variant changing only the background keeps every coordinate;
 * the scene validates against scene.rng; bad input is refused with
 * file:line, and `synthpipe sample` exits 2 writing nothing.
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

#include "dataset/sampler_internal.h"
#include "dataset/sampler_place.h"
#include "io/exr.h"
#include "io/image_io.h"
#include "synthpipe/camera.h"
#include "synthpipe/database.h"
#include "synthpipe/images.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "synthpipe/trajectory.h"
#include "testutil.h"

#define RW 1242
#define RH 375
#define MW 320
#define MH 240

static char *dir;          /* the database copy */
static sp_database *db;

static char *path_in(const char *rel)
{
    size_t n = strlen(dir) + strlen(rel) + 2;
    char *p = malloc(n);
    snprintf(p, n, "%s/%s", dir, rel);
    return p;
}

static void gray_png(const char *rel, int w, int h, int right_half_black)
{
    float *px = malloc((size_t)w * h * sizeof *px);
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++)
            px[j * w + i] = right_half_black && i >= w / 2 ? 0.0f : 1.0f;
    char *p = path_in(rel);
    assert_int_equal(sp__png_write(p, px, w, h, 1, 8, 0, NULL), SP_OK);
    free(p);
    free(px);
}

/* The room of the RGB-D background: the nearest surface along each pixel's
 * ray (test_planes.c's room without noise). */
typedef struct wall {
    double n[3], d;
} wall;
static const wall room[4] = {
    {{0, 0, 1}, 0}, {{0, -1, 0}, 5}, {{1, 0, 0}, 2}, {{0, 0, 1}, -0.75}};
static sp_intrinsics room_k = {250, 250, 160, 120, 0};
static double room_pose[16];

static int room_inside(int s, const double p[3])
{
    return s == 3 ? fabs(p[0]) <= 0.6 && p[1] >= 2 && p[1] <= 3
           : s == 0 ? p[0] >= -2 && p[1] <= 5
           : s == 1 ? p[0] >= -2 && p[2] >= 0
                    : p[1] <= 5 && p[2] >= 0;
}

/* A pixel of a photo taken through the Brown-Conrady lens d (k1 k2 p1 p2
 * k3) of camera k, back into the pinhole image, by OpenCV's fixed-point
 * iteration of cv::undistortPoints (an independent method: post/lens.c uses
 * Newton's method); converged to 1e-14 for the mild lenses here. */
static void lens_unpixel(const sp_intrinsics *k, const double *d, double px[2])
{
    double xd = (px[0] - k->cx) / k->fx, yd = (px[1] - k->cy) / k->fy;
    double x = xd, y = yd;
    for (int it = 0; it < 200; it++) {
        double r2 = x * x + y * y, rad = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
        double dx = 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
        double dy = d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
        x = (xd - dx) / rad;
        y = (yd - dy) / rad;
    }
    px[0] = k->fx * x + k->cx;
    px[1] = k->fy * y + k->cy;
}

/* The room's depth map as the photo records it: through the lens d (NULL:
 * a pinhole), each pixel the depth along the view axis of its ray. */
static void room_depth(const char *rel, const double *lens)
{
    float *depth = malloc(MW * MH * sizeof *depth);
    const double *m = room_pose;
    for (int j = 0; j < MH; j++)
        for (int i = 0; i < MW; i++) {
            double px[2] = {i + 0.5, j + 0.5}, dc[3], d[3], o[3] = {m[3], m[7], m[11]};
            if (lens)
                lens_unpixel(&room_k, lens, px);
            sp_camera_ray(&room_k, px, dc);
            for (int r = 0; r < 3; r++)
                d[r] = m[4 * r] * dc[0] + m[4 * r + 1] * dc[1] + m[4 * r + 2] * dc[2];
            double best = INFINITY;
            for (int s = 0; s < 4; s++) {
                const wall *t = &room[s];
                double nd = t->n[0] * d[0] + t->n[1] * d[1] + t->n[2] * d[2];
                if (fabs(nd) < 1e-12)
                    continue;
                double tt = -(t->n[0] * o[0] + t->n[1] * o[1] + t->n[2] * o[2] + t->d) / nd;
                double p[3] = {o[0] + tt * d[0], o[1] + tt * d[1], o[2] + tt * d[2]};
                if (tt > 0 && room_inside(s, p) && tt < best)
                    best = tt;
            }
            depth[j * MW + i] = isfinite(best) ? (float)(best * -dc[2]) : 0.0f;
        }
    sp__exr_channel ch = {"Y", SP__EXR_FLOAT, depth, sizeof(float), MW * sizeof(float)};
    char *p = path_in(rel);
    char *why = NULL;
    sp_status st = sp__exr_write(p, MW, MH, &ch, 1, NULL, &why);
    if (why)
        fprintf(stderr, "%s\n", why);
    assert_int_equal(st, SP_OK);
    free(p);
    free(depth);
}

static const char *KITTI_K =
    "  <camera convention=\"opencv\" fx=\"721.5377\" fy=\"721.5377\" cx=\"609.5593\" "
    "cy=\"172.854\"/>\n  <ground height=\"1.65\"/>\n";

static void background(const char *id, const char *pool, const char *extra)
{
    char rel[256], text[4096];
    snprintf(rel, sizeof rel, "backgrounds/%s.xml", id);
    snprintf(text, sizeof text,
             "<?xml version=\"1.0\"?>\n<background id=\"%s\" image=\"photos/%s.png\" "
             "width=\"1242\" height=\"375\" tags=\"street\" pool=\"%s\">\n%s%s</background>\n",
             id, id, pool, KITTI_K, extra);
    tu_put(dir, rel, text);
    snprintf(rel, sizeof rel, "photos/%s.png", id);
    gray_png(rel, RW, RH, 0);
}

static int setup(void **state)
{
    (void)state;
    char *src = tu_src("materials_db");
    char *tmp = tu_mkdtemp();
    if (!tmp)
        return -1;
    size_t n = strlen(tmp) + 8;
    dir = malloc(n);
    snprintf(dir, n, "%s/db", tmp);
    free(tmp);
    if (tu_copytree(src, dir) != 0)
        return -1;
    free(src);
    char *photos = path_in("photos");
    mkdir(photos, 0755);
    free(photos);
    background("road_a", "train",
               "  <trajectory name=\"lane\" points=\"700 375 640 190\"/>\n"
               "  <trajectory name=\"kerb\" points=\"200 375 420 240 560 190\"/>\n"
               "  <lighting sun=\"0.3 -0.5 0.8\" strength=\"3\"/>\n"
               "  <distortion k1=\"-0.1\" k2=\"0.01\"/>\n");
    background("road_b", "train",
               "  <occupancy file=\"photos/road_b_free.png\"/>\n"
               "  <trajectory name=\"lane\" points=\"650 375 625 200\"/>\n"
               "  <lighting environment=\"city\" rotation=\"30\"/>\n");
    gray_png("photos/road_b_free.png", RW, RH, 1);
    background("road_c", "test", "  <trajectory name=\"lane\" points=\"600 375 615 195\"/>\n");
    background("road_high", "val",
               "  <trajectory name=\"lane\" points=\"600 375 610 150\"/>\n");
    /* a lens that folds (k1 = -0.5: r_d = r - r^3 / 2 turns back at
     * r = sqrt(2/3), where r_d = 0.5443): 'near' ends at r_d = 0.54, just
     * inside what the lens records; 'wide' at r_d = 0.56, beyond it */
    tu_put(dir, "backgrounds/road_fold.xml",
           "<?xml version=\"1.0\"?>\n<background id=\"road_fold\" image=\"photos/road_a.png\" "
           "width=\"1242\" height=\"375\" tags=\"folded\" pool=\"val\">\n"
           "  <camera convention=\"opencv\" fx=\"721.5377\" fy=\"721.5377\" cx=\"609.5593\" "
           "cy=\"172.854\"/>\n  <ground height=\"1.65\"/>\n"
           "  <distortion k1=\"-0.5\"/>\n"
           "  <trajectory name=\"near\" points=\"640 200 955.4 353.7\"/>\n"
           "  <trajectory name=\"wide\" points=\"640 200 971.6 353.7\"/>\n"
           "</background>\n");
    if (sp_camera_ground_pose(1.5, 20, 0, room_pose) != SP_OK)
        return -1;
    tu_put(dir, "backgrounds/room.xml",
        "<?xml version=\"1.0\"?>\n<background id=\"room\" image=\"photos/room.png\" width=\"320\" "
        "height=\"240\" tags=\"indoor\" pool=\"train\">\n"
        "  <camera convention=\"synthpipe\" fx=\"250\" fy=\"250\" cx=\"160\" cy=\"120\"/>\n"
        "  <ground height=\"1.5\" pitch=\"20\"/>\n"
        "  <depth file=\"photos/room_depth.exr\"/>\n"
        "</background>\n");
    gray_png("photos/room.png", MW, MH, 0);
    room_depth("photos/room_depth.exr", NULL);
    /* the same room through a barrel lens: its depth map is the distorted
     * photo's (the planes are found through the lens) */
    static const double room_lens[5] = {-0.25, 0.05, 0, 0, 0};
    tu_put(dir, "backgrounds/room_lens.xml",
        "<?xml version=\"1.0\"?>\n<background id=\"room_lens\" image=\"photos/room.png\" "
        "width=\"320\" height=\"240\" tags=\"indoor\" pool=\"val\">\n"
        "  <camera convention=\"synthpipe\" fx=\"250\" fy=\"250\" cx=\"160\" cy=\"120\"/>\n"
        "  <ground height=\"1.5\" pitch=\"20\"/>\n"
        "  <depth file=\"photos/room_lens_depth.exr\"/>\n"
        "  <distortion k1=\"-0.25\" k2=\"0.05\"/>\n"
        "</background>\n");
    room_depth("photos/room_lens_depth.exr", room_lens);
    /* a second room whose depth map has another size */
    tu_put(dir, "backgrounds/room_bad.xml",
        "<?xml version=\"1.0\"?>\n<background id=\"room_bad\" image=\"photos/room.png\" "
        "width=\"320\" height=\"240\" tags=\"indoor\" pool=\"val\">\n"
        "  <camera convention=\"synthpipe\" fx=\"250\" fy=\"250\" cx=\"160\" cy=\"120\"/>\n"
        "  <ground height=\"1.5\" pitch=\"20\"/>\n"
        "  <depth file=\"photos/small_depth.png\"/>\n"
        "</background>\n");
    gray_png("photos/small_depth.png", 32, 24, 0);
    sp_diagnostics *d = NULL;
    sp_diagnostics_new(&d);
    sp_status st = sp_database_open(dir, d, &db);
    sp_diagnostics_print(d, stderr);
    sp_diagnostics_free(d);
    return st == SP_OK ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    sp_database_free(db);
    char *slash = strrchr(dir, '/');
    *slash = '\0';
    tu_rmtree(dir);
    free(dir);
    return 0;
}

/* A scenario written into the database folder's parent; owned path. */
static char *scenario_file(const char *name, const char *body)
{
    char rel[256];
    snprintf(rel, sizeof rel, "../%s.xml", name);
    size_t n = strlen(body) + 512;
    char *text = malloc(n);
    snprintf(text, n, "<?xml version=\"1.0\"?>\n<scenario format=\"1\" name=\"%s\">\n%s"
                      "</scenario>\n", name, body);
    tu_put(dir, rel, text);
    free(text);
    return path_in(rel);
}

/* Load scenario `name` (body: its elements); the status, *sc, the
 * problems in d. */
static sp_status load_into(const char *name, const char *body, sp_diagnostics *d,
                           sp_scenario **sc)
{
    char *p = scenario_file(name, body);
    *sc = NULL;
    sp_status st = sp_scenario_load(p, d, sc);
    free(p);
    return st;
}

static sp_scenario *load_ok(const char *name, const char *body)
{
    sp_diagnostics *d = NULL;
    sp_diagnostics_new(&d);
    sp_scenario *sc = NULL;
    sp_status st = load_into(name, body, d, &sc);
    sp_diagnostics_print(d, stderr);
    sp_diagnostics_free(d);
    assert_int_equal(st, SP_OK);
    return sc;
}

static sp_sampler *bind_ok(const sp_scenario *sc, const char *split, const char *variant)
{
    sp_diagnostics *d = NULL;
    sp_diagnostics_new(&d);
    sp_sampler_options o = SP_SAMPLER_OPTIONS_DEFAULT;
    o.split = split;
    o.variant = variant;
    o.read_map = sp_image_read_map;
    sp_sampler *s = NULL;
    sp_status st = sp_sampler_new(sc, db, &o, d, &s);
    sp_diagnostics_print(d, stderr);
    sp_diagnostics_free(d);
    assert_int_equal(st, SP_OK);
    return s;
}

/* Scenario `name` loaded (*sc) and bound for the whole sample set. */
static sp_sampler *sampled(const char *name, const char *body, sp_scenario **sc)
{
    *sc = load_ok(name, body);
    return bind_ok(*sc, NULL, NULL);
}

static void done(sp_sampler *s, sp_scenario *sc)
{
    sp_sampler_free(s);
    sp_scenario_free(sc);
}

/* The first "file:line: ..." problem of binding (or loading), owned. */
static char *problem(const char *name, const char *body, int at_load)
{
    sp_diagnostics *d = NULL;
    sp_diagnostics_new(&d);
    sp_scenario *sc = NULL;
    sp_status st = load_into(name, body, d, &sc);
    if (at_load) {
        assert_int_equal(st, SP_ERROR_INVALID_INPUT);
    } else {
        sp_diagnostics_print(d, stderr);
        assert_int_equal(st, SP_OK);
        sp_sampler_options o = SP_SAMPLER_OPTIONS_DEFAULT;
        o.read_map = sp_image_read_map;
        sp_sampler *s = NULL;
        assert_int_equal(sp_sampler_new(sc, db, &o, d, &s), SP_ERROR_INVALID_INPUT);
        assert_null(s);
    }
    assert_true(sp_diagnostics_count(d) > 0);
    char buf[2048];
    snprintf(buf, sizeof buf, "%s:%d: %s", sp_diagnostics_file(d, 0), sp_diagnostics_line(d, 0),
             sp_diagnostics_message(d, 0));
    fprintf(stderr, "  refused: %s\n", buf);
    sp_diagnostics_free(d);
    sp_scenario_free(sc);
    return strdup(buf);
}

/* problem() holds `want` (and `also`, when not NULL). */
static void expect_problem(const char *name, const char *body, int at_load, const char *want,
                           const char *also)
{
    char *m = problem(name, body, at_load);
    if (!strstr(m, want) || (also && !strstr(m, also)))
        fail_msg("%s: the problem is not '%s'%s%s", m, want, also ? " ... " : "",
                 also ? also : "");
    free(m);
}

/* The background a scene took: its id, and its position among the
 * candidates in *pos (when pos is not NULL). */
static const char *bg_of(const sp_scene *scene, double *pos)
{
    const char *id = NULL;
    assert_int_equal(sp_scene_param(scene, "background", pos, &id), SP_OK);
    return id;
}

static __attribute__((noinline)) const char *scene_xml(sp_scene *scene)
{
    const char *xml = NULL;
    assert_int_equal(sp_scene_xml(scene, &xml, NULL), SP_OK);
    return xml;
}

/* The number after ATTR=" in the first ELEM of xml. */
static double xml_attr(const char *xml, const char *elem, const char *attr)
{
    const char *e = strstr(xml, elem);
    assert_non_null(e);
    char key[64];
    snprintf(key, sizeof key, " %s=\"", attr);
    const char *a = strstr(e, key);
    assert_non_null(a);
    return strtod(a + strlen(key), NULL);
}

static __attribute__((noinline)) void xml_numbers(const char *xml, const char *tag, double *out, int n)
{
    const char *e = strstr(xml, tag);
    assert_non_null(e);
    const char *p = e + strlen(tag);
    for (int i = 0; i < n; i++) {
        char *end = NULL;
        out[i] = strtod(p, &end);
        p = end;
    }
}

static const sp_background_info *bg_by_id(const char *id)
{
    size_t i;
    assert_int_equal(sp_database_find_background(db, id, &i), SP_OK);
    return sp_database_background(db, i);
}

/* --- selection ------------------------------------------------------------- */

static void selection_follows_coordinate(void **state)
{
    (void)state;
    sp_scenario *sc;
    sp_sampler *s = sampled("select", "  <sampling samples=\"64\" seed=\"3\"/>\n"
                                        "  <background tags=\"street\"/>\n", &sc);
    size_t hist[4] = {0};
    for (uint64_t i = 0; i < sp_sampler_count(s); i++) {
        sp_scene *scene = tu_resolve(s, i);
        double pos;
        const char *id = bg_of(scene, &pos);
        /* the coordinate's candidate, uniformly over the 4 street photos */
        long q = sp__scenario_find_param(sc, "background");
        double u = scene->u[sc->params[q].coord];
        assert_int_equal((size_t)pos, (size_t)(u * 4));
        hist[(size_t)pos]++;
        const char *xml = scene_xml(scene);
        char want[128];
        snprintf(want, sizeof want, "<background id=\"%s\"", id);
        assert_non_null(strstr(xml, want));
        sp_scene_free(scene);
    }
    for (int k = 0; k < 4; k++)
        assert_int_equal(hist[k], 16);   /* Sobol: stratified */
    done(s, sc);
}

static void splits_keep_photos_apart(void **state)
{
    (void)state;
    sp_scenario *sc = load_ok(
        "splits", "  <sampling samples=\"40\" seed=\"5\"/>\n"
                  "  <background tags=\"street\"><weight id=\"road_b\" value=\"3\"/></background>\n"
                  "  <split name=\"train\" samples=\"200\" pool=\"train\"/>\n"
                  "  <split name=\"test\" samples=\"50\" pool=\"test\"/>\n");
    const char *names[2] = {"train", "test"};
    int seen[2][3] = {{0}};
    for (int k = 0; k < 2; k++) {
        sp_sampler *s = bind_ok(sc, names[k], NULL);
        for (uint64_t i = 0; i < sp_sampler_count(s); i++) {
            sp_scene *scene = tu_resolve(s, i);
            const char *id = bg_of(scene, NULL);
            int which = id[5] - 'a';
            assert_true(which >= 0 && which < 3);
            seen[k][which]++;
            sp_scene_free(scene);
        }
        sp_sampler_free(s);
    }
    /* train: road_a and road_b (weighted 1 : 3), never road_c; test: road_c only */
    assert_true(seen[0][0] > 0 && seen[0][1] > 2 * seen[0][0]);
    assert_int_equal(seen[0][2], 0);
    assert_int_equal(seen[1][0] + seen[1][1], 0);
    assert_int_equal(seen[1][2], 50);
    sp_scenario_free(sc);
}

static void restart_and_order_by_background(void **state)
{
    (void)state;
    sp_scenario *sc;
    sp_sampler *s = sampled("frames", "  <sampling samples=\"5\" restart=\"background\"/>\n"
                                        "  <background tags=\"street\"/>\n"
                                        "  <order by=\"background\"/>\n", &sc);
    assert_int_equal(sp_sampler_count(s), 20);   /* 5 frames for each of 4 photos */
    for (uint64_t i = 0; i < 20; i++) {
        sp_scene *scene = tu_resolve(s, i);
        double pos;
        bg_of(scene, &pos);
        assert_int_equal((uint64_t)pos, i / 5);
        sp_scene_free(scene);
    }
    done(s, sc);
    /* without restart, the render order groups the frames of a photo */
    sc = load_ok("order", "  <sampling samples=\"100\"/>\n  <background tags=\"street\"/>\n"
                          "  <order by=\"background\"/>\n");
    s = bind_ok(sc, NULL, NULL);
    uint64_t order[100];
    assert_int_equal(sp_sampler_order(s, order), SP_OK);
    int runs = 0;
    double prev = -1;
    for (int i = 0; i < 100; i++) {
        sp_scene *scene = tu_resolve(s, order[i]);
        double pos;
        bg_of(scene, &pos);
        if (pos != prev)
            runs++;
        assert_true(pos >= prev);
        prev = pos;
        sp_scene_free(scene);
    }
    assert_int_equal(runs, 4);
    done(s, sc);
}

/* --- the scene ---------------------------------------------------------------- */

static void camera_reproduces_photo(void **state)
{
    (void)state;
    sp_scenario *sc;
    sp_sampler *s = sampled("camera", "  <sampling samples=\"4\"/>\n"
                                        "  <image spp=\"4\"/>\n"
                                        "  <background ids=\"road_a road_b\" colour_match=\"statistics\"/>\n", &sc);
    int seen_a = 0, seen_b = 0;
    for (uint64_t i = 0; i < sp_sampler_count(s); i++) {
        sp_scene *scene = tu_resolve(s, i);
        const char *id = bg_of(scene, NULL);
        const sp_background_info *g = bg_by_id(id);
        const char *xml = scene_xml(scene);
        assert_non_null(strstr(xml, "<camera projection=\"intrinsics\""));
        assert_non_null(strstr(xml, "<image width=\"1242\" height=\"375\" spp=\"4\""));
        assert_non_null(strstr(xml, "<ground mode=\"catcher\" size=\"1000\"/>"));
        assert_non_null(strstr(xml, "colour_match=\"statistics\""));
        /* the element order of the contract: ground, background, lights */
        assert_true(strstr(xml, "<ground") < strstr(xml, "<background"));
        sp_intrinsics k = {xml_attr(xml, "<camera", "fx"), xml_attr(xml, "<camera", "fy"),
                           xml_attr(xml, "<camera", "cx"), xml_attr(xml, "<camera", "cy"),
                           xml_attr(xml, "<camera", "skew")};
        double m[16];
        xml_numbers(xml, "<matrix>", m, 16);
        /* KITTI's P2 in synthpipe's convention */
        assert_true(fabs(k.fx - 721.5377) < 1e-12 && fabs(k.cx - 610.0593) < 1e-12 &&
                    fabs(k.cy - 173.354) < 1e-12 && k.skew == 0);
        /* every trajectory vertex: pixel -> ground (the photo's camera) ->
         * pixel (the scene's camera) */
        for (size_t t = 0; t < g->trajectory_count; t++)
            for (size_t v = 0; v < g->trajectories[t].point_count; v++) {
                const double *px = &g->trajectories[t].points[2 * v];
                double p[3], back[2];
                assert_int_equal(sp_camera_pixel_to_plane(&g->camera, g->cam_to_world, px, 0, p,
                                                          NULL), SP_OK);
                assert_true(fabs(p[2]) < 1e-12);
                assert_int_equal(sp_camera_world_to_pixel(&k, m, p, back), SP_OK);
                assert_true(fabs(back[0] - px[0]) < 1e-6 && fabs(back[1] - px[1]) < 1e-6);
            }
        if (strcmp(id, "road_a") == 0) {
            seen_a = 1;
            assert_non_null(strstr(xml, "<light name=\"background.sun\" type=\"sun\""));
            assert_non_null(strstr(xml, "distortion=\"-0.1 0.01 0 0 0\""));
            assert_null(strstr(xml, "<environment"));
        } else {
            seen_b = 1;
            assert_non_null(strstr(xml, "<environment id=\"city\""));
            assert_true(xml_attr(xml, "<environment", "rotation") == 30);
            assert_non_null(strstr(xml, "occupancy=\"photos/road_b_free.png\""));
            assert_null(strstr(xml, "background.sun"));
        }
        sp_scene_free(scene);
    }
    assert_true(seen_a && seen_b);
    done(s, sc);
}

static void environment_loses_to_background(void **state)
{
    (void)state;
    sp_scenario *sc;
    sp_sampler *s = sampled("envwins", "  <sampling samples=\"8\"/>\n"
                                         "  <environment ids=\"forest\"/>\n"
                                         "  <background ids=\"road_b road_c\"/>\n", &sc);
    const sp_diagnostics *w = sp_sampler_warnings(s);
    assert_int_equal(sp_diagnostics_count(w), 1);
    assert_int_equal(sp_diagnostics_line(w, 0), 4);
    assert_non_null(strstr(sp_diagnostics_message(w, 0), "background's own lighting"));
    for (uint64_t i = 0; i < sp_sampler_count(s); i++) {
        sp_scene *scene = tu_resolve(s, i);
        const char *id = bg_of(scene, NULL);
        const char *xml = scene_xml(scene);
        /* road_b has its own environment; road_c none: the scenario's */
        assert_non_null(strstr(xml, strcmp(id, "road_b") == 0 ? "<environment id=\"city\""
                                                              : "<environment id=\"forest\""));
        sp_scene_free(scene);
    }
    done(s, sc);
}

static void same_sample_same_bytes(void **state)
{
    (void)state;
    const char *body = "  <sampling samples=\"12\" seed=\"9\"/>\n"
                       "  <background ids=\"road_a\"/>\n"
                       "  <object name=\"car\" max=\"3\"><model classes=\"car\"/>"
                       "<place spacing=\"0.5\"><trajectory/></place><material slot=\"*\"/></object>\n";
    sp_scenario *sc = load_ok("bytes", body);
    sp_sampler *s1 = bind_ok(sc, NULL, NULL), *s2 = bind_ok(sc, NULL, NULL);
    for (uint64_t i = 0; i < 12; i++) {
        sp_scene *a = tu_resolve(s1, i), *b = tu_resolve(s2, i);
        size_t la, lb;
        const char *xa, *xb;
        sp_scene_xml(a, &xa, &la);
        sp_scene_xml(b, &xb, &lb);
        assert_int_equal(la, lb);
        assert_memory_equal(xa, xb, la);
        sp_scene_free(a);
        sp_scene_free(b);
    }
    sp_sampler_free(s1);
    sp_sampler_free(s2);
    sp_scenario_free(sc);
}

static void variant_changes_only_background(void **state)
{
    (void)state;
    sp_scenario *sc = load_ok(
        "variant", "  <sampling samples=\"16\" seed=\"2\"/>\n"
                   "  <background ids=\"road_a\"/>\n"
                   "  <object name=\"car\"><model classes=\"car\"/><yaw><uniform min=\"0\" "
                   "max=\"360\"/></yaw><x><uniform min=\"-3\" max=\"3\"/></x>"
                   "<y><uniform min=\"10\" max=\"20\"/></y><material slot=\"*\"/></object>\n"
                   "  <variant name=\"other\"><override param=\"background\" ids=\"road_c\"/></variant>\n");
    sp_sampler *base = bind_ok(sc, NULL, NULL), *var = bind_ok(sc, NULL, "other");
    for (uint64_t i = 0; i < 16; i++) {
        sp_scene *a = tu_resolve(base, i), *b = tu_resolve(var, i);
        assert_memory_equal(a->u, b->u, sc->dims * sizeof *a->u);
        for (size_t q = 0; q < sc->param_count; q++) {
            if ((long)q == sp__scenario_find_param(sc, "background")) {
                assert_true(a->values[q].item != b->values[q].item);
                continue;
            }
            assert_true(a->values[q].u == b->values[q].u);
            assert_true(a->values[q].value == b->values[q].value);
            assert_int_equal(a->values[q].item, b->values[q].item);
        }
        assert_memory_equal(a->objects[0].matrix, b->objects[0].matrix, sizeof a->objects[0].matrix);
        sp_scene_free(a);
        sp_scene_free(b);
    }
    sp_sampler_free(base);
    sp_sampler_free(var);
    sp_scenario_free(sc);
}

/* --- placement on real geometry --------------------------------------------- */

static void corners(const sp__place_item *it, const double m[16], double c[8][3])
{
    for (int k = 0; k < 8; k++) {
        double q[3] = {k & 1 ? it->hi[0] : it->lo[0], k & 2 ? it->hi[1] : it->lo[1],
                       k & 4 ? it->hi[2] : it->lo[2]};
        for (int i = 0; i < 3; i++)
            c[k][i] = m[i * 4] * q[0] + m[i * 4 + 1] * q[1] + m[i * 4 + 2] * q[2] + m[i * 4 + 3];
    }
}

/* A pinhole pixel of background g through its distortion k1 k2 p1 p2 k3
 * (OpenCV's projectPoints formula; the skew is 0 here). */
static void brown_pixel(const sp_background_info *g, double px[2])
{
    const double *d = g->distortion;
    double x = (px[0] - g->camera.cx) / g->camera.fx, y = (px[1] - g->camera.cy) / g->camera.fy;
    double r2 = x * x + y * y, rad = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
    double xd = x * rad + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
    double yd = y * rad + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
    px[0] = g->camera.fx * xd + g->camera.cx;
    px[1] = g->camera.fy * yd + g->camera.cy;
}

/* The inverse of brown_pixel (lens_unpixel). */
static void brown_unpixel(const sp_background_info *g, double px[2])
{
    lens_unpixel(&g->camera, g->distortion, px);
}

static double seg_dist(const double p[2], const double *a, const double *b)
{
    double dx = b[0] - a[0], dy = b[1] - a[1];
    double u = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy);
    u = u < 0 ? 0 : u > 1 ? 1 : u;
    return hypot(p[0] - a[0] - u * dx, p[1] - a[1] - u * dy);
}

static void along_the_lane(void **state)
{
    (void)state;
    sp_scenario *sc;
    sp_sampler *s = sampled(
        "lane", "  <sampling samples=\"200\" seed=\"4\"/>\n"
                "  <background ids=\"road_a\"/>\n"
                "  <object name=\"car\" max=\"2\"><model classes=\"car\"/>"
                "<place spacing=\"1\" attempts=\"64\"><trajectory names=\"lane\"/></place>"
                "<material slot=\"*\"/></object>\n", &sc);
    const sp_background_info *g = bg_by_id("road_a");
    /* the lane is marked on the photo, through its lens: on the ground it
     * runs between the rays of its vertices undistorted */
    const double *marked = g->trajectories[0].points;
    assert_true(g->has_distortion && g->trajectories[0].point_count == 2);
    double lane[4] = {marked[0], marked[1], marked[2], marked[3]};
    brown_unpixel(g, lane);
    brown_unpixel(g, lane + 2);
    for (int k = 0; k < 2; k++) {   /* the inverse is one */
        double back[2] = {lane[2 * k], lane[2 * k + 1]};
        brown_pixel(g, back);
        assert_true(hypot(back[0] - marked[2 * k], back[1] - marked[2 * k + 1]) < 1e-9);
    }
    assert_true(hypot(lane[0] - marked[0], lane[1] - marked[1]) > 0.5 ||
                hypot(lane[2] - marked[2], lane[3] - marked[3]) > 0.5); /* the lens matters */
    size_t placed = 0, outside_tries = 0;
    for (uint64_t i = 0; i < sp_sampler_count(s); i++) {
        sp_scene *scene = tu_resolve(s, i);
        for (size_t oi = 0; oi < 2; oi++) {
            const sp__place_item *it = &scene->place->items[oi];
            outside_tries += it->attempts > 1;
            if (!it->placed)
                continue;
            placed++;
            const double *m = scene->objects[oi].matrix;
            double c[8][3], lowest = INFINITY;
            corners(it, m, c);
            for (int k = 0; k < 8; k++) {
                lowest = fmin(lowest, c[k][2]);
                double px[2];
                /* inside the photo, through its lens (OpenCV's Brown-Conrady
                 * formula, written out here) */
                assert_int_equal(sp_camera_world_to_pixel(&g->camera, g->cam_to_world, c[k], px),
                                 SP_OK);
                assert_true(g->has_distortion);
                brown_pixel(g, px);
                assert_true(px[0] >= 0 && px[0] <= RW && px[1] >= 0 && px[1] <= RH);
            }
            assert_true(fabs(lowest) < 1e-9);   /* on the ground */
            /* the model's origin on the marked lane (undistorted), in pixels */
            double o[3] = {m[3], m[7], 0}, px[2];
            assert_int_equal(sp_camera_world_to_pixel(&g->camera, g->cam_to_world, o, px), SP_OK);
            assert_true(seg_dist(px, lane, lane + 2) < 1e-6);
            /* heading along the lane, towards its last point */
            double a[3], b[3];
            sp_camera_pixel_to_plane(&g->camera, g->cam_to_world, lane, 0, a, NULL);
            sp_camera_pixel_to_plane(&g->camera, g->cam_to_world, lane + 2, 0, b, NULL);
            double heading = atan2(b[1] - a[1], b[0] - a[0]);
            double x_axis = atan2(m[4], m[0]);
            assert_true(fabs(remainder(x_axis - heading, 2 * 3.14159265358979323846)) < 1e-9);
        }
        sp_scene_free(scene);
    }
    printf("lane: %zu cars placed in 200 scenes, %zu needed more than one try\n", placed,
           outside_tries);
    assert_true(placed > 200);
    assert_true(outside_tries > 0);   /* near the camera a car leaves the photo */
    done(s, sc);
}

static void depth_planes_of(const char *bg)
{
    char head[256];
    snprintf(head, sizeof head, "  <sampling samples=\"150\" seed=\"6\"/>\n"
                                "  <background ids=\"%s\"/>\n", bg);
    char text[4096];
    snprintf(text, sizeof text, "%s%s", head,
                  "  <object name=\"crate\"><model ids=\"crate\"/><scale><fixed value=\"0.3\"/></scale>"
                  "<yaw><uniform min=\"0\" max=\"360\"/></yaw>"
                  "<place attempts=\"64\"><plane kind=\"horizontal\"/></place><material slot=\"*\"/></object>\n"
                  "  <object name=\"tv\"><model ids=\"tv\"/>"
                  "<place attempts=\"64\"><plane kind=\"vertical\"/></place><material slot=\"*\"/></object>\n");
    char name[64];
    snprintf(name, sizeof name, "planes_%s", bg);
    sp_scenario *sc;
    sp_sampler *s = sampled(name, text, &sc);
    size_t on_floor = 0, on_table = 0, on_back = 0, on_side = 0;
    double worst = 0;
    for (uint64_t i = 0; i < sp_sampler_count(s); i++) {
        sp_scene *scene = tu_resolve(s, i);
        const sp__place_item *crate = &scene->place->items[0], *tv = &scene->place->items[1];
        double c[8][3];
        if (crate->placed) {
            corners(crate, scene->objects[0].matrix, c);
            double lowest = INFINITY, cx = 0, cy = 0;
            for (int k = 0; k < 8; k++) {
                lowest = fmin(lowest, c[k][2]);
                cx += c[k][0] / 8;
                cy += c[k][1] / 8;
            }
            /* standing: the lowest point on the floor or on the table top */
            double e_floor = fabs(lowest), e_table = fabs(lowest - 0.75);
            if (e_table < 0.01) {
                on_table++;
                assert_true(fabs(cx) <= 0.62 && cy >= 1.98 && cy <= 3.02);
            } else {
                assert_true(e_floor < 0.01);
                on_floor++;
            }
            worst = fmax(worst, fmin(e_floor, e_table));
        }
        if (tv->placed) {
            corners(tv, scene->objects[1].matrix, c);
            double back = INFINITY, side = INFINITY;
            for (int k = 0; k < 8; k++) {
                back = fmin(back, 5 - c[k][1]);    /* distance in front of y = 5 */
                side = fmin(side, c[k][0] + 2);   /* ... of x = -2 */
            }
            /* hanging: the back touches a wall and does not go through it */
            if (fabs(back) < 0.01)
                on_back++;
            else {
                if (!(fabs(side) < 0.01))
                    fprintf(stderr, "tv: back %g side %g\n", back, side);
                assert_true(fabs(side) < 0.01);
                on_side++;
            }
            worst = fmax(worst, fmin(fabs(back), fabs(side)));
        }
        sp_scene_free(scene);
    }
    printf("planes of %s: crates %zu on the floor, %zu on the table; tvs %zu on the back wall, "
           "%zu on the side wall; worst contact %.2f mm\n", bg, on_floor, on_table, on_back,
           on_side, worst * 1000);
    assert_true(on_floor > 0 && on_table > 0 && on_back > 0 && on_side > 0);
    done(s, sc);
}

static void on_depth_planes(void **state)
{
    (void)state;
    depth_planes_of("room");
    /* the depth map of a photo taken through a barrel lens: undistorted
     * before its planes are taken, so objects touch the real walls and
     * floor as without a lens */
    depth_planes_of("room_lens");
}

static void occupancy_respected(void **state)
{
    (void)state;
    sp_scenario *sc;
    sp_sampler *s = sampled(
        "occupancy", "  <sampling samples=\"300\" seed=\"8\"/>\n"
                     "  <background ids=\"road_b\"/>\n"
                     "  <object name=\"crate\" max=\"3\"><model ids=\"crate\"/>"
                     "<yaw><uniform min=\"0\" max=\"360\"/></yaw>"
                     "<place occupancy=\"true\" attempts=\"40\" spacing=\"0.2\"><rect min=\"-8 6\" max=\"8 30\"/></place>"
                     "<material slot=\"*\"/></object>\n", &sc);
    const sp_background_info *g = bg_by_id("road_b");
    size_t placed = 0, rejected = 0, failed = 0;
    for (uint64_t i = 0; i < sp_sampler_count(s); i++) {
        sp_scene *scene = tu_resolve(s, i);
        for (size_t oi = 0; oi < 3; oi++) {
            const sp__place_item *it = &scene->place->items[oi];
            rejected += it->attempts > 1;
            if (it->present && !it->placed)
                failed++;
            if (!it->placed)
                continue;
            placed++;
            /* an 11 x 11 grid over the footprint: every point sees free
             * floor (the left half of the photo) */
            const double *m = scene->objects[oi].matrix;
            for (int a = 0; a <= 10; a++)
                for (int b = 0; b <= 10; b++) {
                    double q[3] = {it->lo[0] + (it->hi[0] - it->lo[0]) * a / 10.0,
                                   it->lo[1] + (it->hi[1] - it->lo[1]) * b / 10.0, it->lo[2]};
                    double w[3], px[2];
                    for (int r = 0; r < 3; r++)
                        w[r] = m[r * 4] * q[0] + m[r * 4 + 1] * q[1] + m[r * 4 + 2] * q[2] +
                               m[r * 4 + 3];
                    w[2] = 0;
                    assert_int_equal(sp_camera_world_to_pixel(&g->camera, g->cam_to_world, w, px),
                                     SP_OK);
                    if (!(px[0] <= RW / 2 + 1e-9))
                        fprintf(stderr, "footprint point (%g %g) at pixel (%g %g), attempts %u\n",
                                w[0], w[1], px[0], px[1], it->attempts);
                    assert_true(px[0] <= RW / 2 + 1e-9);
                }
        }
        sp_scene_free(scene);
    }
    printf("occupancy: %zu crates placed, %zu needed more tries, %zu not placed\n", placed,
           rejected, failed);
    assert_true(placed > 300 && rejected > 100);
    done(s, sc);
}

/* --- bad input ---------------------------------------------------------------- */

static void bad_input(void **state)
{
    (void)state;
    expect_problem("missing", "  <sampling samples=\"2\"/>\n  <background ids=\"nowhere\"/>\n", 0,
                   "missing.xml:4: background: unknown background id 'nowhere'",
                   NULL);
    expect_problem("orbit", "  <sampling samples=\"2\"/>\n  <background ids=\"road_a\"/>\n"
                   "  <camera>\n    <azimuth><uniform min=\"0\" max=\"90\"/></azimuth>\n"
                   "  </camera>\n", 1,
                   "orbit.xml:6: camera.azimuth: the camera is the background's",
                   NULL);
    expect_problem("size", "  <sampling samples=\"2\"/>\n  <image width=\"64\"/>\n"
                   "  <background ids=\"road_a\"/>\n", 1,
                   "size.xml:4: <image width height>",
                   NULL);
    expect_problem("surface", "  <sampling samples=\"2\"/>\n  <background ids=\"road_a\"/>\n"
                   "  <ground mode=\"surface\"><material tags=\"asphalt\"/></ground>\n", 1,
                   "surface.xml:5: <ground mode=\"surface\">",
                   NULL);
    expect_problem("nobg", "  <sampling samples=\"2\"/>\n  <object name=\"car\"><model classes=\"car\"/>\n"
                   "    <place><trajectory/></place><material slot=\"*\"/></object>\n", 1,
                   "nobg.xml:5: object 'car': <trajectory>",
                   NULL);
    /* a lane that goes above the horizon: the background's file and line */
    expect_problem("horizon", "  <sampling samples=\"2\"/>\n  <background ids=\"road_high\"/>\n"
                   "  <object name=\"car\"><model classes=\"car\"/>\n"
                   "    <place><trajectory/></place><material slot=\"*\"/></object>\n", 0,
                   "backgrounds/road_high.xml:5: background 'road_high': trajectory "
                   "'lane': point 2 (610 150) is above the horizon",
                   NULL);
    expect_problem("noname", "  <sampling samples=\"2\"/>\n  <background ids=\"road_a\"/>\n"
                   "  <object name=\"car\"><model classes=\"car\"/>\n"
                   "    <place><trajectory names=\"bus tram\"/></place><material slot=\"*\"/></object>\n", 0,
                   "noname.xml:6: object 'car': <trajectory>: background 'road_a'",
                   "has no trajectory named bus or tram");
    expect_problem("depthsize", "  <sampling samples=\"2\"/>\n  <background ids=\"room_bad\"/>\n"
                   "  <object name=\"crate\"><model ids=\"crate\"/>\n"
                   "    <place><plane/></place><material slot=\"*\"/></object>\n", 0,
                   "backgrounds/room_bad.xml:2: background 'room_bad': the depth map "
                   "'photos/small_depth.png' is 32x24, but the background is declared "
                   "320x240",
                   NULL);
    expect_problem("nodepth", "  <sampling samples=\"2\"/>\n  <background ids=\"road_a\"/>\n"
                   "  <object name=\"crate\"><model ids=\"crate\"/>\n"
                   "    <place><plane/></place><material slot=\"*\"/></object>\n", 0,
                   "nodepth.xml:6: object 'crate': <plane>: background 'road_a'",
                   NULL);
    expect_problem("noocc", "  <sampling samples=\"2\"/>\n  <background ids=\"road_a\"/>\n"
                   "  <object name=\"crate\"><model ids=\"crate\"/>\n"
                   "    <place occupancy=\"true\"><rect min=\"0 5\" max=\"1 6\"/></place>"
                   "<material slot=\"*\"/></object>\n", 0,
                   "noocc.xml:6: object 'crate': <place occupancy=\"true\">: "
                   "background 'road_a'",
                   NULL);
    /* through a lens that folds: a marked point beyond what the lens
     * records is refused; one just inside it is kept (and placed on) */
    expect_problem("foldlane", "  <sampling samples=\"2\"/>\n  <background ids=\"road_fold\"/>\n"
                   "  <object name=\"car\"><model classes=\"car\"/>\n"
                   "    <place><trajectory names=\"wide\"/></place><material slot=\"*\"/>"
                   "</object>\n", 0,
                   "backgrounds/road_fold.xml:7: background 'road_fold': trajectory "
                   "'wide': point 2 (971.6 353.7) is where the background's lens "
                   "records nothing (beyond the fold of its distortion)",
                   NULL);
    {
        sp_scenario *fs = load_ok("foldnear", "  <sampling samples=\"40\"/>\n"
                                              "  <background ids=\"road_fold\"/>\n"
                                              "  <object name=\"car\"><model classes=\"car\"/>"
                                              "<scale><fixed value=\"0.3\"/></scale>\n"
                                              "    <place attempts=\"64\"><trajectory "
                                              "names=\"near\"/></place><material slot=\"*\"/>"
                                              "</object>\n");
        sp_sampler *fsm = bind_ok(fs, NULL, NULL);
        const sp_background_info *g = bg_by_id("road_fold");
        size_t placed = 0;
        double widest = 0;   /* the largest pinhole radius of a placed car's origin */
        for (uint64_t i = 0; i < sp_sampler_count(fsm); i++) {
            sp_scene *scene = tu_resolve(fsm, i);
            const sp__place_item *it = &scene->place->items[0];
            if (it->placed) {
                const double *mm = scene->objects[0].matrix;
                double o[3] = {mm[3], mm[7], 0}, px[2];
                assert_int_equal(sp_camera_world_to_pixel(&g->camera, g->cam_to_world, o, px),
                                 SP_OK);
                double r = hypot((px[0] - g->camera.cx) / g->camera.fx,
                                 (px[1] - g->camera.cy) / g->camera.fy);
                assert_true(r < sqrt(2.0 / 3.0));   /* before the fold */
                widest = fmax(widest, r);
                placed++;
            }
            sp_scene_free(scene);
        }
        printf("lens folding at r = %.4f: %zu of %llu cars placed along the lane that ends "
               "just inside what it records, origins up to r = %.4f\n", sqrt(2.0 / 3.0), placed,
               (unsigned long long)sp_sampler_count(fsm), widest);
        assert_true(placed > 0);
        sp_sampler_free(fsm);
        sp_scenario_free(fs);
    }
    /* the command: exit 2, nothing written */
    char *sc = path_in("../horizon.xml");
    char *out = path_in("../out_horizon");
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "%s sample %s --db %s --out %s 2>&1", SP_CLI_PATH, sc, dir, out);
    char *text = NULL;
    int rc = tu_run(cmd, &text);
    fprintf(stderr, "%s", text ? text : "");
    assert_int_equal(rc, 2);
    assert_non_null(strstr(text, "road_high.xml:5:"));
    struct stat st;
    assert_true(stat(out, &st) != 0);
    free(text);
    /* check: the database's images first (room_bad's depth map has another
     * size), then, without it, the scenario against the photos */
    snprintf(cmd, sizeof cmd, "%s check --db %s --scenario %s 2>&1", SP_CLI_PATH, dir, sc);
    rc = tu_run(cmd, &text);
    fprintf(stderr, "%s", text ? text : "");
    assert_int_equal(rc, 2);
    assert_non_null(strstr(text, "room_bad.xml:2: background 'room_bad': the depth map"));
    free(text);
    char *bad = path_in("backgrounds/room_bad.xml");
    assert_int_equal(remove(bad), 0);
    free(bad);
    rc = tu_run(cmd, &text);
    fprintf(stderr, "%s", text ? text : "");
    assert_int_equal(rc, 2);
    assert_non_null(strstr(text, "road_high.xml:5:"));
    free(text);
    free(sc);
    free(out);
}

/* `synthpipe sample` writes scenes that validate against scene.rng. */
static void cli_scenes_validate(void **state)
{
    (void)state;
    char *sc = scenario_file("cli", "  <sampling samples=\"6\"/>\n  <image spp=\"1\"/>\n"
                                    "  <background tags=\"street indoor\"/>\n"
                                    "  <object name=\"crate\"><model ids=\"crate\"/>"
                                    "<place><rect min=\"-1 6\" max=\"1 9\"/></place>"
                                    "<material slot=\"*\"/></object>\n"
                                    "  <split name=\"train\" samples=\"6\" pool=\"train\"/>\n");
    char *out = path_in("../out_cli");
    char *rng = tu_src("docs/schemas/scene.rng");
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "%s sample %s --db %s --out %s --split train 2>&1 && xmllint "
             "--noout --relaxng %s $(find %s -name 'scene_*.xml') 2>&1", SP_CLI_PATH, sc, dir, out,
             rng, out);
    char *text = NULL;
    int rc = tu_run(cmd, &text);
    fprintf(stderr, "%s", text ? text : "");
    assert_int_equal(rc, 0);
    free(text);
    free(sc);
    free(out);
    free(rng);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(selection_follows_coordinate),
        cmocka_unit_test(splits_keep_photos_apart),
        cmocka_unit_test(restart_and_order_by_background),
        cmocka_unit_test(camera_reproduces_photo),
        cmocka_unit_test(environment_loses_to_background),
        cmocka_unit_test(same_sample_same_bytes),
        cmocka_unit_test(variant_changes_only_background),
        cmocka_unit_test(along_the_lane),
        cmocka_unit_test(on_depth_planes),
        cmocka_unit_test(occupancy_respected),
        cmocka_unit_test(bad_input),
        cmocka_unit_test(cli_scenes_validate),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
