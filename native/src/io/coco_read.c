/*
 * coco_read.c - one image's annotations of a COCO instances file (coco_read.h).
 */
#define _POSIX_C_SOURCE 200809L

#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "base/internal.h"
#include "io/coco_read.h"

void sp__coco_objects_free(sp__coco_object *o, size_t n)
{
    for (size_t i = 0; o && i < n; i++) {
        free(o[i].category);
        free(o[i].mask);
    }
    free(o);
}

typedef struct reader {
    uint32_t w, h;
    char *error;
    sp_status st;
    /* where the problem is, for its line: root[at_key][at_index] (at_index
     * < 0: root[at_key] itself; at_key NULL: the root) */
    const char *at_key;
    long at_index;
} reader;

/* The line (1-based) at which root[key] (index < 0) or root[key][index]
 * begins in the JSON text s (key NULL: the root value); 0 when it is not
 * there.  s is valid JSON (Jansson has parsed it), so a small scanner that
 * skips strings and counts brackets and commas finds it.  Keys are
 * compared as written (the COCO keys have no escapes). */
static int json_line(const char *s, size_t n, const char *key, long index)
{
    int line = 1, depth = 0, expect_key = 0, elem_start = 0;
    int state = 0;   /* 1: the key was read, 2: its ':', 3: inside its array */
    long elem = 0;
    size_t klen = key ? strlen(key) : 0;
    for (size_t i = 0; i < n; i++) {
        char ch = s[i];
        if (ch == '\n') {
            line++;
            continue;
        }
        if (ch == ' ' || ch == '\t' || ch == '\r')
            continue;
        if (!key)
            return line;
        if (state == 2) {   /* the value of root[key] starts here */
            if (index < 0)
                return line;
            if (ch != '[')
                return 0;
            state = 3;
            depth++;
            elem_start = 1;
            continue;
        }
        if (state == 3 && depth == 2 && elem_start) {
            if (ch == ']')
                return 0;
            if (elem == index)
                return line;
            elem_start = 0;
        }
        if (ch == '"') {
            size_t j = i + 1;
            while (j < n && s[j] != '"')
                j += s[j] == '\\' ? 2 : 1;
            if (depth == 1 && expect_key && state == 0 && j - i - 1 == klen &&
                memcmp(s + i + 1, key, klen) == 0)
                state = 1;
            expect_key = 0;
            i = j;
            continue;
        }
        switch (ch) {
        case '{':
        case '[':
            depth++;
            expect_key = depth == 1 && ch == '{';
            break;
        case '}':
        case ']':
            depth--;
            if (state == 3 && depth < 2)
                return 0;
            break;
        case ',':
            expect_key = depth == 1;
            if (state == 3 && depth == 2) {
                elem++;
                elem_start = 1;
            }
            break;
        case ':':
            if (depth == 1 && state == 1)
                state = 2;
            break;
        default:
            break;
        }
    }
    return 0;
}

