/*
 * frame_render.c - rendering a frame: worker threads split the image into
 * rows (the image does not depend on the thread count), progressive passes,
 * cancellation, Cryptomatte counts, normalisation, the passes and writing
 * the outputs.
 */
#define _POSIX_C_SOURCE 200809L

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>

#include "dataset/sequence_internal.h"
#include "render/shading.h"

static void crypto_count(sp__crypto_entry *e, uint32_t item)
{
    for (int k = 0; k < SP__CRYPTO_ENTRIES; k++) {
        if (e[k].item == item) {
            e[k].count++;
            return;
        }
        if (e[k].item == 0) {
            e[k].item = item;
            e[k].count = 1;
            return;
        }
    }
}

/* The sample numbers of film pixel (x, y) are those of its pixel of the
 * output grid (y' W + x' inside the output image, as without overscan; a
 * hash of (x', y') in the margins): a pixel renders the same whatever the
 * overscan around it (docs/post.md#overscan). */
static uint32_t seed_pixel(const sp_frame *f, uint32_t x, uint32_t y)
{
    int64_t ox = (int64_t)x - f->os_left, oy = (int64_t)y - f->os_top;
    if (ox >= 0 && oy >= 0 && ox < (int64_t)f->out_width && oy < (int64_t)f->out_height)
        return (uint32_t)(oy * f->out_width + ox);
    return (uint32_t)sp__hash64(((uint64_t)(uint32_t)ox << 32 | (uint32_t)oy) ^
                                0x6f7665727363616eull);
}

typedef struct work {
    sp_frame *f;
    uint32_t first, count;       /* sample indices of this pass */
    atomic_uint next_row;
} work;

static void *worker(void *arg)
{
    work *w = arg;
    sp_frame *f = w->f;
    sp__pixel_seeds seeds; /* the current pixel's, across its samples */
    for (;;) {
        /* sp_frame_cancel(): stop claiming rows; the claimed ones finish, so
         * the rows done are always a prefix of the pass */
        if (atomic_load_explicit(&f->cancel, memory_order_relaxed))
            break;
        unsigned y = atomic_fetch_add(&w->next_row, 1);
        if (y >= f->height)
            break;
        for (uint32_t x = 0; x < f->width; x++) {
            uint32_t pixel = y * f->width + x;
            sp__pixel_seeds_reset(&seeds, seed_pixel(f, x, y));
            if (!f->aovs_done)
                sp__pixel_aovs(f, x, y);
            double *acc = &f->sum[4 * (size_t)pixel];
            for (uint32_t s = w->first; s < w->first + w->count; s++) {
                float j[4];
                sp__pixel_sample4_seeded(&f->sampler, &seeds, s, 0, j);
                sp__v3 org, dir;
                /* the jittered position in the output's coordinates (float,
                 * as without overscan), then on the film: the same ray
                 * whatever the overscan */
                float ox = (float)((int64_t)x - f->os_left) + j[0];
                float oy = (float)((int64_t)y - f->os_top) + j[1];
                sp__camera_ray(f, (double)ox + f->os_left, (double)oy + f->os_top, &org, &dir);
                float covered;
                uint32_t item;
                sp__catcher_sample cs = {0, {0, 0, 0}, {0, 0, 0}};
                sp__v3 L = sp__trace_path(f, &seeds, s, org, dir, &covered, &item,
                                      f->catcher_sum ? &cs : NULL);
                if (!sp__finite3(L))
                    L = sp__v3_make(0, 0, 0);
                if (cs.hit) {
                    /* over the samples that saw the catcher: with and
                     * without the objects, and what shows through it */
                    double *c = &f->catcher_sum[9 * (size_t)pixel];
                    if (sp__finite3(cs.with) && sp__finite3(cs.without)) {
                        c[0] += cs.with.x;
                        c[1] += cs.with.y;
                        c[2] += cs.with.z;
                        c[3] += cs.without.x;
                        c[4] += cs.without.y;
                        c[5] += cs.without.z;
                    }
                    c[6] += L.x;
                    c[7] += L.y;
                    c[8] += L.z;
                }
                if (f->composite && covered == 0) {
                    /* no object: environment or through the catcher, which
                     * the photo replaces (composite.h) */
                    double *bg = &f->composite->bg_sum[3 * (size_t)pixel];
                    bg[0] += L.x;
                    bg[1] += L.y;
                    bg[2] += L.z;
                }
                acc[0] += L.x;
                acc[1] += L.y;
                acc[2] += L.z;
                acc[3] += covered;
                if (item)
                    crypto_count(&f->crypto[(size_t)pixel * SP__CRYPTO_ENTRIES], item);
            }
        }
    }
    return NULL;
}

