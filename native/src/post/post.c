/*
 * post.c - the image processing stage in its fixed order (post.h).
 */
#include "post/post.h"

#include <stdlib.h>
#include <string.h>

#include "post/blur.h"

void sp__post_params_default(sp__post_params *p)
{
    memset(p, 0, sizeof *p);
    for (int k = 0; k < SP__POST_KIND_COUNT; k++) {
        const sp__post_type *t = sp__post_type_of((sp__post_kind)k);
        double f[SP__POST_MAX_FIELDS];
        for (size_t i = 0; i < t->field_count; i++)
            f[i] = t->fields[i].def;
        sp__post_params_set(p, (sp__post_kind)k, 0, f);
    }
    p->enabled = 0;
}

void sp__post_params_set(sp__post_params *p, sp__post_kind kind, int choice,
                         const double *f)
{
    p->enabled |= 1u << kind;
    switch (kind) {
    case SP__POST_DISTORTION:
        p->lens.model = choice == 1 ? SP__LENS_FISHEYE : SP__LENS_BROWN;
        for (int i = 0; i < 6; i++)
            p->lens.k[i] = f[i];
        p->lens.p[0] = f[6];
        p->lens.p[1] = f[7];
        break;
    case SP__POST_CHROMATIC_ABERRATION:
        p->ca_scale[0] = f[0];
        p->ca_scale[1] = f[1];
        break;
    case SP__POST_DEFOCUS:
        p->defocus_focus = f[0];
        p->defocus_radius = f[1];
        break;
    case SP__POST_MOTION_BLUR:
        p->motion_length = f[0];
        p->motion_angle = f[1];
        break;
    case SP__POST_BLUR:
        p->blur_sigma = f[0];
        break;
    case SP__POST_LONGITUDINAL_CA:
        for (int c = 0; c < 3; c++)
            p->lca_sigma[c] = f[c];
        break;
    case SP__POST_VIGNETTING:
        p->vignetting_strength = f[0];
        p->vignetting_exponent = f[1];
        break;
    case SP__POST_EXPOSURE:
        p->exposure_ev = f[0];
        break;
    case SP__POST_NOISE:
        p->noise.iso = f[0];
        p->noise.full_well = f[1];
        p->noise.read_noise = f[2];
        p->noise.seed = (uint32_t)f[3];
        break;
    case SP__POST_HOT_PIXELS:
        p->hot_fraction = f[0];
        p->hot_value = f[1];
        p->hot_seed = (uint32_t)f[2];
        break;
    case SP__POST_BAYER:
        break;
    case SP__POST_WHITE_BALANCE:
        for (int c = 0; c < 3; c++)
            p->wb_gain[c] = f[c];
        break;
    case SP__POST_TONE:
        p->tone = choice == 1 ? SP__TONE_GAMMA : choice == 2 ? SP__TONE_LINEAR : SP__TONE_SRGB;
        p->tone_gamma = f[0];
        break;
    case SP__POST_SATURATION:
        p->saturation = f[0];
        break;
    case SP__POST_JPEG:
        p->jpeg_quality = (int)f[0];
        break;
    case SP__POST_KIND_COUNT:
    default:
        p->enabled &= ~(1u << kind);
        break;
    }
}

static int on(const sp__post_params *p, sp__post_kind k) { return (p->enabled >> k) & 1u; }

int sp__post_is_geometric(const sp__post_params *p)
{
    return (on(p, SP__POST_DISTORTION) && p->lens.model != SP__LENS_NONE) ||
           (on(p, SP__POST_CHROMATIC_ABERRATION) &&
            (p->ca_scale[0] != 1.0 || p->ca_scale[1] != 1.0));
}

