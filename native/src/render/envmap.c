/*
 * envmap.c - equirectangular environment light: Cycles-compatible lookup and
 * importance sampling; see envmap.h.
 */
#include "render/envmap.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render/distribution2d.h"
#include "base/internal.h"

/* Cycles' M_PI_F and M_2PI_F */
#define ENV_2PI_F (2.0f * SP__PI) /* exactly the float nearest 2 pi */
#define ENV_INV_4PI 0.07957747154594766788f

struct sp__envmap {
    const sp__texture *tex; /* NULL: constant */
    sp__v3 constant;        /* radiance when tex is NULL */
    int uniform;            /* sample uniformly over the sphere */
    sp__distribution2d dist;
};

static void set_error(char **error, const char *msg)
{
    if (error)
        *error = sp__strdup(msg);
}

sp__envmap_rotation sp__envmap_rotation_of(float deg)
{
    /* cos, sin of the angle as float (Blender keeps radians as float) */
    float a = (float)((double)deg * (SP__PI_D / 180.0));
    sp__envmap_rotation r = {cosf(a), sinf(a)};
    return r;
}

/* world -> map: the Mapping node's Rz(r) d */
static sp__v3 to_map(sp__v3 d, const sp__envmap_rotation *r)
{
    float c = r->c, s = r->s;
    return sp__v3_make(c * d.x - s * d.y, s * d.x + c * d.y, d.z);
}

/* map -> world: Rz(-r) m */
static sp__v3 to_world(sp__v3 m, const sp__envmap_rotation *r)
{
    float c = r->c, s = r->s;
    return sp__v3_make(c * m.x + s * m.y, -s * m.x + c * m.y, m.z);
}

/* Cycles' direction_to_equirectangular (range -2pi, pi, -pi, pi), for m of
 * length len. */
static void map_uv(sp__v3 m, float len, float uv[2])
{
    if (!(len > 0.0f)) {
        uv[0] = uv[1] = 0.0f;
        return;
    }
    float z = m.z / len;
    z = z > 1.0f ? 1.0f : (z < -1.0f ? -1.0f : z);
    uv[0] = (atan2f(m.y, m.x) - SP__PI) / -ENV_2PI_F;
    uv[1] = (acosf(z) - SP__PI) / -SP__PI;
}

void sp__envmap_direction_to_uv(sp__v3 dir, float rotation_deg, float uv[2])
{
    sp__envmap_rotation r = sp__envmap_rotation_of(rotation_deg);
    sp__v3 m = to_map(dir, &r);
    map_uv(m, sp__v3_length(m), uv);
}

/* Cycles' equirectangular_to_direction, in map space. */
static sp__v3 uv_map_dir(float u, float v)
{
    float phi = -ENV_2PI_F * u + SP__PI;
    float theta = -SP__PI * v + SP__PI;
    float st = sinf(theta);
    return sp__v3_make(st * cosf(phi), st * sinf(phi), cosf(theta));
}

sp__v3 sp__envmap_uv_to_direction(const float uv[2], float rotation_deg)
{
    sp__envmap_rotation r = sp__envmap_rotation_of(rotation_deg);
    return to_world(uv_map_dir(uv[0], uv[1]), &r);
}

/* The radiance of a textured map at (u, v). */
static sp__v3 lookup_uv(const sp__envmap *e, const float uv[2])
{
    float rgba[4];
    sp__texture_lookup(e->tex, NULL, uv, rgba);
    /* textures from sp__texture_from_image have no NaN/Inf texels; a texture
     * built by hand might: a non-finite radiance counts as 0 */
    for (int k = 0; k < 3; k++)
        if (!isfinite(rgba[k]))
            rgba[k] = 0.0f;
    return sp__v3_make(rgba[0], rgba[1], rgba[2]);
}

/* The density of a non-uniform map at map-space m of length len, whose
 * (u, v) is uv. */
static float pdf_uv(const sp__envmap *e, sp__v3 m, float len, const float uv[2])
{
    if (!(len > 0.0f))
        return 0.0f;
    float sin_theta = sqrtf(m.x * m.x + m.y * m.y) / len;
    if (!(sin_theta > 0.0f))
        return 0.0f;
    /* distribution space: x = u (left to right), y = 1 - v (top to bottom) */
    float xy[2] = {uv[0], 1.0f - uv[1]};
    float p = sp__distribution2d_pdf(&e->dist, xy);
    return p / (2.0f * SP__PI * SP__PI * sin_theta);
}

