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

/* The maps of the geometric effects for the output l: map (green, alpha,
 * labels: the lens alone) and, with lateral chromatic aberration, cmap[0]
 * and cmap[1] (red and blue), else NULL. */
typedef struct geo_maps {
    float *map, *cmap[2];
} geo_maps;

static void maps_free(geo_maps *m)
{
    free(m->map);
    free(m->cmap[0]);
    free(m->cmap[1]);
}

static sp_status maps_make(const sp__post_params *p, const sp__post_layers *l, geo_maps *m)
{
    sp__lens none = {0};
    none.model = SP__LENS_NONE;
    const sp__lens *lens = on(p, SP__POST_DISTORTION) ? &p->lens : &none;
    size_t px = (size_t)l->width * l->height;
    memset(m, 0, sizeof *m);
    m->map = malloc(2 * px * sizeof *m->map);
    if (on(p, SP__POST_CHROMATIC_ABERRATION)) {
        m->cmap[0] = malloc(2 * px * sizeof *m->cmap[0]);
        m->cmap[1] = malloc(2 * px * sizeof *m->cmap[1]);
    }
    if (!m->map || (on(p, SP__POST_CHROMATIC_ABERRATION) && (!m->cmap[0] || !m->cmap[1]))) {
        maps_free(m);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    sp__lens_map(lens, &l->camera, 1.0, l->width, l->height, m->map);
    for (int c = 0; c < 2; c++)
        if (m->cmap[c])
            sp__lens_map(lens, &l->camera, p->ca_scale[c], l->width, l->height, m->cmap[c]);
    return SP_OK;
}

/* Every layer src has, from src through the maps into l (distinct buffers):
 * the beauty bilinearly (red and blue through their own maps with
 * chromatic aberration), the labels nearest-neighbour. */
static void warp_layers(const sp__post_source *s, sp__post_layers *l, const geo_maps *m)
{
#define WARP(from, to, ch, first, count, map, filter)                                        \
    sp__warp_region(from, s->width, s->height, s->x0, s->y0, to, l->width, l->height, ch,   \
                    first, count, map, filter, 0.0f)
    if (s->rgba && l->rgba) {
        if (m->cmap[0]) {
            WARP(s->rgba, l->rgba, 4, 0, 1, m->cmap[0], SP__WARP_BILINEAR);
            WARP(s->rgba, l->rgba, 4, 2, 1, m->cmap[1], SP__WARP_BILINEAR);
            WARP(s->rgba, l->rgba, 4, 1, 1, m->map, SP__WARP_BILINEAR);
            WARP(s->rgba, l->rgba, 4, 3, 1, m->map, SP__WARP_BILINEAR);
        } else {
            WARP(s->rgba, l->rgba, 4, 0, 0, m->map, SP__WARP_BILINEAR);
        }
    }
    if (s->depth && l->depth)
        WARP(s->depth, l->depth, 1, 0, 0, m->map, SP__WARP_NEAREST);
    if (s->normal && l->normal)
        WARP(s->normal, l->normal, 3, 0, 0, m->map, SP__WARP_NEAREST);
    if (s->albedo && l->albedo)
        WARP(s->albedo, l->albedo, 3, 0, 0, m->map, SP__WARP_NEAREST);
    for (int i = 0; i < 3; i++)
        if (s->ids[i] && l->ids[i])
            WARP(s->ids[i], l->ids[i], 1, 0, 0, m->map, SP__WARP_NEAREST);
#undef WARP
}

/* In place (sp__post_apply): each layer copied, then warped back. */
static sp_status geometric(const sp__post_params *p, sp__post_layers *l)
{
    geo_maps m;
    sp_status st = maps_make(p, l, &m);
    if (st != SP_OK)
        return st;
    size_t px = (size_t)l->width * l->height;
    float *layers[7] = {l->rgba, l->depth, l->normal, l->albedo, l->ids[0], l->ids[1], l->ids[2]};
    static const uint32_t ch[7] = {4, 1, 3, 3, 1, 1, 1};
    for (int k = 0; k < 7 && st == SP_OK; k++) {
        if (!layers[k])
            continue;
        float *tmp = malloc(px * ch[k] * sizeof *tmp);
        if (!tmp) {
            st = SP_ERROR_OUT_OF_MEMORY;
            break;
        }
        memcpy(tmp, layers[k], px * ch[k] * sizeof *tmp);
        sp__post_source s;
        memset(&s, 0, sizeof s);
        s.width = l->width;
        s.height = l->height;
        const float **slot[7] = {&s.rgba, &s.depth, &s.normal, &s.albedo, &s.ids[0], &s.ids[1],
                                 &s.ids[2]};
        *slot[k] = tmp;
        warp_layers(&s, l, &m);
        free(tmp);
    }
    maps_free(&m);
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

/* Everything after the geometric effects, on l. */
static sp_status photometric(const sp__post_params *p, sp__post_layers *l)
{
    size_t px = (size_t)l->width * l->height;
    sp_status st = SP_OK;
    if (on(p, SP__POST_DEFOCUS))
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

sp_status sp__post_apply(const sp__post_params *p, sp__post_layers *l)
{
    if (!p || !l || !l->rgba || !l->width || !l->height)
        return SP_ERROR_INVALID_ARGUMENT;
    sp_status st = SP_OK;
    l->display = 0;
    if (sp__post_is_geometric(p))
        st = geometric(p, l);
    return st == SP_OK ? photometric(p, l) : st;
}

/* Cut the output region out of one source layer. */
static void crop(const float *src, const sp__post_source *s, float *out, const sp__post_layers *l,
                 uint32_t ch)
{
    if (!src || !out)
        return;
    for (uint32_t y = 0; y < l->height; y++)
        memcpy(out + (size_t)y * l->width * ch,
               src + ((size_t)(y - s->y0) * s->width - s->x0) * ch,
               (size_t)l->width * ch * sizeof *out);
}

sp_status sp__post_apply_from(const sp__post_params *p, const sp__post_source *s,
                              sp__post_layers *l)
{
    if (!p || !s || !l || !l->rgba || !s->rgba || !l->width || !l->height || s->x0 > 0 ||
        s->y0 > 0 || (int64_t)s->x0 + s->width < (int64_t)l->width ||
        (int64_t)s->y0 + s->height < (int64_t)l->height)
        return SP_ERROR_INVALID_ARGUMENT;
    l->display = 0;
    if (sp__post_is_geometric(p)) {
        geo_maps m;
        sp_status st = maps_make(p, l, &m);
        if (st != SP_OK)
            return st;
        warp_layers(s, l, &m);
        maps_free(&m);
    } else {
        crop(s->rgba, s, l->rgba, l, 4);
        crop(s->depth, s, l->depth, l, 1);
        crop(s->normal, s, l->normal, l, 3);
        crop(s->albedo, s, l->albedo, l, 3);
        for (int i = 0; i < 3; i++)
            crop(s->ids[i], s, l->ids[i], l, 1);
    }
    return photometric(p, l);
}

void sp__post_overscan(const sp__post_params *p, const sp__pinhole *k, uint32_t width,
                       uint32_t height, uint32_t margin[4])
{
    margin[0] = margin[1] = margin[2] = margin[3] = 0;
    if (!sp__post_is_geometric(p))
        return;
    sp__lens none = {0};
    none.model = SP__LENS_NONE;
    const sp__lens *lens = on(p, SP__POST_DISTORTION) ? &p->lens : &none;
    double scales[3] = {1.0, 1.0, 1.0};
    size_t n = 1;
    if (on(p, SP__POST_CHROMATIC_ABERRATION)) {
        scales[1] = p->ca_scale[0];
        scales[2] = p->ca_scale[1];
        n = 3;
    }
    sp__lens_overscan(lens, k, scales, n, width, height, width, height, margin);
}

size_t sp__post_scratch_bytes(const sp__post_params *p, size_t pixels)
{
    /* per output pixel: geometric maps 8 + 2 x 8 (chromatic aberration),
     * in place one layer copy 16; a blur's source copy 16 and its
     * separable pass 16; longitudinal CA one more 16; Bayer 4 */
    size_t per = 0, fixed = 0;
    if (sp__post_is_geometric(p))
        per = 8 + (on(p, SP__POST_CHROMATIC_ABERRATION) ? 16 : 0) + 16;
    if (on(p, SP__POST_DEFOCUS) || on(p, SP__POST_MOTION_BLUR) || on(p, SP__POST_BLUR))
        per = per > 32 ? per : 32;
    if (on(p, SP__POST_LONGITUDINAL_CA))
        per = per > 48 ? per : 48;
    if (on(p, SP__POST_BAYER))
        per = per > 4 ? per : 4;
    if (on(p, SP__POST_MOTION_BLUR) || on(p, SP__POST_DEFOCUS))
        fixed = (size_t)(2 * 256 + 3) * (2 * 256 + 3) * 12;   /* the largest kernel */
    return per * pixels + fixed;
}
