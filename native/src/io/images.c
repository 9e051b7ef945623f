/*
 * images.c - image sizes and the check of background images
 * (synthpipe/images.h), through io/image_io (OpenImageIO).
 */
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "io/coco_read.h"
#include "io/image_io.h"
#include "synthpipe/images.h"

sp_status sp_image_size(const char *path, uint32_t *width, uint32_t *height,
                        sp_diagnostics *diag)
{
    if (!path || !width || !height)
        return SP_ERROR_INVALID_ARGUMENT;
    int w = 0, h = 0;
    char *why = NULL;
    sp_status st = sp__image_info(path, &w, &h, NULL, &why);
    if (st == SP_OK && (w <= 0 || h <= 0))
        st = SP_ERROR_INVALID_INPUT;
    if (st != SP_OK) {
        /* the reader's reason may start with the path: not twice */
        const char *r = why ? why : "not a readable image";
        size_t n = strlen(path);
        if (!strncmp(r, path, n) && r[n] == ':' && r[n + 1] == ' ')
            r += n + 2;
        if (diag)
            sp__diag_addf(diag, path, 0, "%s", r);
        free(why);
        *width = *height = 0;
        return st;
    }
    free(why);
    *width = (uint32_t)w;
    *height = (uint32_t)h;
    return SP_OK;
}

typedef struct coco_bg {
    const char *file;   /* its labels file */
    size_t index;       /* the background */
} coco_bg;

/* COCO backgrounds by labels file, then by index (each file parsed once). */
static int by_labels_file(const void *a, const void *b)
{
    const coco_bg *x = a, *y = b;
    int c = strcmp(x->file, y->file);
    return c ? c : (x->index > y->index) - (x->index < y->index);
}

/* The COCO labels of every background that has them, read as the composite
 * reads them (io/coco_read.c, the background's size): problems as the
 * label file's file:line, then the background's file:line naming them.
 * Returns 1 when there was a problem, -1 out of memory. */
static int check_coco_labels(const sp_database *db, sp_diagnostics *diag)
{
    size_t nb = sp_database_background_count(db), n = 0;
    coco_bg *idx = malloc((nb ? nb : 1) * sizeof *idx);
    if (!idx)
        return -1;
    for (size_t i = 0; i < nb; i++) {
        const sp_background_info *b = sp_database_background(db, i);
        if (b->labels == SP_BACKGROUND_LABELS_COCO && b->labels_file && b->labels_image)
            idx[n++] = (coco_bg){b->labels_file, i};
    }
    qsort(idx, n, sizeof *idx, by_labels_file);
    int bad = 0;
    sp__coco_file *file = NULL;
    const char *open_rel = NULL;   /* the file of `file` (or of its failure) */
    char *full = NULL, *err = NULL;
    int line = 0;
    sp_status open_st = SP_OK;
    for (size_t k = 0; k < n && bad >= 0; k++) {
        const sp_background_info *b = sp_database_background(db, idx[k].index);
        int first = !open_rel || strcmp(open_rel, b->labels_file) != 0;
        if (first) {
            sp__coco_file_close(file);
            file = NULL;
            free(full);
            free(err);
            err = NULL;
            open_rel = b->labels_file;
            if (!(full = sp__path_join(sp_database_dir(db), b->labels_file))) {
                bad = -1;
                break;
            }
            open_st = sp__coco_file_open(full, &file, &err, &line);
            if (open_st == SP_ERROR_OUT_OF_MEMORY) {
                bad = -1;
                break;
            }
            if (open_st != SP_OK)
                sp__diag_addf(diag, full, line, "%s", err ? err : sp_status_string(open_st));
        }
        if (open_st != SP_OK) {
            sp__diag_addf(diag, b->source_file, b->source_line,
                          "background '%s': its COCO labels '%s' are not usable (see above)",
                          b->id, b->labels_file);
            bad = 1;
            continue;
        }
        sp__coco_object *objs = NULL;
        size_t count = 0;
        char *why = NULL;
        int wline = 0;
        sp_status st = sp__coco_file_image(file, b->labels_image, b->width, b->height, &objs,
                                           &count, &why, &wline);
        sp__coco_objects_free(objs, count);
        if (st == SP_ERROR_OUT_OF_MEMORY) {
            free(why);
            bad = -1;
            break;
        }
        if (st != SP_OK) {
            sp__diag_addf(diag, full, wline, "%s", why ? why : sp_status_string(st));
            sp__diag_addf(diag, b->source_file, b->source_line,
                          "background '%s': its COCO labels '%s' (image \"%s\") are not usable "
                          "(see above)",
                          b->id, b->labels_file, b->labels_image);
            bad = 1;
        }
        free(why);
    }
    sp__coco_file_close(file);
    free(full);
    free(err);
    free(idx);
    return bad;
}

