/*
 * mesh.c - the `.spm` mesh file, primitives, shading data (mesh.h;
 * docs/format-mesh.md).
 */
#define _POSIX_C_SOURCE 200809L
#include "render/mesh.h"

#include <assert.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "base/internal.h"


/* --- errors -------------------------------------------------------------- */

static sp_status fail(char **error, sp_status status, const char *path, const char *fmt, ...)
    SP__PRINTF(4, 5);
static sp_status fail(char **error, sp_status status, const char *path, const char *fmt, ...)
{
    if (error) {
        va_list ap;
        va_start(ap, fmt);
        char *what = sp__vasprintf(fmt, ap);
        va_end(ap);
        *error = what ? sp__asprintf("%s: %s", path ? path : "(null)", what) : NULL;
        free(what);
    }
    return status;
}

/* --- byte order: the file is little-endian ------------------------------- */

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
#define SP__BIG_ENDIAN 1
#else
#define SP__BIG_ENDIAN 0
#endif

static void swap32(void *data, size_t count)
{
#if SP__BIG_ENDIAN
    unsigned char *p = data;
    for (size_t i = 0; i < count; i++, p += 4) {
        unsigned char t = p[0];
        p[0] = p[3];
        p[3] = t;
        t = p[1];
        p[1] = p[2];
        p[2] = t;
    }
#else
    (void)data;
    (void)count;
#endif
}

static void swap16(void *data, size_t count)
{
#if SP__BIG_ENDIAN
    unsigned char *p = data;
    for (size_t i = 0; i < count; i++, p += 2) {
        unsigned char t = p[0];
        p[0] = p[1];
        p[1] = t;
    }
#else
    (void)data;
    (void)count;
#endif
}

static void put_u32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)v;
    p[1] = (unsigned char)(v >> 8);
    p[2] = (unsigned char)(v >> 16);
    p[3] = (unsigned char)(v >> 24);
}

/* --- sizes ----------------------------------------------------------------- */

void sp__mesh_free(sp__mesh *mesh)
{
    if (!mesh)
        return;
    free(mesh->positions);
    free(mesh->normals);
    free(mesh->uvs);
    free(mesh->colors);
    free(mesh->indices);
    free(mesh->slots);
    free(mesh->tangents);
    free(mesh->pointiness);
    free(mesh->island_random);
    memset(mesh, 0, sizeof *mesh);
}

/* Allocate the arrays of *m for its counts (positions with one float of
 * padding, zeroed).  0 on success. */
static int mesh_alloc(sp__mesh *m, int normals, int uvs, int colors)
{
    size_t v = m->vertex_count, t = m->triangle_count;
    if (v > (SIZE_MAX / sizeof(float) - 1) / 3 || t > SIZE_MAX / sizeof(uint32_t) / 3)
        return -1;
    size_t pos_bytes = (3 * v + 1) * sizeof(float);
    size_t nrm_bytes = normals ? 3 * v * sizeof(float) : 0;
    size_t uv_bytes = uvs ? 2 * v * sizeof(float) : 0;
    size_t col_bytes = colors ? 4 * v * sizeof(float) : 0;
    size_t idx_bytes = 3 * t * sizeof(uint32_t);
    size_t slot_bytes = t * sizeof(uint16_t);
    m->positions = calloc(1, pos_bytes);
    m->normals = normals ? malloc(nrm_bytes ? nrm_bytes : 1) : NULL;
    m->uvs = uvs ? malloc(uv_bytes ? uv_bytes : 1) : NULL;
    m->colors = colors ? malloc(col_bytes ? col_bytes : 1) : NULL;
    m->indices = malloc(idx_bytes ? idx_bytes : 1);
    m->slots = malloc(slot_bytes ? slot_bytes : 1);
    if (!m->positions || (normals && !m->normals) || (uvs && !m->uvs) ||
        (colors && !m->colors) || !m->indices || !m->slots) {
        sp__mesh_free(m);
        return -1;
    }
    m->bytes = pos_bytes + nrm_bytes + uv_bytes + col_bytes + idx_bytes + slot_bytes;
    return 0;
}

static void compute_bounds(sp__mesh *m)
{
    for (int k = 0; k < 3; k++) {
        m->bounds_min[k] = m->vertex_count ? INFINITY : 0.0f;
        m->bounds_max[k] = m->vertex_count ? -INFINITY : 0.0f;
    }
    for (size_t i = 0; i < m->vertex_count; i++)
        for (int k = 0; k < 3; k++) {
            float x = m->positions[3 * i + k];
            if (x < m->bounds_min[k])
                m->bounds_min[k] = x;
            if (x > m->bounds_max[k])
                m->bounds_max[k] = x;
        }
}

/* --- validation (shared by load and write) --------------------------------- */

/* Check the counts and the arrays of m; on a problem return its status with
 * the message (without the path, owned) in *why. */
static int finite3(const float *p)
{
    return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]);
}