static int fail(reader *r, const char *fmt, ...) SP__PRINTF(2, 3);
static int fail(reader *r, const char *fmt, ...)
{
    if (r->error)
        return -1;
    va_list ap;
    va_start(ap, fmt);
    r->error = sp__vasprintf(fmt, ap);
    va_end(ap);
    r->st = r->error ? SP_ERROR_INVALID_INPUT : SP_ERROR_OUT_OF_MEMORY;
    return -1;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* One polygon [x0, y0, x1, y1, ...] ORed into mask: even-odd rule at pixel
 * centres. */
static int polygon(reader *r, const json_t *poly, const char *where, uint8_t *mask)
{
    size_t m = json_array_size(poly);
    if (!json_is_array(poly) || m < 6 || m % 2)
        return fail(r, "%s: a polygon is not an array of at least 3 x, y pairs", where);
    if (m > 200000)
        return fail(r, "%s: a polygon of %zu numbers (at most 200000)", where, m);
    size_t nv = m / 2;
    double *v = malloc(m * sizeof *v), *xs = malloc(nv * sizeof *xs);
    if (!v || !xs) {
        free(v);
        free(xs);
        r->st = SP_ERROR_OUT_OF_MEMORY;
        return -1;
    }
    int rc = 0;
    for (size_t i = 0; i < m && rc == 0; i++) {
        const json_t *e = json_array_get(poly, i);
        if (!json_is_number(e) || !(fabs(json_number_value(e)) <= 1e7))
            rc = fail(r, "%s: a polygon coordinate is not a number within +-1e7", where);
        else
            v[i] = json_number_value(e);
    }
    /* every point on the image, within the tolerance (else the polygon
     * was drawn on an image of another size) */
    const double tol = SP__COCO_EDGE_TOLERANCE;
    for (size_t i = 0; i < nv && rc == 0; i++)
        if (v[2 * i] < -tol || v[2 * i] > r->w + tol || v[2 * i + 1] < -tol ||
            v[2 * i + 1] > r->h + tol)
            rc = fail(r, "%s: the polygon point (%.9g, %.9g) lies outside the %ux%u image",
                      where, v[2 * i], v[2 * i + 1], r->w, r->h);
    /* only the rows the polygon spans */
    double ymin = INFINITY, ymax = -INFINITY;
    for (size_t i = 0; i < nv && rc == 0; i++) {
        ymin = v[2 * i + 1] < ymin ? v[2 * i + 1] : ymin;
        ymax = v[2 * i + 1] > ymax ? v[2 * i + 1] : ymax;
    }
    uint32_t y0 = 0, y1 = 0;
    if (rc == 0 && ymax > 0.5 && ymin <= r->h - 0.5) {
        y0 = ymin > 0.5 ? (uint32_t)floor(ymin - 0.5) : 0;
        y1 = ymax < r->h - 0.5 ? (uint32_t)ceil(ymax - 0.5) + 1 : r->h;
        if (y1 > r->h)
            y1 = r->h;
    }
    for (uint32_t y = y0; y < y1 && rc == 0; y++) {
        double yc = y + 0.5;
        size_t nx = 0;
        for (size_t i = 0; i < nv; i++) {
            size_t j = (i + 1) % nv;
            double xi = v[2 * i], yi = v[2 * i + 1], xj = v[2 * j], yj = v[2 * j + 1];
            if ((yi > yc) != (yj > yc))
                xs[nx++] = xi + (yc - yi) * (xj - xi) / (yj - yi);
        }
        qsort(xs, nx, sizeof *xs, cmp_double);
        /* inside: an odd number of crossings right of the centre, i.e. the
         * centre in [xs[2k], xs[2k+1]) */
        for (size_t k = 0; k + 1 < nx; k += 2) {
            double a = ceil(xs[k] - 0.5), b = ceil(xs[k + 1] - 0.5) - 1;
            if (a < 0)
                a = 0;
            if (b > (double)r->w - 1)
                b = (double)r->w - 1;
            for (double x = a; x <= b; x++)
                mask[(size_t)y * r->w + (size_t)x] = 1;
        }
    }
    free(v);
    free(xs);
    return rc;
}

/* COCO RLE counts (column-major runs from a run of zeros) into mask. */
static int rle_fill(reader *r, const uint64_t *cnt, size_t n, const char *where, uint8_t *mask)
{
    uint64_t total = (uint64_t)r->w * r->h, pos = 0;
    for (size_t i = 0; i < n; i++) {
        if (cnt[i] > total - pos)
            return fail(r, "%s: the RLE counts cover more than the %ux%u image", where, r->w,
                        r->h);
        if (i % 2)
            for (uint64_t p = pos; p < pos + cnt[i]; p++)
                mask[(size_t)(p % r->h) * r->w + (size_t)(p / r->h)] = 1;
        pos += cnt[i];
    }
    if (pos != total)
        return fail(r, "%s: the RLE counts cover %llu pixels, the image has %llu", where,
                    (unsigned long long)pos, (unsigned long long)total);
    return 0;
}

static int rle(reader *r, const json_t *seg, const char *where, uint8_t *mask)
{
    const json_t *size = json_object_get(seg, "size"), *counts = json_object_get(seg, "counts");
    if (!json_is_array(size) || json_array_size(size) != 2 ||
        !json_is_integer(json_array_get(size, 0)) || !json_is_integer(json_array_get(size, 1)))
        return fail(r, "%s: an RLE segmentation needs \"size\": [height, width]", where);
    json_int_t sh = json_integer_value(json_array_get(size, 0)),
               sw = json_integer_value(json_array_get(size, 1));
    if (sh != (json_int_t)r->h || sw != (json_int_t)r->w)
        return fail(r, "%s: the RLE's size is [%lld, %lld], the image is %ux%u (width x height)",
                    where, (long long)sh, (long long)sw, r->w, r->h);
    uint64_t total = (uint64_t)r->w * r->h;
    uint64_t *cnt = NULL;
    size_t n = 0;
    int rc = 0;
    if (json_is_array(counts)) {
        n = json_array_size(counts);
        cnt = malloc((n ? n : 1) * sizeof *cnt);
        for (size_t i = 0; cnt && i < n && rc == 0; i++) {
            const json_t *e = json_array_get(counts, i);
            if (!json_is_integer(e) || json_integer_value(e) < 0)
                rc = fail(r, "%s: an RLE count is not a non-negative integer", where);
            else
                cnt[i] = (uint64_t)json_integer_value(e);
        }
    } else if (json_is_string(counts)) {
        /* pycocotools' string: per count 5-bit groups, least significant
         * first, 0x20 = more follows, the last group's 0x10 the sign; the
         * characters offset by 48; counts after the second are stored as
         * the difference to the count two before */
        const char *s = json_string_value(counts);
        size_t len = strlen(s);
        cnt = malloc((len ? len : 1) * sizeof *cnt);
        long long *raw = malloc((len ? len : 1) * sizeof *raw);
        size_t p = 0;
        while (cnt && raw && p < len && rc == 0) {
            long long x = 0;
            int k = 0, more = 1;
            while (more) {
                if (p >= len || k >= 12) {
                    rc = fail(r, "%s: the compressed RLE counts string is cut short or malformed",
                              where);
                    break;
                }
                int c = (unsigned char)s[p] - 48;
                if (c < 0 || c > 63) {
                    rc = fail(r, "%s: the compressed RLE counts string has the character '%c'",
                              where, s[p]);
                    break;
                }
                x |= (long long)(c & 0x1f) << (5 * k);
                more = c & 0x20;
                p++;
                k++;
                if (!more && (c & 0x10))
                    x |= (long long)(~0ULL << (5 * k));
            }
            if (rc)
                break;
            if (n > 2)
                x += raw[n - 2];
            if (x < 0 || (uint64_t)x > total) {
                rc = fail(r, "%s: the compressed RLE counts string gives the count %lld", where,
                          x);
                break;
            }
            raw[n] = x;
            cnt[n] = (uint64_t)x;
            n++;
        }
        free(raw);
        if (!raw && rc == 0)
            rc = -1, r->st = SP_ERROR_OUT_OF_MEMORY;
    } else {
        rc = fail(r, "%s: an RLE segmentation's \"counts\" is neither an array nor a string",
                  where);
    }
    if (!cnt && rc == 0) {
        r->st = SP_ERROR_OUT_OF_MEMORY;
        rc = -1;
    }
    if (rc == 0)
        rc = rle_fill(r, cnt, n, where, mask);
    free(cnt);
    return rc;
}

static int number(const json_t *e, double *out)
{
    if (!json_is_number(e) || !isfinite(json_number_value(e)))
        return -1;
    *out = json_number_value(e);
    return 0;
}

static int annotation(reader *r, const json_t *a, size_t index, const json_t *cats,
                      sp__coco_object *o)
{
    char where[96];
    const json_t *idj = json_object_get(a, "id");
    snprintf(where, sizeof where, "annotations[%zu]", index);
    if (json_is_integer(idj)) {
        o->id = (uint64_t)json_integer_value(idj);
        snprintf(where, sizeof where, "annotations[%zu] (id %lld)", index,
                 (long long)json_integer_value(idj));
    }
    const json_t *cid = json_object_get(a, "category_id");
    if (!json_is_integer(cid))
        return fail(r, "%s: category_id is not an integer", where);
    const char *name = NULL;
    for (size_t k = 0; k < json_array_size(cats) && !name; k++) {
        const json_t *c = json_array_get(cats, k);
        if (json_is_integer(json_object_get(c, "id")) &&
            json_integer_value(json_object_get(c, "id")) == json_integer_value(cid))
            name = json_string_value(json_object_get(c, "name"));
    }
    if (!name)
        return fail(r, "%s: category_id %lld is not one of the file's categories (with a name)",
                    where, (long long)json_integer_value(cid));
    if (!(o->category = strdup(name))) {
        r->st = SP_ERROR_OUT_OF_MEMORY;
        return -1;
    }
    const json_t *bb = json_object_get(a, "bbox");
    if (!json_is_array(bb) || json_array_size(bb) != 4)
        return fail(r, "%s: bbox is not [x, y, width, height]", where);
    for (size_t k = 0; k < 4; k++)
        if (number(json_array_get(bb, k), &o->bbox[k]) != 0 || (k >= 2 && o->bbox[k] < 0))
            return fail(r, "%s: bbox is not [x, y, width, height] of finite numbers", where);
    const double tol = SP__COCO_EDGE_TOLERANCE;
    if (o->bbox[0] < -tol || o->bbox[1] < -tol || o->bbox[0] + o->bbox[2] > r->w + tol ||
        o->bbox[1] + o->bbox[3] > r->h + tol)
        return fail(r, "%s: bbox [%.9g, %.9g, %.9g, %.9g] reaches outside the %ux%u image",
                    where, o->bbox[0], o->bbox[1], o->bbox[2], o->bbox[3], r->w, r->h);
    const json_t *area = json_object_get(a, "area");
    if (area && number(area, &o->area) != 0)
        return fail(r, "%s: area is not a number", where);
    if (!area)
        o->area = o->bbox[2] * o->bbox[3];
    const json_t *crowd = json_object_get(a, "iscrowd");
    if (crowd && (!json_is_integer(crowd) || json_integer_value(crowd) < 0 ||
                  json_integer_value(crowd) > 1))
        return fail(r, "%s: iscrowd is not 0 or 1", where);
    o->iscrowd = crowd ? (int)json_integer_value(crowd) : 0;
    const json_t *seg = json_object_get(a, "segmentation");
    if (!seg || json_is_null(seg) || (json_is_array(seg) && json_array_size(seg) == 0))
        return 0;   /* a box only */
    size_t np = (size_t)r->w * r->h;
    if (!(o->mask = calloc(np ? np : 1, 1))) {
        r->st = SP_ERROR_OUT_OF_MEMORY;
        return -1;
    }
    if (json_is_array(seg)) {
        for (size_t k = 0; k < json_array_size(seg); k++)
            if (polygon(r, json_array_get(seg, k), where, o->mask) != 0)
                return -1;
    } else if (json_is_object(seg)) {
        if (rle(r, seg, where, o->mask) != 0)
            return -1;
    } else {
        return fail(r, "%s: segmentation is neither a list of polygons nor an RLE object", where);
    }
    for (size_t p = 0; p < np; p++)
        o->mask_pixels += o->mask[p];
    return 0;
}

struct sp__coco_file {
    char *data;     /* the text (lines of problems) */
    size_t len;
    json_t *root;
};

void sp__coco_file_close(sp__coco_file *f)
{
    if (!f)
        return;
    json_decref(f->root);
    free(f->data);
    free(f);
}

sp_status sp__coco_file_open(const char *path, sp__coco_file **out, char **error, int *line)
{
    *out = NULL;
    *error = NULL;
    *line = 0;
    struct stat sb;
    if (stat(path, &sb) != 0) {
        *error = sp__asprintf("cannot read it");
        return SP_ERROR_INVALID_INPUT;
    }
    if ((uint64_t)sb.st_size > SP__COCO_MAX_BYTES) {
        *error = sp__asprintf("%lld bytes: larger than the %u bytes a COCO labels file may have",
                              (long long)sb.st_size, SP__COCO_MAX_BYTES);
        return SP_ERROR_INVALID_INPUT;
    }
    sp__coco_file *f = calloc(1, sizeof *f);
    if (!f)
        return SP_ERROR_OUT_OF_MEMORY;
    sp_status st = sp__read_file(path, &f->data, &f->len);
    if (st != SP_OK) {
        free(f);
        *error = sp__asprintf("cannot read it: %s", sp_status_string(st));
        return st == SP_ERROR_OUT_OF_MEMORY ? st : SP_ERROR_INVALID_INPUT;
    }
    json_error_t je;
    f->root = json_loadb(f->data, f->len, JSON_REJECT_DUPLICATES, &je);
    if (!f->root) {
        sp__coco_file_close(f);
        *line = je.line > 0 ? je.line : 0;
        *error = sp__asprintf("not valid JSON (column %d): %s", je.column, je.text);
        return *error ? SP_ERROR_INVALID_INPUT : SP_ERROR_OUT_OF_MEMORY;
    }
    *out = f;
    return SP_OK;
}

sp_status sp__coco_read_image(const char *path, const char *file_name, uint32_t width,
                              uint32_t height, sp__coco_object **objects, size_t *count,
                              char **error, int *line)
{
    *objects = NULL;
    *count = 0;
    sp__coco_file *f = NULL;
    sp_status st = sp__coco_file_open(path, &f, error, line);
    if (st != SP_OK)
        return st;
    st = sp__coco_file_image(f, file_name, width, height, objects, count, error, line);
    sp__coco_file_close(f);
    return st;
}

sp_status sp__coco_file_image(const sp__coco_file *f, const char *file_name, uint32_t width,
                              uint32_t height, sp__coco_object **objects, size_t *count,
                              char **error, int *line)
{
    *objects = NULL;
    *count = 0;
    *error = NULL;
    *line = 0;
    const json_t *root = f->root;
    reader r = {width, height, NULL, SP_OK, NULL, -1};
    long img_index = -1;
    sp__coco_object *o = NULL;
    size_t n = 0;
    const json_t *images = json_object_get(root, "images"),
                 *anns = json_object_get(root, "annotations"),
                 *cats = json_object_get(root, "categories");
    const json_t *img = NULL;
    if (!json_is_array(images) || !json_is_array(anns) || !json_is_array(cats)) {
        fail(&r, "not a COCO instances file: \"images\", \"annotations\" and \"categories\" "
                 "must be arrays");
        goto done;
    }
    for (size_t i = 0; i < json_array_size(images); i++) {
        const json_t *e = json_array_get(images, i);
        const char *fn = json_string_value(json_object_get(e, "file_name"));
        if (fn && strcmp(fn, file_name) == 0) {
            r.at_key = "images";
            r.at_index = (long)i;
            if (img) {
                fail(&r, "two images have the file_name \"%s\"", file_name);
                goto done;
            }
            img = e;
            img_index = (long)i;
        }
    }
    r.at_key = "images";
    r.at_index = img_index;
    if (!img) {
        fail(&r, "no image has the file_name \"%s\"", file_name);
        goto done;
    }
    const json_t *iid = json_object_get(img, "id"), *iw = json_object_get(img, "width"),
                 *ih = json_object_get(img, "height");
    if (!json_is_integer(iid) || !json_is_integer(iw) || !json_is_integer(ih)) {
        fail(&r, "the image \"%s\" needs integer id, width and height", file_name);
        goto done;
    }
    if (json_integer_value(iw) != (json_int_t)width || json_integer_value(ih) != (json_int_t)height) {
        fail(&r, "the image \"%s\" is %lldx%lld pixels, the photo %ux%u", file_name,
             (long long)json_integer_value(iw), (long long)json_integer_value(ih), width, height);
        goto done;
    }
    size_t mine = 0, masked = 0;
    for (size_t i = 0; i < json_array_size(anns); i++) {
        const json_t *a = json_array_get(anns, i);
        const json_t *aid = json_object_get(a, "image_id");
        if (json_is_integer(aid) && json_integer_value(aid) == json_integer_value(iid)) {
            const json_t *seg = json_object_get(a, "segmentation");
            mine++;
            masked += seg && !json_is_null(seg) && !(json_is_array(seg) && !json_array_size(seg));
        }
    }
    if ((uint64_t)masked * width * height > SP__COCO_MAX_MASK_BYTES) {
        fail(&r, "the image \"%s\" has %zu segmented annotations: their %ux%u masks would take "
                 "more than %llu bytes", file_name, masked, width, height,
             (unsigned long long)SP__COCO_MAX_MASK_BYTES);
        goto done;
    }
    if (mine > SP__COCO_MAX_OBJECTS) {
        fail(&r, "the image \"%s\" has %zu annotations (at most %u)", file_name, mine,
             SP__COCO_MAX_OBJECTS);
        goto done;
    }
    if (mine && !(o = calloc(mine, sizeof *o))) {
        r.st = SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    for (size_t i = 0; i < json_array_size(anns); i++) {
        const json_t *a = json_array_get(anns, i);
        const json_t *aid = json_object_get(a, "image_id");
        r.at_key = "annotations";
        r.at_index = (long)i;
        if (!json_is_object(a) || !json_is_integer(aid)) {
            fail(&r, "annotations[%zu]: not an object with an integer image_id", i);
            goto done;
        }
        if (json_integer_value(aid) != json_integer_value(iid))
            continue;
        if (annotation(&r, a, i, cats, &o[n++]) != 0)
            goto done;
    }
done:
    if (r.st != SP_OK) {
        if (r.error)
            *line = json_line(f->data, f->len, r.at_key, r.at_index);
        sp__coco_objects_free(o, n);
        *error = r.error;
        return r.st;
    }
    *objects = o;
    *count = n;
    return SP_OK;
}
