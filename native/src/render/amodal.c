/*
 * amodal.c - the instance-alone ("amodal") labels of a frame (amodal.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "render/amodal.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "post/post.h"
#include "render/render_internal.h"
#include "render/shading.h"

/* The overscan window: this many image widths (heights) on each side. */
#define OVERSCAN 1
/* Pixels of margin around a projected box (float rounding of the rays). */
#define MARGIN 2

int sp__amodal_annotated(const sp_frame *f, size_t object)
{
    return object < f->object_count && object < f->desc.object_count &&
           f->desc.objects[object].class_id >= 1 && f->desc.objects[object].annotated &&
           f->objects[object].model;
}

/* The cut-out test of one object in its own TLAS (instance 0 there). */
typedef struct alpha_user {
    const sp_frame *f;
    uint32_t object;
} alpha_user;

static int alpha_one(void *user, uint32_t instance, uint32_t prim, float u, float v)
{
    (void)instance;
    const alpha_user *a = user;
    return sp__alpha_test((void *)a->f, a->object, prim, u, v);
}

/* One traced object. */
typedef struct target {
    size_t object;
    sp__tlas *tlas;
    alpha_user au;
    int32_t x0, x1, y0, y1;      /* traced grid pixels [x0, x1) x [y0, y1) */
    int clipped;
    uint8_t *mask;               /* NULL, or the in-frame part of the rectangle: */
    int32_t mx0, my0, mw, mh;    /* [mx0, mx0 + mw) x [my0, my0 + mh) */
    size_t first_job;
} target;

/* One row of one target, and what it found. */
typedef struct job {
    uint32_t target;
    int32_t row;
} job;

typedef struct row_result {
    uint64_t full, in;
    int32_t minx, maxx;          /* in-frame covered columns; minx > maxx: none */
} row_result;

typedef struct work {
    const sp_frame *f;
    target *t;
    const job *jobs;
    row_result *res;
    size_t njobs;
    atomic_size_t next;
} work;

/* The lens of the scene's geometric image processing (labels follow the
 * green channel: the lens alone), or NULL without one. */
static const sp__lens *label_lens(const sp_frame *f, sp__lens *none)
{
    const sp__post_params *pp = &f->desc.post;
    if (!sp__post_is_geometric(pp))
        return NULL;
    memset(none, 0, sizeof *none);
    none->model = SP__LENS_NONE;
    return (pp->enabled >> SP__POST_DISTORTION) & 1u ? &pp->lens : none;
}

/* Whether the picture shows the centre of pinhole grid pixel (i, j): inside
 * the output image, or, through a lens, distorted into it on the branch the
 * lens records (the inverse model finds the centre again). */
static int shown(const sp_frame *f, const sp__lens *lens, int32_t i, int32_t j)
{
    int32_t W = (int32_t)f->out_width, H = (int32_t)f->out_height;
    if (!lens)
        return i >= 0 && j >= 0 && i < W && j < H;
    sp__pinhole k = {f->fx, f->fy, f->cx, f->cy, f->skew};
    double u = i + 0.5, v = j + 0.5, ud, vd, ub, vb;
    sp__lens_distort_pixel(lens, &k, u, v, &ud, &vd);
    if (!(ud >= 0 && vd >= 0 && ud < W && vd < H))
        return 0;
    return sp__lens_undistort_pixel(lens, &k, ud, vd, &ub, &vb) == 0 && fabs(ub - u) < 1e-3 &&
           fabs(vb - v) < 1e-3;
}

static void trace_row(const sp_frame *f, target *t, int32_t j, row_result *r)
{
    r->full = r->in = 0;
    r->minx = INT32_MAX;
    r->maxx = INT32_MIN;
    sp__lens none;
    const sp__lens *lens = label_lens(f, &none);
    for (int32_t i = t->x0; i < t->x1; i++) {
        sp__v3 org, dir;
        /* the index passes' rays (the film's pixel of grid pixel (i, j)) */
        sp__camera_ray(f, (double)i + f->os_left + 0.5, (double)j + f->os_top + 0.5, &org, &dir);
        sp__hit hit;
        if (!sp__tlas_intersect(t->tlas, org, dir, 0, INFINITY, &hit))
            continue;
        r->full++;
        if (t->mask && i >= t->mx0 && j >= t->my0 && i < t->mx0 + t->mw && j < t->my0 + t->mh)
            t->mask[(size_t)(j - t->my0) * t->mw + (i - t->mx0)] = 1;
        if (!shown(f, lens, i, j))
            continue;
        r->in++;
        if (i < r->minx)
            r->minx = i;
        if (i > r->maxx)
            r->maxx = i;
    }
}

