/*
 * test_backgrounds.c - backgrounds/ *.xml in the database (synthpipe/
 * database.h, docs/format-database.md#backgrounds): a photo with its camera
 * as K (both pixel conventions) or a KITTI calibration, a ground plane or a
 * pose, depth, occupancy, trajectories, lighting and labels, read into
 * sp_background_info; and every bad background refused with file:line
 * (missing calibration, zero focal length, a trajectory outside the image,
 * no ground, an unknown lighting environment, unusable KITTI files); the
 * images against their declared size (sp_database_check_backgrounds and
 * synthpipe check: exit 2 for a depth map of another size); the label files
 * read by the check with the composite's readers: a good COCO file, and
 * each refusal at its line in the label file (bad JSON, not a COCO file,
 * no image entry of the name, an entry of another size, an unknown
 * category, a bbox outside the image, an RLE of another size or coverage,
 * a polygon point outside the image), a file shared by two backgrounds,
 * a KITTI file with a malformed line.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/image_io.h"
#include "synthpipe/database.h"
#include "synthpipe/images.h"
#include "testutil.h"

static char *dir;

static const char *CALIB =
    "P0: 7.215377e+02 0 6.095593e+02 0 0 7.215377e+02 1.72854e+02 0 0 0 1 0\n"
    "P1: 7.215377e+02 0 6.095593e+02 -3.875744e+02 0 7.215377e+02 1.72854e+02 0 0 0 1 0\n"
    "P2: 7.215377e+02 0 6.095593e+02 4.485728e+01 0 7.215377e+02 1.72854e+02 2.163791e-01 "
    "0 0 1 2.745884e-03\n"
    "P3: 7.215377e+02 0 6.095593e+02 -3.395242e+02 0 7.215377e+02 1.72854e+02 2.199936e+00 "
    "0 0 1 2.729905e-03\n";

/* A small database: one environment, the files backgrounds refer to. */
static int setup(void **state)
{
    (void)state;
    dir = tu_mkdtemp();
    if (!dir)
        return -1;
    tu_put(dir, "database.xml", "<?xml version=\"1.0\"?>\n<database format=\"1\" name=\"bg\">\n"
                        "  <class name=\"car\" id=\"1\"/>\n</database>\n");
    tu_put(dir, "environments/forest.xml",
        "<environment id=\"forest\" file=\"hdri/forest.exr\"/>\n");
    tu_put(dir, "hdri/forest.exr", "not read here");
    tu_put(dir, "photos/000000.png", "not read here");
    tu_put(dir, "photos/000000_depth.png", "not read here");
    tu_put(dir, "photos/000000_free.png", "not read here");
    tu_put(dir, "calib/000000.txt", CALIB);
    tu_put(dir, "label_2/000000.txt",
        "Car 0.00 0 -1.57 599.41 156.40 629.75 189.25 2.85 2.63 12.34 0.47 1.49 69.44 -1.56\n"
        "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10\n");
    tu_put(dir, "labels/instances.json", "{}");
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    tu_rmtree(dir);
    free(dir);
    return 0;
}

static void clear_backgrounds(void)
{
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s/backgrounds'", dir);
    assert_int_equal(system(cmd), 0);
}