static sp_status check_arrays(const sp__mesh *m, char **why)
{
    *why = NULL;
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        const float *p = m->positions + 3 * (size_t)i;
        if (!finite3(p)) {
            *why = sp__asprintf("vertex %" PRIu32 ": position is not finite (%g %g %g)", i,
                                (double)p[0], (double)p[1], (double)p[2]);
            return SP_ERROR_INVALID_INPUT;
        }
    }
    if (m->normals)
        for (uint32_t i = 0; i < m->vertex_count; i++) {
            const float *n = m->normals + 3 * (size_t)i;
            if (!finite3(n)) {
                *why = sp__asprintf("vertex %" PRIu32 ": normal is not finite (%g %g %g)", i,
                                    (double)n[0], (double)n[1], (double)n[2]);
                return SP_ERROR_INVALID_INPUT;
            }
        }
    if (m->uvs)
        for (uint32_t i = 0; i < m->vertex_count; i++) {
            const float *uv = m->uvs + 2 * (size_t)i;
            if (!isfinite(uv[0]) || !isfinite(uv[1])) {
                *why = sp__asprintf("vertex %" PRIu32 ": uv is not finite (%g %g)", i,
                                    (double)uv[0], (double)uv[1]);
                return SP_ERROR_INVALID_INPUT;
            }
        }
    if (m->colors)
        for (uint32_t i = 0; i < m->vertex_count; i++) {
            const float *c = m->colors + 4 * (size_t)i;
            if (!finite3(c) || !isfinite(c[3])) {
                *why = sp__asprintf("vertex %" PRIu32 ": colour is not finite (%g %g %g %g)", i,
                                    (double)c[0], (double)c[1], (double)c[2], (double)c[3]);
                return SP_ERROR_INVALID_INPUT;
            }
        }
    for (uint32_t t = 0; t < m->triangle_count; t++)
        for (int k = 0; k < 3; k++) {
            uint32_t idx = m->indices[3 * (size_t)t + k];
            if (idx >= m->vertex_count) {
                *why = sp__asprintf("triangle %" PRIu32 " refers to vertex %" PRIu32
                                    " of %" PRIu32,
                                    t, idx, m->vertex_count);
                return SP_ERROR_INVALID_INPUT;
            }
        }
    for (uint32_t t = 0; t < m->triangle_count; t++)
        if (m->slots[t] >= m->slot_count) {
            *why = sp__asprintf("triangle %" PRIu32 " uses material slot %u of %" PRIu32, t,
                                (unsigned)m->slots[t], m->slot_count);
            return SP_ERROR_INVALID_INPUT;
        }
    return SP_OK;
}

/* Normalize the vertex normals: unit within 2e-6 stays as is (so that a
 * written mesh reads back bit for bit), zero stays zero, others are scaled
 * to unit length (in double: no underflow for tiny vectors). */
static void normalize_normals(sp__mesh *m)
{
    if (!m->normals)
        return;
    for (size_t i = 0; i < m->vertex_count; i++) {
        float *n = m->normals + 3 * i;
        double x = n[0], y = n[1], z = n[2];
        double l2 = x * x + y * y + z * z;
        if (fabs(l2 - 1.0) <= 4e-6)
            continue;
        if (x == 0 && y == 0 && z == 0) {
            n[0] = n[1] = n[2] = 0.0f;
            continue;
        }
        /* Scale first so that the squares neither overflow nor underflow. */
        double s = fmax(fabs(x), fmax(fabs(y), fabs(z)));
        x /= s;
        y /= s;
        z /= s;
        double l = sqrt(x * x + y * y + z * z);
        n[0] = (float)(x / l);
        n[1] = (float)(y / l);
        n[2] = (float)(z / l);
    }
}

/* --- load ------------------------------------------------------------------ */

static int read_exact(FILE *f, void *dst, size_t bytes)
{
    return bytes == 0 || fread(dst, 1, bytes, f) == bytes;
}

