/*
 * composite.c - rendered objects composited into the scene's background
 * photo (composite.h; docs/compositing.md#the-composite).
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <float.h>
#include <math.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "base/internal.h"
#include "io/exr.h"
#include "io/image_io.h"
#include "post/post.h"
#include "render/composite.h"
#include "render/render_internal.h"
#include "render/shading.h"

extern char **environ;

void sp__composite_free(sp__composite *c)
{
    if (!c)
        return;
    /* photo, depth, kitti and the objects' categories and masks are the
     * cache's (composite.h); the frame's pins of them go with the frame */
    free(c->coco);
    free(c->bg_sum);
    free(c->fg);
    free(c->out_fg);
    free(c->out_shadow);
    free(c->out_rgb);
    free(c->error);
    free(c);
}

/* --- loading, through the renderer's cache --------------------------------- */

/* Cached values (docs/renderer.md#resource-cache): an image as decoded, a
 * label file as read.  Immutable once put. */
typedef struct bg_image_res {
    uint32_t width, height;
    float *pixels;
} bg_image_res;

typedef struct bg_kitti_res {
    sp_kitti_label *labels;
    size_t count;
} bg_kitti_res;

typedef struct bg_coco_res {
    sp__coco_object *objects;   /* every annotation of the image, class or not */
    size_t count;
} bg_coco_res;

static void free_image_res(void *v)
{
    bg_image_res *r = v;
    free(r->pixels);
    free(r);
}

static void free_kitti_res(void *v)
{
    bg_kitti_res *r = v;
    sp_kitti_labels_free(r->labels);
    free(r);
}

static void free_coco_res(void *v)
{
    bg_coco_res *r = v;
    sp__coco_objects_free(r->objects, r->count);
    free(r);
}

/* A file of the background: inside the database folder, existing. */
static char *bg_file(const sp_frame *f, const char *attr, const char *rel, sp_diagnostics *diag)
{
    const char *why = NULL;
    char *full = NULL;
    int line = f->desc.background.line;
    if (sp__path_inside(sp_database_dir(f->renderer->db), rel, &full, &why) != 0) {
        sp__diag_addf(diag, f->desc.path, line, "<background %s=\"%s\">: %s", attr, rel, why);
        return NULL;
    }
    if (!sp__path_exists(full)) {
        sp__diag_addf(diag, f->desc.path, line, "<background %s>: %s does not exist", attr,
                      full);
        free(full);
        return NULL;
    }
    return full;
}

/* The cache key of a background file: what it is, how it was decoded
 * (decoding, length-prefixed: it may hold any character), the file's size
 * and modification time (a file changed on disk is another resource) and
 * its whole path (last: never cut).  *size: the file's bytes. */
static char *bg_key(const char *what, const char *decoding, const char *path, uint64_t *size)
{
    struct stat sb;
    long long bytes = 0, sec = 0;
    long nsec = 0;
    if (stat(path, &sb) == 0) {
        bytes = (long long)sb.st_size;
        sec = (long long)sb.st_mtim.tv_sec;
        nsec = (long)sb.st_mtim.tv_nsec;
    }
    *size = bytes > 0 ? (uint64_t)bytes : 0;
    return sp__asprintf("background-%s:%zu:%s:%lld:%lld.%09ld:%s", what, strlen(decoding),
                        decoding, bytes, sec, nsec, path);
}

/* The frame takes the pin of key the cache's get or put gave it. */
static const void *bg_keep(sp_frame *f, const char *key, void *value, sp_status *st)
{
    sp_status s = SP_OK;
    void *v = sp__frame_keep(f, key, value, &s);
    if (!v)
        *st = s;
    return v;
}

/* An image of the background, of the scene's size, decoded as cs with
 * channels channels, every value times scale (the depth map's metres per
 * unit; 1 for the photo): from the cache, or read and put there.  NULL
 * after a report. */
static const float *bg_image(sp_frame *f, const char *attr, const char *rel, sp_colorspace cs,
                             int channels, double scale, sp_diagnostics *diag, sp_status *st)
{
    char *path = bg_file(f, attr, rel, diag);
    if (!path) {
        *st = SP_ERROR_INVALID_INPUT;
        return NULL;
    }
    char decoding[64];
    snprintf(decoding, sizeof decoding, "%s:%d:%.17g",
             cs == SP_COLORSPACE_SRGB ? "srgb" : "linear", channels, scale);
    uint64_t file_bytes = 0;
    char *key = bg_key(attr, decoding, path, &file_bytes);
    if (!key) {
        free(path);
        *st = SP_ERROR_OUT_OF_MEMORY;
        return NULL;
    }
    bg_image_res *res = sp__cache_get(f->renderer->cache, key);
    const bg_image_res *got = NULL;
    if (res) {
        got = bg_keep(f, key, res, st);
    } else {
        sp__image img = {0};
        char *err = NULL;
        sp_status s = sp__image_read_channels(path, cs, channels, &img, &err);
        if (s != SP_OK) {
            sp__diag_addf(diag, f->desc.path, f->desc.background.line, "<background %s>: %s",
                          attr, err ? err : sp_status_string(s));
            *st = s == SP_ERROR_OUT_OF_MEMORY ? s : SP_ERROR_INVALID_INPUT;
        } else if (!(res = malloc(sizeof *res))) {
            *st = SP_ERROR_OUT_OF_MEMORY;
        } else {
            res->width = (uint32_t)img.width;
            res->height = (uint32_t)img.height;
            res->pixels = img.pixels;
            img.pixels = NULL;
            size_t n = (size_t)res->width * res->height * (size_t)channels;
            for (size_t i = 0; scale != 1.0 && i < n; i++)
                res->pixels[i] = (float)(res->pixels[i] * scale);
            sp_status ps = sp__cache_put(f->renderer->cache, key, res,
                                         n * sizeof *res->pixels + sizeof *res, file_bytes,
                                         free_image_res);
            if (ps == SP_OK)
                got = bg_keep(f, key, res, st);
            else
                *st = ps;
        }
        sp__image_free(&img);
        free(err);
    }
    const float *px = NULL;
    if (got && (got->width != f->desc.width || got->height != f->desc.height)) {
        sp__diag_addf(diag, f->desc.path, f->desc.background.line,
                      "<background %s>: %s is %ux%u pixels, the scene's image is %ux%u", attr,
                      path, got->width, got->height, f->desc.width, f->desc.height);
        *st = SP_ERROR_INVALID_INPUT;
    } else if (got) {
        px = got->pixels;
    }
    free(key);
    free(path);
    return px;
}

/* The photo's KITTI label file, from the cache or read (problems as
 * file:line). */