static void good_backgrounds(void **state)
{
    (void)state;
    clear_backgrounds();
    tu_put(dir, "backgrounds/street.xml",
        "<?xml version=\"1.0\"?>\n"
        "<background id=\"street\" image=\"photos/000000.png\" width=\"1242\" height=\"375\"\n"
        "            tags=\"street day\" pool=\"train\">\n"
        "  <camera kitti=\"calib/000000.txt\" camera=\"2\"/>\n"
        "  <ground height=\"1.65\" pitch=\"0.5\" roll=\"-0.25\"/>\n"
        "  <depth file=\"photos/000000_depth.png\" scale=\"0.00390625\"/>\n"
        "  <occupancy file=\"photos/000000_free.png\"/>\n"
        "  <trajectory name=\"lane\" points=\"600 375 610 250 615 200\"/>\n"
        "  <trajectory points=\"0 375 1242 300\"/>\n"
        "  <lighting environment=\"forest\" rotation=\"30\"/>\n"
        "  <labels kitti=\"label_2/000000.txt\"/>\n"
        "</background>\n");
    tu_put(dir, "backgrounds/room.xml",
        "<background id=\"room\" image=\"photos/000000.png\" width=\"640\" height=\"480\">\n"
        "  <camera convention=\"opencv\" fx=\"518.86\" fy=\"519.47\" cx=\"325.58\" cy=\"253.74\""
        " skew=\"0.5\"/>\n"
        "  <distortion k1=\"0.2\" k2=\"-0.5\" p1=\"0.001\" p2=\"-0.002\" k3=\"0.1\"/>\n"
        "  <pose matrix=\"1 0 0 0.5 0 0 1 -2 0 -1 0 1.2 0 0 0 1\"/>\n"
        "  <lighting sun=\"0 3 4\" strength=\"2.5\"/>\n"
        "  <labels coco=\"labels/instances.json\" image=\"0001.png\"/>\n"
        "</background>\n");
    sp_diagnostics *d;
    sp_database *db = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_status st = sp_database_open(dir, d, &db);
    if (st != SP_OK)
        sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    assert_int_equal(sp_database_background_count(db), 2);
    /* sorted by id: room, street */
    const sp_background_info *r = sp_database_background(db, 0);
    const sp_background_info *s = sp_database_background(db, 1);
    assert_string_equal(r->id, "room");
    assert_string_equal(s->id, "street");
    size_t k;
    assert_int_equal(sp_database_find_background(db, "street", &k), SP_OK);
    assert_int_equal(k, 1);
    assert_int_equal(sp_database_find_background(db, "nope", &k), SP_ERROR_NOT_FOUND);
    /* street: KITTI P2, ground pose, files, trajectories, lighting, labels */
    assert_true(s->width == 1242 && s->height == 375);
    assert_true(s->camera.fx == 721.5377 && s->camera.cx == 609.5593 + 0.5 &&
                s->camera.cy == 172.854 + 0.5 && s->camera.skew == 0);
    assert_true(s->has_ground && s->ground_height == 1.65 && s->ground_roll == -0.25);
    assert_true(s->cam_to_world[11] == 1.65 && s->cam_to_world[15] == 1);
    assert_string_equal(s->depth, "photos/000000_depth.png");
    assert_true(s->depth_scale == 0.00390625);
    assert_string_equal(s->occupancy, "photos/000000_free.png");
    assert_int_equal(s->trajectory_count, 2);
    assert_string_equal(s->trajectories[0].name, "lane");
    assert_int_equal(s->trajectories[0].point_count, 3);
    assert_true(s->trajectories[0].points[5] == 200);
    assert_null(s->trajectories[1].name);
    assert_string_equal(s->environment, "forest");
    assert_true(s->environment_rotation == 30 && !s->has_sun);
    assert_int_equal(s->labels, SP_BACKGROUND_LABELS_KITTI);
    assert_string_equal(s->labels_file, "label_2/000000.txt");
    assert_int_equal(s->tag_count, 2);
    assert_string_equal(s->tags[0], "day");
    /* room: OpenCV K shifted by half a pixel, distortion, pose, sun, COCO */
    assert_true(r->camera.cx == 325.58 + 0.5 && r->camera.cy == 253.74 + 0.5 &&
                r->camera.skew == 0.5);
    assert_true(r->has_distortion && r->distortion[1] == -0.5 && r->distortion[4] == 0.1);
    assert_true(!r->has_ground && r->cam_to_world[3] == 0.5 && r->cam_to_world[9] == -1);
    assert_true(r->has_sun && fabs(r->sun_direction[1] - 0.6) < 1e-15 &&
                fabs(r->sun_direction[2] - 0.8) < 1e-15 && r->sun_strength == 2.5);
    assert_null(r->environment);
    assert_int_equal(r->labels, SP_BACKGROUND_LABELS_COCO);
    assert_string_equal(r->labels_image, "0001.png");
    assert_null(r->depth);
    assert_int_equal(r->trajectory_count, 0);
    sp_database_free(db);
    sp_diagnostics_free(d);
}

/* One bad background: the database is refused, and the message names the
 * file and line. */
