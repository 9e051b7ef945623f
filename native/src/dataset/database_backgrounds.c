/* database_backgrounds.c - backgrounds/ *.xml: photographs with their
 * camera, ground, depth, lighting and labels (docs/format-database.md). */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <string.h>

#include "dataset/database_internal.h"
#include <math.h>

#include "synthpipe/kitti.h"

static void read_background_camera(loader *L, const char *path, xml_node *c,
                                   sp_background_info *b)
{
    int line = sp__xml_line(c);
    const char *kitti = sp__db_file(L, path, c, "kitti", "KITTI calibration file");
    char *kitti_attr = sp__xml_attr(c, "kitti");
    if (kitti_attr) {
        free(kitti_attr);
        if (!kitti)
            return;
        double index = 2;
        if (sp__db_double(L, path, c, "camera", RANGE_NONNEG, &index) < 0)
            return;
        if (index != 0 && index != 1 && index != 2 && index != 3) {
            sp__db_report(L, path, line, "<camera camera=\"%g\">: KITTI cameras are 0 to 3", index);
            return;
        }
        char *full = sp__path_join(L->db->dir, kitti);
        sp_kitti_calib cal;
        sp_status st = full ? sp_kitti_calib_read(full, L->diag, &cal) : SP_ERROR_OUT_OF_MEMORY;
        free(full);
        if (st == SP_ERROR_OUT_OF_MEMORY) {
            L->oom = 1;
            return;
        }
        double t[3];
        if (st != SP_OK) {
            sp__db_report(L, path, line, "<camera kitti=\"%s\">: the calibration file is not usable "
                          "(see above)", kitti);
            return;
        }
        if (sp_kitti_camera(cal.P[(int)index], &b->camera, t) != SP_OK)
            sp__db_report(L, path, line, "<camera>: P%d of '%s' is not K [I | t]", (int)index, kitti);
        return;
    }
    char *conv = sp__xml_attr(c, "convention");
    double v[5] = {0, 0, 0, 0, 0};
    static const char *const names[5] = {"fx", "fy", "cx", "cy", "skew"};
    int bad = 0;
    for (int i = 0; i < 5; i++) {
        int rc = sp__db_double(L, path, c, names[i], i < 2 ? RANGE_POSITIVE : RANGE_ANY, &v[i]);
        if (rc < 0)
            bad = 1;
        else if (rc == 0 && i < 4) {
            sp__db_report(L, path, line, "<camera> needs fx, fy, cx and cy (or kitti=\"FILE\"); "
                          "%s is missing", names[i]);
            bad = 1;
        }
    }
    int opencv = conv && strcmp(conv, "opencv") == 0;
    if (!conv || (!opencv && strcmp(conv, "synthpipe") != 0)) {
        sp__db_report(L, path, line, "<camera> needs convention=\"opencv\" (pixel centres at integer "
                      "coordinates, as OpenCV and KITTI write K) or convention=\"synthpipe\" (pixel "
                      "(i, j) covers [i, i+1) x [j, j+1))");
        bad = 1;
    }
    free(conv);
    if (bad)
        return;
    b->camera = (sp_intrinsics){v[0], v[1], v[2] + (opencv ? 0.5 : 0),
                                v[3] + (opencv ? 0.5 : 0), v[4]};
}

