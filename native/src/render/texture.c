/*
 * texture.c - image textures: loading and Cycles-compatible bilinear lookup;
 * see texture.h.
 */
#include "render/texture.h"
#include "base/internal.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* 1 when the file starts like a floating-point image format (OpenEXR,
 * Radiance HDR, PFM): those are linear whatever the colorspace says. */
static int is_float_format(const char *path)
{
    unsigned char m[4] = {0};
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    size_t n = fread(m, 1, sizeof m, f);
    fclose(f);
    if (n >= 4 && m[0] == 0x76 && m[1] == 0x2f && m[2] == 0x31 && m[3] == 0x01)
        return 1; /* OpenEXR */
    if (n >= 2 && m[0] == '#' && m[1] == '?')
        return 1; /* Radiance RGBE: "#?RADIANCE", "#?RGBE" */
    if (n >= 3 && m[0] == 'P' && (m[1] == 'F' || m[1] == 'f') && (m[2] == '\n' || m[2] == '\r'))
        return 1; /* PFM */
    return 0;
}

/* 1 when every value is code / 65535 for an integer code (8-bit codes are
 * 257 times such codes): the image came from an 8/16-bit file. */
static int is_quantised(const float *v, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        float x = v[i];
        if (!(x >= 0.0f && x <= 1.0f))
            return 0;
        float c = x * 65535.0f;
        if (fabsf(c - rintf(c)) > 0.02f)
            return 0;
    }
    return 1;
}

sp_status sp__texture_from_image(sp__image *img, sp__texture *out)
{
    if (out)
        memset(out, 0, sizeof *out);
    if (!img || !out || !img->pixels || img->width < 1 || img->height < 1 || img->channels < 1 ||
        img->channels > 4)
        return SP_ERROR_INVALID_ARGUMENT;
    size_t pixels = (size_t)img->width * (size_t)img->height;
    if (pixels > SP__IMAGE_MAX_PIXELS)
        return SP_ERROR_OUT_OF_RANGE;
    int c = img->channels;
    float *p = img->pixels;
    for (size_t i = 0; i < pixels; i++) {
        float *t = p + i * (size_t)c;
        int bad = 0;
        for (int k = 0; k < c; k++)
            if (!isfinite(t[k]))
                bad = 1;
        if (bad)
            for (int k = 0; k < c; k++)
                t[k] = 0.0f;
    }
    out->width = img->width;
    out->height = img->height;
    out->channels = c;
    out->texels = p;
    out->bytes = pixels * (size_t)c * sizeof(float);
    out->srgb_encoded = 0;
    memset(img, 0, sizeof *img);
    return SP_OK;
}