static void expect_bad(const char *xml, int line, const char *words)
{
    clear_backgrounds();
    tu_put(dir, "backgrounds/bad.xml", xml);
    sp_diagnostics *d;
    sp_database *db = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    assert_int_equal(sp_database_open(dir, d, &db), SP_ERROR_INVALID_INPUT);
    assert_null(db);
    char file[4200];
    snprintf(file, sizeof file, "%s/backgrounds/bad.xml", dir);
    int found = 0;
    for (size_t i = 0; i < sp_diagnostics_count(d) && !found; i++)
        found = !strcmp(sp_diagnostics_file(d, i), file) && sp_diagnostics_line(d, i) == line &&
                strstr(sp_diagnostics_message(d, i), words);
    if (!found) {
        fprintf(stderr, "wanted %s:%d: ...%s...; got:\n", file, line, words);
        sp_diagnostics_print(d, stderr);
    }
    sp_diagnostics_free(d);
    assert_true(found);
}

#define HEAD "<background id=\"b\" image=\"photos/000000.png\" width=\"640\" height=\"480\">\n"
#define CAM "  <camera convention=\"opencv\" fx=\"500\" fy=\"500\" cx=\"319.5\" cy=\"239.5\"/>\n"
#define GROUND "  <ground height=\"1.5\"/>\n"
#define HEAD_A "<background id=\"a\" image=\"photos/a.png\" width=\"64\" height=\"48\">\n"

static void bad_backgrounds(void **state)
{
    (void)state;
    expect_bad(HEAD GROUND "</background>\n", 1, "has no <camera>");
    expect_bad(HEAD "  <camera convention=\"opencv\" fx=\"0\" fy=\"500\" cx=\"1\" cy=\"1\"/>\n"
               GROUND "</background>\n", 2, "fx '0' is out of range");
    expect_bad(HEAD "  <camera fx=\"500\" fy=\"500\" cx=\"1\" cy=\"1\" convention=\"opencv\"/>\n"
               "</background>\n", 1, "neither <ground> nor <pose>");
    expect_bad(HEAD CAM GROUND "  <trajectory points=\"10 10 700 20\"/>\n</background>\n", 4,
               "outside the 640x480 image");
    expect_bad(HEAD CAM GROUND "  <trajectory points=\"10 10\"/>\n</background>\n", 4,
               "at least two points");
    expect_bad(HEAD CAM GROUND "  <lighting environment=\"moon\"/>\n</background>\n", 1,
               "no such environment");
    expect_bad(HEAD CAM "  <ground height=\"1.5\" pitch=\"95\"/>\n</background>\n", 3,
               "pitch must be within");
    expect_bad(HEAD CAM "  <pose matrix=\"2 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\"/>\n</background>\n",
               3, "must be rigid");
    expect_bad(HEAD "  <camera kitti=\"calib/missing.txt\"/>\n" GROUND "</background>\n", 2,
               "does not exist");
    tu_put(dir, "calib/short.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n");
    expect_bad(HEAD "  <camera kitti=\"calib/short.txt\"/>\n" GROUND "</background>\n", 2,
               "not usable");
    expect_bad(HEAD "  <camera kitti=\"calib/000000.txt\" camera=\"5\"/>\n" GROUND
               "</background>\n", 2, "cameras are 0 to 3");
    tu_put(dir, "label_2/bad.txt", "Car 0 9 0 0 0 1 1 1 1 1 0 0 5 0\n");
    expect_bad(HEAD CAM GROUND "  <labels kitti=\"label_2/bad.txt\"/>\n</background>\n", 4,
               "label file is not usable");
    expect_bad(HEAD CAM GROUND "  <depth file=\"../outside.png\"/>\n</background>\n", 4,
               "depth map");
    expect_bad("<background id=\"b\" image=\"photos/none.png\" width=\"640\" height=\"480\">\n"
               CAM GROUND "</background>\n", 1, "does not exist");
    expect_bad("<background id=\"b\" image=\"photos/000000.png\" width=\"640.5\" "
               "height=\"480\">\n" CAM GROUND "</background>\n", 1, "whole numbers");
    clear_backgrounds();
}


static void png(const char *rel, int w, int h)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, rel);
    float *px = calloc((size_t)w * h * 3, sizeof *px);
    assert_non_null(px);
    char *err = NULL;
    assert_int_equal(sp__png_write(path, px, w, h, 3, 8, 1, &err), SP_OK);
    free(err);
    free(px);
}

static int check_cli(char **out)
{
    char cmd[4400];
    snprintf(cmd, sizeof cmd, "'%s' check --db '%s' 2>&1", SP_CLI_PATH, dir);
    return tu_run(cmd, out);
}

