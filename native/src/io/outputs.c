/*
 * outputs.c - what a rendered frame leaves on disk (docs/format-outputs.md):
 * the multi-layer EXR of every pass, the 8-bit sRGB beauty PNG, the 16-bit
 * instance and class PNGs, the per-frame metadata JSON with the objects'
 * boxes, and the batch's COCO instances file.  Every file is written to a
 * temporary name and renamed.
 */
#include <math.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "io/exr.h"
#include "io/image_io.h"
#include "base/internal.h"
#include "render/render_internal.h"

static void json_string(sp__buf *b, const char *s)
{
    sp__buf_puts(b, "\"");
    for (const unsigned char *c = (const unsigned char *)(s ? s : ""); *c; c++) {
        if (*c == '"' || *c == '\\') {
            sp__buf_printf(b, "\\%c", *c);
        } else if (*c < 0x20) {
            sp__buf_printf(b, "\\u%04x", *c);
        } else {
            char ch = (char)*c;
            sp__buf_append(b, &ch, 1);
        }
    }
    sp__buf_puts(b, "\"");
}

static void json_number(sp__buf *b, double v)
{
    char t[32];
    if (!isfinite(v)) {
        sp__buf_puts(b, "null");
        return;
    }
    sp__format_double(t, v);
    sp__buf_puts(b, t);
}

sp_status sp_frame_annotations(const sp_frame *f, sp_object_annotation **out, size_t *count)
{
    if (!f || !out || !count)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    *count = 0;
    size_t n = f->desc.object_count;
    sp_object_annotation *a = calloc(n ? n : 1, sizeof *a);
    uint32_t *minx = malloc((n ? n : 1) * 4 * sizeof *minx);
    if (!a || !minx) {
        free(a);
        free(minx);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < n; i++) {
        const sp__desc_object *o = &f->desc.objects[i];
        a[i].instance = o->instance;
        a[i].class_id = o->class_id;
        a[i].name = o->name;
        a[i].model = o->model;
        a[i].class_name = o->class_name;
        minx[4 * i] = UINT32_MAX;     /* min x */
        minx[4 * i + 1] = UINT32_MAX; /* min y */
        minx[4 * i + 2] = 0;          /* max x */
        minx[4 * i + 3] = 0;          /* max y */
    }
    for (uint32_t y = 0; y < f->height; y++)
        for (uint32_t x = 0; x < f->width; x++) {
            uint32_t id = (uint32_t)f->instance[(size_t)y * f->width + x];
            if (id == 0)
                continue;
            for (size_t i = 0; i < n; i++) {
                if (a[i].instance != id)
                    continue;
                a[i].pixels++;
                uint32_t *m = &minx[4 * i];
                if (x < m[0]) m[0] = x;
                if (y < m[1]) m[1] = y;
                if (x > m[2]) m[2] = x;
                if (y > m[3]) m[3] = y;
                break;
            }
        }
    for (size_t i = 0; i < n; i++)
        if (a[i].pixels) {
            a[i].x = minx[4 * i];
            a[i].y = minx[4 * i + 1];
            a[i].width = minx[4 * i + 2] - minx[4 * i] + 1;
            a[i].height = minx[4 * i + 3] - minx[4 * i + 1] + 1;
        }
    free(minx);
    *out = a;
    *count = n;
    return SP_OK;
}

static void frame_name(const sp_frame *f, char *buf, size_t n)
{
    snprintf(buf, n, "scene_%08llu", (unsigned long long)f->desc.index);
}

