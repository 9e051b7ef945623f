/*
 * frame_rendered.c - a frame made from a rendered EXR instead of the path
 * tracer (sp_frame_load_rendered, synthpipe/render.h; `synthpipe post`,
 * docs/post.md): the scene description gives the camera, the objects and the
 * image processing, the EXR that sp_frame_write wrote gives the passes.
 * The frame is loaded as for a render (models and acceleration structure:
 * the instance-alone labels of amodal.c trace them), then its passes are
 * replaced by the EXR's; it is not path traced.  Its outputs are written
 * from the passes exactly as for a rendered frame, and its EXR is copied
 * byte for byte (sp_frame.source_exr, outputs.c).
 *
 * A frame with a <background> (composite.h) is composited again: the photo,
 * its depth map and labels are loaded as for a render (sp__composite_load,
 * through sp_frame_load), the objects over the transparent film and the
 * shadow ratio are the EXR's (the layers outputs.c writes for it), and the
 * composite runs when the frame is written, as for a render.
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "io/image_io.h"
#include "render/amodal.h"
#include "render/render_internal.h"

/* The EXR header attributes that tie an EXR to its scene (outputs.c). */
const char sp__exr_attr_render_key[] = "synthpipe/renderKey";
const char sp__exr_attr_samples[] = "synthpipe/samples";
const char sp__exr_attr_overscan[] = "synthpipe/overscan";

