/*
 * import_cmd.c - `synthpipe import-kitti` (docs/cli.md): a folder of the
 * KITTI object benchmark (image_2/NNNNNN.png, calib/NNNNNN.txt, optional
 * label_2/NNNNNN.txt) becomes background items of an existing database
 * (docs/format-database.md#backgrounds).
 *
 * Every frame is checked first (the calibration and labels with the
 * synthpipe/kitti.h readers, the photo's size with sp_image_size); any
 * problem: all of them on stderr, exit 2, nothing written.  Then the files
 * are copied to DB/photos/kitti/{image_2,calib,label_2}/ and the items
 * written to DB/backgrounds/kitti_NNNNNN.xml, each through a temporary name
 * (ds_write_atomic); a file whose content is already the same is left alone,
 * so that importing again changes nothing.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "cli.h"
#include "dataset.h"
#include "synthpipe/camera.h"
#include "synthpipe/database.h"
#include "synthpipe/images.h"
#include "synthpipe/kitti.h"
#include "synthpipe/numbers.h"
#include "synthpipe/status.h"

enum { EXIT_OK = 0, EXIT_INTERNAL = 1, EXIT_BAD_INPUT = 2 };

const char cli_usage_import_kitti[] =
    "usage: synthpipe import-kitti KITTI_DIR --db DB [options]\n"
    "\n"
    "Turns a folder of the KITTI object benchmark (image_2/NNNNNN.png,\n"
    "calib/NNNNNN.txt, optional label_2/NNNNNN.txt) into backgrounds of the\n"
    "database DB: the files are copied to DB/photos/kitti/ and each frame gets\n"
    "DB/backgrounds/kitti_NNNNNN.xml.  Everything is checked first; any problem\n"
    "is printed as file:line and nothing is written (exit 2).  Importing again\n"
    "leaves identical files alone.\n"
    "\n"
    "options:\n"
    "  --camera N        the rectified camera 0-3 of the photos (default 2)\n"
    "  --height M        camera height above the ground in metres (default 1.65)\n"
    "  --pitch DEG       degrees down from the horizon (default 0)\n"
    "  --roll DEG        degrees, right side up for > 0 (default 0)\n"
    "  --first N         only frames numbered N or more\n"
    "  --count N         at most N frames\n"
    "  --tags \"A B\"      tags of every imported background\n"
    "  --pool \"P ...\"    pools (train val test) of every imported background\n"
    "  --lighting ENV    an environment of DB that lights inserted objects\n"
    "  --quiet           no summary line\n";

typedef struct frame {
    char *stem;                 /* "000000" */
    uint64_t number;
    char *src_image, *src_calib, *src_label;   /* src_label NULL when none */
    uint32_t width, height;
} frame;

static int cmp_frame(const void *a, const void *b)
{
    const frame *x = a, *y = b;
    if (x->number != y->number)
        return x->number < y->number ? -1 : 1;
    return strcmp(x->stem, y->stem);
}

static void frames_free(frame *f, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        free(f[i].stem);
        free(f[i].src_image);
        free(f[i].src_calib);
        free(f[i].src_label);
    }
    free(f);
}

/* A token of the database's syntax: one or more of A-Z a-z 0-9 _ . - */
static int is_token_char(char c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
           c == '_' || c == '.' || c == '-';
}

/* A white-space separated list of tokens (at least one); pools_only: each
 * one of train, val, test.  0 when good. */
static int check_list(const char *s, int pools_only)
{
    size_t n = 0;
    const char *p = s;
    while (*p) {
        while (*p == ' ' || *p == '\t')
            p++;
        if (!*p)
            break;
        const char *b = p;
        while (*p && *p != ' ' && *p != '\t') {
            if (!is_token_char(*p))
                return -1;
            p++;
        }
        size_t len = (size_t)(p - b);
        if (pools_only && !((len == 5 && !strncmp(b, "train", 5)) ||
                            (len == 3 && !strncmp(b, "val", 3)) ||
                            (len == 4 && !strncmp(b, "test", 4))))
            return -1;
        n++;
    }
    return n ? 0 : -1;
}