/* Samples first .. first + count - 1 for rows first_row .. height - 1.
 * Returns the end of the rows done: height, or less when cancelled. */
static uint32_t run_pass(sp_frame *f, uint32_t first, uint32_t count, uint32_t first_row)
{
    work w;
    w.f = f;
    w.first = first;
    w.count = count;
    atomic_init(&w.next_row, first_row);
    uint32_t nt = f->renderer->threads;
    if (nt > f->height)
        nt = f->height ? f->height : 1;
    pthread_t *th = nt > 1 ? calloc(nt - 1, sizeof *th) : NULL;
    uint32_t started = 0;
    for (uint32_t t = 0; th && t + 1 < nt; t++)
        if (pthread_create(&th[t], NULL, worker, &w) == 0)
            started++;
        else
            break;
    worker(&w);
    for (uint32_t t = 0; t < started; t++)
        pthread_join(th[t], NULL);
    free(th);
    unsigned end = atomic_load(&w.next_row);
    if (end >= f->height) {
        f->aovs_done = 1;
        return f->height;
    }
    return end;
}

/* Run a pass; a cancelled one is kept pending (rows done: a prefix) and
 * completed first by the next sp_frame_render().  Returns 0 when cancelled. */
static int pass(sp_frame *f, uint32_t count, uint32_t first_row)
{
    uint32_t end = run_pass(f, f->samples, count, first_row);
    if (end < f->height) {
        /* the request stopped this pass: it is used up (one that comes after
         * every row was taken stays set and stops the next pass) */
        atomic_store(&f->cancel, 0);
        f->pending = 1;
        f->pending_rows = end;
        f->pending_count = count;
        return 0;
    }
    f->pending = 0;
    f->pending_rows = 0;
    f->pending_count = 0;
    f->samples += count;
    return 1;
}

static void normalize(sp_frame *f)
{
    /* rows of a pending pass hold its samples too */
    size_t row = 4 * (size_t)f->width;
    for (uint32_t y = 0; y < f->height; y++) {
        uint32_t n = f->samples + (f->pending && y < f->pending_rows ? f->pending_count : 0);
        double inv = n ? 1.0 / n : 0;
        for (size_t i = row * y; i < row * (y + 1); i++)
            f->beauty[i] = (float)(f->sum[i] * inv);
        if (f->composite)
            sp__composite_normalize_row(f, y, inv);
        if (!f->catcher_sum)
            continue;
        /* shadow = with / without over the catcher's samples (1 where none
         * saw it or nothing lit it); what shows through the catcher is
         * multiplied by it: beauty = (sum + (shadow - 1) * through) / n */
        for (size_t x = 0; x < f->width; x++) {
            size_t p = (size_t)y * f->width + x;
            const double *c = &f->catcher_sum[9 * p];
            for (int k = 0; k < 3; k++) {
                double s = c[3 + k] != 0 ? c[k] / c[3 + k] : 1.0;
                f->shadow[3 * p + (size_t)k] = (float)s;
                if (s != 1.0)
                    f->beauty[4 * p + (size_t)k] =
                        (float)((f->sum[4 * p + (size_t)k] + (s - 1.0) * c[6 + k]) * inv);
            }
        }
    }
}