/* Warp one layer in place through map. */
static sp_status warp_layer(float *layer, uint32_t ch, const sp__post_layers *l, const float *map,
                            sp__warp_filter filter, uint32_t first, uint32_t count)
{
    size_t n = (size_t)l->width * l->height * ch;
    float *tmp = malloc(n * sizeof *tmp);
    if (!tmp)
        return SP_ERROR_OUT_OF_MEMORY;
    memcpy(tmp, layer, n * sizeof *tmp);
    sp__warp(tmp, layer, l->width, l->height, ch, first, count, map, filter, 0.0f);
    free(tmp);
    return SP_OK;
}

static sp_status geometric(const sp__post_params *p, sp__post_layers *l)
{
    sp__lens none = {0};
    none.model = SP__LENS_NONE;
    const sp__lens *lens = on(p, SP__POST_DISTORTION) ? &p->lens : &none;
    int ca = on(p, SP__POST_CHROMATIC_ABERRATION);
    size_t px = (size_t)l->width * l->height;
    float *map = malloc(2 * px * sizeof *map);
    if (!map)
        return SP_ERROR_OUT_OF_MEMORY;
    sp_status st = SP_OK;
    /* green (and alpha, and every label) through the lens alone */
    sp__lens_map(lens, &l->camera, 1.0, l->width, l->height, map);
    if (ca) {
        /* red and blue first, each through its own magnified map, from the
         * unwarped beauty; then green and alpha */
        float *src = malloc(4 * px * sizeof *src);
        float *cmap = malloc(2 * px * sizeof *cmap);
        if (!src || !cmap) {
            free(src);
            free(cmap);
            free(map);
            return SP_ERROR_OUT_OF_MEMORY;
        }
        memcpy(src, l->rgba, 4 * px * sizeof *src);
        sp__lens_map(lens, &l->camera, p->ca_scale[0], l->width, l->height, cmap);
        sp__warp(src, l->rgba, l->width, l->height, 4, 0, 1, cmap, SP__WARP_BILINEAR, 0.0f);
        sp__lens_map(lens, &l->camera, p->ca_scale[1], l->width, l->height, cmap);
        sp__warp(src, l->rgba, l->width, l->height, 4, 2, 1, cmap, SP__WARP_BILINEAR, 0.0f);
        sp__warp(src, l->rgba, l->width, l->height, 4, 1, 1, map, SP__WARP_BILINEAR, 0.0f);
        sp__warp(src, l->rgba, l->width, l->height, 4, 3, 1, map, SP__WARP_BILINEAR, 0.0f);
        free(src);
        free(cmap);
    } else {
        st = warp_layer(l->rgba, 4, l, map, SP__WARP_BILINEAR, 0, 0);
    }
    if (st == SP_OK && l->depth)
        st = warp_layer(l->depth, 1, l, map, SP__WARP_NEAREST, 0, 0);
    if (st == SP_OK && l->normal)
        st = warp_layer(l->normal, 3, l, map, SP__WARP_NEAREST, 0, 0);
    if (st == SP_OK && l->albedo)
        st = warp_layer(l->albedo, 3, l, map, SP__WARP_NEAREST, 0, 0);
    for (int i = 0; i < 3 && st == SP_OK; i++)
        if (l->ids[i])
            st = warp_layer(l->ids[i], 1, l, map, SP__WARP_NEAREST, 0, 0);
    free(map);
    return st;
}

/* Run a blur from rgba into a scratch buffer and copy it back. */
typedef sp_status (*blur_fn)(const sp__post_params *p, const sp__post_layers *l, const float *src,
                             float *out);

static sp_status run_blur(const sp__post_params *p, sp__post_layers *l, blur_fn fn)
{
    size_t n = (size_t)l->width * l->height * 4;
    float *src = malloc(n * sizeof *src);
    if (!src)
        return SP_ERROR_OUT_OF_MEMORY;
    memcpy(src, l->rgba, n * sizeof *src);
    sp_status st = fn(p, l, src, l->rgba);
    free(src);
    return st;
}