static int check_tags(const char *s)
{
    return check_list(s, 0);
}

static int check_pools(const char *s)
{
    return check_list(s, 1);
}

/* The frames of dir/image_2: files named by digits and ".png". */
static int list_frames(const char *kitti_dir, frame **out, size_t *count)
{
    *out = NULL;
    *count = 0;
    char *img_dir = cli_join_path(kitti_dir, "image_2");
    if (!img_dir)
        return -1;
    DIR *d = opendir(img_dir);
    if (!d) {
        int e = errno;
        fprintf(stderr, "synthpipe import-kitti: %s: %s\n", img_dir, strerror(e));
        free(img_dir);
        return e == ENOENT || e == ENOTDIR ? EXIT_BAD_INPUT : EXIT_INTERNAL;
    }
    size_t cap = 0;
    frame *f = NULL;
    int rc = 0;
    for (struct dirent *e; rc == 0 && (e = readdir(d)) != NULL;) {
        const char *name = e->d_name;
        size_t len = strlen(name), digits = 0;
        while (digits < len && name[digits] >= '0' && name[digits] <= '9')
            digits++;
        if (digits == 0 || digits > 18 || len != digits + 4 || strcmp(name + digits, ".png"))
            continue;
        if (*count == cap) {
            size_t nc = cap ? cap * 2 : 64;
            frame *nf = realloc(f, nc * sizeof *nf);
            if (!nf) {
                rc = EXIT_INTERNAL;
                break;
            }
            f = nf;
            cap = nc;
        }
        frame *fr = &f[*count];
        memset(fr, 0, sizeof *fr);
        fr->stem = strndup(name, digits);
        fr->src_image = cli_join_path(img_dir, name);
        fr->number = strtoull(name, NULL, 10);
        (*count)++;
        if (!fr->stem || !fr->src_image)
            rc = EXIT_INTERNAL;
    }
    closedir(d);
    free(img_dir);
    if (rc == 0 && *count)
        qsort(f, *count, sizeof *f, cmp_frame);
    *out = f;
    return rc;
}

/* path holds exactly data[0..len)? */
static int same_content(const char *path, const char *data, size_t len)
{
    size_t have = 0;
    char *old = ds_read_file(path, &have);
    int same = old && have == len && memcmp(old, data, len) == 0;
    free(old);
    return same;
}

/* Write data to path (creating its folder) unless it is already there.
 * 0, or -1 after a message. */
static int put_file(const char *path, const char *data, size_t len, size_t *written)
{
    if (same_content(path, data, len))
        return 0;
    char *dir = strdup(path);
    if (!dir)
        return -1;
    char *slash = strrchr(dir, '/');
    if (slash && slash != dir) {
        *slash = '\0';
        if (ds_mkdirs(dir) != 0) {
            fprintf(stderr, "synthpipe import-kitti: %s: %s\n", dir, strerror(errno));
            free(dir);
            return -1;
        }
    }
    free(dir);
    if (ds_write_atomic(path, data, len) != 0) {
        fprintf(stderr, "synthpipe import-kitti: %s: %s\n", path, strerror(errno));
        return -1;
    }
    (*written)++;
    return 0;
}

/* Copy src to DB/rel. */
static int copy_file(const char *src, const char *db_dir, const char *rel, size_t *written)
{
    size_t len = 0;
    char *data = ds_read_file(src, &len);
    if (!data) {
        fprintf(stderr, "synthpipe import-kitti: %s: %s\n", src, strerror(errno));
        return -1;
    }
    char *dst = cli_join_path(db_dir, rel);
    int rc = dst ? put_file(dst, data, len, written) : -1;
    free(dst);
    free(data);
    return rc;
}