static sp_status read_passes(sp_frame *f, const char *exr, sp_diagnostics *diag)
{
#define VL "ViewLayer."
    sp__named_channel ch[14 + 3 + SP__COMPOSITE_EXR_CHANNELS] = {
        {VL "Combined.R", f->beauty + 0, 4}, {VL "Combined.G", f->beauty + 1, 4},
        {VL "Combined.B", f->beauty + 2, 4}, {VL "Combined.A", f->beauty + 3, 4},
        {VL "Depth.Z", f->depth, 1},         {VL "Normal.X", f->normal + 0, 3},
        {VL "Normal.Y", f->normal + 1, 3},   {VL "Normal.Z", f->normal + 2, 3},
        {VL "Albedo.R", f->albedo + 0, 3},   {VL "Albedo.G", f->albedo + 1, 3},
        {VL "Albedo.B", f->albedo + 2, 3},   {VL "IndexOB.X", f->instance, 1},
        {VL "IndexClass.X", f->class_id, 1}, {VL "IndexMA.X", f->material, 1},
    };
    size_t nch = 14;
    if (f->ground_mode == SP__GROUND_CATCHER) {
        /* the shadow ratio (1 without a catcher: film_alloc's) */
        static const char *const sc[3] = {VL "Shadow Catcher.R", VL "Shadow Catcher.G",
                                          VL "Shadow Catcher.B"};
        for (int k = 0; k < 3; k++)
            ch[nch++] = (sp__named_channel){sc[k], f->shadow + k, 3};
    }
#undef VL
    if (f->composite) {
        /* the objects over the transparent film (composite.h) */
        for (int k = 0; k < SP__COMPOSITE_EXR_CHANNELS; k++) {
            size_t stride = 0;
            float *dst = sp__composite_fg_channel(f, k, &stride);
            ch[nch++] = (sp__named_channel){sp__composite_exr_names[k], dst, stride};
        }
    }
    const char *const names[2] = {sp__exr_attr_render_key, sp__exr_attr_samples};
    char *values[2] = {NULL, NULL}, *err = NULL;
    sp_status st = sp__image_read_named(exr, ch, nch, (int)f->width, (int)f->height, names, 2,
                                        values, &err);
    if (st == SP_ERROR_NOT_FOUND && f->composite) {
        /* an EXR of a composite frame holds the layers the composite is
         * redone from (renders before they were written do not) */
        sp__diag_addf(diag, exr, 0,
                      "%s: a frame with a <background> is composited again from the layers "
                      "`synthpipe render` keeps in its EXR (the objects over the transparent "
                      "film, ViewLayer.Objects.R .G .B .A): render the scene again",
                      err && !strncmp(err, exr, strlen(exr)) && err[strlen(exr)] == ':'
                          ? err + strlen(exr) + 2
                          : err ? err : sp_status_string(st));
        free(err);
        return SP_ERROR_INVALID_INPUT;
    }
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

sp_status sp_frame_load_rendered(sp_renderer *r, const char *scene_path, const char *exr_path,
                                 sp_diagnostics *diag, sp_frame **out)
{
    if (!r || !scene_path || !exr_path || !diag || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    int data[4], display[4];
    char *err = NULL;
    sp_status st = sp__image_windows(exr_path, data, display, &err);
    if (st != SP_OK) {
        sp__diag_addf(diag, exr_path, 0, "%s",
                      st == SP_ERROR_IO ? "no such rendered EXR (or it cannot be read)"
                      : err             ? err
                                        : sp_status_string(st));
        free(err);
        return st == SP_ERROR_OUT_OF_MEMORY ? st : SP_ERROR_INVALID_INPUT;
    }
    free(err);
    /* the output is the EXR's display window, the film its data window: the
     * margins between them are the render's overscan */
    int64_t margin[4] = {-(int64_t)data[0], -(int64_t)data[1],
                         (int64_t)data[0] + data[2] - display[2],
                         (int64_t)data[1] + data[3] - display[3]};
    if (display[0] != 0 || display[1] != 0 || display[2] < 1 || display[3] < 1 ||
        margin[0] < 0 || margin[1] < 0 || margin[2] < 0 || margin[3] < 0 ||
        margin[0] > display[2] || margin[2] > display[2] || margin[1] > display[3] ||
        margin[3] > display[3]) {
        sp__diag_addf(diag, exr_path, 0,
                      "its data window (%d,%d %dx%d) does not hold its display window (%d,%d "
                      "%dx%d) as an overscanned render of `synthpipe render` does",
                      data[0], data[1], data[2], data[3], display[0], display[1], display[2],
                      display[3]);
        return SP_ERROR_INVALID_INPUT;
    }
    /* the scene's geometry as for a render (the instance-alone labels need
     * it), at the EXR's size (sp_frame_configure scales the intrinsics) */
    sp_frame *f = NULL;
    if ((st = sp_frame_load(r, scene_path, diag, &f)) != SP_OK)
        return st;
    if (f->composite &&
        ((uint32_t)display[2] != f->out_width || (uint32_t)display[3] != f->out_height)) {
        /* the photo fixes the image (render --width/--height refuse such a
         * frame): an EXR of another size was not rendered from this scene */
        sp__diag_addf(diag, scene_path, f->desc.background.line,
                      "<background>: the EXR %s is %dx%d pixels, the photo %ux%u: it was not "
                      "rendered from this scene (a frame with a background is rendered at its "
                      "photo's size)",
                      exr_path, display[2], display[3], f->out_width, f->out_height);
        sp_frame_free(f);
        return SP_ERROR_INVALID_INPUT;
    }
    if ((uint32_t)display[2] != f->out_width || (uint32_t)display[3] != f->out_height) {
        sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
        fs.width = (uint32_t)display[2];
        fs.height = (uint32_t)display[3];
        if ((st = sp_frame_configure(f, &fs)) != SP_OK) {
            sp_frame_free(f);
            return st;
        }
    }
    /* the film: the EXR's data window */
    uint32_t need[4], have[4];
    for (int k = 0; k < 4; k++)
        have[k] = (uint32_t)margin[k];
    if ((have[0] != f->os_left || have[1] != f->os_top ||
         (uint32_t)data[2] != f->width || (uint32_t)data[3] != f->height) &&
        (st = sp__frame_set_overscan(f, have)) != SP_OK) {
        sp_frame_free(f);
        return st;
    }
    if ((st = read_passes(f, exr_path, diag)) != SP_OK ||
        !(f->source_exr = sp__strdup(exr_path))) {
        sp_frame_free(f);
        return st != SP_OK ? st : SP_ERROR_OUT_OF_MEMORY;
    }
    /* the lens of this scene must find its sources in the EXR's film: an EXR
     * of less overscan than it needs is not used (render it again) */
    sp__frame_needed_overscan(f, need);
    if (have[0] < need[0] || have[1] < need[1] || have[2] < need[2] || have[3] < need[3]) {
        sp__diag_addf(diag, f->desc.path, 0,
                      "the EXR %s was rendered with an overscan of %u %u %u %u pixels (left "
                      "top right bottom), less than this scene's lens needs (%u %u %u %u): "
                      "render the scene again",
                      exr_path, have[0], have[1], have[2], have[3], need[0], need[1], need[2],
                      need[3]);
        sp_frame_free(f);
        return SP_ERROR_INVALID_INPUT;
    }
    f->aovs_done = 1;
    if ((st = sp__frame_amodal(f)) != SP_OK) {
        sp_frame_free(f);
        return st;
    }
    *out = f;
    return SP_OK;
}