static const bg_kitti_res *bg_kitti(sp_frame *f, sp_diagnostics *diag, sp_status *st)
{
    const sp__desc_background *b = &f->desc.background;
    char *path = bg_file(f, "labels_file", b->labels_file, diag);
    if (!path) {
        *st = SP_ERROR_INVALID_INPUT;
        return NULL;
    }
    uint64_t file_bytes = 0;
    char *key = bg_key("kitti", "", path, &file_bytes);
    const bg_kitti_res *got = NULL;
    bg_kitti_res *res = key ? sp__cache_get(f->renderer->cache, key) : NULL;
    if (!key) {
        *st = SP_ERROR_OUT_OF_MEMORY;
    } else if (res) {
        got = bg_keep(f, key, res, st);
    } else if (!(res = calloc(1, sizeof *res))) {
        *st = SP_ERROR_OUT_OF_MEMORY;
    } else {
        sp_status s = sp_kitti_labels_read(path, diag, &res->labels, &res->count);
        if (s != SP_OK) {
            free_kitti_res(res);
            *st = s == SP_ERROR_OUT_OF_MEMORY ? s : SP_ERROR_INVALID_INPUT;
        } else {
            size_t bytes = sizeof *res + res->count * sizeof *res->labels;
            if ((s = sp__cache_put(f->renderer->cache, key, res, bytes, file_bytes,
                                   free_kitti_res)) == SP_OK)
                got = bg_keep(f, key, res, st);
            else
                *st = s;
        }
    }
    free(key);
    free(path);
    return got;
}

/* The annotations of the photo's image in its COCO file, from the cache
 * or read (problems as file:line).  The key holds the image's file_name
 * and size: they decide what is read. */
static const bg_coco_res *bg_coco(sp_frame *f, sp_diagnostics *diag, sp_status *st)
{
    const sp__desc_background *b = &f->desc.background;
    char *path = bg_file(f, "labels_file", b->labels_file, diag);
    if (!path) {
        *st = SP_ERROR_INVALID_INPUT;
        return NULL;
    }
    uint64_t file_bytes = 0;
    char *decoding = sp__asprintf("%ux%u:%s", f->desc.width, f->desc.height, b->labels_image);
    char *key = decoding ? bg_key("coco", decoding, path, &file_bytes) : NULL;
    free(decoding);
    const bg_coco_res *got = NULL;
    bg_coco_res *res = key ? sp__cache_get(f->renderer->cache, key) : NULL;
    if (!key) {
        *st = SP_ERROR_OUT_OF_MEMORY;
    } else if (res) {
        got = bg_keep(f, key, res, st);
    } else if (!(res = calloc(1, sizeof *res))) {
        *st = SP_ERROR_OUT_OF_MEMORY;
    } else {
        char *err = NULL;
        int eline = 0;
        sp_status s = sp__coco_read_image(path, b->labels_image, f->desc.width, f->desc.height,
                                          &res->objects, &res->count, &err, &eline);
        if (s != SP_OK) {
            sp__diag_addf(diag, path, eline, "%s", err ? err : sp_status_string(s));
            free_coco_res(res);
            *st = s == SP_ERROR_OUT_OF_MEMORY ? s : SP_ERROR_INVALID_INPUT;
        } else {
            size_t bytes = sizeof *res + res->count * sizeof *res->objects;
            for (size_t i = 0; i < res->count; i++)
                bytes += strlen(res->objects[i].category) + 1 +
                         (res->objects[i].mask ? (size_t)f->desc.width * f->desc.height : 0);
            if ((s = sp__cache_put(f->renderer->cache, key, res, bytes, file_bytes,
                                   free_coco_res)) == SP_OK)
                got = bg_keep(f, key, res, st);
            else
                *st = s;
        }
        free(err);
    }
    free(key);
    free(path);
    return got;
}

/* This frame's copy of the photo's COCO objects whose category is a
 * database class (by name, case-insensitive, as the KITTI labels' types):
 * the structs are the frame's, their category and mask the cache's. */
static sp_status coco_objects_of(sp_frame *f, const bg_coco_res *res)
{
    sp__composite *c = f->composite;
    const sp_database *db = f->renderer->db;
    c->coco = calloc(res->count ? res->count : 1, sizeof *c->coco);
    if (!c->coco)
        return SP_ERROR_OUT_OF_MEMORY;
    size_t kept = 0;
    for (size_t i = 0; i < res->count; i++) {
        sp__coco_object o = res->objects[i];
        for (size_t k = 0; k < sp_database_class_count(db) && !o.has_class; k++)
            if (strcasecmp(sp_database_class(db, k)->name, o.category) == 0) {
                o.has_class = 1;
                o.class_id = (uint32_t)sp_database_class(db, k)->id;
                o.class_name = sp_database_class(db, k)->name;
            }
        if (o.has_class)
            c->coco[kept++] = o;
    }
    c->coco_count = kept;
    return SP_OK;
}

/* The first failure is what the load returns (out of memory or invalid
 * input; every problem is reported). */
static void worse(sp_status *worst, sp_status st)
{
    if (*worst == SP_OK && st != SP_OK)
        *worst = st == SP_ERROR_OUT_OF_MEMORY ? st : SP_ERROR_INVALID_INPUT;
}

sp_status sp__composite_load(sp_frame *f, sp_diagnostics *diag)
{
    const sp__desc_background *b = &f->desc.background;
    sp__post_params *pp = &f->desc.post;
    const unsigned geometric = (1u << SP__POST_DISTORTION) | (1u << SP__POST_CHROMATIC_ABERRATION);
    if (pp->enabled & geometric) {
        sp__diag_addf(diag, f->desc.path, b->line,
                      "<background>: the scene's own <post> distortion or chromatic aberration "
                      "would move the objects against the photo; a background's lens is its "
                      "distortion attribute");
        return SP_ERROR_INVALID_INPUT;
    }
    sp__composite *c = calloc(1, sizeof *c);
    if (!c)
        return SP_ERROR_OUT_OF_MEMORY;
    f->composite = c;
    c->width = f->desc.width;
    c->height = f->desc.height;
    sp_status st = SP_OK, worst = SP_OK;
    c->photo = bg_image(f, "image", b->image, SP_COLORSPACE_SRGB, 3, 1.0, diag, &st);
    if (!c->photo)
        worse(&worst, st);
    if (b->depth) {
        st = SP_OK;
        c->depth = bg_image(f, "depth", b->depth, SP_COLORSPACE_LINEAR, 1, b->depth_scale, diag,
                            &st);
        if (!c->depth)
            worse(&worst, st);
    }
    if (b->labels == SP__LABELS_KITTI) {
        st = SP_OK;
        const bg_kitti_res *k = bg_kitti(f, diag, &st);
        if (k) {
            c->kitti = k->labels;
            c->kitti_count = k->count;
        } else {
            worse(&worst, st);
        }
    } else if (b->labels == SP__LABELS_COCO) {
        st = SP_OK;
        const bg_coco_res *o = bg_coco(f, diag, &st);
        if (!o)
            worse(&worst, st);
        else if ((st = coco_objects_of(f, o)) != SP_OK)
            worse(&worst, st);
    }
    if (worst != SP_OK)
        return worst;
    if (b->has_distortion) {
        /* the post stage's Brown-Conrady lens: the rendered layers and the
         * amodal masks go through it as through a <post type="distortion"> */
        sp__lens_brown5(b->distortion, &pp->lens);
        pp->enabled |= 1u << SP__POST_DISTORTION;
    }
    return SP_OK;
}