/* Radiance (without the intensity) and, when pdf is not NULL, density of
 * world direction d: one (u, v) serves both. */
static sp__v3 eval_pdf(const sp__envmap *e, sp__v3 d, const sp__envmap_rotation *r, float *pdf)
{
    if (!e->tex) {
        if (pdf)
            *pdf = ENV_INV_4PI;
        return e->constant;
    }
    sp__v3 m = to_map(d, r);
    float len = sp__v3_length(m), uv[2];
    map_uv(m, len, uv);
    if (pdf)
        *pdf = e->uniform ? ENV_INV_4PI : pdf_uv(e, m, len, uv);
    return lookup_uv(e, uv);
}

sp__v3 sp__envmap_eval_pdf(const sp__envmap *e, sp__v3 dir, const sp__envmap_rotation *r,
                           float intensity, float *pdf)
{
    return sp__v3_scale(eval_pdf(e, dir, r, pdf), intensity);
}

sp__v3 sp__envmap_eval(const sp__envmap *e, sp__v3 dir, float rotation_deg, float intensity)
{
    if (!e->tex)
        return sp__v3_scale(e->constant, intensity);
    sp__envmap_rotation r = sp__envmap_rotation_of(rotation_deg);
    return sp__v3_scale(eval_pdf(e, dir, &r, NULL), intensity);
}

float sp__envmap_pdf(const sp__envmap *e, sp__v3 dir, float rotation_deg)
{
    if (e->uniform)
        return ENV_INV_4PI;
    sp__envmap_rotation r = sp__envmap_rotation_of(rotation_deg);
    sp__v3 m = to_map(dir, &r);
    float len = sp__v3_length(m), uv[2];
    map_uv(m, len, uv);
    return pdf_uv(e, m, len, uv);
}

static float clamp01(float u)
{
    if (!(u > 0.0f))
        return 0.0f;
    return u < 0x1.fffffep-1f ? u : 0x1.fffffep-1f;
}

sp__v3 sp__envmap_sample_rotated(const sp__envmap *e, float u1, float u2,
                                 const sp__envmap_rotation *r, float intensity, sp__v3 *dir,
                                 float *pdf)
{
    sp__v3 m;
    if (e->uniform) {
        float z = 1.0f - 2.0f * clamp01(u1);
        float rad = sqrtf(sp__fmaxf(0.0f, 1.0f - z * z));
        float phi = ENV_2PI_F * clamp01(u2);
        m = sp__v3_make(rad * cosf(phi), rad * sinf(phi), z);
    } else {
        float xy[2];
        sp__distribution2d_sample(&e->dist, u1, u2, xy, NULL, NULL, NULL);
        m = uv_map_dir(xy[0], 1.0f - xy[1]);
    }
    sp__v3 d = to_world(m, r);
    *dir = d;
    /* the pdf and radiance of the direction as returned, so that the pdf
     * equals pdf() bit for bit */
    return sp__v3_scale(eval_pdf(e, d, r, pdf), intensity);
}

sp__v3 sp__envmap_sample(const sp__envmap *e, float u1, float u2, float rotation_deg,
                         float intensity, sp__v3 *dir, float *pdf)
{
    sp__envmap_rotation r = sp__envmap_rotation_of(rotation_deg);
    return sp__envmap_sample_rotated(e, u1, u2, &r, intensity, dir, pdf);
}