static sp_status do_defocus(const sp__post_params *p, const sp__post_layers *l, const float *src,
                            float *out)
{
    if (!l->depth)
        return SP_ERROR_INVALID_ARGUMENT;
    return sp__blur_defocus(src, l->depth, out, l->width, l->height, 4, p->defocus_focus,
                            p->defocus_radius);
}

static sp_status do_motion(const sp__post_params *p, const sp__post_layers *l, const float *src,
                           float *out)
{
    return sp__blur_motion(src, out, l->width, l->height, 4, p->motion_length, p->motion_angle);
}

static sp_status do_gauss(const sp__post_params *p, const sp__post_layers *l, const float *src,
                          float *out)
{
    return sp__blur_gaussian(src, out, l->width, l->height, 4, 0, 0, p->blur_sigma);
}

static sp_status do_lca(const sp__post_params *p, const sp__post_layers *l, const float *src,
                        float *out)
{
    sp_status st = SP_OK;
    memcpy(out, src, (size_t)l->width * l->height * 4 * sizeof *out);
    for (uint32_t c = 0; c < 3 && st == SP_OK; c++) {
        if (!(p->lca_sigma[c] >= 1e-3))
            continue;
        /* one channel at a time: out keeps the others */
        float *tmp = malloc((size_t)l->width * l->height * 4 * sizeof *tmp);
        if (!tmp)
            return SP_ERROR_OUT_OF_MEMORY;
        st = sp__blur_gaussian(src, tmp, l->width, l->height, 4, c, 1, p->lca_sigma[c]);
        for (size_t q = 0; st == SP_OK && q < (size_t)l->width * l->height; q++)
            out[4 * q + c] = tmp[4 * q + c];
        free(tmp);
    }
    return st;
}

sp_status sp__post_apply(const sp__post_params *p, sp__post_layers *l)
{
    if (!p || !l || !l->rgba || !l->width || !l->height)
        return SP_ERROR_INVALID_ARGUMENT;
    size_t px = (size_t)l->width * l->height;
    sp_status st = SP_OK;
    l->display = 0;
    if (sp__post_is_geometric(p))
        st = geometric(p, l);
    if (st == SP_OK && on(p, SP__POST_DEFOCUS))
        st = run_blur(p, l, do_defocus);
    if (st == SP_OK && on(p, SP__POST_MOTION_BLUR))
        st = run_blur(p, l, do_motion);
    if (st == SP_OK && on(p, SP__POST_BLUR))
        st = run_blur(p, l, do_gauss);
    if (st == SP_OK && on(p, SP__POST_LONGITUDINAL_CA))
        st = run_blur(p, l, do_lca);
    if (st != SP_OK)
        return st;
    if (on(p, SP__POST_VIGNETTING))
        sp__post_vignetting(l->rgba, l->width, l->height, 4, l->camera.cx, l->camera.cy,
                            p->vignetting_strength, p->vignetting_exponent);
    if (on(p, SP__POST_EXPOSURE))
        sp__post_exposure(l->rgba, px, 4, p->exposure_ev);
    if (on(p, SP__POST_NOISE))
        sp__post_noise(l->rgba, px, 4, &p->noise);
    if (on(p, SP__POST_HOT_PIXELS))
        sp__post_hot_pixels(l->rgba, px, 4, p->hot_fraction, p->hot_value, p->hot_seed);
    if (on(p, SP__POST_BAYER) && (st = sp__post_bayer(l->rgba, l->width, l->height, 4)) != SP_OK)
        return st;
    if (on(p, SP__POST_WHITE_BALANCE))
        sp__post_white_balance(l->rgba, px, 4, p->wb_gain);
    if (on(p, SP__POST_TONE)) {
        sp__post_tone(l->rgba, px, 4, p->tone, p->tone_gamma);
        l->display = p->tone != SP__TONE_LINEAR;
    }
    if (on(p, SP__POST_SATURATION))
        sp__post_saturation(l->rgba, px, 4, p->saturation);
    /* SP__POST_JPEG: applied by the writer (io/outputs.c) at p->jpeg_quality */
    return SP_OK;
}
