/*
 * noise.c - seeded procedural noise (noise.h).
 */
#include "render/noise.h"

#include <math.h>

/* Chris Wellons' lowbias32 integer finalizer (bias ~0.17). */
static inline uint32_t mix32(uint32_t h)
{
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return h;
}



/* sp__noise_hash3 in stages: the hash nests x, then y, then z, so the 8
 * corners of a cell share their x and xy prefixes (15 mixes, not 32; the
 * same values). */
#define HASH_SEED(seed) mix32((seed) ^ 0x9e3779b9u)
#define HASH_X(h, x) mix32((h) + (uint32_t)(x))
#define HASH_Y(h, y) mix32((h) + (uint32_t)(y) * 0x85ebca6bu)
#define HASH_Z(h, z) mix32((h) + (uint32_t)(z) * 0xc2b2ae35u)

uint32_t sp__noise_hash3(int32_t x, int32_t y, int32_t z, uint32_t seed)
{
    return HASH_Z(HASH_Y(HASH_X(HASH_SEED(seed), x), y), z);
}

float sp__noise_hash3_unit(int32_t x, int32_t y, int32_t z, uint32_t seed)
{
    return (float)(sp__noise_hash3(x, y, z, seed) >> 8) * (1.0f / 16777216.0f);
}

/* floor as int32; non-finite and huge values map to 0 (the lattice hash
 * stays defined, the result stays in range). */
static inline int32_t lattice(float x, float *frac)
{
    if (!(fabsf(x) < 2.0e9f)) {
        *frac = 0;
        return 0;
    }
    /* floor without the libm call (no SSE4.1 round in the baseline ISA):
     * exact, as floorf, for |x| < 2^31 */
    int32_t i = (int32_t)x;
    i -= x < (float)i;
    *frac = x - (float)i;
    return i;
}

static inline float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }
static inline float lerpf(float a, float b, float t) { return a + t * (b - a); }

/* Perlin's 2002 gradient selection: the 12 cube edges (4 repeated). */
static inline float grad(uint32_t h, float x, float y, float z)
{
    uint32_t k = h & 15u;
    float u = k < 8 ? x : y;
    float v = k < 4 ? y : (k == 12 || k == 14) ? x : z;
    return ((k & 1u) ? -u : u) + ((k & 2u) ? -v : v);
}

float sp__noise_perlin(float x, float y, float z, uint32_t seed)
{
    float fx, fy, fz;
    int32_t ix = lattice(x, &fx), iy = lattice(y, &fy), iz = lattice(z, &fz);
    float u = fade(fx), v = fade(fy), w = fade(fz);
    uint32_t hs = HASH_SEED(seed);
    uint32_t hx[2] = {HASH_X(hs, ix), HASH_X(hs, (uint32_t)ix + 1u)};
    uint32_t yv[2] = {(uint32_t)iy, (uint32_t)iy + 1u}, zv[2] = {(uint32_t)iz, (uint32_t)iz + 1u};
    float g[2][2][2];   /* [dz][dy][dx] */
    for (int dy = 0; dy < 2; dy++)
        for (int dx = 0; dx < 2; dx++) {
            uint32_t hxy = HASH_Y(hx[dx], yv[dy]);
            for (int dz = 0; dz < 2; dz++)
                /* the top bits (the best mixed) pick the gradient */
                g[dz][dy][dx] = grad(HASH_Z(hxy, zv[dz]) >> 28, fx - (float)dx, fy - (float)dy,
                                     fz - (float)dz);
        }
    float x00 = lerpf(g[0][0][0], g[0][0][1], u);
    float x10 = lerpf(g[0][1][0], g[0][1][1], u);
    float x01 = lerpf(g[1][0][0], g[1][0][1], u);
    float x11 = lerpf(g[1][1][0], g[1][1][1], u);
    float n = lerpf(lerpf(x00, x10, v), lerpf(x01, x11, v), w) * 0.965f;
    return n > 1.0f ? 1.0f : n < -1.0f ? -1.0f : n;
}

static int octave_count(const sp__noise_fbm_params *p)
{
    int n = p ? p->octaves : 1;
    return n < 1 ? 1 : n > 16 ? 16 : n;
}