static void *worker(void *arg)
{
    work *w = arg;
    for (;;) {
        size_t k = atomic_fetch_add(&w->next, 1);
        if (k >= w->njobs)
            break;
        trace_row(w->f, &w->t[w->jobs[k].target], w->jobs[k].row, &w->res[k]);
    }
    return NULL;
}

/* The grid rectangle that holds the projection of the object's model box,
 * clipped to the overscan window; t->clipped when it had to be clipped. */
static void project_rect(const sp_frame *f, size_t object, target *t)
{
    const sp__robject *o = &f->objects[object];
    const sp__mesh *m = &o->model->mesh;
    double W = f->out_width, H = f->out_height;
    double wx0 = -OVERSCAN * W, wx1 = (1 + OVERSCAN) * W;
    double wy0 = -OVERSCAN * H, wy1 = (1 + OVERSCAN) * H;
    double lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
    int behind = 0;
    for (int c = 0; c < 8; c++) {
        double p[3] = {c & 1 ? m->bounds_max[0] : m->bounds_min[0],
                       c & 2 ? m->bounds_max[1] : m->bounds_min[1],
                       c & 4 ? m->bounds_max[2] : m->bounds_min[2]};
        double q[3], e[3];
        for (int r = 0; r < 3; r++)
            q[r] = o->to_world.m[4 * r] * p[0] + o->to_world.m[4 * r + 1] * p[1] +
                   o->to_world.m[4 * r + 2] * p[2] + o->to_world.m[4 * r + 3];
        for (int r = 0; r < 3; r++)
            e[r] = f->world_to_cam.m[4 * r] * q[0] + f->world_to_cam.m[4 * r + 1] * q[1] +
                   f->world_to_cam.m[4 * r + 2] * q[2] + f->world_to_cam.m[4 * r + 3];
        double z = -e[2]; /* the camera looks down -z */
        if (!(z > 1e-9)) {
            behind = 1;
            break;
        }
        double px = f->cx + (f->fx * e[0] - f->skew * e[1]) / z;
        double py = f->cy - f->fy * e[1] / z;
        lo_x = fmin(lo_x, px);
        hi_x = fmax(hi_x, px);
        lo_y = fmin(lo_y, py);
        hi_y = fmax(hi_y, py);
    }
    if (behind || !isfinite(lo_x) || !isfinite(hi_x) || !isfinite(lo_y) || !isfinite(hi_y)) {
        lo_x = -INFINITY;
        hi_x = INFINITY;
        lo_y = -INFINITY;
        hi_y = INFINITY;
    } else {
        lo_x = floor(lo_x) - MARGIN;
        lo_y = floor(lo_y) - MARGIN;
        hi_x = ceil(hi_x) + MARGIN;
        hi_y = ceil(hi_y) + MARGIN;
    }
    t->clipped = lo_x < wx0 || lo_y < wy0 || hi_x > wx1 || hi_y > wy1;
    t->x0 = (int32_t)fmax(lo_x, wx0);
    t->x1 = (int32_t)fmin(hi_x, wx1);
    t->y0 = (int32_t)fmax(lo_y, wy0);
    t->y1 = (int32_t)fmin(hi_y, wy1);
    if (t->x1 < t->x0)
        t->x1 = t->x0;
    if (t->y1 < t->y0)
        t->y1 = t->y0;
}

/* Set up one target: its rectangle, its TLAS, its mask when asked. */
static sp_status target_init(const sp_frame *f, size_t object, int want_mask, target *t)
{
    memset(t, 0, sizeof *t);
    t->object = object;
    project_rect(f, object, t);
    const sp__robject *o = &f->objects[object];
    const sp__blas *blas = o->model->blas;
    char *err = NULL;
    sp_status st = sp__tlas_new(f->renderer->device, &blas, &o->to_world, 1, &t->tlas, &err);
    free(err);
    if (st != SP_OK)
        return st;
    int has_alpha = 0;
    for (size_t k = 0; k < o->slot_count; k++)
        has_alpha |= o->slots[k].has_alpha;
    if (has_alpha) {
        t->au.f = f;
        t->au.object = (uint32_t)object;
        sp__tlas_set_alpha(t->tlas, alpha_one, &t->au);
    }
    if (want_mask) {
        /* the rectangle's part on the film (the output and its overscan) */
        int32_t fx0 = -(int32_t)f->os_left, fy0 = -(int32_t)f->os_top;
        int32_t fx1 = fx0 + (int32_t)f->width, fy1 = fy0 + (int32_t)f->height;
        t->mx0 = t->x0 > fx0 ? t->x0 : fx0;
        t->my0 = t->y0 > fy0 ? t->y0 : fy0;
        int32_t mx1 = t->x1 < fx1 ? t->x1 : fx1;
        int32_t my1 = t->y1 < fy1 ? t->y1 : fy1;
        t->mw = mx1 > t->mx0 ? mx1 - t->mx0 : 0;
        t->mh = my1 > t->my0 ? my1 - t->my0 : 0;
        size_t bytes = (size_t)t->mw * (size_t)t->mh;
        t->mask = calloc(bytes ? bytes : 1, 1);
        if (!t->mask)
            return SP_ERROR_OUT_OF_MEMORY;
    }
    return SP_OK;
}

