/*
 * frame_post.c - the image processing stage on a rendered frame
 * (render_internal.h, post/post.h, docs/post.md): copies of the passes go
 * through the scene's <post> effects; the rendered passes stay as they are
 * (they are the linear input that `synthpipe post` re-processes).
 *
 * The picture is made from the beauty as the EXR stores it: each value
 * rounded to a half float (what the EXR's Combined channels hold), values
 * beyond the half range (+-inf in the EXR) taken as +-65504.  So the
 * picture, ids, boxes and JSON of a render are a function of the scene
 * description and its EXR alone, and `synthpipe post` re-making them from
 * the EXR writes the same bytes.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io/exr.h"
#include "post/post.h"
#include "render/render_internal.h"

float sp__frame_picture_value(float v)
{
    float h = sp__half_to_float(sp__float_to_half(v));
    if (isinf(h))
        return h > 0 ? 65504.0f : -65504.0f;
    return h;
}

void sp__frame_post_free(sp_frame *f)
{
    free(f->post_rgba);
    free(f->post_depth);
    free(f->post_normal);
    free(f->post_albedo);
    for (int i = 0; i < 3; i++)
        free(f->post_ids[i]);
    f->post_rgba = f->post_depth = f->post_normal = f->post_albedo = NULL;
    f->post_ids[0] = f->post_ids[1] = f->post_ids[2] = NULL;
    f->post_display = f->post_geometric = 0;
    f->post_done = 0;
}

sp_status sp__frame_post_ensure(const sp_frame *f)
{
    /* the result is a cache of the frame's passes: computing it on a frame
     * seen as const is the write path's lazy evaluation (the frame was
     * allocated writable; one thread at a time, render.h) */
    return f->post_done ? SP_OK : sp__frame_post((sp_frame *)f);
}

sp_status sp__frame_post(sp_frame *f)
{
    sp__frame_post_free(f);
    const sp__post_params *pp = &f->desc.post;
    size_t nf = (size_t)f->width * f->height, n = (size_t)f->out_width * f->out_height;
    int overscan = f->width != f->out_width || f->height != f->out_height;
    float *film = malloc(4 * nf * sizeof *film);  /* the beauty as the EXR stores it */
    f->post_rgba = malloc(4 * n * sizeof *f->post_rgba);
    if (!film || !f->post_rgba) {
        free(film);
        sp__frame_post_free(f);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < 4 * nf; i++)
        film[i] = sp__frame_picture_value(f->beauty[i]);
    if (f->composite) {
        /* the composite (composite.c: the background's lens from the film
         * with its overscan into the picture, occlusion by its depth), then
         * the scene's photometric effects on it, in the picture */
        free(film);
        sp_status cst = sp__composite_post(f);
        sp__post_params q = *pp;
        q.enabled &= ~((1u << SP__POST_DISTORTION) | (1u << SP__POST_CHROMATIC_ABERRATION));
        sp__post_layers l = {f->out_width, f->out_height, f->post_rgba, f->post_depth,
                             f->post_normal, f->post_albedo,
                             {f->post_ids[0], f->post_ids[1], f->post_ids[2]},
                             {f->fx, f->fy, f->cx, f->cy, f->skew}, 0};
        if (cst == SP_OK && q.enabled)
            cst = sp__post_apply(&q, &l);
        if (cst != SP_OK) {
            sp__frame_post_free(f);
            return cst;
        }
        f->post_display = l.display;
        f->post_done = 1;
        return SP_OK;
    }
    f->post_geometric = sp__post_is_geometric(pp);
    /* the label passes of the output: warped when pixels move, the output
     * region of the film's with overscan */
    if (f->post_geometric || overscan) {
        f->post_depth = malloc(n * sizeof(float));
        f->post_normal = malloc(3 * n * sizeof(float));
        f->post_albedo = malloc(3 * n * sizeof(float));
        for (int i = 0; i < 3; i++)
            f->post_ids[i] = malloc(n * sizeof(float));
        if (!f->post_depth || !f->post_normal || !f->post_albedo || !f->post_ids[0] ||
            !f->post_ids[1] || !f->post_ids[2]) {
            free(film);
            sp__frame_post_free(f);
            return SP_ERROR_OUT_OF_MEMORY;
        }
    }
    sp__post_source src = {f->width, f->height, -(int32_t)f->os_left, -(int32_t)f->os_top,
                           film, f->post_depth ? f->depth : NULL, f->normal, f->albedo,
                           {f->instance, f->class_id, f->material}};
    /* defocus reads the depth pass: the output's */
    sp__post_layers l = {f->out_width, f->out_height, f->post_rgba,
                         f->post_depth ? f->post_depth : f->depth,
                         f->post_normal, f->post_albedo,
                         {f->post_ids[0], f->post_ids[1], f->post_ids[2]},
                         {f->fx, f->fy, f->cx, f->cy, f->skew}, 0};
    sp_status st = sp__post_apply_from(pp, &src, &l);
    free(film);
    if (st != SP_OK) {
        sp__frame_post_free(f);
        return st;
    }
    f->post_display = l.display;
    f->post_done = 1;
    return SP_OK;
}

const float *sp__frame_label_pass(const sp_frame *f, int which)
{
    if (f->post_ids[which])
        return f->post_ids[which];
    return which == 0 ? f->instance : which == 1 ? f->class_id : f->material;
}