sp_status sp_database_check_backgrounds(const sp_database *db, sp_diagnostics *diag)
{
    if (!db || !diag)
        return SP_ERROR_INVALID_ARGUMENT;
    int bad = 0;
    for (size_t i = 0; i < sp_database_background_count(db); i++) {
        const sp_background_info *b = sp_database_background(db, i);
        const char *files[3] = {b->image, b->depth, b->occupancy};
        static const char *const what[3] = {"image", "depth map", "occupancy map"};
        for (int k = 0; k < 3; k++) {
            if (!files[k])
                continue;
            char *full = sp__path_join(sp_database_dir(db), files[k]);
            if (!full)
                return SP_ERROR_OUT_OF_MEMORY;
            uint32_t w, h;
            int w0 = 0, h0 = 0;
            char *why = NULL;
            sp_status st = sp__image_info(full, &w0, &h0, NULL, &why);
            free(full);
            w = w0 > 0 ? (uint32_t)w0 : 0;
            h = h0 > 0 ? (uint32_t)h0 : 0;
            if (st != SP_OK || !w || !h) {
                sp__diag_addf(diag, b->source_file, b->source_line,
                              "background '%s': the %s '%s' is not a readable image: %s",
                              b->id, what[k], files[k], why ? why : sp_status_string(st));
                bad = 1;
            } else if (w != b->width || h != b->height) {
                sp__diag_addf(diag, b->source_file, b->source_line,
                              "background '%s': the %s '%s' is %ux%u, but the background is "
                              "declared %ux%u",
                              b->id, what[k], files[k], w, h, b->width, b->height);
                bad = 1;
            }
            free(why);
        }
    }
    int labels = check_coco_labels(db, diag);
    if (labels < 0)
        return SP_ERROR_OUT_OF_MEMORY;
    return bad || labels ? SP_ERROR_INVALID_INPUT : SP_OK;
}

/* Integer files: the first channel's values as stored (a 16-bit depth PNG in
 * its own units, scaled by the background's depth_scale); floating-point
 * files (EXR, HDR, float TIFF): the first channel as stored. */
sp_status sp_image_read_map(void *ctx, const char *path, float **pixels, uint32_t *width,
                            uint32_t *height, char **error)
{
    (void)ctx;
    if (error)
        *error = NULL;
    if (!path || !pixels || !width || !height)
        return SP_ERROR_INVALID_ARGUMENT;
    *pixels = NULL;
    *width = *height = 0;
    uint32_t *ids = NULL;
    int w = 0, h = 0;
    char *why = NULL;
    sp_status st = sp__image_read_ids(path, NULL, &ids, &w, &h, &why);
    if (st == SP_OK) {
        size_t n = (size_t)w * (size_t)h;
        float *f = malloc((n ? n : 1) * sizeof *f);
        if (!f) {
            free(ids);
            free(why);
            return SP_ERROR_OUT_OF_MEMORY;
        }
        for (size_t i = 0; i < n; i++)
            f[i] = (float)ids[i];
        free(ids);
        free(why);
        *pixels = f;
        *width = (uint32_t)w;
        *height = (uint32_t)h;
        return SP_OK;
    }
    if (st != SP_ERROR_INVALID_INPUT) {
        if (error)
            *error = why;
        else
            free(why);
        return st;
    }
    free(why);
    sp__image img;
    st = sp__image_read_channels(path, SP_COLORSPACE_LINEAR, 1, &img, error);
    if (st != SP_OK)
        return st;
    *pixels = img.pixels;
    *width = (uint32_t)img.width;
    *height = (uint32_t)img.height;
    return SP_OK;
}