static char *fmt_num(double v, char buf[SP_DOUBLE_BUFSIZE])
{
    sp_format_double(buf, v);
    return buf;
}

/* The background item of frame f. */
static char *background_xml(const frame *f, int camera, double height, double pitch,
                            double roll, const char *tags, const char *pool,
                            const char *lighting)
{
    char h[SP_DOUBLE_BUFSIZE], p[SP_DOUBLE_BUFSIZE], r[SP_DOUBLE_BUFSIZE];
    char *labels = f->src_label ? ds_printf("  <labels kitti=\"photos/kitti/label_2/%s.txt\"/>\n",
                                            f->stem)
                                : strdup("");
    char *light = lighting ? ds_printf("  <lighting environment=\"%s\"/>\n", lighting)
                           : strdup("");
    char *tag_attr = tags ? ds_printf(" tags=\"%s\"", tags) : strdup("");
    char *pool_attr = pool ? ds_printf(" pool=\"%s\"", pool) : strdup("");
    char *xml = NULL;
    if (labels && light && tag_attr && pool_attr)
        xml = ds_printf("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                        "<!-- imported by synthpipe import-kitti -->\n"
                        "<background id=\"kitti_%s\" image=\"photos/kitti/image_2/%s.png\" "
                        "width=\"%u\" height=\"%u\"%s%s>\n"
                        "  <camera kitti=\"photos/kitti/calib/%s.txt\" camera=\"%d\"/>\n"
                        "  <ground height=\"%s\" pitch=\"%s\" roll=\"%s\"/>\n"
                        "%s%s</background>\n",
                        f->stem, f->stem, (unsigned)f->width, (unsigned)f->height, tag_attr,
                        pool_attr, f->stem, camera, fmt_num(height, h), fmt_num(pitch, p),
                        fmt_num(roll, r), light, labels);
    free(labels);
    free(light);
    free(tag_attr);
    free(pool_attr);
    return xml;
}