sp_status sp__texture_load(const char *path, sp_colorspace cs, sp__texture *out, char **error)
{
    if (error)
        *error = NULL;
    if (out)
        memset(out, 0, sizeof *out);
    if (!path || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    int want_srgb = cs == SP_COLORSPACE_SRGB && !is_float_format(path);
    sp__image img = {0};
    /* sRGB integer files are read encoded (normalised only) and decoded in
     * the lookup, after filtering. */
    sp_status st = sp__image_read(path, want_srgb ? SP_COLORSPACE_LINEAR : cs, &img, error);
    if (st != SP_OK)
        return st;
    int encoded = 0;
    if (want_srgb) {
        encoded = is_quantised(img.pixels, (size_t)img.width * (size_t)img.height *
                                               (size_t)img.channels);
        if (!encoded) {
            /* not an 8/16-bit file (float TIFF, 32-bit integers...): let the
             * reader decide and decode as it does for such files */
            sp__image_free(&img);
            st = sp__image_read(path, cs, &img, error);
            if (st != SP_OK)
                return st;
        }
    }
    st = sp__texture_from_image(&img, out);
    if (st != SP_OK) {
        sp__image_free(&img);
        return st;
    }
    out->srgb_encoded = encoded;
    return SP_OK;
}

void sp__texture_free(sp__texture *t)
{
    if (!t)
        return;
    free(t->texels);
    memset(t, 0, sizeof *t);
}

static int wrap(int i, int n)
{
    if ((unsigned)i < (unsigned)n) /* the usual case, without a division */
        return i;
    i %= n;
    return i < 0 ? i + n : i;
}

/* Texel (x, y) with y counted from the top row, wrapped, expanded to RGBA,
 * still encoded when the texture is. */
static void fetch(const sp__texture *t, int x, int y, float o[4])
{
    const float *p = t->texels + ((size_t)y * (size_t)t->width + (size_t)x) * (size_t)t->channels;
    switch (t->channels) {
    case 1:
        o[0] = o[1] = o[2] = p[0];
        o[3] = 1.0f;
        break;
    case 2:
        o[0] = o[1] = o[2] = p[0];
        o[3] = p[1];
        break;
    case 3:
        o[0] = p[0];
        o[1] = p[1];
        o[2] = p[2];
        o[3] = 1.0f;
        break;
    default:
        o[0] = p[0];
        o[1] = p[1];
        o[2] = p[2];
        o[3] = p[3];
        break;
    }
}

/* sRGB decoding of values in [0, 1] by linear interpolation in a table of
 * SRGB_STEPS + 1 exact values: the interpolation error is below 2.5e-8
 * (|f''| <= 3.1 on [0, 1], h^2 |f''| / 8), under half a float ulp of the
 * values near 1.  Values outside [0, 1] (filtering can overshoot by an
 * ulp) and the linear segment near 0 are computed exactly. */
#define SRGB_STEPS 4096
static float srgb_table[SRGB_STEPS + 1];
static pthread_once_t srgb_once = PTHREAD_ONCE_INIT;

static void srgb_table_init(void)
{
    for (int i = 0; i <= SRGB_STEPS; i++)
        srgb_table[i] = sp__srgb_to_linear((float)((double)i / SRGB_STEPS));
}

static float srgb_decode(float v)
{
    if (!(v > 0.04045f && v < 1.0f))
        return sp__srgb_to_linear(v);
    float x = v * (float)SRGB_STEPS;
    int i = (int)x;
    float f = x - (float)i;
    return srgb_table[i] + f * (srgb_table[i + 1] - srgb_table[i]);
}

static void decode(const sp__texture *t, float o[4])
{
    if (t->srgb_encoded) {
        pthread_once(&srgb_once, srgb_table_init);
        for (int k = 0; k < 3; k++)
            o[k] = srgb_decode(o[k] > 0.0f ? o[k] : 0.0f);
    }
}

void sp__texture_texel(const sp__texture *t, int x, int y, float out[4])
{
    if (!t || !t->texels || t->width < 1 || t->height < 1) {
        out[0] = 1.0f, out[1] = 0.0f, out[2] = 1.0f, out[3] = 1.0f;
        return;
    }
    fetch(t, wrap(x, t->width), wrap(y, t->height), out);
    decode(t, out);
}

/* Cycles' continuous texel coordinate c * n - 0.5, kept in int range. */
static float texel_coord(float c, int n)
{
    if (isnan(c))
        c = 0.0f;
    float x = c * (float)n - 0.5f;
    if (!(fabsf(x) < 1e9f)) {
        c -= floorf(c); /* periodic: only the fraction matters */
        if (!isfinite(c))
            c = 0.0f;
        x = c * (float)n - 0.5f;
    }
    return x;
}

void sp__texture_lookup(const sp__texture *t, const sp_texture_ref *ref, const float uv[2],
                        float out[4])
{
    if (!t || !t->texels || t->width < 1 || t->height < 1) {
        out[0] = 1.0f, out[1] = 0.0f, out[2] = 1.0f, out[3] = 1.0f;
        return;
    }
    float u = uv[0], v = uv[1];
    if (ref) {
        float su = u * ref->scale[0], sv = v * ref->scale[1];
        float a = (float)((double)ref->rotation * (SP__PI_D / 180.0));
        float ca = 1.0f, sa = 0.0f; /* cosf(0), sinf(0): the usual unrotated case */
        if (a != 0.0f) {
            ca = cosf(a);
            sa = sinf(a);
        }
        u = ca * su - sa * sv + ref->offset[0];
        v = sa * su + ca * sv + ref->offset[1];
    }
    int w = t->width, h = t->height;
    float x = texel_coord(u, w), y = texel_coord(v, h);
    float fx = floorf(x), fy = floorf(y);
    float tx = x - fx, ty = y - fy;
    int ix = wrap((int)fx, w), iy = wrap((int)fy, h);
    int nix = ix + 1 < w ? ix + 1 : 0, niy = iy + 1 < h ? iy + 1 : 0;
    /* Blender rows count from the bottom; ours from the top */
    int r0 = h - 1 - iy, r1 = h - 1 - niy;
    float a[4], b[4], c[4], d[4];
    fetch(t, ix, r0, a);
    fetch(t, nix, r0, b);
    fetch(t, ix, r1, c);
    fetch(t, nix, r1, d);
    for (int k = 0; k < 4; k++)
        out[k] = (1.0f - ty) * (1.0f - tx) * a[k] + (1.0f - ty) * tx * b[k] +
                 ty * (1.0f - tx) * c[k] + ty * tx * d[k];
    decode(t, out);
}

/* Texel index i of n under an extension; -1: outside (CLIP). */
static int extend_index(int i, int n, int ext)
{
    switch (ext) {
    case SP__TEX_EXTEND:
        return i < 0 ? 0 : i >= n ? n - 1 : i;
    case SP__TEX_CLIP:
        return i < 0 || i >= n ? -1 : i;
    case SP__TEX_MIRROR: {
        long long m = ((long long)i + (i < 0)) % (2LL * n);
        if (m < 0)
            m = -m;
        return m >= n ? (int)(2LL * n - m - 1) : (int)m;
    }
    default:
        return wrap(i, n);
    }
}

/* Texel (x, y) in Blender's rows (from the bottom), already extended; zero
 * when either is -1. */
static void fetch_ext(const sp__texture *t, int x, int y, float o[4])
{
    if (x < 0 || y < 0) {
        o[0] = o[1] = o[2] = o[3] = 0.0f;
        return;
    }
    fetch(t, x, t->height - 1 - y, o);
}

/* floor of a continuous texel coordinate, kept in int range */
static int floor_index(float x, float *frac)
{
    if (isnan(x))
        x = 0.0f;
    x = x < -1e9f ? -1e9f : x > 1e9f ? 1e9f : x;
    float f = floorf(x);
    *frac = x - f;
    return (int)f;
}

/* CLIP at the border: Cycles filters associated (premultiplied) colour, in
 * which the texels outside are (0, 0, 0, 0), and divides the colour by the
 * filtered alpha after; with our straight filtering that is the colour
 * renormalised over the texels inside (weight sum `in`), the alpha as
 * filtered.  (Before the sRGB decoding, as Cycles.) */
static void unclip(float c[4], float in)
{
    if (in > 0.0f && in != 1.0f)
        for (int k = 0; k < 3; k++)
            c[k] /= in;
}

static void cubic_weights(float t, float w[4])
{
    /* Horner with fused multiply-adds, as Blender's AVX2 kernel contracts
     * them (docs/shader-nodes.md, "Rounding"): it decides whether a weight
     * that is 0 in exact arithmetic (t = 1) is a tiny non-zero, which
     * matters for CLIP, where the colour is divided by the alpha */
    w[0] = fmaf(fmaf(fmaf(-1.0f / 6.0f, t, 0.5f), t, -0.5f), t, 1.0f / 6.0f);
    w[1] = fmaf(fmaf(0.5f, t, -1.0f) * t, t, 2.0f / 3.0f);
    w[2] = fmaf(fmaf(fmaf(-0.5f, t, 0.5f), t, 0.5f), t, 1.0f / 6.0f);
    w[3] = (1.0f / 6.0f) * t * t * t;
}

void sp__texture_sample(const sp__texture *t, float u, float v, int interpolation, int extension,
                        float out[4])
{
    if (!t || !t->texels || t->width < 1 || t->height < 1) {
        out[0] = 1.0f, out[1] = 0.0f, out[2] = 1.0f, out[3] = 1.0f;
        return;
    }
    if (interpolation == SP__TEX_LINEAR && extension == SP__TEX_REPEAT) {
        float uv[2] = {u, v};
        sp__texture_lookup(t, NULL, uv, out);
        return;
    }
    int w = t->width, h = t->height;
    if (isnan(u))
        u = 0.0f;
    if (isnan(v))
        v = 0.0f;
    if (extension == SP__TEX_REPEAT) { /* only the fraction matters */
        if (!(fabsf(u) < 1e6f))
            u = isfinite(u) ? u - floorf(u) : 0.0f;
        if (!(fabsf(v) < 1e6f))
            v = isfinite(v) ? v - floorf(v) : 0.0f;
    }
    float tx, ty;
    if (interpolation == SP__TEX_CLOSEST) {
        if (extension == SP__TEX_CLIP && (u < 0.0f || v < 0.0f || u > 1.0f || v > 1.0f)) {
            out[0] = out[1] = out[2] = out[3] = 0.0f;
            return;
        }
        int ix = floor_index(u * (float)w, &tx), iy = floor_index(v * (float)h, &ty);
        /* Closest under CLIP inside [0, 1]: u = 1 is the last texel (extended) */
        int e = extension == SP__TEX_CLIP ? SP__TEX_EXTEND : extension;
        fetch_ext(t, extend_index(ix, w, e), extend_index(iy, h, e), out);
        decode(t, out);
        return;
    }
    int ix = floor_index(u * (float)w - 0.5f, &tx), iy = floor_index(v * (float)h - 0.5f, &ty);
    if (interpolation == SP__TEX_CUBIC) {
        float wu[4], wv[4];
        cubic_weights(tx, wu);
        cubic_weights(ty, wv);
        int xs[4], ys[4];
        for (int k = 0; k < 4; k++) {
            xs[k] = extend_index(ix - 1 + k, w, extension);
            ys[k] = extend_index(iy - 1 + k, h, extension);
        }
        float acc[4] = {0, 0, 0, 0};
        for (int j = 0; j < 4; j++) {
            float row[4] = {0, 0, 0, 0};
            for (int i = 0; i < 4; i++) {
                float q[4];
                fetch_ext(t, xs[i], ys[j], q);
                for (int k = 0; k < 4; k++)
                    row[k] += wu[i] * q[k];
            }
            for (int k = 0; k < 4; k++)
                acc[k] += wv[j] * row[k];
        }
        if (extension == SP__TEX_CLIP) {
            float in = 0;
            for (int j = 0; j < 4; j++)
                for (int i = 0; i < 4; i++)
                    in += xs[i] >= 0 && ys[j] >= 0 ? wu[i] * wv[j] : 0.0f;
            unclip(acc, in);
        }
        memcpy(out, acc, sizeof acc);
        decode(t, out);
        return;
    }
    int x0 = extend_index(ix, w, extension), x1 = extend_index(ix + 1, w, extension);
    int y0 = extend_index(iy, h, extension), y1 = extend_index(iy + 1, h, extension);
    float a[4], b[4], c[4], d[4];
    fetch_ext(t, x0, y0, a);
    fetch_ext(t, x1, y0, b);
    fetch_ext(t, x0, y1, c);
    fetch_ext(t, x1, y1, d);
    for (int k = 0; k < 4; k++)
        out[k] = (1.0f - ty) * (1.0f - tx) * a[k] + (1.0f - ty) * tx * b[k] +
                 ty * (1.0f - tx) * c[k] + ty * tx * d[k];
    if (extension == SP__TEX_CLIP) {
        float in = (x0 >= 0 && y0 >= 0 ? (1.0f - ty) * (1.0f - tx) : 0.0f) +
                   (x1 >= 0 && y0 >= 0 ? (1.0f - ty) * tx : 0.0f) +
                   (x0 >= 0 && y1 >= 0 ? ty * (1.0f - tx) : 0.0f) +
                   (x1 >= 0 && y1 >= 0 ? ty * tx : 0.0f);
        unclip(out, in);
    }
    decode(t, out);
}