sp_status sp__composite_film(sp_frame *f)
{
    sp__composite *c = f->composite;
    if (f->out_width != c->width || f->out_height != c->height)
        return SP_ERROR_INVALID_ARGUMENT;   /* the photo fixes the picture's size */
    size_t n = (size_t)f->width * f->height;
    free(c->bg_sum);
    free(c->fg);
    c->bg_sum = calloc(3 * n, sizeof *c->bg_sum);
    c->fg = calloc(4 * n, sizeof *c->fg);
    return c->bg_sum && c->fg ? SP_OK : SP_ERROR_OUT_OF_MEMORY;
}

void sp__composite_normalize_row(sp_frame *f, uint32_t y, double inv)
{
    sp__composite *c = f->composite;
    for (size_t p = (size_t)y * f->width; p < (size_t)(y + 1) * f->width; p++) {
        for (int k = 0; k < 3; k++)
            c->fg[4 * p + (size_t)k] =
                (float)((f->sum[4 * p + (size_t)k] - c->bg_sum[3 * p + (size_t)k]) * inv);
        c->fg[4 * p + 3] = f->beauty[4 * p + 3];
    }
}

/* --- the composite --------------------------------------------------------- */

/* Depth along the view axis of the ground z = 0 (within the catcher's
 * square) seen through pinhole position (u, v) of the picture's grid;
 * INFINITY when the ray misses it. */
static float ground_depth(const sp_frame *f, double u, double v)
{
    if (f->ground_mode != SP__GROUND_CATCHER || !isfinite(u) || !isfinite(v))
        return INFINITY;
    sp__v3 org, dir;
    sp__camera_ray(f, u + f->os_left, v + f->os_top, &org, &dir);   /* film coordinates */
    if (!(dir.z < 0) || !(org.z > 0))
        return INFINITY;
    float t = -org.z / dir.z;
    float half = (float)(0.5 * f->desc.ground_size);
    float x = org.x + t * dir.x, y = org.y + t * dir.y;
    if (fabsf(x) > half || fabsf(y) > half)
        return INFINITY;
    const float *m = f->cam_to_world.m;   /* forward: the camera's -z axis */
    float along = -(dir.x * m[2] + dir.y * m[6] + dir.z * m[10]);
    return t * along;
}

/* Reinhard et al. 2001 ("Color transfer between images"): linear RGB ->
 * LMS -> log10 -> l alpha beta. */
static void to_lab(const float *rgb, double out[3])
{
    double r = rgb[0], g = rgb[1], b = rgb[2];
    double L = 0.3811 * r + 0.5783 * g + 0.0402 * b;
    double M = 0.1967 * r + 0.7244 * g + 0.0782 * b;
    double S = 0.0241 * r + 0.1288 * g + 0.8444 * b;
    L = log10(L > 1e-6 ? L : 1e-6);
    M = log10(M > 1e-6 ? M : 1e-6);
    S = log10(S > 1e-6 ? S : 1e-6);
    out[0] = (L + M + S) / sqrt(3.0);
    out[1] = (L + M - 2 * S) / sqrt(6.0);
    out[2] = (L - M) / sqrt(2.0);
}

static void from_lab(const double lab[3], float *rgb)
{
    double a = lab[0] / sqrt(3.0), b = lab[1] / sqrt(6.0), c = lab[2] / sqrt(2.0);
    double L = pow(10.0, a + b + c), M = pow(10.0, a + b - c), S = pow(10.0, a - 2 * b);
    rgb[0] = (float)(4.4679 * L - 3.5873 * M + 0.1193 * S);
    rgb[1] = (float)(-1.2186 * L + 2.3809 * M - 0.1624 * S);
    rgb[2] = (float)(0.0497 * L - 0.2439 * M + 1.2045 * S);
}

/* Colour matching (colour_match="statistics"): the objects' colour (fg
 * un-premultiplied) where an object is visible with coverage >= 0.5 (the
 * mask), and the photo's pixels around it (the ring: the mask's bounding
 * box widened by half its size on every side, minus the object pixels),
 * both in l alpha beta; the objects' colours are moved so that their mean
 * and standard deviation per channel become the ring's. */