void sp_frame_cancel(sp_frame *f)
{
    if (f)
        atomic_store(&f->cancel, 1);
}

sp_status sp_frame_render(sp_frame *f, uint32_t samples, sp_progress_fn progress, void *user)
{
    if (!f || f->source_exr)   /* a frame made from an EXR has nothing to trace */
        return SP_ERROR_INVALID_ARGUMENT;
    /* the image processing runs when the frame is written, on the samples
     * it has then (frame_post.c): not after every progressive pass */
    sp__frame_post_free(f);
    /* the cut-out filter costs every hit: only where some slot has alpha */
    int any_alpha = 0;
    for (size_t i = 0; i < f->object_count; i++)
        for (size_t k = 0; k < f->objects[i].slot_count; k++)
            any_alpha |= f->objects[i].slots[k].has_alpha;
    if (f->ground_mode != SP__GROUND_NONE)
        any_alpha |= f->ground_slot.has_alpha;
    sp__tlas_set_alpha(f->tlas, any_alpha ? sp__alpha_test : NULL, any_alpha ? f : NULL);
    sp_status st = SP_OK;
    /* first the rest of a pass that sp_frame_cancel() interrupted */
    if (f->pending && !pass(f, f->pending_count, f->pending_rows))
        st = SP_ERROR_CANCELLED;
    if (samples == 0)
        samples = f->target_spp > f->samples ? f->target_spp - f->samples : 0;
    if (st == SP_OK && samples == 0 && f->aovs_done) {
        normalize(f);
        /* the instance-alone labels, once per film (amodal.h) */
        return sp__frame_amodal(f);
    }
    /* passes of a few samples (at most 16, so that a row of a pass, the
     * unit of sp_frame_cancel(), stays short), so progress and cancellation
     * come often */
    uint32_t done = 0;
    uint32_t chunk = samples / 8 ? samples / 8 : 1;
    if (chunk > 16)
        chunk = 16;
    if (st == SP_OK && samples == 0 && !pass(f, 0, 0))
        st = SP_ERROR_CANCELLED;
    while (st == SP_OK && done < samples) {
        uint32_t n = samples - done < chunk ? samples - done : chunk;
        if (!pass(f, n, 0)) {
            st = SP_ERROR_CANCELLED;
            break;
        }
        done += n;
        if (progress && progress(user, (double)done / samples) && done < samples) {
            st = SP_ERROR_CANCELLED;
            break;
        }
    }
    normalize(f);
    /* the instance-alone labels, once per film (amodal.h) */
    if (st == SP_OK && f->aovs_done)
        st = sp__frame_amodal(f);
    return st;
}

sp_status sp_frame_pass(const sp_frame *f, sp_pass pass, const float **pixels, int *channels)
{
    if (!f || !pixels)
        return SP_ERROR_INVALID_ARGUMENT;
    static const int ch[SP_PASS_COUNT] = {4, 1, 3, 3, 1, 1, 1, 3};
    const float *p[SP_PASS_COUNT] = {f->beauty, f->depth, f->normal, f->albedo,
                                     f->instance, f->class_id, f->material, f->shadow};
    if ((int)pass < 0 || pass >= SP_PASS_COUNT)
        return SP_ERROR_INVALID_ARGUMENT;
    *pixels = p[pass];
    if (channels)
        *channels = ch[pass];
    return SP_OK;
}

sp_status sp_frame_write(const sp_frame *f, const char *out_dir, sp_diagnostics *diag)
{
    if (!f || !out_dir || !diag)
        return SP_ERROR_INVALID_ARGUMENT;
    sp_status st = sp__frame_post_ensure(f);
    if (st != SP_OK) {
        if (f->composite && f->composite->error)   /* the composite hook's */
            sp__diag_addf(diag, f->desc.path, 0, "%s", f->composite->error);
        return st;
    }
    return sp__frame_write_outputs(f, out_dir, diag);
}