static int read_background(loader *L, const char *path, xml_node *root, void *item)
{
    sp_background_info *b = item;
    sp_database *db = L->db;
    int line = b->source_line;
    sp__db_list(L, root, "tags", &b->tags, &b->tag_count, NULL);
    b->pools = sp__db_pools(L, root);
    b->depth_scale = 1;
    b->image = sp__db_file(L, path, root, "image", "background image");
    double w = 0, h = 0;
    sp__db_double(L, path, root, "width", RANGE_AT_LEAST_1, &w);
    sp__db_double(L, path, root, "height", RANGE_AT_LEAST_1, &h);
    if (w != floor(w) || h != floor(h) || w > 65536 || h > 65536)
        sp__db_report(L, path, line, "<background> width and height must be whole numbers of "
                      "pixels from 1 to 65536");
    else {
        b->width = (uint32_t)w;
        b->height = (uint32_t)h;
    }
    int cameras = 0, poses = 0, lights = 0, labels = 0;
    size_t ntraj = 0;
    for (xml_node *c = sp__xml_first_child(root); c; c = sp__xml_next(c))
        ntraj += sp__xml_is(c, "trajectory");
    sp_background_trajectory *traj =
        ntraj ? sp__db_alloc(db, ntraj * sizeof *traj) : NULL;
    if (ntraj && !traj)
        L->oom = 1;
    for (xml_node *c = sp__xml_first_child(root); c && !L->oom; c = sp__xml_next(c)) {
        int cl = sp__xml_line(c);
        if (sp__xml_is(c, "camera")) {
            if (cameras++)
                sp__db_report(L, path, cl, "<background> has more than one <camera>");
            else
                read_background_camera(L, path, c, b);
        } else if (sp__xml_is(c, "distortion")) {
            static const char *const k[5] = {"k1", "k2", "p1", "p2", "k3"};
            b->has_distortion = 1;
            for (int i = 0; i < 5; i++)
                sp__db_double(L, path, c, k[i], RANGE_ANY, &b->distortion[i]);
        } else if (sp__xml_is(c, "ground") || sp__xml_is(c, "pose")) {
            if (poses++) {
                sp__db_report(L, path, cl, "<background>: give one <ground> or one <pose>");
                continue;
            }
            if (sp__xml_is(c, "ground")) {
                b->has_ground = 1;
                sp__db_double(L, path, c, "height", RANGE_POSITIVE, &b->ground_height);
                sp__db_double(L, path, c, "pitch", RANGE_ANY, &b->ground_pitch);
                sp__db_double(L, path, c, "roll", RANGE_ANY, &b->ground_roll);
                if (b->ground_height > 0 &&
                    sp_camera_ground_pose(b->ground_height, b->ground_pitch, b->ground_roll,
                                          b->cam_to_world) != SP_OK)
                    sp__db_report(L, path, cl, "<ground>: the pitch must be within (-90, 90) degrees");
            } else {
                char *text = sp__xml_attr(c, "matrix");
                double m[16];
                if (!text || sp__parse_doubles(text, m, 16) != 0)
                    sp__db_report(L, path, cl, "<pose matrix>: the camera-to-world matrix, 16 "
                                  "numbers, row-major");
                else if (sp_camera_pose_check(m) != SP_OK)
                    sp__db_report(L, path, cl, "<pose> must be rigid (a rotation and a "
                                  "translation, last row 0 0 0 1)");
                else
                    memcpy(b->cam_to_world, m, sizeof m);
                free(text);
            }
        } else if (sp__xml_is(c, "depth")) {
            b->depth = sp__db_file(L, path, c, "file", "depth map");
            sp__db_double(L, path, c, "scale", RANGE_POSITIVE, &b->depth_scale);
        } else if (sp__xml_is(c, "occupancy")) {
            b->occupancy = sp__db_file(L, path, c, "file", "occupancy map");
        } else if (sp__xml_is(c, "trajectory")) {
            sp_background_trajectory *t = &traj[b->trajectory_count++];
            t->name = sp__db_attr(L, c, "name");
            t->source_line = cl;
            char *text = sp__xml_attr(c, "points");
            sp__strlist tok = {0};
            if (text && sp__strlist_split(&tok, text) != SP_OK)
                L->oom = 1;
            size_t n = tok.count;
            double *pts = n ? sp__db_alloc(db, n * sizeof *pts) : NULL;
            int bad = n < 4 || n % 2 != 0 || !pts;
            for (size_t i = 0; i < n && !bad; i++)
                bad = sp__parse_double(tok.items[i], &pts[i]) != 0;
            if (bad)
                sp__db_report(L, path, cl, "<trajectory points>: at least two points, each as "
                              "\"u v\" in pixels");
            else {
                for (size_t i = 0; i < n; i += 2)
                    if (b->width && (pts[i] < 0 || pts[i] > b->width || pts[i + 1] < 0 ||
                                     pts[i + 1] > b->height)) {
                        sp__db_report(L, path, cl, "<trajectory>: point %zu (%g, %g) is outside "
                                      "the %ux%u image", i / 2 + 1, pts[i], pts[i + 1], b->width,
                                      b->height);
                        bad = 1;
                        break;
                    }
                t->points = pts;
                t->point_count = n / 2;
            }
            sp__strlist_free(&tok);
            free(text);
        } else if (sp__xml_is(c, "lighting")) {
            if (lights++) {
                sp__db_report(L, path, cl, "<background> has more than one <lighting>");
                continue;
            }
            b->environment = sp__db_attr(L, c, "environment");
            sp__db_double(L, path, c, "rotation", RANGE_ANY, &b->environment_rotation);
            char *sun = sp__xml_attr(c, "sun");
            if (sun) {
                double d[3];
                double len = 0;
                if (sp__parse_doubles(sun, d, 3) == 0)
                    len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                if (!(len > 0))
                    sp__db_report(L, path, cl, "<lighting sun>: a direction towards the sun, "
                                  "3 numbers, not all 0");
                else {
                    b->has_sun = 1;
                    for (int i = 0; i < 3; i++)
                        b->sun_direction[i] = d[i] / len;
                    b->sun_strength = 1;
                    sp__db_double(L, path, c, "strength", RANGE_NONNEG, &b->sun_strength);
                }
                free(sun);
            }
            if (!b->environment && !b->has_sun)
                sp__db_report(L, path, cl, "<lighting> needs environment=\"ID\" or sun=\"x y z\"");
        } else if (sp__xml_is(c, "labels")) {
            if (labels++) {
                sp__db_report(L, path, cl, "<background> has more than one <labels>");
                continue;
            }
            char *coco = sp__xml_attr(c, "coco"), *kit = sp__xml_attr(c, "kitti");
            if (!!coco == !!kit)
                sp__db_report(L, path, cl, "<labels> needs one of coco=\"FILE\" (with "
                              "image=\"FILE_NAME\") or kitti=\"FILE\"");
            else if (coco) {
                b->labels = SP_BACKGROUND_LABELS_COCO;
                b->labels_file = sp__db_file(L, path, c, "coco", "COCO labels file");
                b->labels_image = sp__db_attr(L, c, "image");
                if (!b->labels_image)
                    sp__db_report(L, path, cl, "<labels coco>: image=\"FILE_NAME\" names the photo "
                                  "in the COCO file");
            } else {
                b->labels = SP_BACKGROUND_LABELS_KITTI;
                b->labels_file = sp__db_file(L, path, c, "kitti", "KITTI label file");
                if (b->labels_file) {
                    char *full = sp__path_join(db->dir, b->labels_file);
                    sp_kitti_label *kl = NULL;
                    size_t kn = 0;
                    sp_status st = full ? sp_kitti_labels_read(full, L->diag, &kl, &kn)
                                        : SP_ERROR_OUT_OF_MEMORY;
                    free(full);
                    sp_kitti_labels_free(kl);
                    if (st == SP_ERROR_OUT_OF_MEMORY)
                        L->oom = 1;
                    else if (st != SP_OK)
                        sp__db_report(L, path, cl, "<labels kitti=\"%s\">: the label file is not "
                                      "usable (see above)", b->labels_file);
                }
            }
            free(coco);
            free(kit);
        }
    }
    b->trajectories = traj;
    if (!cameras)
        sp__db_report(L, path, line, "<background> '%s' has no <camera>: a background needs the "
                      "photo's calibration (fx fy cx cy, or kitti=\"calib file\")", b->id);
    else if (b->width && sp_intrinsics_check(&b->camera, b->width, b->height) != SP_OK &&
             b->camera.fx > 0)
        sp__db_report(L, path, line, "<background> '%s': the camera is not usable", b->id);
    if (!poses)
        sp__db_report(L, path, line, "<background> '%s' has neither <ground> nor <pose>: objects "
                      "cannot be placed without the camera's position", b->id);
    return 0;
}

/* Lighting environments refer to environments: checked once both are read. */
void sp__db_check_background_refs(loader *L)
{
    sp_database *db = L->db;
    for (size_t i = 0; i < db->background_count; i++) {
        const sp_background_info *b = &db->backgrounds[i];
        size_t k;
        if (b->environment &&
            sp_database_find_environment(db, b->environment, &k) != SP_OK)
            sp__db_report(L, b->source_file, b->source_line,
                          "<background> '%s': <lighting environment=\"%s\">: no such environment",
                          b->id, b->environment);
    }
}

SP__DB_ITEM_CMP(background_cmp, sp_background_info)

const sp__db_kind sp__db_backgrounds = SP__DB_KIND(
    sp_background_info, backgrounds, background, "background", "backgrounds", 0,
    background_cmp, read_background);