static void target_free(target *t)
{
    sp__tlas_free(t->tlas);
    free(t->mask);
    t->tlas = NULL;
    t->mask = NULL;
}

/* Trace the rows of every target with the renderer's threads. */
static sp_status trace_all(const sp_frame *f, target *t, size_t nt, row_result **res_out)
{
    size_t njobs = 0;
    for (size_t k = 0; k < nt; k++) {
        t[k].first_job = njobs;
        njobs += (size_t)(t[k].y1 - t[k].y0);
    }
    job *jobs = malloc((njobs ? njobs : 1) * sizeof *jobs);
    row_result *res = malloc((njobs ? njobs : 1) * sizeof *res);
    if (!jobs || !res) {
        free(jobs);
        free(res);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t k = 0, q = 0; k < nt; k++)
        for (int32_t j = t[k].y0; j < t[k].y1; j++, q++) {
            jobs[q].target = (uint32_t)k;
            jobs[q].row = j;
        }
    work w;
    w.f = f;
    w.t = t;
    w.jobs = jobs;
    w.res = res;
    w.njobs = njobs;
    atomic_init(&w.next, 0);
    uint32_t nth = f->renderer->threads ? f->renderer->threads : 1;
    if (nth > njobs)
        nth = njobs ? (uint32_t)njobs : 1;
    pthread_t *th = nth > 1 ? calloc(nth - 1, sizeof *th) : NULL;
    uint32_t started = 0;
    for (uint32_t k = 0; th && k + 1 < nth; k++)
        if (pthread_create(&th[k], NULL, worker, &w) == 0)
            started++;
        else
            break;
    worker(&w);
    for (uint32_t k = 0; k < started; k++)
        pthread_join(th[k], NULL);
    free(th);
    free(jobs);
    *res_out = res;
    return SP_OK;
}

/* The film pixel (its index) each output pixel's labels come from through
 * the lens map of the geometric image processing, as post.c warps the ids
 * (sp__warp_nearest_pixel): -1 where the lens sees beyond the film. */
static int64_t *label_sources(const sp_frame *f)
{
    sp__lens none;
    const sp__lens *lens = label_lens(f, &none);
    size_t n = (size_t)f->out_width * f->out_height;
    float *map = malloc(2 * n * sizeof *map);
    int64_t *src = malloc(n * sizeof *src);
    if (!map || !src || !lens) {
        free(map);
        free(src);
        return NULL;
    }
    sp__pinhole k = {f->fx, f->fy, f->cx, f->cy, f->skew};
    sp__lens_map(lens, &k, 1.0, f->out_width, f->out_height, map);
    for (size_t p = 0; p < n; p++) {
        size_t q;
        src[p] = sp__warp_nearest_pixel(map[2 * p], map[2 * p + 1], f->width, f->height,
                                        -(int32_t)f->os_left, -(int32_t)f->os_top, &q)
                     ? (int64_t)q : -1;
    }
    free(map);
    return src;
}

void sp__frame_amodal_free(sp_frame *f)
{
    if (!f)
        return;
    for (size_t i = 0; f->amodal && i < f->object_count; i++)
        free(f->amodal[i].mask);
    free(f->amodal);
    f->amodal = NULL;
}

/* Whether output pixel (x, y) of the picture is in target t's in-frame
 * mask: through the lens (src) when warped, else directly. */
static int covered(const sp_frame *f, const target *t, const int64_t *src, uint32_t x, uint32_t y)
{
    int64_t si = x, sj = y;
    if (src) {
        int64_t s = src[(size_t)y * f->out_width + x];
        if (s < 0)
            return 0;
        /* the film pixel in grid coordinates, then in the mask */
        si = s % f->width - (int64_t)f->os_left;
        sj = s / f->width - (int64_t)f->os_top;
    }
    si -= t->mx0;
    sj -= t->my0;
    return si >= 0 && sj >= 0 && si < t->mw && sj < t->mh && t->mask[(size_t)sj * t->mw + si];
}