static void image_sizes(void **state)
{
    (void)state;
    clear_backgrounds();
    png("photos/a.png", 64, 48);
    png("photos/a_depth.png", 64, 48);
    png("photos/a_free.png", 32, 24);
    tu_put(dir, "backgrounds/a.xml", HEAD_A CAM GROUND "  <depth file=\"photos/a_depth.png\"/>\n"
                             "</background>\n");
    sp_diagnostics *d;
    sp_database *db = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    assert_int_equal(sp_database_open(dir, d, &db), SP_OK);
    uint32_t w, h;
    char path[4200];
    snprintf(path, sizeof path, "%s/photos/a_free.png", dir);
    assert_int_equal(sp_image_size(path, &w, &h, d), SP_OK);
    assert_true(w == 32 && h == 24);
    snprintf(path, sizeof path, "%s/hdri/forest.exr", dir);   /* not an image */
    assert_int_not_equal(sp_image_size(path, &w, &h, d), SP_OK);
    sp_diagnostics_clear(d);
    assert_int_equal(sp_database_check_backgrounds(db, d), SP_OK);
    assert_int_equal(sp_diagnostics_count(d), 0);
    sp_database_free(db);
    char *out = NULL;
    assert_int_equal(check_cli(&out), 0);
    assert_non_null(strstr(out, "1 backgrounds,"));
    free(out);
    /* the occupancy map is 32x24, the background 64x48 */
    tu_put(dir, "backgrounds/a.xml", HEAD_A CAM GROUND "  <occupancy file=\"photos/a_free.png\"/>\n"
                             "</background>\n");
    assert_int_equal(sp_database_open(dir, d, &db), SP_OK);
    assert_int_equal(sp_database_check_backgrounds(db, d), SP_ERROR_INVALID_INPUT);
    char file[4200];
    snprintf(file, sizeof file, "%s/backgrounds/a.xml", dir);
    assert_string_equal(sp_diagnostics_file(d, 0), file);
    assert_int_equal(sp_diagnostics_line(d, 0), 1);
    assert_non_null(strstr(sp_diagnostics_message(d, 0), "is 32x24, but the background is "
                                                          "declared 64x48"));
    sp_database_free(db);
    sp_diagnostics_free(d);
    int rc = check_cli(&out);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "a.xml:1: background 'a': the occupancy map"));
    free(out);
    clear_backgrounds();
}

/* COCO label files through sp_database_check_backgrounds and `synthpipe
 * check` (the reader the composite uses, io/coco_read.c): one image per
 * line, one annotation per line, so each problem's line is known. */
#define COCO_HEAD                                                                      \
    "{\"images\": [\n"                                                               \
    "  {\"id\": 1, \"file_name\": \"a.png\", \"width\": 64, \"height\": 48},\n"           \
    "  {\"id\": 2, \"file_name\": \"b.png\", \"width\": 64, \"height\": 48}],\n"          \
    " \"categories\": [{\"id\": 3, \"name\": \"car\"}],\n"                              \
    " \"annotations\": [\n"
#define ANN_GOOD                                                                       \
    "  {\"id\": 10, \"image_id\": 1, \"category_id\": 3, \"bbox\": [4, 5, 10, 8], "       \
    "\"segmentation\": [[4, 5, 14, 5, 14, 13, 4, 13]]},\n"                              \
    "  {\"id\": 11, \"image_id\": 1, \"category_id\": 3, \"bbox\": [0, 0, 64, 48], "       \
    "\"segmentation\": {\"size\": [48, 64], \"counts\": [0, 3072]}},\n"                 \
    "  {\"id\": 12, \"image_id\": 2, \"category_id\": 3, \"bbox\": [63.5, 47.5, 1, 1]}"
#define COCO_BG(IMAGE)                                                                 \
    HEAD_A CAM GROUND "  <labels coco=\"labels/instances.json\" image=\"" IMAGE "\"/>\n" \
    "</background>\n"

/* The labels file as given; the check refuses it with labels file:line
 * and words, and names the background at its line 1. */