static sp_status write_json(const sp_frame *f, const char *path, const char *base)
{
    sp_object_annotation *a;
    size_t n;
    sp_status st = sp_frame_annotations(f, &a, &n);
    if (st != SP_OK)
        return st;
    const sp__scene_desc *d = &f->desc;
    sp__buf b = {0};
    sp__buf_puts(&b, "{\n  \"format\": 1,\n  \"scene\": ");
    json_string(&b, d->path);
    sp__buf_puts(&b, ",\n  \"scenario\": ");
    json_string(&b, d->scenario);
    sp__buf_puts(&b, ",\n  \"database\": ");
    json_string(&b, d->database);
    if (d->split) {
        sp__buf_puts(&b, ",\n  \"split\": ");
        json_string(&b, d->split);
    }
    if (d->variant) {
        sp__buf_puts(&b, ",\n  \"variant\": ");
        json_string(&b, d->variant);
    }
    sp__buf_printf(&b, ",\n  \"index\": %llu,\n  \"sequence\": ", (unsigned long long)d->index);
    json_string(&b, d->sequence);
    sp__buf_printf(&b, ",\n  \"seed\": %llu,\n  \"point\": %llu,\n  \"vector\": [",
                   (unsigned long long)d->seed, (unsigned long long)d->point);
    for (uint32_t i = 0; i < d->dimensions && d->vector; i++) {
        if (i)
            sp__buf_puts(&b, ", ");
        json_number(&b, d->vector[i]);
    }
    sp__buf_puts(&b, "],\n  \"parameters\": {");
    for (size_t i = 0; i < d->param_count; i++) {
        sp__buf_puts(&b, i ? ",\n    " : "\n    ");
        json_string(&b, d->params[i].name);
        sp__buf_printf(&b, ": {\"coord\": %u, \"u\": ", d->params[i].coord);
        json_number(&b, d->params[i].u);
        if (d->params[i].value) {
            double v;
            sp__buf_puts(&b, ", \"value\": ");
            if (sp__parse_double(d->params[i].value, &v) == 0)
                json_number(&b, v);
            else
                json_string(&b, d->params[i].value);
        }
        sp__buf_puts(&b, "}");
    }
    sp__buf_printf(&b, "\n  },\n  \"image\": {\"width\": %u, \"height\": %u, \"spp\": %u, "
                       "\"file\": \"%s.png\", \"exr\": \"%s.exr\"},\n  \"objects\": [",
                   f->width, f->height, f->samples, base, base);
    for (size_t i = 0; i < n; i++) {
        sp__buf_puts(&b, i ? ",\n    " : "\n    ");
        sp__buf_printf(&b, "{\"instance\": %u, \"name\": ", a[i].instance);
        json_string(&b, a[i].name);
        sp__buf_puts(&b, ", \"model\": ");
        json_string(&b, a[i].model);
        sp__buf_puts(&b, ", \"class\": ");
        json_string(&b, a[i].class_name);
        sp__buf_printf(&b, ", \"class_id\": %u, \"pixels\": %llu, \"bbox\": [%u, %u, %u, %u]}",
                       a[i].class_id, (unsigned long long)a[i].pixels, a[i].x, a[i].y,
                       a[i].width, a[i].height);
    }
    sp__buf_puts(&b, "\n  ]\n}\n");
    free(a);
    if (b.failed) {
        sp__buf_free(&b);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    st = sp__write_file_atomic(path, b.data, b.len);
    int e = errno;
    sp__buf_free(&b);
    errno = e;
    return st;
}

sp_status sp__frame_write_outputs(const sp_frame *f, const char *out_dir, sp_diagnostics *diag)
{
    if (sp__mkdirs(out_dir) != SP_OK) {
        sp__diag_addf(diag, out_dir, 0, "cannot create the output folder");
        return SP_ERROR_IO;
    }
    char base[40];
    frame_name(f, base, sizeof base);
    size_t np = (size_t)f->width * f->height;
    int w = (int)f->width, h = (int)f->height;
    uint32_t *ids = malloc(np * 3 * sizeof *ids);
    uint16_t *ids16 = malloc(np * sizeof *ids16);
    float *rgb = malloc(np * 3 * sizeof *rgb);
    char *path = NULL, *err = NULL;
    sp_status st = SP_OK;
    if (!ids || !ids16 || !rgb) {
        st = SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    for (size_t i = 0; i < np; i++) {
        ids[3 * i] = (uint32_t)f->instance[i];
        ids[3 * i + 1] = (uint32_t)f->class_id[i];
        ids[3 * i + 2] = (uint32_t)f->material[i];
    }
    const size_t fs = sizeof(float);
    size_t row4 = 4 * fs * f->width, row3 = 3 * fs * f->width, row1 = fs * f->width;
    size_t rowid = 3 * sizeof(uint32_t) * f->width;
    const sp__exr_channel ch[] = {
        {"R", SP__EXR_HALF, f->beauty + 0, 4 * fs, row4},
        {"G", SP__EXR_HALF, f->beauty + 1, 4 * fs, row4},
        {"B", SP__EXR_HALF, f->beauty + 2, 4 * fs, row4},
        {"A", SP__EXR_HALF, f->beauty + 3, 4 * fs, row4},
        {"depth.Z", SP__EXR_FLOAT, f->depth, fs, row1},
        {"normal.X", SP__EXR_FLOAT, f->normal + 0, 3 * fs, row3},
        {"normal.Y", SP__EXR_FLOAT, f->normal + 1, 3 * fs, row3},
        {"normal.Z", SP__EXR_FLOAT, f->normal + 2, 3 * fs, row3},
        {"albedo.R", SP__EXR_HALF, f->albedo + 0, 3 * fs, row3},
        {"albedo.G", SP__EXR_HALF, f->albedo + 1, 3 * fs, row3},
        {"albedo.B", SP__EXR_HALF, f->albedo + 2, 3 * fs, row3},
        {"instance.id", SP__EXR_UINT, ids + 0, 3 * sizeof(uint32_t), rowid},
        {"class.id", SP__EXR_UINT, ids + 1, 3 * sizeof(uint32_t), rowid},
        {"material.id", SP__EXR_UINT, ids + 2, 3 * sizeof(uint32_t), rowid},
    };
    sp__exr_options opt = SP__EXR_OPTIONS_DEFAULT;
    path = sp__asprintf("%s/%s.exr", out_dir, base);
    if (!path || (st = sp__exr_write(path, w, h, ch, sizeof ch / sizeof *ch, &opt, &err)) != SP_OK)
        goto fail;
    free(path);
    path = sp__asprintf("%s/%s.png", out_dir, base);
    /* the PNG is the opaque picture (background included); coverage is
     * in the EXR's A channel */
    for (size_t i = 0; i < np; i++)
        for (int k = 0; k < 3; k++)
            rgb[3 * i + k] = f->beauty[4 * i + k];
    if (!path || (st = sp__png_write(path, rgb, w, h, 3, 8, 1, &err)) != SP_OK)
        goto fail;
    for (int pass = 0; pass < 2; pass++) {
        const float *src = pass ? f->class_id : f->instance;
        for (size_t i = 0; i < np; i++)
            ids16[i] = src[i] > 65535 ? 65535 : (uint16_t)src[i];
        free(path);
        path = sp__asprintf("%s/%s_%s.png", out_dir, base, pass ? "class" : "instance");
        if (!path || (st = sp__png_write_u16(path, ids16, w, h, &err)) != SP_OK)
            goto fail;
    }
    free(path);
    path = sp__asprintf("%s/%s.json", out_dir, base);
    if (!path || (st = write_json(f, path, base)) != SP_OK) {
        if (st == SP_ERROR_IO)
            err = sp__asprintf("cannot write: %s", strerror(errno));
        goto fail;
    }
    goto done;
fail:
    if (!path && st == SP_OK)
        st = SP_ERROR_OUT_OF_MEMORY;
    {
        /* the writers' messages start with the path: name it once */
        const char *msg = err ? err : sp_status_string(st);
        size_t pl = path ? strlen(path) : 0;
        if (err && path && strncmp(err, path, pl) == 0 && strncmp(err + pl, ": ", 2) == 0)
            msg = err + pl + 2;
        sp__diag_addf(diag, path ? path : out_dir, 0, "%s", msg);
    }
done:
    free(path);
    free(err);
    free(ids);
    free(ids16);
    free(rgb);
    return st;
}

/* --- COCO ------------------------------------------------------------------ */

struct sp_coco {
    const sp_database *db;
    sp__buf images, annotations;
    uint64_t image_count, annotation_count;
};

sp_status sp_coco_new(const sp_database *db, sp_coco **out)
{
    if (!db || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = calloc(1, sizeof **out);
    if (!*out)
        return SP_ERROR_OUT_OF_MEMORY;
    (*out)->db = db;
    return SP_OK;
}

void sp_coco_free(sp_coco *c)
{
    if (!c)
        return;
    sp__buf_free(&c->images);
    sp__buf_free(&c->annotations);
    free(c);
}

/* Uncompressed COCO RLE of one instance: run lengths of the mask in
 * column-major order, starting with a run of zeros. */
static void rle(sp__buf *b, const sp_frame *f, uint32_t id)
{
    sp__buf_printf(b, "{\"size\": [%u, %u], \"counts\": [", f->height, f->width);
    int value = 0;
    uint64_t run = 0;
    int first = 1;
    for (uint32_t x = 0; x < f->width; x++)
        for (uint32_t y = 0; y < f->height; y++) {
            int v = (uint32_t)f->instance[(size_t)y * f->width + x] == id;
            if (v != value) {
                sp__buf_printf(b, "%s%llu", first ? "" : ", ", (unsigned long long)run);
                first = 0;
                run = 0;
                value = v;
            }
            run++;
        }
    sp__buf_printf(b, "%s%llu]}", first ? "" : ", ", (unsigned long long)run);
}

sp_status sp_coco_add(sp_coco *c, const sp_frame *f, const char *image_file)
{
    if (!c || !f || !image_file)
        return SP_ERROR_INVALID_ARGUMENT;
    sp_object_annotation *a;
    size_t n;
    sp_status st = sp_frame_annotations(f, &a, &n);
    if (st != SP_OK)
        return st;
    uint64_t image_id = f->desc.index;
    sp__buf_puts(&c->images, c->image_count ? ",\n    " : "\n    ");
    sp__buf_printf(&c->images, "{\"id\": %llu, \"file_name\": ", (unsigned long long)image_id);
    json_string(&c->images, image_file);
    sp__buf_printf(&c->images, ", \"width\": %u, \"height\": %u}", f->width, f->height);
    c->image_count++;
    for (size_t i = 0; i < n; i++) {
        if (!a[i].pixels)
            continue;
        sp__buf_puts(&c->annotations, c->annotation_count ? ",\n    " : "\n    ");
        c->annotation_count++;
        sp__buf_printf(&c->annotations,
                       "{\"id\": %llu, \"image_id\": %llu, \"category_id\": %u, "
                       "\"bbox\": [%u, %u, %u, %u], \"area\": %llu, \"iscrowd\": 0, "
                       "\"instance\": %u, \"segmentation\": ",
                       (unsigned long long)c->annotation_count, (unsigned long long)image_id,
                       a[i].class_id, a[i].x, a[i].y, a[i].width, a[i].height,
                       (unsigned long long)a[i].pixels, a[i].instance);
        rle(&c->annotations, f, a[i].instance);
        sp__buf_puts(&c->annotations, "}");
    }
    free(a);
    return c->images.failed || c->annotations.failed ? SP_ERROR_OUT_OF_MEMORY : SP_OK;
}

sp_status sp_coco_write(const sp_coco *c, const char *path)
{
    if (!c || !path)
        return SP_ERROR_INVALID_ARGUMENT;
    sp__buf b = {0};
    sp__buf_puts(&b, "{\n  \"info\": {\"description\": \"synthpipe render\", \"version\": \"1\"},\n"
                     "  \"images\": [");
    if (c->images.data)
        sp__buf_puts(&b, c->images.data);
    sp__buf_puts(&b, "\n  ],\n  \"annotations\": [");
    if (c->annotations.data)
        sp__buf_puts(&b, c->annotations.data);
    sp__buf_puts(&b, "\n  ],\n  \"categories\": [");
    for (size_t i = 0; i < sp_database_class_count(c->db); i++) {
        const sp_class_info *cl = sp_database_class(c->db, i);
        sp__buf_printf(&b, "%s{\"id\": %u, \"name\": ", i ? ",\n    " : "\n    ", (unsigned)cl->id);
        json_string(&b, cl->name);
        sp__buf_puts(&b, "}");
    }
    sp__buf_puts(&b, "\n  ]\n}\n");
    sp_status st = b.failed ? SP_ERROR_OUT_OF_MEMORY : sp__write_file_atomic(path, b.data, b.len);
    int e = errno;
    sp__buf_free(&b);
    errno = e; /* the reason of a failed write, for the caller's message */
    return st;
}