sp_status sp__frame_amodal(sp_frame *f)
{
    if (!f)
        return SP_ERROR_INVALID_ARGUMENT;
    if (f->amodal)
        return SP_OK;
    size_t n = f->object_count;
    sp__amodal *out = calloc(n ? n : 1, sizeof *out);
    target *t = calloc(n ? n : 1, sizeof *t);
    if (!out || !t) {
        free(out);
        free(t);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    /* the lens of the scene's image processing (the post result itself is made
     * lazily, when the frame is written) */
    int warped = sp__post_is_geometric(&f->desc.post);
    sp_status st = SP_OK;
    size_t nt = 0;
    for (size_t i = 0; i < n && st == SP_OK; i++) {
        if (!sp__amodal_annotated(f, i))
            continue;
        st = target_init(f, i, 1, &t[nt]);
        nt++;
    }
    row_result *res = NULL;
    if (st == SP_OK)
        st = trace_all(f, t, nt, &res);
    int64_t *src = NULL;
    if (st == SP_OK && warped && nt && !(src = label_sources(f)))
        st = SP_ERROR_OUT_OF_MEMORY;
    for (size_t k = 0; k < nt && st == SP_OK; k++) {
        sp__amodal *a = &out[t[k].object];
        a->computed = 1;
        a->clipped = t[k].clipped;
        int32_t minx = INT32_MAX, maxx = INT32_MIN, miny = INT32_MAX, maxy = INT32_MIN;
        for (int32_t j = t[k].y0; j < t[k].y1; j++) {
            const row_result *r = &res[t[k].first_job + (size_t)(j - t[k].y0)];
            a->full_pixels += r->full;
            a->frame_pixels += r->in;
            if (r->in) {
                minx = r->minx < minx ? r->minx : minx;
                maxx = r->maxx > maxx ? r->maxx : maxx;
                miny = j < miny ? j : miny;
                maxy = j > maxy ? j : maxy;
            }
        }
        if (warped) { /* the picture's pixels: the mask through the lens */
            minx = miny = INT32_MAX;
            maxx = maxy = INT32_MIN;
            a->pixels = 0;
            for (uint32_t y = 0; y < f->out_height; y++)
                for (uint32_t x = 0; x < f->out_width; x++) {
                    if (!covered(f, &t[k], src, x, y))
                        continue;
                    a->pixels++;
                    minx = (int32_t)x < minx ? (int32_t)x : minx;
                    maxx = (int32_t)x > maxx ? (int32_t)x : maxx;
                    miny = (int32_t)y < miny ? (int32_t)y : miny;
                    maxy = (int32_t)y > maxy ? (int32_t)y : maxy;
                }
        } else {
            a->pixels = a->frame_pixels;
        }
        if (a->pixels) {
            a->x = (uint32_t)minx;
            a->y = (uint32_t)miny;
            a->width = (uint32_t)(maxx - minx + 1);
            a->height = (uint32_t)(maxy - miny + 1);
            /* the picture's mask over its box, for the COCO segmentation */
            a->mask = malloc((size_t)a->width * a->height);
            if (!a->mask) {
                st = SP_ERROR_OUT_OF_MEMORY;
                break;
            }
            for (uint32_t y = 0; y < a->height; y++)
                for (uint32_t x = 0; x < a->width; x++)
                    a->mask[(size_t)y * a->width + x] =
                        (uint8_t)covered(f, &t[k], src, a->x + x, a->y + y);
        }
    }
    free(src);
    free(res);
    for (size_t k = 0; k < nt; k++)
        target_free(&t[k]);
    free(t);
    if (st != SP_OK) {
        for (size_t i = 0; i < n; i++)
            free(out[i].mask);
        free(out);
        return st;
    }
    f->amodal = out;
    return SP_OK;
}

sp_status sp__frame_amodal_mask(const sp_frame *f, size_t object, uint8_t *mask)
{
    if (!f || !mask || object >= f->object_count || !f->objects[object].model)
        return SP_ERROR_INVALID_ARGUMENT;
    target t;
    sp_status st = target_init(f, object, 1, &t);
    row_result *res = NULL;
    if (st == SP_OK)
        st = trace_all(f, &t, 1, &res);
    free(res);
    if (st == SP_OK) {
        /* the output image's part of the mask (it covers the film) */
        int32_t W = (int32_t)f->out_width, H = (int32_t)f->out_height;
        memset(mask, 0, (size_t)W * H);
        for (int32_t j = 0; j < t.mh; j++)
            for (int32_t i = 0; i < t.mw; i++) {
                int32_t x = t.mx0 + i, y = t.my0 + j;
                if (x >= 0 && y >= 0 && x < W && y < H)
                    mask[(size_t)y * W + x] = t.mask[(size_t)j * t.mw + i];
            }
    }
    target_free(&t);
    return st;
}