sp_status sp__mesh_load(const char *path, uint32_t model_slot_count, sp__mesh *out,
                        char **error)
{
    if (error)
        *error = NULL;
    if (out)
        memset(out, 0, sizeof *out);
    if (!path || !out)
        return fail(error, SP_ERROR_INVALID_ARGUMENT, path, "sp__mesh_load: NULL argument");

    FILE *f = fopen(path, "rb");
    if (!f)
        return fail(error, SP_ERROR_IO, path, "cannot open: %s", strerror(errno));
    sp_status st = SP_OK;
    sp__mesh m = {0};
    char *why = NULL;
    sp__spm_header hd;
    st = sp__spm_read_header(f, model_slot_count, &hd, &why);
    if (st != SP_OK) {
        st = why ? fail(error, st, path, "%s", why) : SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    uint32_t flags = hd.flags;
    m.vertex_count = hd.vertex_count;
    m.triangle_count = hd.triangle_count;
    m.slot_count = hd.slot_count;
    uint64_t expected = hd.file_bytes;
    if (expected > SIZE_MAX ||
        mesh_alloc(&m, (flags & SP__MESH_FLAG_NORMALS) != 0, (flags & SP__MESH_FLAG_UVS) != 0,
                   (flags & SP__MESH_FLAG_COLORS) != 0)) {
        st = fail(error, SP_ERROR_OUT_OF_MEMORY, path, "out of memory (%" PRIu64 " bytes)",
                  expected);
        goto done;
    }
    size_t v = m.vertex_count, t = m.triangle_count;
    unsigned char pad[2] = {0, 0};
    if (!read_exact(f, m.positions, 12 * v) || (m.normals && !read_exact(f, m.normals, 12 * v)) ||
        (m.uvs && !read_exact(f, m.uvs, 8 * v)) || (m.colors && !read_exact(f, m.colors, 16 * v)) ||
        !read_exact(f, m.indices, 12 * t) ||
        !read_exact(f, m.slots, 2 * t) || !read_exact(f, pad, (t & 1) * 2)) {
        st = fail(error, SP_ERROR_IO, path, "read error (was the file changed while reading?)");
        goto done;
    }
    if (pad[0] || pad[1]) {
        st = fail(error, SP_ERROR_INVALID_INPUT, path,
                  "the 2 padding bytes after the slots are not zero");
        goto done;
    }
    swap32(m.positions, 3 * v);
    if (m.normals)
        swap32(m.normals, 3 * v);
    if (m.uvs)
        swap32(m.uvs, 2 * v);
    if (m.colors)
        swap32(m.colors, 4 * v);
    swap32(m.indices, 3 * t);
    swap16(m.slots, t);
    st = check_arrays(&m, &why);
    if (st != SP_OK) {
        st = why ? fail(error, st, path, "%s", why) : SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    normalize_normals(&m);
    compute_bounds(&m);
    *out = m;
    memset(&m, 0, sizeof m);
done:
    free(why);
    sp__mesh_free(&m);
    fclose(f);
    return st;
}

/* --- write ----------------------------------------------------------------- */

static unsigned char *put_array(unsigned char *p, const void *src, size_t bytes, int word)
{
    if (bytes) {
        memcpy(p, src, bytes);
        if (word == 4)
            swap32(p, bytes / 4);
        else
            swap16(p, bytes / 2);
    }
    return p + bytes;
}

sp_status sp__mesh_write(const char *path, const sp__mesh *mesh, char **error)
{
    if (error)
        *error = NULL;
    if (!path || !mesh)
        return fail(error, SP_ERROR_INVALID_ARGUMENT, path, "sp__mesh_write: NULL argument");
    char *why = NULL;
    sp_status st = sp__spm_check_counts(mesh->vertex_count, mesh->triangle_count, mesh->slot_count, &why);
    if (st == SP_OK && (!mesh->positions || !mesh->indices || !mesh->slots))
        why = sp__strdup("the mesh has no positions, indices or slots");
    else if (st == SP_OK)
        st = check_arrays(mesh, &why);
    if (st != SP_OK || why) {
        sp_status r = why ? fail(error, SP_ERROR_INVALID_ARGUMENT, path, "cannot write: %s", why)
                          : SP_ERROR_OUT_OF_MEMORY;
        free(why);
        return r;
    }
    uint32_t flags = (mesh->normals ? SP__MESH_FLAG_NORMALS : 0) |
                     (mesh->uvs ? SP__MESH_FLAG_UVS : 0) |
                     (mesh->colors ? SP__MESH_FLAG_COLORS : 0);
    uint64_t total = sp__spm_file_bytes(flags, mesh->vertex_count, mesh->triangle_count);
    if (total > SIZE_MAX)
        return fail(error, SP_ERROR_OUT_OF_MEMORY, path, "out of memory (%" PRIu64 " bytes)",
                    total);
    unsigned char *buf = calloc(1, (size_t)total);
    if (!buf)
        return fail(error, SP_ERROR_OUT_OF_MEMORY, path, "out of memory (%" PRIu64 " bytes)",
                    total);
    size_t v = mesh->vertex_count, t = mesh->triangle_count;
    memcpy(buf, SP__MESH_MAGIC, 8);
    put_u32(buf + 8, SP__MESH_VERSION);
    put_u32(buf + 12, flags);
    put_u32(buf + 16, mesh->vertex_count);
    put_u32(buf + 20, mesh->triangle_count);
    put_u32(buf + 24, mesh->slot_count);
    unsigned char *p = buf + SP__MESH_HEADER_BYTES;
    p = put_array(p, mesh->positions, 12 * v, 4);
    if (mesh->normals)
        p = put_array(p, mesh->normals, 12 * v, 4);
    if (mesh->uvs)
        p = put_array(p, mesh->uvs, 8 * v, 4);
    if (mesh->colors)
        p = put_array(p, mesh->colors, 16 * v, 4);
    p = put_array(p, mesh->indices, 12 * t, 4);
    p = put_array(p, mesh->slots, 2 * t, 2);
    assert((uint64_t)(p - buf) + (t & 1) * 2 == total);
    st = sp__write_file_atomic(path, (const char *)buf, (size_t)total);
    free(buf);
    if (st == SP_ERROR_OUT_OF_MEMORY)
        return fail(error, st, path, "out of memory");
    if (st != SP_OK)
        return fail(error, SP_ERROR_IO, path, "cannot write: %s", strerror(errno));
    return SP_OK;
}

/* --- primitives ------------------------------------------------------------ */

/* The point k/n of the way around the unit circle (n divisible by 4,
 * 0 <= k <= n), computed in the first quadrant and rotated exactly, so that
 * quarter turns are exact (1, 0...) and the circle is exactly symmetric. */
static void circle_point(uint32_t k, uint32_t n, double *c, double *s)
{
    uint32_t q4 = n / 4;
    uint32_t quadrant = (k / q4) % 4, r = k % q4;
    double a = 2.0 * SP__PI_D * (double)r / (double)n;
    double x = cos(a), y = sin(a);
    switch (quadrant) {
    case 0: *c = x; *s = y; break;
    case 1: *c = -y; *s = x; break;
    case 2: *c = -x; *s = -y; break;
    default: *c = y; *s = -x; break;
    }
}

typedef struct builder {
    sp__mesh *m;
    uint32_t nv, nt;
} builder;

static uint32_t add_vertex(builder *b, double x, double y, double z, double nx, double ny,
                           double nz, double u, double v)
{
    uint32_t i = b->nv++;
    assert(i < b->m->vertex_count);
    float *p = b->m->positions + 3 * (size_t)i, *n = b->m->normals + 3 * (size_t)i,
          *uv = b->m->uvs + 2 * (size_t)i;
    p[0] = (float)x;
    p[1] = (float)y;
    p[2] = (float)z;
    double l = sqrt(nx * nx + ny * ny + nz * nz);
    n[0] = (float)(nx / l);
    n[1] = (float)(ny / l);
    n[2] = (float)(nz / l);
    uv[0] = (float)u;
    uv[1] = (float)v;
    return i;
}

static void add_triangle(builder *b, uint32_t a, uint32_t c, uint32_t d)
{
    uint32_t i = b->nt++;
    assert(i < b->m->triangle_count);
    b->m->indices[3 * (size_t)i] = a;
    b->m->indices[3 * (size_t)i + 1] = c;
    b->m->indices[3 * (size_t)i + 2] = d;
    b->m->slots[i] = 0;
}

/* One square face: centre n*h, u axis U, v axis V (U x V = n); uv (0,0) at
 * centre - h U - h V.  Two triangles, diagonal from uv (0,0) to (1,1). */
static void add_square(builder *b, const double n[3], const double U[3], const double V[3],
                       double h, double z_offset)
{
    uint32_t idx[4];
    static const int corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    for (int k = 0; k < 4; k++) {
        double su = corner[k][0] ? h : -h, sv = corner[k][1] ? h : -h;
        double p[3];
        for (int a = 0; a < 3; a++)
            p[a] = n[a] * z_offset + U[a] * su + V[a] * sv;
        idx[k] = add_vertex(b, p[0], p[1], p[2], n[0], n[1], n[2], corner[k][0], corner[k][1]);
    }
    add_triangle(b, idx[0], idx[1], idx[2]);
    add_triangle(b, idx[0], idx[2], idx[3]);
}

static void build_plane(builder *b, double h)
{
    static const double n[3] = {0, 0, 1}, U[3] = {1, 0, 0}, V[3] = {0, 1, 0};
    add_square(b, n, U, V, h, 0.0);
}

static void build_cube(builder *b, double h)
{
    /* normal, u axis, v axis per face: seen from outside u goes right and v
     * up; sides have v along +z, the top has u = +x, v = +y, the bottom
     * u = +x, v = -y. */
    static const double faces[6][3][3] = {
        {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},    /* +x */
        {{-1, 0, 0}, {0, -1, 0}, {0, 0, 1}},  /* -x */
        {{0, 1, 0}, {-1, 0, 0}, {0, 0, 1}},   /* +y */
        {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},   /* -y */
        {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},    /* +z */
        {{0, 0, -1}, {1, 0, 0}, {0, -1, 0}},  /* -z */
    };
    for (int f = 0; f < 6; f++)
        add_square(b, faces[f][0], faces[f][1], faces[f][2], h, h);
}

static void build_sphere(builder *b, double r)
{
    const uint32_t ns = SP__SPHERE_SEGMENTS, nr = SP__SPHERE_RINGS;
    /* Ring i (0 < i < nr) at polar angle pi i / nr from the south pole;
     * ns + 1 vertices per ring (the seam u = 0 / u = 1 is duplicated). */
    uint32_t first_ring = b->nv;
    for (uint32_t i = 1; i < nr; i++) {
        double ct, st; /* cos and sin of the polar angle */
        circle_point(i, 2 * nr, &ct, &st);
        for (uint32_t j = 0; j <= ns; j++) {
            double c, s;
            circle_point(j, ns, &c, &s);
            double nx = st * c, ny = st * s, nz = -ct;
            add_vertex(b, r * nx, r * ny, r * nz, nx, ny, nz, (double)j / ns, (double)i / nr);
        }
    }
#define RING(i, j) (first_ring + ((i) - 1) * (ns + 1) + (j))
    for (uint32_t i = 1; i + 1 < nr; i++)
        for (uint32_t j = 0; j < ns; j++) {
            uint32_t a = RING(i, j), c = RING(i, j + 1), d = RING(i + 1, j + 1), e = RING(i + 1, j);
            add_triangle(b, a, c, d);
            add_triangle(b, a, d, e);
        }
    /* Poles: one vertex per segment, at u = (j + 0.5) / ns. */
    for (uint32_t j = 0; j < ns; j++) {
        uint32_t south = add_vertex(b, 0, 0, -r, 0, 0, -1, (j + 0.5) / ns, 0.0);
        add_triangle(b, south, RING(1, j + 1), RING(1, j));
    }
    for (uint32_t j = 0; j < ns; j++) {
        uint32_t north = add_vertex(b, 0, 0, r, 0, 0, 1, (j + 0.5) / ns, 1.0);
        add_triangle(b, RING(nr - 1, j), RING(nr - 1, j + 1), north);
    }
#undef RING
}

static void build_cylinder(builder *b, double h)
{
    const uint32_t ns = SP__CYLINDER_SEGMENTS;
    double r = h;
    /* Side: two rings of ns + 1 vertices (seam duplicated), smooth normals. */
    uint32_t side = b->nv;
    for (uint32_t j = 0; j <= ns; j++) {
        double c, s;
        circle_point(j, ns, &c, &s);
        add_vertex(b, r * c, r * s, -h, c, s, 0, (double)j / ns, 0.0);
        add_vertex(b, r * c, r * s, h, c, s, 0, (double)j / ns, 1.0);
    }
    for (uint32_t j = 0; j < ns; j++) {
        uint32_t a = side + 2 * j, c = side + 2 * (j + 1), d = c + 1, e = a + 1;
        add_triangle(b, a, c, d);
        add_triangle(b, a, d, e);
    }
    /* Caps: fans around a centre vertex, flat normals, planar UVs. */
    for (int top = 1; top >= 0; top--) {
        double z = top ? h : -h, nz = top ? 1 : -1;
        uint32_t centre = add_vertex(b, 0, 0, z, 0, 0, nz, 0.5, 0.5);
        uint32_t ring = b->nv;
        for (uint32_t j = 0; j < ns; j++) {
            double c, s;
            circle_point(j, ns, &c, &s);
            double v = top ? 0.5 + 0.5 * s : 0.5 - 0.5 * s;
            add_vertex(b, r * c, r * s, z, 0, 0, nz, 0.5 + 0.5 * c, v);
        }
        for (uint32_t j = 0; j < ns; j++) {
            uint32_t a = ring + j, c = ring + (j + 1) % ns;
            if (top)
                add_triangle(b, centre, a, c);
            else
                add_triangle(b, centre, c, a);
        }
    }
}

sp_status sp__mesh_primitive(sp_primitive shape, float size, sp__mesh *out)
{
    if (!out)
        return SP_ERROR_INVALID_ARGUMENT;
    memset(out, 0, sizeof *out);
    if (!(size > 0.0f) || !isfinite(size))
        return SP_ERROR_INVALID_ARGUMENT;
    sp__mesh m = {0};
    const uint32_t ss = SP__SPHERE_SEGMENTS, sr = SP__SPHERE_RINGS, cs = SP__CYLINDER_SEGMENTS;
    switch (shape) {
    case SP_PRIMITIVE_PLANE: m.vertex_count = 4; m.triangle_count = 2; break;
    case SP_PRIMITIVE_CUBE: m.vertex_count = 24; m.triangle_count = 12; break;
    case SP_PRIMITIVE_SPHERE:
        m.vertex_count = (sr - 1) * (ss + 1) + 2 * ss;
        m.triangle_count = 2 * ss * (sr - 1);
        break;
    case SP_PRIMITIVE_CYLINDER:
        m.vertex_count = 2 * (cs + 1) + 2 * (cs + 1);
        m.triangle_count = 4 * cs;
        break;
    default: return SP_ERROR_INVALID_ARGUMENT;
    }
    m.slot_count = 1;
    if (mesh_alloc(&m, 1, 1, 0))
        return SP_ERROR_OUT_OF_MEMORY;
    builder b = {&m, 0, 0};
    double h = 0.5 * (double)size;
    switch (shape) {
    case SP_PRIMITIVE_PLANE: build_plane(&b, h); break;
    case SP_PRIMITIVE_CUBE: build_cube(&b, h); break;
    case SP_PRIMITIVE_SPHERE: build_sphere(&b, h); break;
    default: build_cylinder(&b, h); break;
    }
    assert(b.nv == m.vertex_count && b.nt == m.triangle_count);
    compute_bounds(&m);
    *out = m;
    return SP_OK;
}

/* --- shading data ---------------------------------------------------------- */

static sp__v3 load3(const float *a, uint32_t i)
{
    return sp__v3_make(a[3 * (size_t)i], a[3 * (size_t)i + 1], a[3 * (size_t)i + 2]);
}

static int is_zero3(sp__v3 a)
{
    return a.x == 0.0f && a.y == 0.0f && a.z == 0.0f;
}

void sp__mesh_surface(const sp__mesh *mesh, uint32_t prim, float u, float v, sp__surface *out)
{
    assert(prim < mesh->triangle_count);
    const uint32_t *tri = mesh->indices + 3 * (size_t)prim;
    uint32_t i0 = tri[0], i1 = tri[1], i2 = tri[2];
    float w = 1.0f - u - v;
    sp__v3 p0 = load3(mesh->positions, i0), p1 = load3(mesh->positions, i1),
           p2 = load3(mesh->positions, i2);
    out->p = sp__v3_add(sp__v3_add(sp__v3_scale(p0, w), sp__v3_scale(p1, u)), sp__v3_scale(p2, v));
    sp__v3 e1 = sp__v3_sub(p1, p0), e2 = sp__v3_sub(p2, p0);
    sp__v3 ng = sp__v3_cross(e1, e2);
    float lng = sp__v3_length(ng);
    if (lng > 0.0f && isfinite(lng))
        ng = sp__v3_scale(ng, 1.0f / lng);
    else
        ng = sp__v3_make(0.0f, 0.0f, 1.0f);
    out->ng = ng;
    out->slot = mesh->slots[prim];

    out->n = ng;
    if (mesh->normals) {
        sp__v3 n0 = load3(mesh->normals, i0), n1 = load3(mesh->normals, i1),
               n2 = load3(mesh->normals, i2);
        if (!is_zero3(n0) && !is_zero3(n1) && !is_zero3(n2)) {
            sp__v3 n = sp__v3_add(sp__v3_add(sp__v3_scale(n0, w), sp__v3_scale(n1, u)),
                                  sp__v3_scale(n2, v));
            float l = sp__v3_length(n);
            if (l > 1e-12f)
                out->n = sp__v3_scale(n, 1.0f / l);
        }
    }

    if (mesh->colors) {
        const float *c0 = mesh->colors + 4 * (size_t)i0, *c1 = mesh->colors + 4 * (size_t)i1,
                    *c2 = mesh->colors + 4 * (size_t)i2;
        for (int k = 0; k < 4; k++)
            out->color[k] = w * c0[k] + u * c1[k] + v * c2[k];
    } else {
        out->color[0] = out->color[1] = out->color[2] = out->color[3] = 0.0f;
    }

    int have_tangents = 0;
    if (mesh->uvs) {
        const float *t0 = mesh->uvs + 2 * (size_t)i0, *t1 = mesh->uvs + 2 * (size_t)i1,
                    *t2 = mesh->uvs + 2 * (size_t)i2;
        out->uv[0] = w * t0[0] + u * t1[0] + v * t2[0];
        out->uv[1] = w * t0[1] + u * t1[1] + v * t2[1];
        float du1 = t1[0] - t0[0], dv1 = t1[1] - t0[1];
        float du2 = t2[0] - t0[0], dv2 = t2[1] - t0[1];
        float det = du1 * dv2 - dv1 * du2;
        if (det != 0.0f && isfinite(det)) {
            float inv = 1.0f / det;
            /* [e1; e2] = [du1 dv1; du2 dv2] [dpdu; dpdv] */
            sp__v3 dpdu =
                sp__v3_scale(sp__v3_sub(sp__v3_scale(e1, dv2), sp__v3_scale(e2, dv1)), inv);
            sp__v3 dpdv =
                sp__v3_scale(sp__v3_sub(sp__v3_scale(e2, du1), sp__v3_scale(e1, du2)), inv);
            sp__v3 c = sp__v3_cross(dpdu, dpdv);
            float lc = sp__v3_length(c);
            if (lc > 0.0f && isfinite(lc) && isfinite(sp__v3_length(dpdu)) &&
                isfinite(sp__v3_length(dpdv))) {
                out->dpdu = dpdu;
                out->dpdv = dpdv;
                have_tangents = 1;
            }
        }
    } else {
        out->uv[0] = out->uv[1] = 0.0f;
    }
    if (!have_tangents) {
        sp__frame f = sp__frame_from_normal(ng);
        out->dpdu = f.t;
        out->dpdv = f.b;
    }
}

/* Whether the 3x3 part of t is a rotation times a uniform scale (columns
 * orthogonal and of equal length, to float rounding). */
static int is_similarity(const sp__xform *t)
{
    const float *m = t->m;
    sp__v3 a = sp__v3_make(m[0], m[4], m[8]), b = sp__v3_make(m[1], m[5], m[9]),
           c = sp__v3_make(m[2], m[6], m[10]);
    float la = sp__v3_dot(a, a), lb = sp__v3_dot(b, b), lc = sp__v3_dot(c, c);
    float tol = 1e-6f * (la + lb + lc);
    return fabsf(la - lb) <= tol && fabsf(la - lc) <= tol && fabsf(sp__v3_dot(a, b)) <= tol &&
           fabsf(sp__v3_dot(a, c)) <= tol && fabsf(sp__v3_dot(b, c)) <= tol;
}

sp__v3 sp__mesh_normal_world(const sp__mesh *mesh, uint32_t prim, float u, float v,
                             const sp__surface *s, const sp__xform *to_object)
{
    sp__v3 flat = sp__v3_normalize(sp__xform_normal(to_object, s->n));
    if (!mesh->normals || is_similarity(to_object))
        return flat;
    const uint32_t *tri = mesh->indices + 3 * (size_t)prim;
    sp__v3 n[3];
    for (int k = 0; k < 3; k++) {
        n[k] = load3(mesh->normals, tri[k]);
        if (is_zero3(n[k]))
            return flat;
        n[k] = sp__v3_normalize(sp__xform_normal(to_object, n[k]));
    }
    float w = 1.0f - u - v;
    sp__v3 r = sp__v3_add(sp__v3_add(sp__v3_scale(n[0], w), sp__v3_scale(n[1], u)),
                          sp__v3_scale(n[2], v));
    float l = sp__v3_length(r);
    return l > 1e-12f && isfinite(l) ? sp__v3_scale(r, 1.0f / l) : flat;
}

/* --- tangents (MikkTSpace) ---------------------------------------------- */

/* A corner's welding key: its position, normal and UV (-0 made +0) and the
 * orientation of its UV triangle.  Corners weld when the 8 floats are the
 * same bytes and the orientation is the same. */
typedef struct corner_key {
    float k[8];      /* position, normal, uv */
    uint32_t orient; /* 1: the UV triangle is counter-clockwise */
} corner_key;

static uint64_t corner_hash(const corner_key *key)
{
    uint64_t w[4];
    memcpy(w, key->k, sizeof w);
    uint64_t h = 0x9e3779b97f4a7c15u ^ key->orient;
    for (int i = 0; i < 4; i++) {
        h ^= w[i];
        h *= 0xff51afd7ed558ccdu;
        h ^= h >> 32;
    }
    h *= 0xc4ceb9fe1a85ec53u;
    return h ^ (h >> 29);
}

static int same_key(const corner_key *a, const corner_key *b)
{
    return a->orient == b->orient && memcmp(a->k, b->k, sizeof a->k) == 0;
}

/* The corners' groups: the distinct keys in the order of their first corner,
 * each with the sum of its corners' contributions, found through an open
 * addressing table of group numbers (UINT32_MAX: empty). */
typedef struct tan_groups {
    corner_key *key;
    sp__v3 *sum;
    uint32_t count, cap;
    uint32_t *table;
    size_t mask;
} tan_groups;

static int groups_rehash(tan_groups *g, size_t slots)
{
    uint32_t *t = malloc(slots * sizeof *t);
    if (!t)
        return -1;
    memset(t, 0xff, slots * sizeof *t);
    for (uint32_t i = 0; i < g->count; i++) {
        size_t s = (size_t)corner_hash(&g->key[i]) & (slots - 1);
        while (t[s] != UINT32_MAX)
            s = (s + 1) & (slots - 1);
        t[s] = i;
    }
    free(g->table);
    g->table = t;
    g->mask = slots - 1;
    return 0;
}

/* The group of key, added (with a zero sum) when new; UINT32_MAX when out
 * of memory.  At most `limit` groups (the corner count) are ever made. */
static uint32_t groups_find(tan_groups *g, const corner_key *key, uint32_t limit)
{
    size_t s = (size_t)corner_hash(key) & g->mask;
    for (; g->table[s] != UINT32_MAX; s = (s + 1) & g->mask)
        if (same_key(&g->key[g->table[s]], key))
            return g->table[s];
    if (g->count == g->cap) {
        uint32_t cap = g->cap > limit / 2 ? limit : 2 * g->cap;
        corner_key *k = realloc(g->key, (size_t)cap * sizeof *k);
        if (!k)
            return UINT32_MAX;
        g->key = k;
        sp__v3 *sum = realloc(g->sum, (size_t)cap * sizeof *sum);
        if (!sum)
            return UINT32_MAX;
        g->sum = sum;
        g->cap = cap;
    }
    uint32_t i = g->count++;
    g->key[i] = *key;
    g->sum[i] = sp__v3_make(0, 0, 0);
    g->table[s] = i;
    /* load at most 1/2 */
    if (2 * (size_t)g->count > g->mask + 1 && groups_rehash(g, 2 * (g->mask + 1)) != 0)
        return UINT32_MAX;
    return i;
}

static sp__v3 project_unit(sp__v3 v, sp__v3 n)
{
    return sp__v3_normalize(sp__v3_sub(v, sp__v3_scale(n, sp__v3_dot(n, v))));
}

/* One pass over the corners in order: each corner's contribution is added
 * to its group's sum as it comes, so every sum adds its corners in
 * increasing corner order.  The corners of a smooth triangle take their
 * key from their vertex alone, so a vertex's group is remembered per
 * orientation (vgroup) and looked up in the table once. */
sp_status sp__mesh_tangents(sp__mesh *mesh)
{
    free(mesh->tangents);
    mesh->tangents = NULL;
    if (!mesh->uvs || mesh->triangle_count == 0)
        return SP_OK;
    size_t nc = 3 * (size_t)mesh->triangle_count;
    uint32_t limit = nc > UINT32_MAX - 1 ? UINT32_MAX - 1 : (uint32_t)nc;
    float *tan = malloc(4 * nc * sizeof(float));
    uint32_t *cgroup = malloc(nc * sizeof *cgroup);
    uint32_t *vgroup = malloc(2 * (size_t)mesh->vertex_count * sizeof *vgroup);
    tan_groups g;
    memset(&g, 0, sizeof g);
    size_t guess = (size_t)mesh->vertex_count + 16;
    g.cap = guess < limit ? (uint32_t)guess : limit;
    g.key = malloc((size_t)g.cap * sizeof *g.key);
    g.sum = malloc((size_t)g.cap * sizeof *g.sum);
    size_t slots = 16;
    while (slots < 2 * (size_t)g.cap)
        slots *= 2;
    sp_status st = SP_ERROR_OUT_OF_MEMORY;
    if (!tan || !cgroup || !vgroup || !g.key || !g.sum || groups_rehash(&g, slots) != 0)
        goto done;
    memset(vgroup, 0xff, 2 * (size_t)mesh->vertex_count * sizeof *vgroup);
    for (uint32_t t = 0; t < mesh->triangle_count; t++) {
        const uint32_t *tri = mesh->indices + 3 * (size_t)t;
        sp__v3 p[3], n[3];
        const float *uv[3];
        for (int j = 0; j < 3; j++) {
            p[j] = load3(mesh->positions, tri[j]);
            uv[j] = mesh->uvs + 2 * (size_t)tri[j];
        }
        sp__v3 d1 = sp__v3_sub(p[1], p[0]), d2 = sp__v3_sub(p[2], p[0]);
        sp__v3 ng = sp__v3_normalize(sp__v3_cross(d1, d2));
        int smooth = mesh->normals != NULL;
        for (int j = 0; j < 3 && smooth; j++)
            smooth = !is_zero3(load3(mesh->normals, tri[j]));
        for (int j = 0; j < 3; j++)
            n[j] = smooth ? load3(mesh->normals, tri[j]) : ng;
        float t21x = uv[1][0] - uv[0][0], t21y = uv[1][1] - uv[0][1];
        float t31x = uv[2][0] - uv[0][0], t31y = uv[2][1] - uv[0][1];
        float area = t21x * t31y - t21y * t31x;
        uint32_t orient = area > 0;
        sp__v3 os = sp__v3_sub(sp__v3_scale(d1, t31y), sp__v3_scale(d2, t21y));
        float los = sp__v3_length(os);
        int ok = area != 0 && los > 0 && isfinite(los);
        if (ok)
            os = sp__v3_scale(os, (orient ? 1.0f : -1.0f) / los);
        for (int j = 0; j < 3; j++) {
            size_t c = 3 * (size_t)t + j;
            uint32_t *vg = smooth ? &vgroup[2 * (size_t)tri[j] + orient] : NULL;
            uint32_t gi = vg ? *vg : UINT32_MAX;
            if (gi == UINT32_MAX) {
                corner_key k;
                k.k[0] = p[j].x, k.k[1] = p[j].y, k.k[2] = p[j].z;
                k.k[3] = n[j].x, k.k[4] = n[j].y, k.k[5] = n[j].z;
                k.k[6] = uv[j][0], k.k[7] = uv[j][1];
                for (int q = 0; q < 8; q++)
                    if (k.k[q] == 0.0f)
                        k.k[q] = 0.0f; /* -0 and +0 weld */
                k.orient = orient;
                if ((gi = groups_find(&g, &k, limit)) == UINT32_MAX)
                    goto done;
                if (vg)
                    *vg = gi;
            }
            cgroup[c] = gi;
            sp__v3 contrib = sp__v3_make(0, 0, 0);
            if (ok) {
                sp__v3 v1 = project_unit(sp__v3_sub(p[(j + 2) % 3], p[j]), n[j]);
                sp__v3 v2 = project_unit(sp__v3_sub(p[(j + 1) % 3], p[j]), n[j]);
                float cs = sp__v3_dot(v1, v2);
                cs = cs > 1.0f ? 1.0f : cs < -1.0f ? -1.0f : cs;
                contrib = sp__v3_scale(project_unit(os, n[j]), acosf(cs));
            }
            g.sum[gi] = sp__v3_add(g.sum[gi], contrib);
        }
    }
    for (uint32_t i = 0; i < g.count; i++)
        g.sum[i] = sp__v3_normalize(g.sum[i]);
    for (size_t c = 0; c < nc; c++) {
        uint32_t gi = cgroup[c];
        float *o = tan + 4 * c;
        o[0] = g.sum[gi].x, o[1] = g.sum[gi].y, o[2] = g.sum[gi].z;
        o[3] = g.key[gi].orient ? 1.0f : -1.0f;
    }
    mesh->tangents = tan;
    mesh->bytes += 4 * nc * sizeof(float);
    tan = NULL;
    st = SP_OK;
done:
    free(tan);
    free(cgroup);
    free(vgroup);
    free(g.key);
    free(g.sum);
    free(g.table);
    return st;
}

sp__v3 sp__mesh_tangent_at(const sp__mesh *mesh, uint32_t prim, float u, float v, float *sign,
                           sp__v3 *normal)
{
    const uint32_t *tri = mesh->indices + 3 * (size_t)prim;
    float w = 1.0f - u - v;
    sp__v3 n[3];
    int smooth = mesh->normals != NULL;
    for (int j = 0; j < 3 && smooth; j++)
        smooth = !is_zero3(n[j] = load3(mesh->normals, tri[j]));
    if (smooth) {
        *normal = sp__v3_add(sp__v3_add(sp__v3_scale(n[0], w), sp__v3_scale(n[1], u)),
                             sp__v3_scale(n[2], v));
    } else {
        sp__v3 p0 = load3(mesh->positions, tri[0]);
        *normal = sp__v3_normalize(sp__v3_cross(sp__v3_sub(load3(mesh->positions, tri[1]), p0),
                                                sp__v3_sub(load3(mesh->positions, tri[2]), p0)));
    }
    if (!mesh->tangents) {
        *sign = 1.0f;
        return sp__v3_make(0, 0, 0);
    }
    const float *t = mesh->tangents + 12 * (size_t)prim;
    *sign = w * t[3] + u * t[7] + v * t[11];
    return sp__v3_make(w * t[0] + u * t[4] + v * t[8], w * t[1] + u * t[5] + v * t[9],
                       w * t[2] + u * t[6] + v * t[10]);
}
