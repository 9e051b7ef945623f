/*
 * outputs.c - what a rendered frame leaves on disk (docs/format-outputs.md):
 * the multi-layer EXR of every pass, the 8-bit sRGB beauty PNG, the 16-bit
 * instance and class PNGs, the per-frame metadata JSON with the objects'
 * boxes, and the batch's COCO instances file.  Every file is written to a
 * temporary name and renamed.
 */
#define _POSIX_C_SOURCE 200809L /* stat */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <sys/stat.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "io/cryptomatte.h"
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

/* KITTI's `occluded` levels from the occlusion fraction o (our thresholds:
 * KITTI's annotators judged by eye): 0 fully visible (o < 0.05), 1 partly
 * occluded (o < 0.5), 2 largely occluded, 3 unknown (nothing of the object
 * in the frame). */
#define KITTI_PARTLY 0.05
#define KITTI_LARGELY 0.5

/* The amodal fields of an annotation from the instance-alone counts. */
static void amodal_labels(const sp__amodal *m, sp_object_annotation *a)
{
    if (!m->computed)
        return;
    a->amodal = 1;
    a->amodal_pixels = m->pixels;
    a->amodal_x = m->x;
    a->amodal_y = m->y;
    a->amodal_width = m->width;
    a->amodal_height = m->height;
    a->projection_pixels = m->full_pixels;
    a->projection_clipped = m->clipped;
    /* a visible pixel is always an amodal one (the same rays); the clamp
     * only keeps the fraction in [0, 1] should that ever fail */
    a->occlusion = m->pixels ? 1.0 - (a->pixels < m->pixels ? (double)a->pixels / m->pixels : 1.0)
                             : NAN;
    a->truncation = m->full_pixels ? 1.0 - (double)m->frame_pixels / m->full_pixels : NAN;
    a->kitti_occluded = !m->pixels ? 3 : a->occlusion < KITTI_PARTLY ? 0
                                       : a->occlusion < KITTI_LARGELY ? 1 : 2;
    a->kitti_truncated = m->full_pixels ? a->truncation : 1.0;
}

sp_status sp_frame_annotations(const sp_frame *f, sp_object_annotation **out, size_t *count)
{
    if (!f || !out || !count)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    *count = 0;
    sp_status pst = sp__frame_post_ensure(f);   /* the labels of the processed picture */
    if (pst != SP_OK)
        return pst;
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
        a[i].annotated = o->annotated;
        minx[4 * i] = UINT32_MAX;     /* min x */
        minx[4 * i + 1] = UINT32_MAX; /* min y */
        minx[4 * i + 2] = 0;          /* max x */
        minx[4 * i + 3] = 0;          /* max y */
    }
    const float *inst = sp__frame_label_pass(f, 0);
    for (uint32_t y = 0; y < f->out_height; y++)
        for (uint32_t x = 0; x < f->out_width; x++) {
            uint32_t id = (uint32_t)inst[(size_t)y * f->out_width + x];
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
    for (size_t i = 0; i < n && f->amodal && i < f->object_count; i++)
        amodal_labels(&f->amodal[i], &a[i]);
    *out = a;
    *count = n;
    return SP_OK;
}

void sp_object_annotations_free(sp_object_annotation *annotations)
{
    free(annotations);
}

static void frame_name(const sp_frame *f, char *buf, size_t n)
{
    snprintf(buf, n, "scene_%08llu", (unsigned long long)f->desc.index);
}

/* The picture's file extension: JPEG when the scene's post re-encodes it. */
static const char *image_ext(const sp_frame *f)
{
    return (f->desc.post.enabled >> SP__POST_JPEG) & 1u ? "jpg" : "png";
}

/* "post": the image processing effects applied, every field with its value
 * (docs/format-outputs.md). */
