/*
 * frame_rendered.c - a frame made from a rendered EXR instead of the path
 * tracer (sp_frame_load_rendered, synthpipe/render.h; `synthpipe post`,
 * docs/post.md): the scene description gives the camera, the objects and the
 * image processing, the EXR that sp_frame_write wrote gives the passes.
 * Such a frame has no geometry (no models, no acceleration structure); its
 * outputs are written from the passes exactly as for a rendered frame, and
 * its EXR is copied byte for byte (sp_frame.source_exr, outputs.c).
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "io/image_io.h"
#include "render/render_internal.h"

/* The EXR header attributes that tie an EXR to its scene (outputs.c). */
const char sp__exr_attr_render_key[] = "synthpipe/renderKey";
const char sp__exr_attr_samples[] = "synthpipe/samples";

static sp_status film(sp_frame *f)
{
    size_t n = (size_t)f->width * f->height;
    f->beauty = malloc(n * 4 * sizeof(float));
    f->depth = malloc(n * sizeof(float));
    f->normal = malloc(n * 3 * sizeof(float));
    f->albedo = malloc(n * 3 * sizeof(float));
    f->instance = malloc(n * sizeof(float));
    f->class_id = malloc(n * sizeof(float));
    f->material = malloc(n * sizeof(float));
    return f->beauty && f->depth && f->normal && f->albedo && f->instance && f->class_id &&
                   f->material
               ? SP_OK
               : SP_ERROR_OUT_OF_MEMORY;
}

static sp_status read_passes(sp_frame *f, const char *exr, sp_diagnostics *diag)
{
#define VL "ViewLayer."
    const sp__named_channel ch[] = {
        {VL "Combined.R", f->beauty + 0, 4}, {VL "Combined.G", f->beauty + 1, 4},
        {VL "Combined.B", f->beauty + 2, 4}, {VL "Combined.A", f->beauty + 3, 4},
        {VL "Depth.Z", f->depth, 1},         {VL "Normal.X", f->normal + 0, 3},
        {VL "Normal.Y", f->normal + 1, 3},   {VL "Normal.Z", f->normal + 2, 3},
        {VL "Albedo.R", f->albedo + 0, 3},   {VL "Albedo.G", f->albedo + 1, 3},
        {VL "Albedo.B", f->albedo + 2, 3},   {VL "IndexOB.X", f->instance, 1},
        {VL "IndexClass.X", f->class_id, 1}, {VL "IndexMA.X", f->material, 1},
    };
#undef VL
    const char *const names[2] = {sp__exr_attr_render_key, sp__exr_attr_samples};
    char *values[2] = {NULL, NULL}, *err = NULL;
    sp_status st = sp__image_read_named(exr, ch, sizeof ch / sizeof *ch, (int)f->width,
                                        (int)f->height, names, 2, values, &err);
    if (st != SP_OK) {
        sp__diag_addf(diag, exr, 0, "%s",
                      err && !strncmp(err, exr, strlen(exr)) && err[strlen(exr)] == ':'
                          ? err + strlen(exr) + 2
                          : err ? err : sp_status_string(st));
        free(err);
        return st == SP_ERROR_OUT_OF_MEMORY || st == SP_ERROR_IO ? st : SP_ERROR_INVALID_INPUT;
    }
    char want[17];
    snprintf(want, sizeof want, "%016" PRIx64, f->desc.render_key);
    int64_t samples = 0;
    if (!values[0] || !values[1] || sp__parse_int64(values[1], &samples) != 0 ||
        samples < 0 || samples > UINT32_MAX) {
        sp__diag_addf(diag, exr, 0,
                      "not an EXR of `synthpipe render` (no %s and %s attributes): only the "
                      "EXRs synthpipe writes can be re-processed",
                      sp__exr_attr_render_key, sp__exr_attr_samples);
        st = SP_ERROR_INVALID_INPUT;
    } else if (strcmp(values[0], want) != 0) {
        sp__diag_addf(diag, f->desc.path, 0,
                      "the EXR %s was rendered from another scene (render key %s, this "
                      "scene's is %s): a scene may differ from the rendered one only in its "
                      "<post>, <parameters> and <sample>",
                      exr, values[0], want);
        st = SP_ERROR_INVALID_INPUT;
    } else {
        f->samples = (uint32_t)samples;
    }
    free(values[0]);
    free(values[1]);
    return st;
}

sp_status sp_frame_load_rendered(const char *scene_path, const char *exr_path,
                                 sp_diagnostics *diag, sp_frame **out)
{
    if (!scene_path || !exr_path || !diag || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    sp_frame *f = calloc(1, sizeof *f);
    if (!f)
        return SP_ERROR_OUT_OF_MEMORY;
    atomic_init(&f->cancel, 0);
    sp_status st = sp__scene_desc_read(scene_path, diag, &f->desc);
    if (st != SP_OK) {
        free(f);
        return st;
    }
    const sp__scene_desc *d = &f->desc;
    int w = 0, h = 0;
    char *err = NULL;
    if ((st = sp__image_info(exr_path, &w, &h, NULL, &err)) != SP_OK) {
        sp__diag_addf(diag, exr_path, 0, "%s",
                      st == SP_ERROR_IO ? "no such rendered EXR (or it cannot be read)"
                      : err             ? err
                                        : sp_status_string(st));
        free(err);
        sp_frame_free(f);
        return st == SP_ERROR_OUT_OF_MEMORY ? st : SP_ERROR_INVALID_INPUT;
    }
    f->width = (uint32_t)w;
    f->height = (uint32_t)h;
    f->target_spp = d->spp;
    f->max_bounces = d->max_bounces;
    /* the camera of the scene, its intrinsics scaled with the image as
     * sp_frame_configure scales them for a render at another size */
    if (d->intrinsics) {
        f->fx = d->fx;
        f->fy = d->fy;
        f->cx = d->cx;
        f->cy = d->cy;
        f->skew = d->skew;
    } else {
        f->fx = f->fy = 0.5 * d->width / tan(0.5 * d->fov * (SP__PI_D / 180.0));
        f->cx = 0.5 * d->width;
        f->cy = 0.5 * d->height;
        f->skew = 0;
    }
    if (f->width != d->width || f->height != d->height) {
        double sx = (double)f->width / d->width, sy = (double)f->height / d->height;
        f->fx *= sx;
        f->cx *= sx;
        f->skew *= sx;
        f->fy *= sy;
        f->cy *= sy;
    }
    if ((st = film(f)) != SP_OK || (st = read_passes(f, exr_path, diag)) != SP_OK ||
        !(f->source_exr = sp__strdup(exr_path))) {
        sp_frame_free(f);
        return st != SP_OK ? st : SP_ERROR_OUT_OF_MEMORY;
    }
    f->aovs_done = 1;
    *out = f;
    return SP_OK;
}