static void expect_coco_bad(const char *json, int line, const char *words)
{
    tu_put(dir, "labels/instances.json", json);
    sp_database *db = NULL;
    sp_diagnostics *d;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    assert_int_equal(sp_database_open(dir, d, &db), SP_OK);
    assert_int_equal(sp_database_check_backgrounds(db, d), SP_ERROR_INVALID_INPUT);
    char file[4200], bg[4200];
    snprintf(file, sizeof file, "%s/labels/instances.json", dir);
    snprintf(bg, sizeof bg, "%s/backgrounds/a.xml", dir);
    int found = 0, named = 0;
    for (size_t i = 0; i < sp_diagnostics_count(d); i++) {
        found |= !strcmp(sp_diagnostics_file(d, i), file) && sp_diagnostics_line(d, i) == line &&
                 strstr(sp_diagnostics_message(d, i), words) != NULL;
        named |= !strcmp(sp_diagnostics_file(d, i), bg) && sp_diagnostics_line(d, i) == 1 &&
                 strstr(sp_diagnostics_message(d, i),
                        "background 'a': its COCO labels 'labels/instances.json'") != NULL;
    }
    if (!found || !named) {
        fprintf(stderr, "wanted %s:%d: ...%s...; got:\n", file, line, words);
        sp_diagnostics_print(d, stderr);
    }
    assert_true(found && named);
    sp_database_free(db);
    sp_diagnostics_free(d);
    /* synthpipe check: the same line, exit 2 */
    char *out = NULL;
    char want[4400];
    snprintf(want, sizeof want, "%s:%d: ", file, line);
    assert_int_equal(check_cli(&out), 2);
    if (!strstr(out, want) || !strstr(out, words))
        fprintf(stderr, "synthpipe check said:\n%s\n", out);
    assert_non_null(strstr(out, want));
    assert_non_null(strstr(out, words));
    free(out);
}

static void coco_labels_check(void **state)
{
    (void)state;
    clear_backgrounds();
    png("photos/a.png", 64, 48);
    tu_put(dir, "backgrounds/a.xml", COCO_BG("a.png"));
    /* a good file: polygon, RLE, a box on the image's last pixel */
    tu_put(dir, "labels/instances.json", COCO_HEAD ANN_GOOD "]}\n");
    sp_database *db = NULL;
    sp_diagnostics *d;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    assert_int_equal(sp_database_open(dir, d, &db), SP_OK);
    assert_int_equal(sp_database_check_backgrounds(db, d), SP_OK);
    assert_int_equal(sp_diagnostics_count(d), 0);
    sp_database_free(db);
    sp_diagnostics_free(d);
    char *out = NULL;
    assert_int_equal(check_cli(&out), 0);
    assert_non_null(strstr(out, "1 backgrounds,"));
    free(out);

    /* malformed JSON: Jansson's line */
    expect_coco_bad(COCO_HEAD ANN_GOOD ",\n  {\"id\": 13,, }]}\n", 9, "not valid JSON");
    /* not a COCO instances file: the root's line */
    expect_coco_bad("\n\n{\"images\": []}\n", 3, "not a COCO instances file");
    /* no image of the background's file_name: the "images" key's line */
    tu_put(dir, "backgrounds/a.xml", COCO_BG("c.png"));
    expect_coco_bad(COCO_HEAD ANN_GOOD "]}\n", 1, "no image has the file_name \"c.png\"");
    tu_put(dir, "backgrounds/a.xml", COCO_BG("a.png"));
    /* the image entry of another size: its line */
    expect_coco_bad("{\"images\": [\n  {\"id\": 2, \"file_name\": \"b.png\", \"width\": 64, "
                    "\"height\": 48},\n  {\"id\": 1, \"file_name\": \"a.png\", \"width\": 32, "
                    "\"height\": 48}],\n \"categories\": [], \"annotations\": []}\n",
                    3, "is 32x48 pixels, the photo 64x48");
    /* a category that is not in the file: the annotation's line */
    expect_coco_bad(COCO_HEAD ANN_GOOD ",\n  {\"id\": 13, \"image_id\": 1, \"category_id\": 9, "
                    "\"bbox\": [1, 1, 2, 2]}]}\n",
                    9, "category_id 9 is not one of the file's categories");
    /* a bbox outside the image (more than a pixel) */
    expect_coco_bad(COCO_HEAD ANN_GOOD ",\n  {\"id\": 13, \"image_id\": 1, \"category_id\": 3, "
                    "\"bbox\": [60, 40, 6, 9.5]}]}\n",
                    9, "bbox [60, 40, 6, 9.5] reaches outside the 64x48 image");
    expect_coco_bad(COCO_HEAD "  {\"id\": 13, \"image_id\": 1, \"category_id\": 3, "
                    "\"bbox\": [-1.5, 0, 6, 9]}]}\n",
                    6, "reaches outside the 64x48 image");
    /* an RLE of another size; an RLE whose counts do not cover the image */
    expect_coco_bad(COCO_HEAD ANN_GOOD ",\n  {\"id\": 13, \"image_id\": 1, \"category_id\": 3, "
                    "\"bbox\": [0, 0, 1, 1], \"segmentation\": {\"size\": [64, 48], "
                    "\"counts\": [0, 3072]}}]}\n",
                    9, "the RLE's size is [64, 48], the image is 64x48");
    expect_coco_bad(COCO_HEAD "  {\"id\": 13, \"image_id\": 1, \"category_id\": 3, "
                    "\"bbox\": [0, 0, 1, 1], \"segmentation\": {\"size\": [48, 64], "
                    "\"counts\": [5, 3000]}}]}\n",
                    6, "the RLE counts cover 3005 pixels, the image has 3072");
    /* a polygon drawn on a larger image */
    expect_coco_bad(COCO_HEAD ANN_GOOD ",\n  {\"id\": 13, \"image_id\": 1, \"category_id\": 3, "
                    "\"bbox\": [4, 5, 10, 8], \"segmentation\": [[4, 5, 140, 5, 14, 13]]}]}\n",
                    9, "the polygon point (140, 5) lies outside the 64x48 image");
    /* an annotation of another image is not read for this one: b.png's
     * bad box does not concern background a */
    tu_put(dir, "labels/instances.json", COCO_HEAD ANN_GOOD ",\n  {\"id\": 13, \"image_id\": 2, "
                                 "\"category_id\": 9, \"bbox\": [1, 1, 2, 2]}]}\n");
    assert_int_equal(check_cli(&out), 0);
    free(out);
    /* two backgrounds on one file, the second's image has the bad
     * annotation: only it is named (the file parsed once) */
    tu_put(dir, "backgrounds/b.xml", "<background id=\"b\" image=\"photos/a.png\" width=\"64\" "
                             "height=\"48\">\n" CAM GROUND
                             "  <labels coco=\"labels/instances.json\" image=\"b.png\"/>\n"
                             "</background>\n");
    assert_int_equal(check_cli(&out), 2);
    assert_non_null(strstr(out, "instances.json:9: annotations[3] (id 13): category_id 9"));
    assert_non_null(strstr(out, "b.xml:1: background 'b': its COCO labels"));
    assert_null(strstr(out, "background 'a'"));
    free(out);
    clear_backgrounds();
}