static void colour_match(sp_frame *f, float *fg, const float *inst)
{
    sp__composite *c = f->composite;
    uint32_t w = f->out_width, h = f->out_height;
    uint32_t x0 = w, y0 = h, x1 = 0, y1 = 0;
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            size_t p = (size_t)y * w + x;
            if (inst[p] > 0 && fg[4 * p + 3] >= 0.5f) {
                if (x < x0) x0 = x;
                if (x > x1) x1 = x;
                if (y < y0) y0 = y;
                if (y > y1) y1 = y;
            }
        }
    c->matched = 0;
    if (x0 > x1)
        return;
    uint32_t mx = (x1 - x0 + 1) / 2, my = (y1 - y0 + 1) / 2;
    uint32_t rx0 = x0 > mx ? x0 - mx : 0, ry0 = y0 > my ? y0 - my : 0;
    uint32_t rx1 = x1 + mx < w ? x1 + mx : w - 1, ry1 = y1 + my < h ? y1 + my : h - 1;
    double s[2][6] = {{0}};   /* per set: sum, sum of squares per channel */
    double cnt[2] = {0, 0};
    for (uint32_t y = ry0; y <= ry1; y++)
        for (uint32_t x = rx0; x <= rx1; x++) {
            size_t p = (size_t)y * w + x;
            double lab[3];
            int set;
            if (inst[p] > 0 && fg[4 * p + 3] >= 0.5f) {
                float col[3];
                for (int k = 0; k < 3; k++)
                    col[k] = fg[4 * p + (size_t)k] / fg[4 * p + 3];
                to_lab(col, lab);
                set = 0;
            } else if (inst[p] == 0 && fg[4 * p + 3] == 0) {
                to_lab(&c->photo[3 * p], lab);
                set = 1;
            } else {
                continue;
            }
            cnt[set]++;
            for (int k = 0; k < 3; k++) {
                s[set][k] += lab[k];
                s[set][3 + k] += lab[k] * lab[k];
            }
        }
    if (cnt[0] < 1 || cnt[1] < 1)
        return;
    double mean[2][3], sd[2][3];
    for (int set = 0; set < 2; set++)
        for (int k = 0; k < 3; k++) {
            mean[set][k] = s[set][k] / cnt[set];
            double var = s[set][3 + k] / cnt[set] - mean[set][k] * mean[set][k];
            sd[set][k] = var > 0 ? sqrt(var) : 0;
            (set ? c->match_target : c->match_source)[k] = mean[set][k];
            (set ? c->match_target : c->match_source)[3 + k] = sd[set][k];
        }
    c->matched = 1;
    size_t n = (size_t)w * h;
    for (size_t p = 0; p < n; p++) {
        float a = fg[4 * p + 3];
        if (!(a > 0))
            continue;
        float col[3];
        for (int k = 0; k < 3; k++)
            col[k] = fg[4 * p + (size_t)k] / a;
        double lab[3];
        to_lab(col, lab);
        for (int k = 0; k < 3; k++) {
            double g = sd[0][k] > 1e-9 ? sd[1][k] / sd[0][k] : 1.0;
            lab[k] = (lab[k] - mean[0][k]) * g + mean[1][k];
        }
        from_lab(lab, col);
        for (int k = 0; k < 3; k++)
            fg[4 * p + (size_t)k] = (col[k] > 0 ? col[k] : 0) * a;
    }
}

/* The composite hook (sp_render_options.composite_hook, docs/compositing.md#hook):
 * CMD IMAGE MASK OUT through /bin/sh, in a private temporary folder. */