static void json_post(sp__buf *b, const sp_frame *f)
{
    const sp__scene_desc *d = &f->desc;
    sp__buf_puts(b, ",\n  \"post\": [");
    int first = 1;
    for (int k = 0; k < SP__POST_KIND_COUNT; k++) {
        if (!((d->post.enabled >> k) & 1u))
            continue;
        const sp__post_type *t = sp__post_type_of((sp__post_kind)k);
        sp__buf_puts(b, first ? "\n    {\"type\": " : ",\n    {\"type\": ");
        first = 0;
        json_string(b, t->name);
        /* the values as the scene gives them: read back from its <post> */
        for (size_t i = 0; i < d->post_field_count[k]; i++) {
            sp__buf_puts(b, ", ");
            json_string(b, t->fields[i].name);
            sp__buf_puts(b, ": ");
            json_number(b, d->post_field[k][i]);
        }
        if (t->attribute) {
            sp__buf_puts(b, ", ");
            json_string(b, t->attribute);
            sp__buf_puts(b, ": ");
            json_string(b, t->choices[d->post_choice[k]]);
        }
        sp__buf_puts(b, "}");
    }
    sp__buf_puts(b, first ? "]" : "\n  ]");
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
    sp__buf_puts(&b, "\n  }");
    json_post(&b, f);
    sp__buf_printf(&b, ",\n  \"image\": {\"width\": %u, \"height\": %u, \"spp\": %u, "
                       "\"file\": \"%s.%s\", \"exr\": \"%s.exr\"%s%s%s",
                   f->out_width, f->out_height, f->samples, base, image_ext(f), base,
                   f->post_geometric ? ", \"labels_exr\": \"" : "",
                   f->post_geometric ? base : "", f->post_geometric ? "_post.exr\"" : "");
    if (f->width != f->out_width || f->height != f->out_height) {
        /* the EXR's render reaches beyond the picture (docs/post.md#overscan) */
        uint32_t needed[4];
        sp__frame_needed_overscan(f, needed);
        sp__buf_printf(&b, ",\n    \"overscan\": {\"left\": %u, \"top\": %u, \"right\": %u, "
                           "\"bottom\": %u, \"render_width\": %u, \"render_height\": %u, "
                           "\"needed\": [%u, %u, %u, %u]}",
                       f->os_left, f->os_top, f->width - f->out_width - f->os_left,
                       f->height - f->out_height - f->os_top, f->width, f->height, needed[0],
                       needed[1], needed[2], needed[3]);
    }
    if (f->composite) { /* a composite: its KITTI labels and the background */
        sp__buf_printf(&b, ", \"composite_exr\": \"%s_composite.exr\", "
                           "\"kitti_labels\": \"%s_kitti.txt\"},\n", base, base);
        sp__composite_json(f, &b);
        sp__buf_puts(&b, "  \"objects\": [");
    } else {
        sp__buf_puts(&b, "},\n  \"objects\": [");
    }
    for (size_t i = 0; i < n; i++) {
        sp__buf_puts(&b, i ? ",\n    " : "\n    ");
        sp__buf_printf(&b, "{\"instance\": %u, \"name\": ", a[i].instance);
        json_string(&b, a[i].name);
        sp__buf_puts(&b, ", \"model\": ");
        json_string(&b, a[i].model);
        sp__buf_puts(&b, ", \"class\": ");
        json_string(&b, a[i].class_name);
        sp__buf_printf(&b, ", \"class_id\": %u, \"pixels\": %llu, \"bbox\": [%u, %u, %u, %u]",
                       a[i].class_id, (unsigned long long)a[i].pixels, a[i].x, a[i].y,
                       a[i].width, a[i].height);
        if (!a[i].annotated)   /* a distractor: rendered, not labelled */
            sp__buf_puts(&b, ", \"annotated\": false");
        if (a[i].amodal) {
            sp__buf_printf(&b, ",\n     \"amodal_pixels\": %llu, \"amodal_bbox\": [%u, %u, %u, %u], "
                               "\"projection_pixels\": %llu, \"projection_clipped\": %s, "
                               "\"occlusion\": ",
                           (unsigned long long)a[i].amodal_pixels, a[i].amodal_x, a[i].amodal_y,
                           a[i].amodal_width, a[i].amodal_height,
                           (unsigned long long)a[i].projection_pixels,
                           a[i].projection_clipped ? "true" : "false");
            json_number(&b, a[i].occlusion);
            sp__buf_puts(&b, ", \"truncation\": ");
            json_number(&b, a[i].truncation);
            sp__buf_printf(&b, ", \"kitti\": {\"occluded\": %d, \"truncated\": ",
                           a[i].kitti_occluded);
            json_number(&b, a[i].kitti_truncated);
            sp__buf_puts(&b, "}");
        }
        sp__buf_puts(&b, "}");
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

/* --- EXR ------------------------------------------------------------------ */

/* The view layer of the channel names (Blender's default view layer). */
#define VIEW_LAYER "ViewLayer"
/* Cryptomatte ranks written per type: Blender's default depth, 6 (layers
 * TYPE00, TYPE01, TYPE02 of two ranks each). */
#define CRYPTO_RANKS 6
#define CRYPTO_LAYERS (CRYPTO_RANKS / 2)
/* The Cryptomatte types: objects (instance names), materials (database
 * material ids), classes (class names). */
enum { CRYPTO_OBJECT, CRYPTO_MATERIAL, CRYPTO_CLASS, CRYPTO_TYPES };
static const char *const crypto_type[CRYPTO_TYPES] = {"CryptoObject", "CryptoMaterial",
                                                      "CryptoClass"};

/* The Cryptomatte of a frame: per item (sp__rslot.crypto_item - 1) its id
 * bits in each type (0: no name, not counted), the manifests, and the
 * channel data (CRYPTO_TYPES * CRYPTO_RANKS * 2 floats per pixel). */
typedef struct crypto {
    size_t items;
    uint32_t (*bits)[CRYPTO_TYPES];
    sp__buf manifest[CRYPTO_TYPES];
    char *key_name[CRYPTO_TYPES][4];   /* cryptomatte/KEY/{name,hash,conversion,manifest} */
    char *layer_name[CRYPTO_TYPES];    /* ViewLayer.CryptoObject ... */
    char *channel_name[CRYPTO_TYPES][CRYPTO_LAYERS][4];
    float *pixels;
} crypto;

static void crypto_free(crypto *c)
{
    free(c->bits);
    free(c->pixels);
    for (int t = 0; t < CRYPTO_TYPES; t++) {
        sp__buf_free(&c->manifest[t]);
        free(c->layer_name[t]);
        for (int k = 0; k < 4; k++)
            free(c->key_name[t][k]);
        for (int l = 0; l < CRYPTO_LAYERS; l++)
            for (int k = 0; k < 4; k++)
                free(c->channel_name[t][l][k]);
    }
}

/* Add "name":"bits" to a manifest. */
static void manifest_add(sp__buf *m, const char *name, uint32_t bits)
{
    sp__buf_puts(m, m->len ? "," : "{");
    json_string(m, name);
    sp__buf_printf(m, ":\"%08x\"", (unsigned)bits);
}

/* One pixel's entries ranked in one type: ids summed over the items that
 * share them, by count (ties: smaller id bits first). */
typedef struct ranked {
    uint32_t bits, count;
} ranked;

static int rank_pixel(const sp__crypto_entry *e, const crypto *c, int type, ranked *out)
{
    int n = 0;
    for (int k = 0; k < SP__CRYPTO_ENTRIES && e[k].item; k++) {
        if (e[k].item > c->items)
            continue;
        uint32_t b = c->bits[e[k].item - 1][type];
        if (!b)
            continue;
        int j = 0;
        while (j < n && out[j].bits != b)
            j++;
        if (j == n) {
            out[n].bits = b;
            out[n].count = 0;
            n++;
        }
        out[j].count += e[k].count;
    }
    for (int i = 1; i < n; i++) { /* insertion sort: n <= SP__CRYPTO_ENTRIES */
        ranked r = out[i];
        int j = i - 1;
        while (j >= 0 && (out[j].count < r.count ||
                          (out[j].count == r.count && out[j].bits > r.bits))) {
            out[j + 1] = out[j];
            j--;
        }
        out[j + 1] = r;
    }
    return n;
}

static sp_status crypto_build(const sp_frame *f, crypto *c)
{
    memset(c, 0, sizeof *c);
    const sp__scene_desc *d = &f->desc;
    for (size_t i = 0; i < f->object_count; i++)
        c->items += f->objects[i].slot_count ? f->objects[i].slot_count : 1;
    size_t np = (size_t)f->width * f->height;
    c->bits = calloc(c->items ? c->items : 1, sizeof *c->bits);
    c->pixels = calloc(np * CRYPTO_TYPES * CRYPTO_RANKS * 2, sizeof *c->pixels);
    if (!c->bits || !c->pixels)
        return SP_ERROR_OUT_OF_MEMORY;
    /* ids and manifests, items in order */
    size_t item = 0;
    for (size_t i = 0; i < f->object_count && i < d->object_count; i++) {
        const sp__desc_object *o = &d->objects[i];
        size_t slots = f->objects[i].slot_count ? f->objects[i].slot_count : 1;
        for (size_t k = 0; k < slots; k++, item++) {
            const char *names[CRYPTO_TYPES] = {
                o->name, k < o->slot_count ? o->slots[k].material : NULL, o->class_name};
            for (int t = 0; t < CRYPTO_TYPES; t++) {
                if (!names[t] || !names[t][0])
                    continue;
                uint32_t b;
                sp__cryptomatte_id(names[t], &b);
                /* once per name: an earlier item may have it */
                int known = 0;
                for (size_t j = 0; j < item && !known; j++)
                    known = c->bits[j][t] == b;
                if (!known)
                    manifest_add(&c->manifest[t], names[t], b);
                c->bits[item][t] = b;
            }
        }
    }
    for (int t = 0; t < CRYPTO_TYPES; t++) {
        sp__buf_puts(&c->manifest[t], c->manifest[t].len ? "}" : "{}");
        c->layer_name[t] = sp__asprintf("%s.%s", VIEW_LAYER, crypto_type[t]);
        if (!c->layer_name[t])
            return SP_ERROR_OUT_OF_MEMORY;
        char key[16];
        snprintf(key, sizeof key, "%08x",
                 (unsigned)sp__murmur3_32(c->layer_name[t], strlen(c->layer_name[t]), 0));
        key[7] = '\0';
        static const char *const fields[4] = {"name", "hash", "conversion", "manifest"};
        for (int k = 0; k < 4; k++)
            if (!(c->key_name[t][k] = sp__asprintf("cryptomatte/%s/%s", key, fields[k])))
                return SP_ERROR_OUT_OF_MEMORY;
        for (int l = 0; l < CRYPTO_LAYERS; l++)
            for (int k = 0; k < 4; k++)
                if (!(c->channel_name[t][l][k] =
                          sp__asprintf("%s%02d.%c", c->layer_name[t], l, "rgba"[k])))
                    return SP_ERROR_OUT_OF_MEMORY;
        if (c->manifest[t].failed)
            return SP_ERROR_OUT_OF_MEMORY;
    }
    /* the ranks: coverage = the item's samples / the pixel's samples */
    for (uint32_t y = 0; y < f->height; y++) {
        uint32_t n = f->samples + (f->pending && y < f->pending_rows ? f->pending_count : 0);
        float inv = n ? 1.0f / (float)n : 0.0f;
        for (uint32_t x = 0; x < f->width; x++) {
            size_t p = (size_t)y * f->width + x;
            const sp__crypto_entry *e = &f->crypto[p * SP__CRYPTO_ENTRIES];
            float *out = &c->pixels[p * CRYPTO_TYPES * CRYPTO_RANKS * 2];
            for (int t = 0; t < CRYPTO_TYPES; t++) {
                ranked r[SP__CRYPTO_ENTRIES];
                int m = rank_pixel(e, c, t, r);
                for (int k = 0; k < m && k < CRYPTO_RANKS; k++) {
                    memcpy(&out[t * CRYPTO_RANKS * 2 + 2 * k], &r[k].bits, sizeof(float));
                    out[t * CRYPTO_RANKS * 2 + 2 * k + 1] = (float)r[k].count * inv;
                }
            }
        }
    }
    return SP_OK;
}

/* worldToCamera and worldToNDC (OpenEXR's standard attributes, Imath M44f:
 * row vectors, p' = p * M) of the frame's camera.  OpenEXR's camera space is
 * RenderMan's: left-handed, x right, y up, z the viewing direction; ours
 * (Blender's) looks down -z, so z is negated.  NDC: (0, 0) the top-left
 * corner of the image, (1, 1) the bottom-right; its z is 1 / the depth. */
static void camera_matrices(const sp_frame *f, float w2c[16], float w2ndc[16])
{
    const double *m = f->desc.cam_matrix; /* camera to world, row-major */
    /* world to camera (column vectors): [R^-1 | -R^-1 t] */
    double a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], g = m[6], h = m[8], k = m[9],
           l = m[10];
    double det = a * (e * l - g * k) - b * (d * l - g * h) + c * (d * k - e * h);
    double inv[3][3] = {{(e * l - g * k) / det, (c * k - b * l) / det, (b * g - c * e) / det},
                        {(g * h - d * l) / det, (a * l - c * h) / det, (c * d - a * g) / det},
                        {(d * k - e * h) / det, (b * h - a * k) / det, (a * e - b * d) / det}};
    double cam[4][4] = {{0}};
    for (int r = 0; r < 3; r++) {
        double sign = r == 2 ? -1.0 : 1.0; /* to OpenEXR's +z forward */
        for (int q = 0; q < 3; q++)
            cam[r][q] = sign * inv[r][q];
        cam[r][3] = -sign * (inv[r][0] * m[3] + inv[r][1] * m[7] + inv[r][2] * m[11]);
    }
    cam[3][3] = 1;
    /* camera (x, y, z), z > 0 in front -> pixel (px, py):
     * px = cx + (fx x - skew y) / z, py = cy - fy y / z; NDC = pixel / size */
    double W = f->out_width, H = f->out_height;   /* the display window */
    double proj[4][4] = {{f->fx / W, -f->skew / W, f->cx / W, 0},
                         {0, -f->fy / H, f->cy / H, 0},
                         {0, 0, 0, 1},
                         {0, 0, 1, 0}};
    double ndc[4][4];
    for (int r = 0; r < 4; r++)
        for (int q = 0; q < 4; q++) {
            ndc[r][q] = 0;
            for (int j = 0; j < 4; j++)
                ndc[r][q] += proj[r][j] * cam[j][q];
        }
    /* Imath's row-vector matrices are the transposes */
    for (int r = 0; r < 4; r++)
        for (int q = 0; q < 4; q++) {
            w2c[4 * r + q] = (float)cam[q][r];
            w2ndc[4 * r + q] = (float)ndc[q][r];
        }
}

/* The label passes of an EXR (Blender's multilayer names, VIEWLAYER.PASS.CHANNEL:
 * docs/format-outputs.md): depth, normal, albedo, and the instance / class /
 * material ids interleaved in ids (3 per pixel). */
#define LABEL_CHANNELS 10
static void label_channels(sp__exr_channel out[LABEL_CHANNELS], const float *depth,
                           const float *normal, const float *albedo, const uint32_t *ids,
                           uint32_t width)
{
    const size_t fs = sizeof(float), is = 3 * sizeof(uint32_t);
    size_t row3 = 3 * fs * width, row1 = fs * width, rowid = is * width;
#define VL VIEW_LAYER "."
    const sp__exr_channel c[LABEL_CHANNELS] = {
        {VL "Depth.Z", SP__EXR_FLOAT, depth, fs, row1},
        {VL "Normal.X", SP__EXR_FLOAT, normal + 0, 3 * fs, row3},
        {VL "Normal.Y", SP__EXR_FLOAT, normal + 1, 3 * fs, row3},
        {VL "Normal.Z", SP__EXR_FLOAT, normal + 2, 3 * fs, row3},
        {VL "Albedo.R", SP__EXR_HALF, albedo + 0, 3 * fs, row3},
        {VL "Albedo.G", SP__EXR_HALF, albedo + 1, 3 * fs, row3},
        {VL "Albedo.B", SP__EXR_HALF, albedo + 2, 3 * fs, row3},
        {VL "IndexOB.X", SP__EXR_UINT, ids + 0, is, rowid},
        {VL "IndexClass.X", SP__EXR_UINT, ids + 1, is, rowid},
        {VL "IndexMA.X", SP__EXR_UINT, ids + 2, is, rowid},
    };
#undef VL
    memcpy(out, c, sizeof c);
}

/* Copy src to dst (atomically); nothing when they are the same file. */
static sp_status copy_file(const char *src, const char *dst, char **err)
{
    struct stat a, b;
    if (stat(src, &a) == 0 && stat(dst, &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino)
        return SP_OK;
    char *data = NULL;
    size_t len = 0;
    sp_status st = sp__read_file(src, &data, &len);
    if (st != SP_OK) {
        *err = sp__asprintf("cannot read %s: %s", src, strerror(errno));
        return st;
    }
    st = sp__write_file_atomic(dst, data, len);
    if (st != SP_OK)
        *err = sp__asprintf("cannot write: %s", strerror(errno));
    free(data);
    return st;
}

static sp_status write_outputs(const sp_frame *f, const char *out_dir, const char *base,
                               sp_diagnostics *diag);

sp_status sp__frame_write_outputs(const sp_frame *f, const char *out_dir, sp_diagnostics *diag)
{
    char base[40];
    frame_name(f, base, sizeof base);
    return write_outputs(f, out_dir, base, diag);
}

/* A name for files: no folder, no "." or "..", nothing but printable ASCII
 * without quotes or backslashes (it goes into JSON). */
static int plain_name(const char *s)
{
    if (!*s || !strcmp(s, ".") || !strcmp(s, ".."))
        return 0;
    for (; *s; s++)
        if (*s == '/' || *s == '\\' || *s == '"' || (unsigned char)*s < 0x20 ||
            (unsigned char)*s > 0x7e)
            return 0;
    return 1;
}

sp_status sp_frame_write_as(const sp_frame *f, const char *out_dir, const char *name,
                            sp_diagnostics *diag)
{
    if (!f || !out_dir || !name || !diag || !plain_name(name) || strlen(name) > 200)
        return SP_ERROR_INVALID_ARGUMENT;
    return write_outputs(f, out_dir, name, diag);
}

size_t sp_frame_output_suffixes(const sp_frame *f, const char *const **suffixes)
{
    static const char *const png[] = {".exr", ".png", "_instance.png", "_class.png", ".json"};
    static const char *const jpg[] = {".exr", ".jpg", "_instance.png", "_class.png", ".json"};
    static const char *const png_post[] = {".exr", "_post.exr", ".png", "_instance.png",
                                           "_class.png", ".json"};
    static const char *const jpg_post[] = {".exr", "_post.exr", ".jpg", "_instance.png",
                                           "_class.png", ".json"};
    static const char *const png_bg[] = {".exr", "_post.exr", ".png", "_instance.png",
                                         "_class.png", "_composite.exr", "_kitti.txt", ".json"};
    static const char *const jpg_bg[] = {".exr", "_post.exr", ".jpg", "_instance.png",
                                         "_class.png", "_composite.exr", "_kitti.txt", ".json"};
    int jpeg = (f->desc.post.enabled >> SP__POST_JPEG) & 1u;
    if (f->composite) {
        *suffixes = jpeg ? jpg_bg : png_bg;
        return 8;
    }
    if (sp__post_is_geometric(&f->desc.post)) {   /* before the stage has run, too */
        *suffixes = jpeg ? jpg_post : png_post;
        return 6;
    }
    *suffixes = jpeg ? jpg : png;
    return 5;
}

static sp_status write_outputs(const sp_frame *f, const char *out_dir, const char *base,
                               sp_diagnostics *diag)
{
    if (sp__mkdirs(out_dir) != SP_OK) {
        sp__diag_addf(diag, out_dir, 0, "cannot create the output folder");
        return SP_ERROR_IO;
    }
    /* the picture and labels of the image processing (sp_frame_write_as
     * comes here without sp_frame_write's call) */
    sp_status pst = sp__frame_post_ensure(f);
    if (pst != SP_OK)
        return pst;
    /* the film (the EXR) is width x height, the picture and labels out_width x
     * out_height: they differ with overscan */
    size_t np = (size_t)f->width * f->height, no = (size_t)f->out_width * f->out_height;
    int w = (int)f->out_width, h = (int)f->out_height;
    uint32_t *ids = malloc(np * 3 * sizeof *ids);
    uint16_t *ids16 = malloc(no * sizeof *ids16);
    float *rgb = malloc(no * 3 * sizeof *rgb);
    char *path = NULL, *err = NULL;
    crypto cm;
    /* a frame made from an EXR copies it: no Cryptomatte to build */
    sp_status st = SP_OK;
    if (f->source_exr)
        memset(&cm, 0, sizeof cm);
    else
        st = crypto_build(f, &cm);
    if (st != SP_OK)
        goto done;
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
    size_t row4 = 4 * fs * f->width;
    /* Blender's multilayer names: VIEWLAYER.PASS.CHANNEL (docs/format-outputs.md) */
#define VL VIEW_LAYER "."
    sp__exr_channel ch[17 + SP__COMPOSITE_EXR_CHANNELS + CRYPTO_TYPES * CRYPTO_RANKS * 2] = {
        {VL "Combined.R", SP__EXR_HALF, f->beauty + 0, 4 * fs, row4},
        {VL "Combined.G", SP__EXR_HALF, f->beauty + 1, 4 * fs, row4},
        {VL "Combined.B", SP__EXR_HALF, f->beauty + 2, 4 * fs, row4},
        {VL "Combined.A", SP__EXR_HALF, f->beauty + 3, 4 * fs, row4},
    };
#undef VL
    label_channels(ch + 4, f->depth, f->normal, f->albedo, ids, f->width);
    size_t nch = 14;
    const size_t cstride = CRYPTO_TYPES * CRYPTO_RANKS * 2 * fs;
    for (int t = 0; t < CRYPTO_TYPES; t++)
        for (int l = 0; l < CRYPTO_LAYERS; l++)
            for (int k = 0; k < 4; k++)
                ch[nch++] = (sp__exr_channel){cm.channel_name[t][l][k], SP__EXR_FLOAT,
                                              cm.pixels + t * CRYPTO_RANKS * 2 + 4 * l + k,
                                              cstride, cstride * f->width};
    if (f->ground_mode == SP__GROUND_CATCHER) {
        /* Blender's name of Cycles' shadow catcher pass */
        static const char *const sc[3] = {VIEW_LAYER ".Shadow Catcher.R",
                                          VIEW_LAYER ".Shadow Catcher.G",
                                          VIEW_LAYER ".Shadow Catcher.B"};
        for (int k = 0; k < 3; k++)
            ch[nch++] = (sp__exr_channel){sc[k], SP__EXR_FLOAT, f->shadow + k, 3 * fs,
                                          3 * fs * f->width};
    }
    if (f->composite) {
        /* what `synthpipe post` composites again from (composite.h) */
        sp__composite_exr_channels(f, ch + nch);
        nch += SP__COMPOSITE_EXR_CHANNELS;
    }
    /* header: Rec.709 primaries and D65 (the beauty is linear Rec.709), the
     * camera, the Cryptomatte metadata */
    char key[17], samples[16];
    snprintf(key, sizeof key, "%016" PRIx64, f->desc.render_key);
    snprintf(samples, sizeof samples, "%" PRIu32, f->samples);
    char overscan[64];
    snprintf(overscan, sizeof overscan, "%" PRIu32 " %" PRIu32 " %" PRIu32 " %" PRIu32,
             f->os_left, f->os_top, f->width - f->out_width - f->os_left,
             f->height - f->out_height - f->os_top);
    sp__exr_attribute attr[6 + 4 * CRYPTO_TYPES] = {
        {"chromaticities", SP__EXR_ATTR_CHROMATICITIES, NULL,
         {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f}},
        {"worldToCamera", SP__EXR_ATTR_M44F, NULL, {0}},
        {"worldToNDC", SP__EXR_ATTR_M44F, NULL, {0}},
        {sp__exr_attr_render_key, SP__EXR_ATTR_STRING, key, {0}},
        {sp__exr_attr_samples, SP__EXR_ATTR_STRING, samples, {0}},
    };
    camera_matrices(f, attr[1].values, attr[2].values);
    size_t nattr = 5;
    if (f->width != f->out_width || f->height != f->out_height)
        attr[nattr++] = (sp__exr_attribute){sp__exr_attr_overscan, SP__EXR_ATTR_STRING, overscan,
                                            {0}};
    for (int t = 0; t < CRYPTO_TYPES; t++) {
        const char *values[4] = {cm.layer_name[t], "MurmurHash3_32", "uint32_to_float32",
                                 cm.manifest[t].data};
        for (int k = 0; k < 4; k++)
            attr[nattr++] = (sp__exr_attribute){cm.key_name[t][k], SP__EXR_ATTR_STRING,
                                                values[k], {0}};
    }
    sp__exr_options opt = SP__EXR_OPTIONS_DEFAULT;
    opt.attributes = attr;
    opt.attribute_count = nattr;
    /* the overscan: a data window around the display window (the output) */
    opt.data_x = -(int)f->os_left;
    opt.data_y = -(int)f->os_top;
    opt.display_width = w;
    opt.display_height = h;
    path = sp__asprintf("%s/%s.exr", out_dir, base);
    if (!path)
        goto fail;
    if (f->source_exr) {
        /* a frame made from an EXR (sp_frame_load_rendered): that EXR */
        if ((st = copy_file(f->source_exr, path, &err)) != SP_OK)
            goto fail;
    } else if ((st = sp__exr_write(path, (int)f->width, (int)f->height, ch, nch, &opt, &err)) !=
               SP_OK) {
        goto fail;
    }
    free(path);
    if (f->post_geometric) {
        /* the label passes as the processed picture shows them */
        for (size_t i = 0; i < no; i++)
            for (int k = 0; k < 3; k++)
                ids[3 * i + k] = (uint32_t)f->post_ids[k][i];
        sp__exr_channel pch[LABEL_CHANNELS];
        label_channels(pch, f->post_depth, f->post_normal, f->post_albedo, ids, f->out_width);
        /* the pinhole camera matrices and the Cryptomatte layers do not
         * describe the warped passes: only the primaries */
        sp__exr_options popt = SP__EXR_OPTIONS_DEFAULT;
        popt.attributes = attr;
        popt.attribute_count = 1;
        path = sp__asprintf("%s/%s_post.exr", out_dir, base);
        if (!path ||
            (st = sp__exr_write(path, w, h, pch, sizeof pch / sizeof *pch, &popt, &err)) != SP_OK)
            goto fail;
        free(path);
    }
    path = sp__asprintf("%s/%s.%s", out_dir, base, image_ext(f));
    /* the picture is opaque (background included); coverage is in the
     * EXR's A channel.  With <post>: the processed picture. */
    int encode = !(f->post_rgba && f->post_display);   /* sRGB-encode linear values */
    for (size_t i = 0; i < no; i++)
        for (int k = 0; k < 3; k++)
            rgb[3 * i + k] = f->post_rgba[4 * i + k];
    if (!path)
        goto fail;
    if ((f->desc.post.enabled >> SP__POST_JPEG) & 1u)
        st = sp__jpeg_write(path, rgb, w, h, encode, f->desc.post.jpeg_quality, &err);
    else
        st = sp__png_write(path, rgb, w, h, 3, 8, encode, &err);
    if (st != SP_OK)
        goto fail;
    for (int pass = 0; pass < 2; pass++) {
        const float *src = sp__frame_label_pass(f, pass);
        for (size_t i = 0; i < no; i++)
            ids16[i] = src[i] > 65535 ? 65535 : (uint16_t)src[i];
        free(path);
        path = sp__asprintf("%s/%s_%s.png", out_dir, base, pass ? "class" : "instance");
        if (!path || (st = sp__png_write_u16(path, ids16, w, h, &err)) != SP_OK)
            goto fail;
    }
    free(path);
    path = NULL;
    if (f->composite) {
        path = sp__asprintf("%s/%s_composite.exr", out_dir, base);
        if (!path || (st = sp__composite_write_exr(f, path, &err)) != SP_OK)
            goto fail;
        free(path);
        path = sp__asprintf("%s/%s_kitti.txt", out_dir, base);
        if (!path || (st = sp__composite_write_kitti(f, path)) != SP_OK) {
            if (st == SP_ERROR_IO)
                err = sp__asprintf("cannot write: %s", strerror(errno));
            goto fail;
        }
        free(path);
    }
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
    crypto_free(&cm);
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

/* The COCO RLE of one mask over the picture: the pixels of the instance
 * pass equal to id, or with amodal, the instance-alone mask (its box and
 * bytes). */
typedef struct rle_mask {
    const sp_frame *f;
    const float *inst;
    uint32_t id;
    const sp__amodal *amodal;
} rle_mask;

static int rle_in(const void *ctx, uint32_t x, uint32_t y)
{
    const rle_mask *m = ctx;
    const sp__amodal *a = m->amodal;
    if (!a)
        return (uint32_t)m->inst[(size_t)y * m->f->out_width + x] == m->id;
    return a->mask && x - a->x < a->width && y - a->y < a->height &&
           a->mask[(size_t)(y - a->y) * a->width + (x - a->x)];
}

static void rle(sp__buf *b, const sp_frame *f, uint32_t id, const sp__amodal *amodal)
{
    rle_mask m = {f, sp__frame_label_pass(f, 0), id, amodal};
    sp__buf_coco_rle(b, f->out_width, f->out_height, rle_in, &m);
}

/* Append the image entry of f to images and its annotations (visible
 * objects) to annotations, each entry preceded by sep_* when the list is not
 * empty.  ann_id(k, instance) gives the annotation ids: next_id counts them
 * up when id_base is 0 (sp_coco_add), else id_base * 65536 + instance. */
static sp_status coco_entries(const sp_frame *f, const char *image_file, uint64_t image_id,
                              uint64_t id_base, sp__buf *images, uint64_t *image_count,
                              sp__buf *annotations, uint64_t *annotation_count,
                              const char *sep)
{
    sp_object_annotation *a;
    size_t n;
    sp_status st = sp_frame_annotations(f, &a, &n);
    if (st != SP_OK)
        return st;
    for (size_t i = 0; i < n && id_base; i++)
        if (a[i].instance > 65535) {
            free(a);
            return SP_ERROR_OUT_OF_RANGE;
        }
    sp__buf_puts(images, *image_count ? sep : sep + 1);
    sp__buf_printf(images, "{\"id\": %llu, \"file_name\": ", (unsigned long long)image_id);
    json_string(images, image_file);
    sp__buf_printf(images, ", \"width\": %u, \"height\": %u}", f->out_width, f->out_height);
    (*image_count)++;
    for (size_t i = 0; i < n; i++) {
        if (!a[i].pixels || !a[i].annotated)   /* distractors are not labelled */
            continue;
        sp__buf_puts(annotations, *annotation_count ? sep : sep + 1);
        (*annotation_count)++;
        uint64_t id = id_base ? id_base * 65536u + a[i].instance : *annotation_count;
        sp__buf_printf(annotations,
                       "{\"id\": %llu, \"image_id\": %llu, \"category_id\": %u, "
                       "\"bbox\": [%u, %u, %u, %u], \"area\": %llu, \"iscrowd\": 0, "
                       "\"instance\": %u, \"segmentation\": ",
                       (unsigned long long)id, (unsigned long long)image_id,
                       a[i].class_id, a[i].x, a[i].y, a[i].width, a[i].height,
                       (unsigned long long)a[i].pixels, a[i].instance);
        rle(annotations, f, a[i].instance, NULL);
        if (a[i].amodal) { /* extra fields: COCO readers ignore them */
            sp__buf_printf(annotations,
                           ", \"amodal_bbox\": [%u, %u, %u, %u], \"amodal_area\": %llu, "
                           "\"amodal_segmentation\": ",
                           a[i].amodal_x, a[i].amodal_y, a[i].amodal_width, a[i].amodal_height,
                           (unsigned long long)a[i].amodal_pixels);
            rle(annotations, f, 0, &f->amodal[i]);
            sp__buf_puts(annotations, ", \"occlusion\": ");
            json_number(annotations, a[i].occlusion);
            sp__buf_puts(annotations, ", \"truncation\": ");
            json_number(annotations, a[i].truncation);
            sp__buf_printf(annotations, ", \"kitti_occluded\": %d, \"kitti_truncated\": ",
                           a[i].kitti_occluded);
            json_number(annotations, a[i].kitti_truncated);
        }
        sp__buf_puts(annotations, "}");
    }
    free(a);
    if (f->composite) /* the photo's own labels */
        sp__composite_coco(f, image_id, id_base, annotations, annotation_count, sep);
    return images->failed || annotations->failed ? SP_ERROR_OUT_OF_MEMORY : SP_OK;
}

sp_status sp_coco_add(sp_coco *c, const sp_frame *f, const char *image_file)
{
    if (!c || !f)
        return SP_ERROR_INVALID_ARGUMENT;
    char own[64];
    if (!image_file) {
        frame_name(f, own, sizeof own - 5);
        strcat(own, ".");
        strcat(own, image_ext(f));
        image_file = own;
    }
    return coco_entries(f, image_file, f->desc.index, 0, &c->images, &c->image_count,
                        &c->annotations, &c->annotation_count, ",\n    ");
}

/* The categories: the database's classes, one per line. */
static void coco_categories(sp__buf *b, const sp_database *db, const char *sep)
{
    for (size_t i = 0; i < sp_database_class_count(db); i++) {
        const sp_class_info *cl = sp_database_class(db, i);
        sp__buf_printf(b, "%s{\"id\": %u, \"name\": ", i ? sep : sep + 1, (unsigned)cl->id);
        json_string(b, cl->name);
        sp__buf_puts(b, "}");
    }
}

/* The one-image file (docs/format-dataset.md), one entry per line so that
 * sp_coco_join() can take it apart without a JSON parser:
 *   {"images": [
 *   IMAGE
 *   ], "annotations": [
 *   ANNOTATION,          (zero or more; every line but the last ends in ',')
 *   ], "categories": [
 *   CATEGORY,
 *   ]}
 */
#define FRAG_IMAGES "{\"images\": ["
#define FRAG_ANNOTATIONS "], \"annotations\": ["
#define FRAG_CATEGORIES "], \"categories\": ["
#define FRAG_END "]}"

sp_status sp_coco_write_image(const sp_frame *f, const char *image_file, uint64_t image_id,
                              const char *path)
{
    if (!f || !image_file || !path || image_id == 0 || image_id > (UINT64_C(1) << 47))
        return SP_ERROR_INVALID_ARGUMENT;
    sp__buf images = {0}, annotations = {0}, b = {0};
    uint64_t ni = 0, na = 0;
    sp_status st = coco_entries(f, image_file, image_id, image_id, &images, &ni, &annotations,
                                &na, ",\n");
    if (st == SP_OK) {
        /* every entry list starts with its own "\n" */
        sp__buf_puts(&b, FRAG_IMAGES);
        sp__buf_puts(&b, images.data);
        sp__buf_puts(&b, "\n" FRAG_ANNOTATIONS);
        if (annotations.data)
            sp__buf_puts(&b, annotations.data);
        sp__buf_puts(&b, "\n" FRAG_CATEGORIES);
        coco_categories(&b, f->renderer->db, ",\n");
        sp__buf_puts(&b, "\n" FRAG_END "\n");
        st = b.failed ? SP_ERROR_OUT_OF_MEMORY : sp__write_file_atomic(path, b.data, b.len);
    }
    int e = errno;
    sp__buf_free(&images);
    sp__buf_free(&annotations);
    sp__buf_free(&b);
    errno = e;
    return st;
}

/* One line of a file: without its '\n' and without a trailing ','. */
static int read_line(FILE *in, sp__buf *line)
{
    line->len = 0;
    if (line->data)
        line->data[0] = '\0';
    int c, any = 0;
    while ((c = getc(in)) != EOF && c != '\n') {
        char ch = (char)c;
        sp__buf_append(line, &ch, 1);
        any = 1;
    }
    if (!any && c == EOF)
        return 0;
    if (line->len && line->data[line->len - 1] == ',')
        line->data[--line->len] = '\0';
    if (!line->data)
        sp__buf_puts(line, "");
    return 1;
}

/* Copy the entries of one section of the one-image file at path (section
 * 0 images, 1 annotations, 2 categories) to out, each preceded by ",\n    "
 * when *count is nonzero (else by "\n    ").  SP_ERROR_INVALID_INPUT when
 * the file is not one sp_coco_write_image() wrote. */
static sp_status copy_section(const char *path, int section, FILE *out, uint64_t *count)
{
    static const char *const heads[] = {FRAG_IMAGES, FRAG_ANNOTATIONS, FRAG_CATEGORIES, FRAG_END};
    FILE *in = fopen(path, "rb");
    if (!in)
        return SP_ERROR_IO;
    sp__buf line = {0};
    sp_status st = SP_OK;
    int where = -1, ended = 0;
    while (st == SP_OK && read_line(in, &line)) {
        if (line.failed) {
            st = SP_ERROR_OUT_OF_MEMORY;
            break;
        }
        if (where < 3 && !strcmp(line.data, heads[where + 1])) {
            where++;
            ended = where == 3;
            continue;
        }
        if (where < 0 || where == 3) {
            st = SP_ERROR_INVALID_INPUT;
            break;
        }
        if (where == section) {
            if (fputs(*count ? ",\n    " : "\n    ", out) < 0 || fputs(line.data, out) < 0)
                st = SP_ERROR_IO;
            (*count)++;
        }
    }
    if (st == SP_OK && ferror(in))
        st = SP_ERROR_IO;
    if (st == SP_OK && !ended)
        st = SP_ERROR_INVALID_INPUT;
    int e = errno;
    fclose(in);
    sp__buf_free(&line);
    errno = e;
    return st;
}

sp_status sp_coco_join(const char *const *image_files, size_t count, const char *path,
                       const char **failed_file)
{
    if ((!image_files && count) || !path)
        return SP_ERROR_INVALID_ARGUMENT;
    if (failed_file)
        *failed_file = NULL;
    char *tmp = sp__asprintf("%s.tmp-%ld", path, (long)getpid());
    if (!tmp)
        return SP_ERROR_OUT_OF_MEMORY;
    FILE *out = fopen(tmp, "wb");
    if (!out) {
        int e = errno;
        free(tmp);
        errno = e;
        return SP_ERROR_IO;
    }
    sp_status st = SP_OK;
    static const char *const heads[] = {"\n  ],\n  \"annotations\": [", "\n  ],\n  \"categories\": [",
                                        "\n  ]\n}\n"};
    if (fputs("{\n  \"info\": {\"description\": \"synthpipe run\", \"version\": \"1\"},\n"
              "  \"images\": [", out) < 0)
        st = SP_ERROR_IO;
    for (int section = 0; section < 3 && st == SP_OK; section++) {
        uint64_t n = 0;
        /* categories: those of the first file (every file has the database's) */
        size_t end = section == 2 ? (count ? 1 : 0) : count;
        for (size_t i = 0; i < end && st == SP_OK; i++) {
            st = copy_section(image_files[i], section, out, &n);
            if (st != SP_OK && failed_file && st != SP_ERROR_OUT_OF_MEMORY)
                *failed_file = image_files[i];
        }
        if (st == SP_OK && fputs(heads[section], out) < 0)
            st = SP_ERROR_IO;
    }
    int e = errno;
    if (fclose(out) != 0 && st == SP_OK) {
        st = SP_ERROR_IO;
        e = errno;
    }
    if (st == SP_OK && rename(tmp, path) != 0) {
        st = SP_ERROR_IO;
        e = errno;
    }
    if (st != SP_OK)
        remove(tmp);
    free(tmp);
    errno = e;
    return st;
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
    coco_categories(&b, c->db, ",\n    ");
    sp__buf_puts(&b, "\n  ]\n}\n");
    sp_status st = b.failed ? SP_ERROR_OUT_OF_MEMORY : sp__write_file_atomic(path, b.data, b.len);
    int e = errno;
    sp__buf_free(&b);
    errno = e; /* the reason of a failed write, for the caller's message */
    return st;
}