/* Check frame f: its calibration, labels and photo; problems to diag. */
static sp_status check_frame(const char *kitti_dir, frame *f, int camera,
                             sp_diagnostics *diag)
{
    sp_status worst = SP_OK;
    char *rel = ds_printf("calib/%s.txt", f->stem);
    f->src_calib = rel ? cli_join_path(kitti_dir, rel) : NULL;
    free(rel);
    rel = ds_printf("label_2/%s.txt", f->stem);
    char *label = rel ? cli_join_path(kitti_dir, rel) : NULL;
    free(rel);
    if (!f->src_calib || !label) {
        free(label);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    if (!ds_exists(f->src_calib)) {
        char *msg = ds_printf("no calibration: %s is missing", f->src_calib);
        sp_diagnostics_add(diag, f->src_image, 0, msg ? msg : "no calibration");
        free(msg);
        worst = SP_ERROR_INVALID_INPUT;
    } else {
        sp_kitti_calib calib;
        sp_status st = sp_kitti_calib_read(f->src_calib, diag, &calib);
        if (st == SP_OK) {
            sp_intrinsics k;
            double t[3];
            if (sp_kitti_camera(calib.P[camera], &k, t) != SP_OK) {
                char msg[96];
                snprintf(msg, sizeof msg, "P%d is not a rectified projection K [I | t]",
                         camera);
                sp_diagnostics_add(diag, f->src_calib, 0, msg);
                st = SP_ERROR_INVALID_INPUT;
            }
        }
        if (st != SP_OK)
            worst = st;
    }
    if (ds_exists(label)) {
        sp_kitti_label *labels = NULL;
        size_t n = 0;
        sp_status st = sp_kitti_labels_read(label, diag, &labels, &n);
        sp_kitti_labels_free(labels);
        if (st != SP_OK && worst == SP_OK)
            worst = st;
        f->src_label = label;
    } else {
        free(label);
    }
    sp_status st = sp_image_size(f->src_image, &f->width, &f->height, diag);
    if (st != SP_OK && worst == SP_OK)
        worst = SP_ERROR_INVALID_INPUT;
    return worst;
}

int cli_cmd_import_kitti(int argc, char **argv)
{
    const char *kitti_dir = NULL, *db_dir = NULL, *tags = NULL, *pool = NULL,
               *lighting = NULL;
    uint32_t camera = 2;
    double height = 1.65, pitch = 0, roll = 0;
    uint64_t first = 0, count = UINT64_MAX;
    int quiet = 0;
    const cli_opt opts[] = {
        {"--db", CLI_STRING, .dest = &db_dir},
        {"--camera", CLI_U32, .dest = &camera, .max = 3, .bad = "--camera needs 0, 1, 2 or 3, got"},
        {"--height", CLI_DOUBLE, .dest = &height},
        {"--pitch", CLI_DOUBLE, .dest = &pitch},
        {"--roll", CLI_DOUBLE, .dest = &roll},
        {"--first", CLI_U64, .dest = &first, .bad = "--first needs a frame number, got"},
        {"--count", CLI_U64, .dest = &count, .bad = "--count needs a number, got"},
        {"--tags", CLI_STRING, .dest = &tags, .check = check_tags,
         .bad = "--tags needs tokens (A-Z a-z 0-9 _ . -), got"},
        {"--pool", CLI_STRING, .dest = &pool, .check = check_pools,
         .bad = "--pool needs train, val, test, got"},
        {"--lighting", CLI_STRING, .dest = &lighting},
        {"--quiet", CLI_FLAG, .dest = &quiet}};
    const cli_command cmd = {"import-kitti", cli_usage_import_kitti, opts,
                             sizeof opts / sizeof *opts, 1};
    const char **operands;
    size_t noperands;
    int prc = cli_parse(&cmd, argc, argv, &operands, &noperands);
    if (prc != CLI_GO)
        return prc;
    kitti_dir = operands[0];
    free(operands);
    if (!kitti_dir)
        return cli_fail_usage("import-kitti", "a KITTI_DIR is required", NULL);
    if (!db_dir)
        return cli_fail_usage("import-kitti", "--db DB is required", NULL);
    double pose[16];
    if (sp_camera_ground_pose(height, pitch, roll, pose) != SP_OK)
        return cli_fail_usage("import-kitti",
                              "--height must be > 0 and --pitch within (-90, 90)", NULL);

    sp_diagnostics *diag;
    if (sp_diagnostics_new(&diag) != SP_OK)
        return EXIT_INTERNAL;
    sp_database *db = NULL;
    frame *frames = NULL;
    size_t nframes = 0;
    int rc = EXIT_OK;
    sp_status st = sp_database_open(db_dir, diag, &db);
    if (st != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        if (sp_diagnostics_count(diag) == 0)
            fprintf(stderr, "synthpipe import-kitti: %s: %s\n", db_dir, sp_status_string(st));
        rc = st == SP_ERROR_INVALID_INPUT || st == SP_ERROR_NOT_FOUND ? EXIT_BAD_INPUT
                                                                        : EXIT_INTERNAL;
        goto done;
    }
    size_t env;
    if (lighting && sp_database_find_environment(db, lighting, &env) != SP_OK) {
        fprintf(stderr, "synthpipe import-kitti: --lighting '%s' is not an environment of %s\n",
                lighting, db_dir);
        rc = EXIT_BAD_INPUT;
        goto done;
    }
    rc = list_frames(kitti_dir, &frames, &nframes);
    if (rc != 0)
        goto done;

    /* the selection: numbers >= first, at most count of them */
    size_t begin = 0;
    while (begin < nframes && frames[begin].number < first)
        begin++;
    size_t end = begin;
    while (end < nframes && (uint64_t)(end - begin) < count)
        end++;
    if (begin == end) {
        fprintf(stderr, "synthpipe import-kitti: %s/image_2: no frames NNNNNN.png%s\n",
                kitti_dir, nframes ? " in the selection (--first, --count)" : "");
        rc = EXIT_BAD_INPUT;
        goto done;
    }
    for (size_t i = begin; i + 1 < end; i++) {
        if (frames[i].number == frames[i + 1].number) {
            char *msg = ds_printf("the same frame number as %s", frames[i].src_image);
            sp_diagnostics_add(diag, frames[i + 1].src_image, 0, msg ? msg : "duplicate");
            free(msg);
            st = SP_ERROR_INVALID_INPUT;
        }
    }

    /* check everything before writing anything */
    for (size_t i = begin; i < end; i++) {
        sp_status s = check_frame(kitti_dir, &frames[i], (int)camera, diag);
        if (s == SP_ERROR_OUT_OF_MEMORY) {
            rc = EXIT_INTERNAL;
            goto done;
        }
        if (s != SP_OK && st == SP_OK)
            st = s;
        /* an id of the database held by another file */
        char id[64];
        snprintf(id, sizeof id, "kitti_%s", frames[i].stem);
        size_t bi;
        if (sp_database_find_background(db, id, &bi) == SP_OK) {
            const sp_background_info *b = sp_database_background(db, bi);
            char own[96];
            snprintf(own, sizeof own, "backgrounds/kitti_%s.xml", frames[i].stem);
            const char *sf = b->source_file ? b->source_file : "";
            size_t ls = strlen(sf), lo = strlen(own);
            if (ls < lo || strcmp(sf + ls - lo, own) != 0 ||
                (ls > lo && sf[ls - lo - 1] != '/')) {
                char *msg = ds_printf("background '%s' already exists; import-kitti would "
                                      "write a second one (%s)", id, own);
                sp_diagnostics_add(diag, sf, b->source_line, msg ? msg : "duplicate id");
                free(msg);
                st = SP_ERROR_INVALID_INPUT;
            }
        }
    }
    if (st != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        fprintf(stderr, "synthpipe import-kitti: nothing written\n");
        rc = EXIT_BAD_INPUT;
        goto done;
    }

    size_t written = 0;
    for (size_t i = begin; i < end && rc == EXIT_OK; i++) {
        const frame *f = &frames[i];
        char *r_img = ds_printf("photos/kitti/image_2/%s.png", f->stem);
        char *r_cal = ds_printf("photos/kitti/calib/%s.txt", f->stem);
        char *r_lab = ds_printf("photos/kitti/label_2/%s.txt", f->stem);
        char *r_xml = ds_printf("backgrounds/kitti_%s.xml", f->stem);
        char *xml = background_xml(f, (int)camera, height, pitch, roll, tags, pool, lighting);
        char *xml_path = r_xml ? cli_join_path(db_dir, r_xml) : NULL;
        if (!r_img || !r_cal || !r_lab || !xml || !xml_path ||
            copy_file(f->src_image, db_dir, r_img, &written) != 0 ||
            copy_file(f->src_calib, db_dir, r_cal, &written) != 0 ||
            (f->src_label && copy_file(f->src_label, db_dir, r_lab, &written) != 0) ||
            put_file(xml_path, xml, strlen(xml), &written) != 0)
            rc = EXIT_INTERNAL;
        free(r_img);
        free(r_cal);
        free(r_lab);
        free(r_xml);
        free(xml);
        free(xml_path);
    }
    if (rc == EXIT_OK && !quiet)
        printf("import-kitti: %zu frames into %s/backgrounds (%zu files written, the others "
               "unchanged)\n",
               end - begin, db_dir, written);
done:
    frames_free(frames, nframes);
    sp_database_free(db);
    sp_diagnostics_free(diag);
    if (fflush(stdout) != 0 && rc == EXIT_OK)
        rc = EXIT_INTERNAL;
    return rc;
}