static sp_status run_hook(sp_frame *f, float *rgba)
{
    sp__composite *c = f->composite;
    const char *cmd = f->renderer->composite_hook;
    const char *tmp = getenv("TMPDIR");
    char *dir = sp__asprintf("%s/synthpipe-hook-XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!dir)
        return SP_ERROR_OUT_OF_MEMORY;
    if (!mkdtemp(dir)) {
        c->error = sp__asprintf("composite hook: cannot create a temporary folder %s: %s", dir,
                                strerror(errno));
        free(dir);
        return SP_ERROR_IO;
    }
    size_t n = (size_t)f->out_width * f->out_height;
    char *image = sp__asprintf("%s/image.png", dir), *mask = sp__asprintf("%s/mask.png", dir);
    char *out = sp__asprintf("%s/out.png", dir);
    float *rgb = malloc(3 * n * sizeof *rgb), *m = malloc(n * sizeof *m);
    char *err = NULL;
    sp_status st = SP_OK;
    if (!image || !mask || !out || !rgb || !m) {
        st = SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    const float *inst = f->post_ids[0];
    for (size_t p = 0; p < n; p++) {
        for (int k = 0; k < 3; k++)
            rgb[3 * p + (size_t)k] = rgba[4 * p + (size_t)k];
        m[p] = inst[p] > 0 ? 1.0f : 0.0f;
    }
    if ((st = sp__png_write(image, rgb, (int)f->out_width, (int)f->out_height, 3, 8, 1,
                            &err)) != SP_OK ||
        (st = sp__png_write(mask, m, (int)f->out_width, (int)f->out_height, 1, 8, 0, &err)) !=
            SP_OK) {
        c->error = sp__asprintf("composite hook: %s", err ? err : sp_status_string(st));
        goto done;
    }
    char *script = sp__asprintf("%s \"$1\" \"$2\" \"$3\"", cmd);
    if (!script) {
        st = SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    char *argv[] = {"sh", "-c", script, "sh", image, mask, out, NULL};
    pid_t pid;
    int rc = posix_spawn(&pid, "/bin/sh", NULL, NULL, argv, environ);
    int status = 0;
    if (rc == 0)
        while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
        }
    free(script);
    if (rc != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        c->error = rc ? sp__asprintf("composite hook '%s': cannot run /bin/sh: %s", cmd,
                                     strerror(rc))
                 : WIFEXITED(status)
                     ? sp__asprintf("composite hook '%s' exited with status %d", cmd,
                                    WEXITSTATUS(status))
                     : sp__asprintf("composite hook '%s' was killed by signal %d", cmd,
                                    WIFSIGNALED(status) ? WTERMSIG(status) : 0);
        st = SP_ERROR_INVALID_INPUT;
        goto done;
    }
    sp__image img = {0};
    st = sp__image_read_channels(out, SP_COLORSPACE_SRGB, 3, &img, &err);
    if (st != SP_OK) {
        c->error = sp__asprintf("composite hook '%s': its output: %s", cmd,
                                err ? err : sp_status_string(st));
        st = SP_ERROR_INVALID_INPUT;
    } else if ((uint32_t)img.width != f->out_width || (uint32_t)img.height != f->out_height) {
        c->error = sp__asprintf("composite hook '%s': its output is %dx%d pixels, the image "
                                "%ux%u", cmd, img.width, img.height, f->out_width,
                                f->out_height);
        st = SP_ERROR_INVALID_INPUT;
    } else {
        for (size_t p = 0; p < n; p++)
            for (int k = 0; k < 3; k++)
                rgba[4 * p + (size_t)k] = img.pixels[3 * p + (size_t)k];
        c->hooked = 1;
    }
    sp__image_free(&img);
done:
    if (image) unlink(image);
    if (mask) unlink(mask);
    if (out) unlink(out);
    rmdir(dir);
    free(dir);
    free(image);
    free(mask);
    free(out);
    free(rgb);
    free(m);
    free(err);
    return st;
}

/* The photo's COCO objects under the inserted ones: a mask pixel where an
 * inserted object is visible (the composite's final instance pass: the
 * photo's depth has already hidden what stands behind real surfaces) is
 * hidden; the rest is the object's visible part. */
static void photo_occlusion(sp_frame *f)
{
    sp__composite *c = f->composite;
    const float *inst = f->post_ids[0];
    uint32_t w = f->out_width, h = f->out_height;
    for (size_t i = 0; i < c->coco_count; i++) {
        sp__coco_object *o = &c->coco[i];
        o->visible = o->hidden = 0;
        o->vx0 = w;
        o->vy0 = h;
        o->vx1 = o->vy1 = 0;
        o->occlusion = NAN;
        o->kitti_occluded = 3;
        if (!o->mask)
            continue;
        for (uint32_t y = 0; y < h; y++)
            for (uint32_t x = 0; x < w; x++) {
                size_t p = (size_t)y * w + x;
                if (!o->mask[p])
                    continue;
                if (inst[p] > 0) {
                    o->hidden++;
                    continue;
                }
                o->visible++;
                if (x < o->vx0) o->vx0 = x;
                if (x > o->vx1) o->vx1 = x;
                if (y < o->vy0) o->vy0 = y;
                if (y > o->vy1) o->vy1 = y;
            }
        if (o->mask_pixels) {
            o->occlusion = (double)o->hidden / (double)o->mask_pixels;
            o->kitti_occluded = o->occlusion < 0.05 ? 0 : o->occlusion < 0.5 ? 1 : 2;
        }
    }
}

/* The lens step of the composite (docs/compositing.md, step 1): the film's
 * layers into the picture, as the post stage's distortion does with a
 * <post type="distortion"> frame (frame_post.c, docs/post.md#overscan): the
 * objects over the transparent film (as the EXR would hold them: half
 * floats) bilinearly into fg, the label passes nearest-neighbour into the
 * frame's post_* passes, the shadow ratio through the same map into shadow
 * (1 where the lens sees beyond the film), each from the film with its
 * overscan margins.  Without a lens the picture region is cut from the
 * film.  *map: the lens map of the picture (sp__lens_map; owned by the
 * caller), NULL without a lens.  fg, shadow and the post_* passes are
 * caller-allocated, picture-sized. */
static sp_status composite_lens(sp_frame *f, float *fg, float *shadow, float **map)
{
    sp__composite *c = f->composite;
    size_t nf = (size_t)f->width * f->height, n = (size_t)f->out_width * f->out_height;
    const sp__post_params *pp = &f->desc.post;
    sp__pinhole k = {f->fx, f->fy, f->cx, f->cy, f->skew};
    int lens = (pp->enabled >> SP__POST_DISTORTION) & 1u;
    int32_t x0 = -(int32_t)f->os_left, y0 = -(int32_t)f->os_top;
    *map = NULL;
    float *film_fg = malloc(4 * nf * sizeof *film_fg);
    if (!film_fg)
        return SP_ERROR_OUT_OF_MEMORY;
    for (size_t i = 0; i < 4 * nf; i++)
        film_fg[i] = sp__frame_picture_value(c->fg[i]);
    sp__post_params g;
    sp__post_params_default(&g);
    g.enabled = lens ? 1u << SP__POST_DISTORTION : 0;
    g.lens = pp->lens;
    sp__post_source src = {f->width, f->height, x0, y0, film_fg, f->depth, f->normal, f->albedo,
                           {f->instance, f->class_id, f->material}};
    sp__post_layers l = {f->out_width, f->out_height, fg, f->post_depth, f->post_normal,
                         f->post_albedo, {f->post_ids[0], f->post_ids[1], f->post_ids[2]}, k, 0};
    sp_status st = sp__post_apply_from(&g, &src, &l);
    free(film_fg);
    if (st != SP_OK)
        return st;
    if (!lens) {
        for (uint32_t y = 0; y < f->out_height; y++)
            memcpy(shadow + 3 * (size_t)y * f->out_width,
                   f->shadow + 3 * ((size_t)(y + f->os_top) * f->width + f->os_left),
                   3 * (size_t)f->out_width * sizeof *shadow);
        return SP_OK;
    }
    if (!(*map = malloc(2 * n * sizeof **map)))
        return SP_ERROR_OUT_OF_MEMORY;
    sp__lens_map(&pp->lens, &k, 1.0, f->out_width, f->out_height, *map);
    sp__warp_region(f->shadow, f->width, f->height, x0, y0, shadow, f->out_width, f->out_height,
                    3, 0, 0, *map, SP__WARP_BILINEAR, 1.0f);
    return SP_OK;
}

sp_status sp__composite_post(sp_frame *f)
{
    sp__composite *c = f->composite;
    /* the picture (the photo's size); the film is larger with overscan */
    const uint32_t w = f->out_width, h = f->out_height;
    size_t n = (size_t)w * h;
    free(c->error);
    c->error = NULL;
    c->hidden_pixels = 0;
    c->matched = c->hooked = 0;
    /* the layers in the picture: the objects over a transparent film, the
     * shadow ratio, the label passes */
    float *fg = malloc(4 * n * sizeof *fg);
    float *shadow = malloc(3 * n * sizeof *shadow);
    float *gdepth = malloc(n * sizeof *gdepth);
    float *map = NULL;
    f->post_depth = malloc(n * sizeof(float));
    f->post_normal = malloc(3 * n * sizeof(float));
    f->post_albedo = malloc(3 * n * sizeof(float));
    for (int i = 0; i < 3; i++)
        f->post_ids[i] = malloc(n * sizeof(float));
    f->post_geometric = 1;
    sp_status st = SP_OK;
    if (!fg || !shadow || !gdepth || !f->post_depth || !f->post_normal || !f->post_albedo ||
        !f->post_ids[0] || !f->post_ids[1] || !f->post_ids[2]) {
        st = SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    if ((st = composite_lens(f, fg, shadow, &map)) != SP_OK)
        goto done;
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            size_t p = (size_t)y * w + x;
            gdepth[p] = map ? ground_depth(f, map[2 * p], map[2 * p + 1])
                            : ground_depth(f, x + 0.5, y + 0.5);
        }
    if (c->depth) {
        /* occlusion by the photo: a real surface nearer than the object
         * hides it (its pixel shows the photo, its labels are removed); a
         * real surface nearer than the catcher takes no shadow */
        const double tol = 1.0 - SP__COMPOSITE_DEPTH_TOLERANCE;
        for (uint32_t y = 0; y < h; y++)
            for (uint32_t x = 0; x < w; x++) {
                size_t p = (size_t)y * w + x;
                float real = c->depth[p];
                if (!(real > 0) || !isfinite(real))
                    continue;
                /* the object's depth: its centre ray's, or at an edge pixel
                 * (coverage without a centre hit) the nearest of its 3x3
                 * neighbours' centre hits, else the ground's there (the
                 * objects stand on it) */
                float od = f->post_ids[0][p] > 0 ? f->post_depth[p] : INFINITY;
                if (!(f->post_ids[0][p] > 0) && fg[4 * p + 3] > 0) {
                    for (long yy = (long)y - 1; yy <= (long)y + 1; yy++)
                        for (long xx = (long)x - 1; xx <= (long)x + 1; xx++) {
                            if (xx < 0 || yy < 0 || xx >= (long)w || yy >= (long)h)
                                continue;
                            size_t pq = (size_t)yy * w + (size_t)xx;
                            if (f->post_ids[0][pq] > 0 && f->post_depth[pq] < od)
                                od = f->post_depth[pq];
                        }
                    if (!isfinite(od))
                        od = isfinite(gdepth[p]) ? gdepth[p] : FLT_MAX;
                }
                if (od < INFINITY && real < od * tol) {
                    if (f->post_ids[0][p] > 0)
                        c->hidden_pixels++;
                    for (int q = 0; q < 4; q++)
                        fg[4 * p + (size_t)q] = 0;
                    for (int q = 0; q < 3; q++) {
                        f->post_ids[q][p] = 0;
                        f->post_normal[3 * p + (size_t)q] = 0;
                        f->post_albedo[3 * p + (size_t)q] = 0;
                    }
                    f->post_depth[p] = real;
                }
                if (real < gdepth[p] * tol)
                    for (int q = 0; q < 3; q++)
                        shadow[3 * p + (size_t)q] = 1.0f;
            }
    }
    if (f->desc.background.colour_match)
        colour_match(f, fg, f->post_ids[0]);
    free(c->out_fg);
    free(c->out_shadow);
    free(c->out_rgb);
    c->out_fg = fg;
    c->out_shadow = shadow;
    c->out_rgb = malloc(3 * n * sizeof *c->out_rgb);
    fg = shadow = NULL;
    if (!c->out_rgb) {
        st = SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    for (size_t p = 0; p < n; p++) {
        float a = c->out_fg[4 * p + 3];
        a = a < 0 ? 0 : a > 1 ? 1 : a;
        for (int q = 0; q < 3; q++)
            f->post_rgba[4 * p + (size_t)q] =
                c->out_fg[4 * p + (size_t)q] + (1 - a) * c->out_shadow[3 * p + (size_t)q] *
                                                   c->photo[3 * p + (size_t)q];
        f->post_rgba[4 * p + 3] = 1.0f;
    }
    if (f->renderer->composite_hook)
        st = run_hook(f, f->post_rgba);
    for (size_t p = 0; st == SP_OK && p < n; p++)
        for (int q = 0; q < 3; q++)
            c->out_rgb[3 * p + (size_t)q] = f->post_rgba[4 * p + (size_t)q];
    photo_occlusion(f);
done:
    free(fg);
    free(shadow);
    free(gdepth);
    free(map);
    return st;
}

const char *const sp__composite_exr_names[SP__COMPOSITE_EXR_CHANNELS] = {
    "ViewLayer.Objects.R", "ViewLayer.Objects.G", "ViewLayer.Objects.B", "ViewLayer.Objects.A"};

void sp__composite_exr_channels(const sp_frame *f, sp__exr_channel *out)
{
    const sp__composite *c = f->composite;
    const size_t fs = sizeof(float);
    for (int k = 0; k < SP__COMPOSITE_EXR_CHANNELS; k++)
        out[k] = (sp__exr_channel){sp__composite_exr_names[k], SP__EXR_HALF, c->fg + k, 4 * fs,
                                   4 * fs * f->width};
}

float *sp__composite_fg_channel(sp_frame *f, int k, size_t *stride)
{
    *stride = 4;
    return f->composite->fg + k;
}

sp_status sp__composite_write_exr(const sp_frame *f, const char *path, char **error)
{
    const sp__composite *c = f->composite;
    const size_t fs = sizeof(float);
    size_t r3 = 3 * fs * f->out_width, r4 = 4 * fs * f->out_width;   /* the picture's */
    sp__exr_channel ch[10] = {
        {"ViewLayer.Composite.R", SP__EXR_FLOAT, c->out_rgb + 0, 3 * fs, r3},
        {"ViewLayer.Composite.G", SP__EXR_FLOAT, c->out_rgb + 1, 3 * fs, r3},
        {"ViewLayer.Composite.B", SP__EXR_FLOAT, c->out_rgb + 2, 3 * fs, r3},
        {"ViewLayer.Objects.R", SP__EXR_FLOAT, c->out_fg + 0, 4 * fs, r4},
        {"ViewLayer.Objects.G", SP__EXR_FLOAT, c->out_fg + 1, 4 * fs, r4},
        {"ViewLayer.Objects.B", SP__EXR_FLOAT, c->out_fg + 2, 4 * fs, r4},
        {"ViewLayer.Objects.A", SP__EXR_FLOAT, c->out_fg + 3, 4 * fs, r4},
        {"ViewLayer.Shadow.R", SP__EXR_FLOAT, c->out_shadow + 0, 3 * fs, r3},
        {"ViewLayer.Shadow.G", SP__EXR_FLOAT, c->out_shadow + 1, 3 * fs, r3},
        {"ViewLayer.Shadow.B", SP__EXR_FLOAT, c->out_shadow + 2, 3 * fs, r3},
    };
    sp__exr_attribute attr = {"chromaticities", SP__EXR_ATTR_CHROMATICITIES, NULL,
                              {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f}};
    sp__exr_options opt = SP__EXR_OPTIONS_DEFAULT;
    opt.attributes = &attr;
    opt.attribute_count = 1;
    return sp__exr_write(path, (int)f->out_width, (int)f->out_height, ch, 10, &opt, error);
}

/* --- labels ---------------------------------------------------------------- */

static double wrap_pi(double a)
{
    while (a > SP__PI_D)
        a -= 2 * SP__PI_D;
    while (a < -SP__PI_D)
        a += 2 * SP__PI_D;
    return a;
}

/* A world point in KITTI's camera frame: x right, y down, z forward (ours:
 * x right, y up, looking down -z). */
static void to_kitti(const sp_frame *f, const double w[3], double out[3])
{
    const float *m = f->world_to_cam.m;
    double c[3];
    for (int r = 0; r < 3; r++)
        c[r] = m[4 * r] * w[0] + m[4 * r + 1] * w[1] + m[4 * r + 2] * w[2] + m[4 * r + 3];
    out[0] = c[0];
    out[1] = -c[1];
    out[2] = -c[2];
}

typedef struct kitti_box {
    double dim[3];     /* height, width, length */
    double loc[3];     /* bottom centre, KITTI camera frame */
    double ry, alpha;
} kitti_box;

/* The 3-D box of object i from its transform and its model's bounds: the
 * model's +X is its length (front), +Y its width, +Z its height. */
static void object_box(const sp_frame *f, size_t i, kitti_box *kb)
{
    const sp__desc_object *o = &f->desc.objects[i];
    const sp__mesh *m = &f->objects[i].model->mesh;
    const double *t = o->transform;
    double scale[3];
    for (int a = 0; a < 3; a++)
        scale[a] = sqrt(t[a] * t[a] + t[4 + a] * t[4 + a] + t[8 + a] * t[8 + a]);
    kb->dim[0] = (m->bounds_max[2] - m->bounds_min[2]) * scale[2];
    kb->dim[1] = (m->bounds_max[1] - m->bounds_min[1]) * scale[1];
    kb->dim[2] = (m->bounds_max[0] - m->bounds_min[0]) * scale[0];
    double b[3] = {0.5 * (m->bounds_min[0] + m->bounds_max[0]),
                   0.5 * (m->bounds_min[1] + m->bounds_max[1]), m->bounds_min[2]};
    double w[3], fw[3];
    for (int r = 0; r < 3; r++) {
        w[r] = t[4 * r] * b[0] + t[4 * r + 1] * b[1] + t[4 * r + 2] * b[2] + t[4 * r + 3];
        fw[r] = w[r] + t[4 * r];   /* one step along the model's +X */
    }
    double kf[3];
    to_kitti(f, w, kb->loc);
    to_kitti(f, fw, kf);
    double dx = kf[0] - kb->loc[0], dz = kf[2] - kb->loc[2];
    /* KITTI: R_y(ry) maps the object's x axis to (cos ry, 0, -sin ry) */
    kb->ry = wrap_pi(atan2(-dz, dx));
    kb->alpha = wrap_pi(kb->ry - atan2(kb->loc[0], kb->loc[2]));
}

sp_status sp__composite_write_kitti(const sp_frame *f, const char *path)
{
    sp_object_annotation *a;
    size_t n;
    sp_status st = sp_frame_annotations(f, &a, &n);
    if (st != SP_OK)
        return st;
    sp__buf b = {0};
    for (size_t i = 0; i < n && i < f->object_count; i++) {
        if (!a[i].annotated || !a[i].pixels || !f->objects[i].model)
            continue;
        kitti_box kb;
        object_box(f, i, &kb);
        char type[64];
        snprintf(type, sizeof type, "%s", a[i].class_name ? a[i].class_name : "object");
        for (char *s = type; *s; s++)
            if (*s == ' ')
                *s = '_';
        /* box: KITTI's pixel convention (centres at integers): the first and
         * last pixel's centres of the visible mask */
        sp__buf_printf(&b, "%s %.2f %d %.2f %.2f %.2f %.2f %.2f %.2f %.2f %.2f %.2f %.2f %.2f %.2f\n",
                       type, a[i].amodal ? a[i].kitti_truncated : 0.0,
                       a[i].amodal ? a[i].kitti_occluded : 3, kb.alpha, (double)a[i].x,
                       (double)a[i].y, (double)(a[i].x + a[i].width - 1),
                       (double)(a[i].y + a[i].height - 1), kb.dim[0], kb.dim[1], kb.dim[2],
                       kb.loc[0], kb.loc[1], kb.loc[2], kb.ry);
    }
    free(a);
    const sp__composite *c = f->composite;
    for (size_t i = 0; c && i < c->kitti_count; i++) {
        const sp_kitti_label *l = &c->kitti[i];
        sp__buf_printf(&b, "%s %.2f %d %.2f %.2f %.2f %.2f %.2f %.2f %.2f %.2f %.2f %.2f %.2f %.2f\n",
                       l->type, l->truncated, l->occluded, l->alpha, l->box[0], l->box[1],
                       l->box[2], l->box[3], l->dimensions[0], l->dimensions[1],
                       l->dimensions[2], l->location[0], l->location[1], l->location[2],
                       l->rotation_y);
    }
    for (size_t i = 0; c && i < c->coco_count; i++) {
        /* the photo's COCO objects: type the class name, the 2-D box (of the
         * visible mask, or the file's bbox without a mask), the rest
         * KITTI's "unknown" values (as its DontCare lines) */
        const sp__coco_object *o = &c->coco[i];
        double l, t, r, bt;
        if (o->mask) {
            if (!o->visible)
                continue;   /* wholly hidden by inserted objects */
            l = o->vx0, t = o->vy0, r = o->vx1, bt = o->vy1;
        } else {
            l = o->bbox[0], t = o->bbox[1], r = o->bbox[0] + o->bbox[2] - 1,
            bt = o->bbox[1] + o->bbox[3] - 1;
        }
        char type[64];
        snprintf(type, sizeof type, "%s", o->class_name);
        for (char *s = type; *s; s++)
            if (*s == ' ')
                *s = '_';
        sp__buf_printf(&b, "%s -1.00 %d -10.00 %.2f %.2f %.2f %.2f -1.00 -1.00 -1.00 -1000.00 "
                           "-1000.00 -1000.00 -10.00\n",
                       type, o->kitti_occluded, l, t, r, bt);
    }
    if (b.failed) {
        sp__buf_free(&b);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    st = sp__write_file_atomic(path, b.data ? b.data : "", b.len);
    sp__buf_free(&b);
    return st;
}

static void json_str(sp__buf *b, const char *s)
{
    sp__buf_puts(b, "\"");
    for (; s && *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
            sp__buf_printf(b, "\\%c", ch);
        else if (ch < 0x20)
            sp__buf_printf(b, "\\u%04x", ch);
        else
            sp__buf_append(b, s, 1);
    }
    sp__buf_puts(b, "\"");
}

void sp__composite_json(const sp_frame *f, sp__buf *b)
{
    const sp__desc_background *bg = &f->desc.background;
    const sp__composite *c = f->composite;
    sp__buf_puts(b, "  \"background\": {\"id\": ");
    json_str(b, bg->id);
    sp__buf_puts(b, ", \"image\": ");
    json_str(b, bg->image);
    sp__buf_puts(b, ", \"depth\": ");
    if (bg->depth)
        json_str(b, bg->depth);
    else
        sp__buf_puts(b, "null");
    sp__buf_puts(b, ", \"distortion\": ");
    if (bg->has_distortion)
        sp__buf_printf(b, "[%.17g, %.17g, %.17g, %.17g, %.17g]", bg->distortion[0],
                       bg->distortion[1], bg->distortion[2], bg->distortion[3],
                       bg->distortion[4]);
    else
        sp__buf_puts(b, "null");
    sp__buf_printf(b, ", \"hidden_pixels\": %llu, \"colour_match\": \"%s\"",
                   (unsigned long long)c->hidden_pixels,
                   bg->colour_match ? "statistics" : "none");
    if (c->matched) {
        sp__buf_puts(b, ", \"colour_statistics\": {\"objects\": [");
        for (int k = 0; k < 6; k++)
            sp__buf_printf(b, "%s%.9g", k ? ", " : "", c->match_source[k]);
        sp__buf_puts(b, "], \"photo\": [");
        for (int k = 0; k < 6; k++)
            sp__buf_printf(b, "%s%.9g", k ? ", " : "", c->match_target[k]);
        sp__buf_puts(b, "]}");
    }
    sp__buf_printf(b, ", \"hook\": %s, \"photo_objects\": [", c->hooked ? "true" : "false");
    for (size_t i = 0; i < c->kitti_count; i++) {
        const sp_kitti_label *l = &c->kitti[i];
        sp__buf_puts(b, i ? ", {\"type\": " : "{\"type\": ");
        json_str(b, l->type);
        sp__buf_printf(b, ", \"box\": [%.17g, %.17g, %.17g, %.17g], \"occluded\": %d, "
                          "\"truncated\": %.17g}",
                       l->box[0], l->box[1], l->box[2], l->box[3], l->occluded, l->truncated);
    }
    for (size_t i = 0; i < c->coco_count; i++) {
        const sp__coco_object *o = &c->coco[i];
        sp__buf_puts(b, i || c->kitti_count ? ", {\"type\": " : "{\"type\": ");
        json_str(b, o->class_name);
        sp__buf_printf(b, ", \"coco_id\": %llu, \"bbox\": [%.17g, %.17g, %.17g, %.17g], "
                          "\"has_mask\": %s",
                       (unsigned long long)o->id, o->bbox[0], o->bbox[1], o->bbox[2], o->bbox[3],
                       o->mask ? "true" : "false");
        if (o->mask && o->mask_pixels)
            sp__buf_printf(b, ", \"mask_pixels\": %llu, \"pixels\": %llu, \"hidden\": %llu, "
                              "\"occlusion\": %.17g",
                           (unsigned long long)o->mask_pixels, (unsigned long long)o->visible,
                           (unsigned long long)o->hidden, o->occlusion);
        sp__buf_puts(b, "}");
    }
    sp__buf_puts(b, "]},\n");
}

static void sp__composite_coco_photo(const sp_frame *f, uint64_t image_id, uint64_t id_base,
                                     sp__buf *ann, uint64_t *count, const char *sep);

void sp__composite_coco(const sp_frame *f, uint64_t image_id, uint64_t id_base,
                        sp__buf *ann, uint64_t *count, const char *sep)
{
    const sp__composite *c = f->composite;
    const sp_database *db = f->renderer->db;
    for (size_t i = 0; c && i < c->kitti_count; i++) {
        const sp_kitti_label *l = &c->kitti[i];
        const sp_class_info *cl = NULL;
        for (size_t k = 0; k < sp_database_class_count(db) && !cl; k++)
            if (strcasecmp(sp_database_class(db, k)->name, l->type) == 0)
                cl = sp_database_class(db, k);
        if (!cl)
            continue;
        /* KITTI's box (centres at integers) as COCO's [x, y, w, h] of pixel
         * edges */
        double x0 = l->box[0], y0 = l->box[1], bw = l->box[2] - l->box[0] + 1,
               bh = l->box[3] - l->box[1] + 1;
        sp__buf_puts(ann, *count ? sep : sep + 1);
        (*count)++;
        uint64_t id = id_base ? id_base * 65536u + 32768u + i : *count;
        sp__buf_printf(ann,
                       "{\"id\": %llu, \"image_id\": %llu, \"category_id\": %u, "
                       "\"bbox\": [%.17g, %.17g, %.17g, %.17g], \"area\": %.17g, \"iscrowd\": 0, "
                       "\"source\": \"photo\", \"kitti_occluded\": %d, \"kitti_truncated\": %.17g}",
                       (unsigned long long)id, (unsigned long long)image_id, (unsigned)cl->id,
                       x0, y0, bw, bh, bw * bh, l->occluded, l->truncated);
    }
    sp__composite_coco_photo(f, image_id, id_base, ann, count, sep);
}

/* Uncompressed COCO RLE of what stays visible of a photo object's mask. */
typedef struct visible_mask {
    const sp_frame *f;
    const sp__coco_object *o;
} visible_mask;

static int visible_in(const void *ctx, uint32_t x, uint32_t y)
{
    const visible_mask *m = ctx;
    size_t p = (size_t)y * m->f->out_width + x;
    return m->o->mask[p] && !(m->f->post_ids[0][p] > 0);
}

static void visible_rle(sp__buf *b, const sp_frame *f, const sp__coco_object *o)
{
    visible_mask m = {f, o};
    sp__buf_coco_rle(b, f->out_width, f->out_height, visible_in, &m);
}

static void sp__composite_coco_photo(const sp_frame *f, uint64_t image_id, uint64_t id_base,
                              sp__buf *ann, uint64_t *count, const char *sep)
{
    const sp__composite *c = f->composite;
    for (size_t i = 0; c && i < c->coco_count; i++) {
        const sp__coco_object *o = &c->coco[i];
        if (o->mask && !o->visible)
            continue;   /* wholly hidden by inserted objects */
        sp__buf_puts(ann, *count ? sep : sep + 1);
        (*count)++;
        uint64_t id = id_base ? id_base * 65536u + 32768u + i : *count;
        sp__buf_printf(ann, "{\"id\": %llu, \"image_id\": %llu, \"category_id\": %u, ",
                       (unsigned long long)id, (unsigned long long)image_id, o->class_id);
        if (o->mask)
            sp__buf_printf(ann, "\"bbox\": [%u, %u, %u, %u], \"area\": %llu, ", o->vx0, o->vy0,
                           o->vx1 - o->vx0 + 1, o->vy1 - o->vy0 + 1,
                           (unsigned long long)o->visible);
        else
            sp__buf_printf(ann, "\"bbox\": [%.17g, %.17g, %.17g, %.17g], \"area\": %.17g, ",
                           o->bbox[0], o->bbox[1], o->bbox[2], o->bbox[3], o->area);
        sp__buf_printf(ann, "\"iscrowd\": %d, ", o->iscrowd);
        if (o->mask) {
            sp__buf_puts(ann, "\"segmentation\": ");
            visible_rle(ann, f, o);
            sp__buf_printf(ann, ", \"photo_pixels\": %llu, \"hidden_by_inserted\": %llu, "
                                "\"occlusion\": %.17g, \"kitti_occluded\": %d, ",
                           (unsigned long long)o->mask_pixels, (unsigned long long)o->hidden,
                           o->occlusion, o->kitti_occluded);
        }
        sp__buf_printf(ann, "\"source\": \"photo\", \"photo_id\": %llu, "
                            "\"photo_bbox\": [%.17g, %.17g, %.17g, %.17g], \"photo_area\": %.17g}",
                       (unsigned long long)o->id, o->bbox[0], o->bbox[1], o->bbox[2], o->bbox[3],
                       o->area);
    }
}