/* A KITTI label file with a malformed line: sp_database_open reads it
 * (the composite's reader, sp_kitti_labels_read), so `synthpipe check`
 * names the label file's line and exits 2. */
static void kitti_labels_check(void **state)
{
    (void)state;
    clear_backgrounds();
    png("photos/a.png", 64, 48);
    tu_put(dir, "label_2/a.txt",
        "Car 0.00 0 -1.57 10.00 20.00 30.00 40.00 1.50 1.60 3.90 -4.00 1.60 12.00 -1.50\n"
        "Car 0.00 0 -1.57 10.00 20.00 30.00 1.50 1.60 3.90 -4.00 1.60 12.00 -1.50\n");
    tu_put(dir, "backgrounds/a.xml", HEAD_A CAM GROUND "  <labels kitti=\"label_2/a.txt\"/>\n"
                             "</background>\n");
    char *out = NULL;
    assert_int_equal(check_cli(&out), 2);
    char want[4400];
    snprintf(want, sizeof want, "%s/label_2/a.txt:2: ", dir);
    if (!strstr(out, want))
        fprintf(stderr, "synthpipe check said:\n%s\n", out);
    assert_non_null(strstr(out, want));
    assert_non_null(strstr(out, "a.xml:4: <labels kitti=\"label_2/a.txt\">: the label file is "
                                "not usable"));
    free(out);
    /* the good line alone: ok */
    tu_put(dir, "label_2/a.txt",
        "Car 0.00 0 -1.57 10.00 20.00 30.00 40.00 1.50 1.60 3.90 -4.00 1.60 12.00 -1.50\n");
    assert_int_equal(check_cli(&out), 0);
    free(out);
    clear_backgrounds();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(good_backgrounds),
        cmocka_unit_test(bad_backgrounds),
        cmocka_unit_test(image_sizes),
        cmocka_unit_test(coco_labels_check),
        cmocka_unit_test(kitti_labels_check),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