static float fractal(float x, float y, float z, uint32_t seed, const sp__noise_fbm_params *p,
                     int absolute)
{
    int n = octave_count(p);
    float lac = p && p->lacunarity > 0 ? p->lacunarity : 2.0f;
    float gain = p && p->gain > 0 && p->gain <= 1 ? p->gain : 0.5f;
    float sum = 0, norm = 0, amp = 1, freq = 1;
    for (int i = 0; i < n; i++) {
        float v = sp__noise_perlin(x * freq, y * freq, z * freq, seed + (uint32_t)i * 0x9e3779b9u);
        sum += amp * (absolute ? fabsf(v) : v);
        norm += amp;
        amp *= gain;
        freq *= lac;
    }
    float r = sum / norm;
    float lo = absolute ? 0.0f : -1.0f;
    return r > 1.0f ? 1.0f : r < lo ? lo : r;
}

float sp__noise_fbm(float x, float y, float z, uint32_t seed, const sp__noise_fbm_params *p)
{
    return fractal(x, y, z, seed, p, 0);
}

float sp__noise_turbulence(float x, float y, float z, uint32_t seed,
                           const sp__noise_fbm_params *p)
{
    return fractal(x, y, z, seed, p, 1);
}

/* Squared distance along one axis from frac f in [0,1) of the point to the
 * cell at offset d. */
static inline float axis_gap2(int d, float f)
{
    float g = d > 0 ? (float)d - f : d < 0 ? f - (float)(d + 1) : 0.0f;
    return g * g;
}

/* The feature point of cell (ix+dx, iy+dy, iz+dz), relative to the point
 * (whose position in its own cell is f): offsets stay small, so precision
 * does not depend on how far from the origin the point is. */
static inline void worley_cell(uint32_t h, int dx, int dy, int dz, float fx, float fy, float fz,
                               float *d1, float *d2, uint32_t *id)
{
    uint32_t h2 = mix32(h ^ 0x68e31da4u);
    /* jitters in [0, 1): 10 bits each, two from h, one from h2 */
    float jx = (float)(h >> 22) * (1.0f / 1024.0f);
    float jy = (float)((h >> 12) & 1023u) * (1.0f / 1024.0f);
    float jz = (float)(h2 >> 22) * (1.0f / 1024.0f);
    float ex = (float)dx + jx - fx, ey = (float)dy + jy - fy, ez = (float)dz + jz - fz;
    float d = ex * ex + ey * ey + ez * ez;
    if (d < *d1) {
        *d2 = *d1;
        *d1 = d;
        *id = h2;
    } else if (d < *d2) {
        *d2 = d;
    }
}

void sp__noise_worley(float x, float y, float z, uint32_t seed, float *f1, float *f2,
                      uint32_t *cell_id)
{
    float fx, fy, fz;
    int32_t ix = lattice(x, &fx), iy = lattice(y, &fy), iz = lattice(z, &fz);
    float d1 = INFINITY, d2 = INFINITY;   /* squared */
    uint32_t id = 0;
    /* the 27 cells around the point first (they hold F1 and F2 nearly
     * always), then every farther cell whose box is nearer than F2: with
     * one point per cell F2 <= sqrt(17)/2 < 3, so offsets up to 3 suffice */
    uint32_t hs = HASH_SEED(seed);
    for (int dx = -1; dx <= 1; dx++) {
        uint32_t hx = HASH_X(hs, (uint32_t)ix + (uint32_t)dx);
        for (int dy = -1; dy <= 1; dy++) {
            uint32_t hxy = HASH_Y(hx, (uint32_t)iy + (uint32_t)dy);
            for (int dz = -1; dz <= 1; dz++)
                worley_cell(HASH_Z(hxy, (uint32_t)iz + (uint32_t)dz), dx, dy, dz, fx, fy, fz,
                            &d1, &d2, &id);
        }
    }
    for (int dz = -3; dz <= 3; dz++) {
        float gz = axis_gap2(dz, fz);
        if (gz >= d2)
            continue;
        for (int dy = -3; dy <= 3; dy++) {
            float gy = gz + axis_gap2(dy, fy);
            if (gy >= d2)
                continue;
            for (int dx = -3; dx <= 3; dx++) {
                if (dx >= -1 && dx <= 1 && dy >= -1 && dy <= 1 && dz >= -1 && dz <= 1)
                    continue;
                if (gy + axis_gap2(dx, fx) >= d2)
                    continue;
                worley_cell(sp__noise_hash3(ix + dx, iy + dy, iz + dz, seed), dx, dy, dz, fx, fy,
                            fz, &d1, &d2, &id);
            }
        }
    }
    if (f1)
        *f1 = sqrtf(d1);
    if (f2)
        *f2 = sqrtf(d2);
    if (cell_id)
        *cell_id = id;
}