sp_status sp__envmap_new_constant(sp__v3 radiance, sp__envmap **out)
{
    if (!out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    if (!(isfinite(radiance.x) && isfinite(radiance.y) && isfinite(radiance.z)) ||
        radiance.x < 0.0f || radiance.y < 0.0f || radiance.z < 0.0f)
        return SP_ERROR_INVALID_ARGUMENT;
    sp__envmap *e = calloc(1, sizeof *e);
    if (!e)
        return SP_ERROR_OUT_OF_MEMORY;
    e->constant = radiance;
    e->uniform = 1;
    *out = e;
    return SP_OK;
}

static float texel_luminance(const sp__texture *t, int x, int y)
{
    float o[4];
    sp__texture_texel(t, x, y, o);
    float l = sp__luminance(sp__v3_make(o[0], o[1], o[2]));
    return (isfinite(l) && l > 0.0f) ? l : 0.0f;
}

/* The sampling weights: cell average of the bilinear luminance * sin(theta). */
static sp_status build_weights(const sp__texture *t, float **out)
{
    int w = t->width, h = t->height;
    size_t n = (size_t)w * (size_t)h;
    float *lum = malloc(n * sizeof *lum);
    float *acc = malloc(n * sizeof *acc);
    if (!lum || !acc) {
        free(lum);
        free(acc);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            lum[(size_t)y * (size_t)w + (size_t)x] = texel_luminance(t, x, y);
    /* horizontal pass (columns wrap) */
    for (int y = 0; y < h; y++) {
        const float *row = lum + (size_t)y * (size_t)w;
        float *o = acc + (size_t)y * (size_t)w;
        for (int x = 0; x < w; x++) {
            int xl = x == 0 ? w - 1 : x - 1, xr = x == w - 1 ? 0 : x + 1;
            o[x] = 0.125f * row[xl] + 0.75f * row[x] + 0.125f * row[xr];
        }
    }
    /* vertical pass (rows wrap, as Cycles' Repeat extension does), sin(theta) */
    for (int y = 0; y < h; y++) {
        int yu = y == 0 ? h - 1 : y - 1, yd = y == h - 1 ? 0 : y + 1;
        const float *a = acc + (size_t)yu * (size_t)w;
        const float *b = acc + (size_t)y * (size_t)w;
        const float *c = acc + (size_t)yd * (size_t)w;
        float st = (float)sin(SP__PI_D * ((double)y + 0.5) / (double)h);
        float *o = lum + (size_t)y * (size_t)w;
        for (int x = 0; x < w; x++)
            o[x] = (0.125f * a[x] + 0.75f * b[x] + 0.125f * c[x]) * st;
    }
    free(acc);
    *out = lum;
    return SP_OK;
}

sp_status sp__envmap_new(const sp__texture *tex, sp__envmap **out, char **error)
{
    if (error)
        *error = NULL;
    if (!out) {
        set_error(error, "environment map: no output pointer");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    *out = NULL;
    if (!tex) {
        set_error(error, "environment map: no texture");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    if (tex->width < 0 || tex->height < 0) {
        set_error(error, "environment map: negative texture size");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    if (tex->width == 0 || tex->height == 0) {
        sp_status st = sp__envmap_new_constant(sp__v3_make(0.0f, 0.0f, 0.0f), out);
        if (st != SP_OK)
            set_error(error, "environment map: out of memory");
        return st;
    }
    if (!tex->texels || tex->channels < 1 || tex->channels > 4) {
        set_error(error, "environment map: texture without texels or with 0 or more than 4 "
                         "channels");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    sp__envmap *e = calloc(1, sizeof *e);
    if (!e)
        return SP_ERROR_OUT_OF_MEMORY;
    e->tex = tex;
    float *weights = NULL;
    sp_status st = build_weights(tex, &weights);
    if (st == SP_OK) {
        st = sp__distribution2d_init(&e->dist, weights, tex->width, tex->height);
        free(weights);
    }
    if (st != SP_OK) {
        free(e);
        if (st == SP_ERROR_OUT_OF_RANGE)
            set_error(error, "environment map: a side of 2^24 texels or more");
        return st;
    }
    if (!(e->dist.sum > 0.0)) {
        /* black map: no information to importance-sample with */
        sp__distribution2d_free(&e->dist);
        e->uniform = 1;
    }
    *out = e;
    return SP_OK;
}

void sp__envmap_free(sp__envmap *e)
{
    if (!e)
        return;
    sp__distribution2d_free(&e->dist);
    free(e);
}

size_t sp__envmap_bytes(const sp__envmap *e)
{
    if (!e)
        return 0;
    return sizeof *e + sp__distribution2d_bytes(&e->dist);
}
