/* test_mesh.c - the `.spm` mesh file, the primitives and the shading data
 * (mesh.h, docs/format-mesh.md).  The fixtures tests/fixtures/meshes (wedge.spm, flat.spm)
 * were written by scripts/obj_to_spm.py (an independent Python writer of the
 * format) from wedge.obj. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "render/mesh.h"
#include "testutil.h"

#define PI_D 3.14159265358979323846

/* --- helpers ------------------------------------------------------------- */

static char *join(const char *dir, const char *name)
{
    char *p = sp__path_join(dir, name);
    assert_non_null(p);
    return p;
}

static void write_bytes(const char *path, const unsigned char *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    if (len)
        assert_int_equal(fwrite(data, 1, len, f), len);
    assert_int_equal(fclose(f), 0);
}

static unsigned char *read_bytes(const char *path, size_t *len)
{
    unsigned char *d = (unsigned char *)tu_read(path, len);
    assert_non_null(d);
    return d;
}

static void set_u32(unsigned char *p, size_t off, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        p[off + k] = (unsigned char)(v >> (8 * k));
}

static void set_f32(unsigned char *p, size_t off, float f)
{
    uint32_t v;
    memcpy(&v, &f, 4);
    set_u32(p, off, v);
}

/* Load path; the status must be `want` and the message exactly
 * "PATH: message". */
static void expect_load_error(const char *path, uint32_t model_slots, sp_status want,
                              const char *message)
{
    sp__mesh m;
    char *err = NULL;
    sp_status st = sp__mesh_load(path, model_slots, &m, &err);
    char *expected = sp__asprintf("%s: %s", path, message);
    assert_non_null(expected);
    if (st != want || !err || strcmp(err, expected) != 0)
        fprintf(stderr, "status %s (want %s)\n  message: %s\n  wanted:  %s\n",
                sp_status_string(st), sp_status_string(want), err ? err : "(none)", expected);
    assert_int_equal(st, want);
    assert_non_null(err);
    assert_string_equal(err, expected);
    assert_null(m.positions);
    assert_int_equal(m.vertex_count, 0);
    free(expected);
    free(err);
}

static sp__v3 vert(const sp__mesh *m, uint32_t i)
{
    return sp__v3_make(m->positions[3 * i], m->positions[3 * i + 1], m->positions[3 * i + 2]);
}

static sp__v3 normal(const sp__mesh *m, uint32_t i)
{
    return sp__v3_make(m->normals[3 * i], m->normals[3 * i + 1], m->normals[3 * i + 2]);
}

static double signed_volume(const sp__mesh *m)
{
    double vol = 0;
    for (uint32_t t = 0; t < m->triangle_count; t++) {
        sp__v3 a = vert(m, m->indices[3 * t]), b = vert(m, m->indices[3 * t + 1]),
               c = vert(m, m->indices[3 * t + 2]);
        double cx = (double)b.y * c.z - (double)b.z * c.y;
        double cy = (double)b.z * c.x - (double)b.x * c.z;
        double cz = (double)b.x * c.y - (double)b.y * c.x;
        vol += (a.x * cx + a.y * cy + a.z * cz) / 6.0;
    }
    return vol;
}

static void assert_near(double got, double want, double tol)
{
    if (fabs(got - want) > tol)
        fprintf(stderr, "got %.9g, want %.9g (tolerance %g)\n", got, want, tol);
    assert_true(fabs(got - want) <= tol);
}

static void assert_v3_near(sp__v3 a, sp__v3 b, double tol)
{
    assert_near(a.x, b.x, tol);
    assert_near(a.y, b.y, tol);
    assert_near(a.z, b.z, tol);
}

/* Checks shared by every primitive. */
static void check_primitive_common(const sp__mesh *m, uint32_t v, uint32_t t)
{
    assert_int_equal(m->vertex_count, v);
    assert_int_equal(m->triangle_count, t);
    assert_int_equal(m->slot_count, 1);
    assert_non_null(m->normals);
    assert_non_null(m->uvs);
    assert_true(m->bytes >= (size_t)v * 32 + (size_t)t * 14);
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t i = 0; i < v; i++) {
        assert_near(sp__v3_length(normal(m, i)), 1.0, 1e-6);
        assert_true(m->uvs[2 * i] >= 0.0f && m->uvs[2 * i] <= 1.0f);
        assert_true(m->uvs[2 * i + 1] >= 0.0f && m->uvs[2 * i + 1] <= 1.0f);
        for (int k = 0; k < 3; k++) {
            lo[k] = fminf(lo[k], m->positions[3 * i + k]);
            hi[k] = fmaxf(hi[k], m->positions[3 * i + k]);
        }
    }
    for (int k = 0; k < 3; k++) {
        assert_true(lo[k] == m->bounds_min[k]);
        assert_true(hi[k] == m->bounds_max[k]);
    }
    for (uint32_t i = 0; i < t; i++) {
        assert_int_equal(m->slots[i], 0);
        for (int k = 0; k < 3; k++)
            assert_true(m->indices[3 * i + k] < v);
        /* Non-degenerate, and the tangent frame is right-handed seen from the
         * front: textures are not mirrored. */
        sp__surface s;
        sp__mesh_surface(m, i, 1.0f / 3, 1.0f / 3, &s);
        sp__v3 a = vert(m, m->indices[3 * i]), b = vert(m, m->indices[3 * i + 1]),
               c = vert(m, m->indices[3 * i + 2]);
        assert_true(sp__v3_length(sp__v3_cross(sp__v3_sub(b, a), sp__v3_sub(c, a))) > 0.0f);
        assert_true(sp__v3_dot(sp__v3_cross(s.dpdu, s.dpdv), s.ng) > 0.0f);
        /* The shading normal is on the front side of the face. */
        assert_true(sp__v3_dot(s.n, s.ng) > 0.9f);
    }
}

static void assert_bounds(const sp__mesh *m, float x, float y, float zlo, float zhi)
{
    assert_true(m->bounds_min[0] == -x && m->bounds_max[0] == x);
    assert_true(m->bounds_min[1] == -y && m->bounds_max[1] == y);
    assert_true(m->bounds_min[2] == zlo && m->bounds_max[2] == zhi);
}

/* Every triangle of a closed primitive centred at the origin faces away
 * from the centre. */
static void check_outward(const sp__mesh *m)
{
    for (uint32_t i = 0; i < m->triangle_count; i++) {
        sp__surface s;
        sp__mesh_surface(m, i, 1.0f / 3, 1.0f / 3, &s);
        assert_true(sp__v3_dot(s.ng, s.p) > 0.0f);
    }
}

static double wrap_angle_u(double x, double y)
{
    double a = atan2(y, x) / (2 * PI_D);
    return a < 0 ? a + 1 : a;
}

/* --- primitives ------------------------------------------------------------ */

static const float SIZE = 0.6f;

static void test_plane(void **state)
{
    (void)state;
    sp__mesh m;
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_PLANE, SIZE, &m), SP_OK);
    check_primitive_common(&m, 4, 2);
    float h = SIZE * 0.5f;
    assert_bounds(&m, h, h, 0.0f, 0.0f);
    for (uint32_t i = 0; i < 4; i++) {
        sp__v3 p = vert(&m, i);
        assert_true(p.z == 0.0f);
        assert_true(fabsf(p.x) == h && fabsf(p.y) == h);
        assert_v3_near(normal(&m, i), sp__v3_make(0, 0, 1), 0);
        /* uv (0,0) at (-h,-h), (1,1) at (h,h) */
        assert_true(m.uvs[2 * i] == (p.x > 0 ? 1.0f : 0.0f));
        assert_true(m.uvs[2 * i + 1] == (p.y > 0 ? 1.0f : 0.0f));
    }
    double area = 0;
    for (uint32_t t = 0; t < 2; t++) {
        sp__surface s;
        sp__mesh_surface(&m, t, 0.2f, 0.3f, &s);
        assert_v3_near(s.ng, sp__v3_make(0, 0, 1), 0);
        assert_v3_near(s.n, sp__v3_make(0, 0, 1), 0);
        assert_v3_near(s.dpdu, sp__v3_make(SIZE, 0, 0), 1e-6);
        assert_v3_near(s.dpdv, sp__v3_make(0, SIZE, 0), 1e-6);
        assert_near(s.uv[0], s.p.x / SIZE + 0.5, 1e-6);
        assert_near(s.uv[1], s.p.y / SIZE + 0.5, 1e-6);
        sp__v3 a = vert(&m, m.indices[3 * t]), b = vert(&m, m.indices[3 * t + 1]),
               c = vert(&m, m.indices[3 * t + 2]);
        area += 0.5 * sp__v3_cross(sp__v3_sub(b, a), sp__v3_sub(c, a)).z;
    }
    assert_near(area, (double)SIZE * SIZE, 1e-6);
    sp__mesh_free(&m);
    assert_null(m.positions);
}

static void test_cube(void **state)
{
    (void)state;
    sp__mesh m;
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_CUBE, SIZE, &m), SP_OK);
    check_primitive_common(&m, 24, 12);
    float h = SIZE * 0.5f;
    assert_bounds(&m, h, h, -h, h);
    assert_near(signed_volume(&m), (double)SIZE * SIZE * SIZE, 1e-6);
    check_outward(&m);
    /* The documented face axes: normal, u axis, v axis. */
    static const float faces[6][3][3] = {
        {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},   {{-1, 0, 0}, {0, -1, 0}, {0, 0, 1}},
        {{0, 1, 0}, {-1, 0, 0}, {0, 0, 1}},  {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
        {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},   {{0, 0, -1}, {1, 0, 0}, {0, -1, 0}},
    };
    int seen[6] = {0};
    for (uint32_t i = 0; i < m.vertex_count; i++) {
        sp__v3 p = vert(&m, i), n = normal(&m, i);
        assert_true(sp__v3_dot(n, p) > 0.0f);
        int f;
        for (f = 0; f < 6; f++)
            if (n.x == faces[f][0][0] && n.y == faces[f][0][1] && n.z == faces[f][0][2])
                break;
        assert_true(f < 6);
        seen[f]++;
        sp__v3 U = sp__v3_make(faces[f][1][0], faces[f][1][1], faces[f][1][2]);
        sp__v3 V = sp__v3_make(faces[f][2][0], faces[f][2][1], faces[f][2][2]);
        assert_true(sp__v3_dot(p, n) == h);   /* on its face */
        assert_true(m.uvs[2 * i] == sp__v3_dot(p, U) / SIZE + 0.5f);
        assert_true(m.uvs[2 * i + 1] == sp__v3_dot(p, V) / SIZE + 0.5f);
    }
    for (int f = 0; f < 6; f++)
        assert_int_equal(seen[f], 4);
    for (uint32_t t = 0; t < 12; t++) {
        sp__surface s;
        sp__mesh_surface(&m, t, 0.25f, 0.25f, &s);
        int f = (int)t / 2;
        assert_v3_near(s.ng, sp__v3_make(faces[f][0][0], faces[f][0][1], faces[f][0][2]), 1e-7);
        assert_v3_near(s.n, s.ng, 1e-7);
        assert_v3_near(s.dpdu,
                       sp__v3_scale(sp__v3_make(faces[f][1][0], faces[f][1][1], faces[f][1][2]), SIZE),
                       1e-6);
        assert_v3_near(s.dpdv,
                       sp__v3_scale(sp__v3_make(faces[f][2][0], faces[f][2][1], faces[f][2][2]), SIZE),
                       1e-6);
    }
    sp__mesh_free(&m);
}

static void test_sphere(void **state)
{
    (void)state;
    const uint32_t ns = SP__SPHERE_SEGMENTS, nr = SP__SPHERE_RINGS;
    sp__mesh m;
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_SPHERE, SIZE, &m), SP_OK);
    check_primitive_common(&m, (nr - 1) * (ns + 1) + 2 * ns, 2 * ns * (nr - 1));
    assert_int_equal(m.vertex_count, 2143);
    assert_int_equal(m.triangle_count, 3968);
    float r = SIZE * 0.5f;
    assert_bounds(&m, r, r, -r, r);
    double exact = 4.0 / 3.0 * PI_D * (double)r * r * r, vol = signed_volume(&m);
    assert_true(vol < exact && vol > 0.99 * exact);
    check_outward(&m);
    for (uint32_t i = 0; i < m.vertex_count; i++) {
        sp__v3 p = vert(&m, i), n = normal(&m, i);
        assert_near(sp__v3_length(p), r, 1e-6);
        assert_true(sp__v3_dot(n, p) > 0.0f);
        assert_v3_near(n, sp__v3_scale(p, 1.0f / r), 1e-6);   /* smooth */
        float u = m.uvs[2 * i], v = m.uvs[2 * i + 1];
        /* v: latitude, 0 at the south pole, 1 at the north pole */
        assert_near(v, 0.5 + asin(fmax(-1.0, fmin(1.0, p.z / r))) / PI_D, 2e-4);
        if (v == 0.0f || v == 1.0f) {
            /* pole vertices: one per segment, at the middle of the segment */
            double k = u * ns - 0.5;
            assert_near(k, round(k), 1e-4);
        } else {
            /* u: longitude / 2 pi from +x towards +y; the seam has u = 0 and 1 */
            double a = wrap_angle_u(p.x, p.y);
            assert_true(fabs(u - a) < 1e-5 || fabs(fabs(u - a) - 1.0) < 1e-5);
            assert_near(v * nr, round(v * nr), 1e-4);
        }
    }
    /* dp/du runs east (counter-clockwise seen from +z), dp/dv north. */
    for (uint32_t t = 0; t < m.triangle_count; t++) {
        sp__surface s;
        sp__mesh_surface(&m, t, 1.0f / 3, 1.0f / 3, &s);
        sp__v3 east = sp__v3_normalize(sp__v3_make(-s.p.y, s.p.x, 0));
        assert_true(sp__v3_dot(sp__v3_normalize(s.dpdu), east) > 0.99f);
        assert_true(s.dpdv.z > 0.0f);
        assert_near(s.uv[0], wrap_angle_u(s.p.x, s.p.y), 0.02);
    }
    sp__mesh_free(&m);
}

static void test_cylinder(void **state)
{
    (void)state;
    const uint32_t ns = SP__CYLINDER_SEGMENTS;
    sp__mesh m;
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_CYLINDER, SIZE, &m), SP_OK);
    check_primitive_common(&m, 4 * (ns + 1), 4 * ns);
    float h = SIZE * 0.5f;
    assert_bounds(&m, h, h, -h, h);
    double exact = PI_D * (double)h * h * SIZE, vol = signed_volume(&m);
    assert_true(vol < exact && vol > 0.99 * exact);
    check_outward(&m);
    uint32_t side = 0, caps = 0;
    for (uint32_t i = 0; i < m.vertex_count; i++) {
        sp__v3 p = vert(&m, i), n = normal(&m, i);
        float u = m.uvs[2 * i], v = m.uvs[2 * i + 1];
        assert_true(fabsf(p.z) == h);
        if (n.z == 0.0f) {
            side++;
            assert_near(sqrt((double)p.x * p.x + (double)p.y * p.y), h, 1e-6);
            assert_v3_near(n, sp__v3_make(p.x / h, p.y / h, 0), 1e-6);
            assert_true(v == (p.z > 0 ? 1.0f : 0.0f));
            double a = wrap_angle_u(p.x, p.y);
            assert_true(fabs(u - a) < 1e-5 || fabs(fabs(u - a) - 1.0) < 1e-5);
        } else {
            caps++;
            assert_true(n.z == (p.z > 0 ? 1.0f : -1.0f) && n.x == 0.0f && n.y == 0.0f);
            assert_near(u, 0.5 + p.x / SIZE, 1e-6);
            assert_near(v, p.z > 0 ? 0.5 + p.y / SIZE : 0.5 - p.y / SIZE, 1e-6);
        }
    }
    assert_int_equal(side, 2 * (ns + 1));
    assert_int_equal(caps, 2 * (ns + 1));
    for (uint32_t t = 0; t < m.triangle_count; t++) {
        sp__surface s;
        sp__mesh_surface(&m, t, 1.0f / 3, 1.0f / 3, &s);
        if (fabsf(s.ng.z) < 0.5f) {
            /* side: u east, v up, one v unit = the height */
            sp__v3 east = sp__v3_normalize(sp__v3_make(-s.p.y, s.p.x, 0));
            assert_true(sp__v3_dot(sp__v3_normalize(s.dpdu), east) > 0.99f);
            assert_v3_near(s.dpdv, sp__v3_make(0, 0, SIZE), 1e-5);
        } else if (s.ng.z > 0) {
            assert_v3_near(s.dpdu, sp__v3_make(SIZE, 0, 0), 1e-5);
            assert_v3_near(s.dpdv, sp__v3_make(0, SIZE, 0), 1e-5);
        } else {
            assert_v3_near(s.dpdu, sp__v3_make(SIZE, 0, 0), 1e-5);
            assert_v3_near(s.dpdv, sp__v3_make(0, -SIZE, 0), 1e-5);
        }
    }
    sp__mesh_free(&m);
}

static void test_primitive_arguments(void **state)
{
    (void)state;
    sp__mesh m;
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_CUBE, 0.0f, &m), SP_ERROR_INVALID_ARGUMENT);
    assert_null(m.positions);
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_CUBE, -1.0f, &m), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_CUBE, NAN, &m), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_CUBE, INFINITY, &m),
                     SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_COUNT, 1.0f, &m), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_CUBE, 1.0f, NULL), SP_ERROR_INVALID_ARGUMENT);
    sp__mesh_free(NULL);
    sp__mesh zero = {0};
    sp__mesh_free(&zero);
}

/* --- files ----------------------------------------------------------------- */

static void test_load_fixture(void **state)
{
    (void)state;
    char *path = tu_src("tests/fixtures/meshes/wedge.spm");
    sp__mesh m;
    char *err = NULL;
    assert_int_equal(sp__mesh_load(path, 2, &m, &err), SP_OK);
    assert_null(err);
    assert_int_equal(m.vertex_count, 7);
    assert_int_equal(m.triangle_count, 3);
    assert_int_equal(m.slot_count, 2);
    assert_non_null(m.normals);
    assert_non_null(m.uvs);
    static const uint32_t idx[9] = {0, 1, 2, 0, 2, 3, 4, 5, 6};
    assert_memory_equal(m.indices, idx, sizeof idx);
    assert_int_equal(m.slots[0], 0);
    assert_int_equal(m.slots[1], 0);
    assert_int_equal(m.slots[2], 1);
    for (int k = 0; k < 3; k++) {
        assert_true(m.bounds_min[k] == 0.0f);
        assert_true(m.bounds_max[k] == 1.0f);
    }
    assert_v3_near(vert(&m, 6), sp__v3_make(0, 0, 1), 0);
    assert_v3_near(normal(&m, 6), sp__v3_make(0, -1, 0), 0);
    assert_true(m.uvs[12] == 0.0f && m.uvs[13] == 1.0f);
    /* the side triangle: (0,0,0) (1,0,0) (0,0,1), uvs (0,0) (1,0) (0,1) */
    sp__surface s;
    sp__mesh_surface(&m, 2, 0.25f, 0.5f, &s);
    assert_v3_near(s.p, sp__v3_make(0.25f, 0, 0.5f), 1e-7);
    assert_v3_near(s.ng, sp__v3_make(0, -1, 0), 0);
    assert_v3_near(s.n, sp__v3_make(0, -1, 0), 0);
    assert_near(s.uv[0], 0.25, 1e-7);
    assert_near(s.uv[1], 0.5, 1e-7);
    assert_v3_near(s.dpdu, sp__v3_make(1, 0, 0), 1e-7);
    assert_v3_near(s.dpdv, sp__v3_make(0, 0, 1), 1e-7);
    assert_int_equal(s.slot, 1);
    sp__mesh_free(&m);
    /* the same mesh without normals and uvs: merged vertices */
    free(path);
    path = tu_src("tests/fixtures/meshes/flat.spm");
    assert_int_equal(sp__mesh_load(path, 2, &m, &err), SP_OK);
    assert_int_equal(m.vertex_count, 5);
    assert_null(m.normals);
    assert_null(m.uvs);
    sp__mesh_surface(&m, 2, 0.25f, 0.5f, &s);
    assert_v3_near(s.n, sp__v3_make(0, -1, 0), 0);
    assert_true(s.uv[0] == 0.0f && s.uv[1] == 0.0f);
    /* no UVs: an orthonormal frame around the face normal */
    assert_near(sp__v3_length(s.dpdu), 1, 1e-6);
    assert_near(sp__v3_length(s.dpdv), 1, 1e-6);
    assert_near(sp__v3_dot(s.dpdu, s.dpdv), 0, 1e-6);
    assert_v3_near(sp__v3_cross(s.dpdu, s.dpdv), s.ng, 1e-6);
    sp__mesh_free(&m);
    free(path);
}

/* File -> load -> write gives the same bytes; mesh -> write -> load gives
 * the same arrays. */
/* The colour attribute (flag 0x4): written, read back bit for bit, checked
 * for finiteness, interpolated by sp__mesh_surface; the file size as
 * docs/format-mesh.md gives it. */
static void test_colors(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    assert_non_null(dir);
    sp__mesh m;
    char *err = NULL, *path = join(dir, "col.spm");
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_CUBE, 1.0f, &m), SP_OK);
    m.colors = malloc(16 * (size_t)m.vertex_count);
    assert_non_null(m.colors);
    for (uint32_t i = 0; i < 4 * m.vertex_count; i++)
        m.colors[i] = (float)(i % 7) / 7.0f + 0.01f * (float)(i / 4);
    assert_int_equal(sp__mesh_write(path, &m, &err), SP_OK);
    size_t len;
    unsigned char *bytes = read_bytes(path, &len);
    assert_int_equal(len, 28 + m.vertex_count * (12 + 12 + 8 + 16) + 14 * m.triangle_count +
                              2 * (m.triangle_count % 2));
    assert_int_equal(bytes[12], 7); /* normals, uvs, colours */
    free(bytes);
    sp__mesh back;
    assert_int_equal(sp__mesh_load(path, 1, &back, &err), SP_OK);
    assert_non_null(back.colors);
    assert_memory_equal(back.colors, m.colors, 16 * (size_t)m.vertex_count);
    const uint32_t *tri = back.indices + 3 * 5;
    sp__surface s;
    sp__mesh_surface(&back, 5, 0.25f, 0.5f, &s);
    for (int k = 0; k < 4; k++) {
        float want = 0.25f * back.colors[4 * tri[0] + k] + 0.25f * back.colors[4 * tri[1] + k] +
                     0.5f * back.colors[4 * tri[2] + k];
        assert_true(fabsf(s.color[k] - want) <= 1e-6f);
    }
    sp__mesh_free(&back);
    m.colors[6] = NAN;
    assert_int_not_equal(sp__mesh_write(path, &m, &err), SP_OK);
    assert_non_null(strstr(err, "vertex 1: colour is not finite"));
    free(err);
    sp__mesh_free(&m);
    free(path);
    free(dir);
}

static void test_round_trip(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    assert_non_null(dir);
    const char *fixtures[2] = {"tests/fixtures/meshes/wedge.spm", "tests/fixtures/meshes/flat.spm"};
    for (int i = 0; i < 2; i++) {
        char *src = tu_src(fixtures[i]), *dst = join(dir, "copy.spm");
        sp__mesh m;
        char *err = NULL;
        assert_int_equal(sp__mesh_load(src, 2, &m, &err), SP_OK);
        assert_int_equal(sp__mesh_write(dst, &m, &err), SP_OK);
        assert_null(err);
        size_t la, lb;
        unsigned char *a = read_bytes(src, &la), *b = read_bytes(dst, &lb);
        assert_int_equal(la, lb);
        assert_memory_equal(a, b, la);
        free(a);
        free(b);
        sp__mesh_free(&m);
        free(src);
        free(dst);
    }
    for (int shape = 0; shape < SP_PRIMITIVE_COUNT; shape++) {
        sp__mesh m, back;
        char *err = NULL, *path = join(dir, "prim.spm"), *path2 = join(dir, "prim2.spm");
        assert_int_equal(sp__mesh_primitive((sp_primitive)shape, 1.7f, &m), SP_OK);
        assert_int_equal(sp__mesh_write(path, &m, &err), SP_OK);
        assert_int_equal(sp__mesh_load(path, 1, &back, &err), SP_OK);
        assert_int_equal(back.vertex_count, m.vertex_count);
        assert_int_equal(back.triangle_count, m.triangle_count);
        assert_int_equal(back.slot_count, 1);
        assert_memory_equal(back.positions, m.positions, 12 * (size_t)m.vertex_count);
        assert_memory_equal(back.normals, m.normals, 12 * (size_t)m.vertex_count);
        assert_memory_equal(back.uvs, m.uvs, 8 * (size_t)m.vertex_count);
        assert_memory_equal(back.indices, m.indices, 12 * (size_t)m.triangle_count);
        assert_memory_equal(back.slots, m.slots, 2 * (size_t)m.triangle_count);
        assert_memory_equal(back.bounds_min, m.bounds_min, sizeof m.bounds_min);
        assert_memory_equal(back.bounds_max, m.bounds_max, sizeof m.bounds_max);
        assert_int_equal(back.bytes, m.bytes);
        assert_int_equal(sp__mesh_write(path2, &back, &err), SP_OK);
        size_t la, lb;
        unsigned char *a = read_bytes(path, &la), *b = read_bytes(path2, &lb);
        assert_int_equal(la, lb);
        assert_memory_equal(a, b, la);
        free(a);
        free(b);
        sp__mesh_free(&m);
        sp__mesh_free(&back);
        free(path);
        free(path2);
    }
    tu_rmtree(dir);
    free(dir);
}

/* Normals are normalized on load; zero normals stay zero and the face
 * normal shades those triangles. */
static void test_normalize(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp(), *path = join(dir, "n.spm");
    float pos[13] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0};
    float nrm[12] = {0, 0, 2, 0, 0, 0, 3, 4, 0, 0, 0, 1e-30f};
    uint32_t idx[6] = {0, 1, 2, 0, 3, 2};
    uint16_t slots[2] = {0, 0};
    sp__mesh m = {.vertex_count = 4, .triangle_count = 2, .slot_count = 1, .positions = pos,
                  .normals = nrm, .indices = idx, .slots = slots};
    char *err = NULL;
    assert_int_equal(sp__mesh_write(path, &m, &err), SP_OK);
    sp__mesh back;
    assert_int_equal(sp__mesh_load(path, 1, &back, &err), SP_OK);
    assert_v3_near(normal(&back, 0), sp__v3_make(0, 0, 1), 0);
    assert_v3_near(normal(&back, 1), sp__v3_make(0, 0, 0), 0);
    assert_v3_near(normal(&back, 2), sp__v3_make(0.6f, 0.8f, 0), 1e-7);
    assert_v3_near(normal(&back, 3), sp__v3_make(0, 0, 1), 0);
    /* triangle 0 has a zero vertex normal: flat */
    sp__surface s;
    sp__mesh_surface(&back, 0, 0.3f, 0.3f, &s);
    assert_v3_near(s.n, s.ng, 0);
    assert_v3_near(s.ng, sp__v3_make(0, 0, 1), 0);
    /* triangle 1 (0, 3, 2): n interpolates */
    sp__mesh_surface(&back, 1, 0.0f, 1.0f, &s);
    assert_v3_near(s.ng, sp__v3_make(0, 0, 1), 0);
    assert_v3_near(s.n, sp__v3_make(0.6f, 0.8f, 0), 1e-6);
    sp__mesh_surface(&back, 1, 0.5f, 0.0f, &s);
    assert_v3_near(s.p, sp__v3_make(0.5f, 0.5f, 0), 1e-7);
    assert_v3_near(s.n, sp__v3_make(0, 0, 1), 1e-6);
    sp__mesh_free(&back);
    tu_rmtree(dir);
    free(path);
    free(dir);
}

/* sp__mesh_surface on a known triangle: interpolation, uv, tangents. */
static void test_surface(void **state)
{
    (void)state;
    float pos[10] = {0, 0, 0, 2, 0, 0, 0, 1, 0, 0};
    const float s2 = 0.70710678f;
    float nrm[9] = {0, 0, 1, s2, 0, s2, 0, s2, s2};
    float uvs[6] = {0.5f, 0.5f, 1.5f, 0.5f, 0.5f, 0.75f};
    uint32_t idx[3] = {0, 1, 2};
    uint16_t slots[1] = {3};
    sp__mesh m = {.vertex_count = 3, .triangle_count = 1, .slot_count = 4, .positions = pos,
                  .normals = nrm, .uvs = uvs, .indices = idx, .slots = slots};
    sp__surface s;
    sp__mesh_surface(&m, 0, 0.25f, 0.5f, &s);
    assert_v3_near(s.p, sp__v3_make(0.5f, 0.5f, 0), 1e-7);
    assert_v3_near(s.ng, sp__v3_make(0, 0, 1), 0);
    sp__v3 n = sp__v3_make(0.25f * s2, 0.5f * s2, 0.25f + 0.75f * s2);
    assert_v3_near(s.n, sp__v3_normalize(n), 1e-6);
    assert_near(s.uv[0], 0.5 + 0.25, 1e-7);
    assert_near(s.uv[1], 0.5 + 0.5 * 0.25, 1e-7);
    /* u spans x (2 m per unit), v spans y (1 m per 0.25 units) */
    assert_v3_near(s.dpdu, sp__v3_make(2, 0, 0), 1e-6);
    assert_v3_near(s.dpdv, sp__v3_make(0, 4, 0), 1e-6);
    assert_int_equal(s.slot, 3);
    /* corners */
    sp__mesh_surface(&m, 0, 0, 0, &s);
    assert_v3_near(s.p, sp__v3_make(0, 0, 0), 0);
    assert_v3_near(s.n, sp__v3_make(0, 0, 1), 1e-7);
    sp__mesh_surface(&m, 0, 1, 0, &s);
    assert_v3_near(s.p, sp__v3_make(2, 0, 0), 0);
    assert_v3_near(s.n, sp__v3_make(s2, 0, s2), 1e-6);
    /* mirrored UVs: dpdv flips, the frame is left-handed (as the UVs) */
    uvs[5] = 0.25f;
    sp__mesh_surface(&m, 0, 0.25f, 0.5f, &s);
    assert_v3_near(s.dpdv, sp__v3_make(0, -4, 0), 1e-6);
    /* degenerate UVs: an orthonormal frame around ng */
    uvs[4] = 1.5f;
    uvs[5] = 0.5f;
    sp__mesh_surface(&m, 0, 0.25f, 0.5f, &s);
    assert_near(sp__v3_length(s.dpdu), 1, 1e-6);
    assert_near(sp__v3_dot(s.dpdu, s.dpdv), 0, 1e-6);
    assert_v3_near(sp__v3_cross(s.dpdu, s.dpdv), s.ng, 1e-6);
    /* opposite normals interpolating to zero: the face normal */
    float nrm2[9] = {1, 0, 0, -1, 0, 0, 0, 0, 1};
    m.normals = nrm2;
    sp__mesh_surface(&m, 0, 0.5f, 0.0f, &s);
    assert_v3_near(s.n, s.ng, 0);
    /* a degenerate triangle: ng = +z, no crash */
    float pos2[10] = {0, 0, 0, 1, 1, 1, 2, 2, 2, 0};
    m.positions = pos2;
    m.normals = NULL;
    sp__mesh_surface(&m, 0, 0.3f, 0.3f, &s);
    assert_v3_near(s.ng, sp__v3_make(0, 0, 1), 0);
    assert_v3_near(s.n, s.ng, 0);
}

/* --- bad files --------------------------------------------------------------- */

/* Offsets in wedge.spm (7 vertices, 3 triangles, normals and uvs). */
enum {
    OFF_VERSION = 8, OFF_FLAGS = 12, OFF_V = 16, OFF_T = 20, OFF_SLOTS_COUNT = 24,
    OFF_POS = 28, OFF_NRM = OFF_POS + 84, OFF_UV = OFF_NRM + 84, OFF_IDX = OFF_UV + 56,
    OFF_SLOT = OFF_IDX + 36, OFF_PAD = OFF_SLOT + 6, WEDGE_BYTES = OFF_PAD + 2
};

typedef struct bad_case {
    const char *what;
    sp_status status;
    const char *message;
} bad_case;

static void test_bad_files(void **state)
{
    (void)state;
    char *src = tu_src("tests/fixtures/meshes/wedge.spm");
    size_t len;
    unsigned char *good = read_bytes(src, &len);
    assert_int_equal(len, WEDGE_BYTES);
    char *dir = tu_mkdtemp(), *path = join(dir, "bad.spm");
    unsigned char buf[WEDGE_BYTES + 8];

#define RESET() (memset(buf, 0, sizeof buf), memcpy(buf, good, len))
    RESET();
    write_bytes(path, buf, 200);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT, "truncated: expected 296 bytes, found 200");
    write_bytes(path, buf, 10);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT,
                      "truncated: expected at least 28 bytes (the header), found 10");
    write_bytes(path, buf, 5);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT,
                      "truncated: expected at least 28 bytes (the header), found 5");
    write_bytes(path, buf, 0);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT,
                      "truncated: expected at least 28 bytes (the header), found 0");
    write_bytes(path, buf, len + 4);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT,
                      "4 trailing bytes after the mesh data: expected 296 bytes, found 300");

    RESET();
    buf[6] = '2';
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT,
                      "not a synthpipe mesh (the file does not start with \"SPMESH1\")");
    write_bytes(path, (const unsigned char *)"PK\3\4", 4);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT,
                      "not a synthpipe mesh (the file does not start with \"SPMESH1\")");

    RESET();
    set_u32(buf, OFF_VERSION, 2);
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT,
                      "unsupported version 2 (this synthpipe reads version 1)");
    RESET();
    set_u32(buf, OFF_FLAGS, 0xF);
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT,
                      "unknown flags 0xf (defined: 0x1 normals, 0x2 uvs, 0x4 colours)");
    RESET();
    set_u32(buf, OFF_FLAGS, 1);   /* claims no uvs: 56 bytes too many */
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT,
                      "56 trailing bytes after the mesh data: expected 240 bytes, found 296");

    RESET();
    set_u32(buf, OFF_IDX + 12 + 4, 999);
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT, "triangle 1 refers to vertex 999 of 7");
    RESET();
    set_u32(buf, OFF_IDX + 24, 7);
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT, "triangle 2 refers to vertex 7 of 7");
    RESET();
    buf[OFF_SLOT + 4] = 7;
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT, "triangle 2 uses material slot 7 of 2");
    RESET();
    write_bytes(path, buf, len);
    expect_load_error(path, 1, SP_ERROR_INVALID_INPUT,
                      "the mesh has 2 material slots but the model declares 1");
    expect_load_error(path, 0, SP_ERROR_INVALID_INPUT,
                      "the mesh has 2 material slots but the model declares 0");

    RESET();
    set_u32(buf, OFF_POS + 2 * 12 + 4, 0x7fc00000u);   /* vertex 2 = (1, nan, 0) */
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT, "vertex 2: position is not finite (1 nan 0)");
    RESET();
    set_f32(buf, OFF_NRM + 3 * 12 + 8, INFINITY);
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT, "vertex 3: normal is not finite (0 0 inf)");
    RESET();
    set_u32(buf, OFF_UV + 6 * 8, 0x7fc00000u);
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT, "vertex 6: uv is not finite (nan 1)");
    RESET();
    buf[OFF_PAD + 1] = 1;
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT,
                      "the 2 padding bytes after the slots are not zero");

    /* counts */
    RESET();
    set_u32(buf, OFF_V, 0xFFFFFFFFu);
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_OUT_OF_RANGE,
                      "too many vertices: 4294967295 (at most 2147483647)");
    RESET();
    set_u32(buf, OFF_T, 0x80000000u);
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_OUT_OF_RANGE,
                      "too many triangles: 2147483648 (at most 2147483647)");
    RESET();
    set_u32(buf, OFF_V, 0x7FFFFFFFu);   /* the largest counts: no overflow in the size */
    set_u32(buf, OFF_T, 0x7FFFFFFFu);
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT,
                      "truncated: expected 98784247792 bytes, found 296");
    RESET();
    set_u32(buf, OFF_SLOTS_COUNT, 70000);
    write_bytes(path, buf, len);
    expect_load_error(path, 70000, SP_ERROR_OUT_OF_RANGE,
                      "too many material slots: 70000 (at most 65535)");
    RESET();
    set_u32(buf, OFF_SLOTS_COUNT, 0);
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT,
                      "slot_count is 0 (every triangle needs a material slot)");
    RESET();
    set_u32(buf, OFF_T, 0);
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT, "the mesh has no triangles");
    RESET();
    set_u32(buf, OFF_V, 0);
    write_bytes(path, buf, len);
    expect_load_error(path, 2, SP_ERROR_INVALID_INPUT, "the mesh has no vertices");

    /* not a readable file */
    char *missing = join(dir, "missing.spm");
    expect_load_error(missing, 2, SP_ERROR_IO, "cannot open: No such file or directory");
    expect_load_error(dir, 2, SP_ERROR_IO, "not a regular file");
    free(missing);

    /* NULL arguments */
    sp__mesh m;
    char *err = NULL;
    assert_int_equal(sp__mesh_load(NULL, 2, &m, &err), SP_ERROR_INVALID_ARGUMENT);
    free(err);
    assert_int_equal(sp__mesh_load(path, 2, NULL, NULL), SP_ERROR_INVALID_ARGUMENT);
    /* error == NULL is allowed */
    assert_int_equal(sp__mesh_load(path, 2, &m, NULL), SP_ERROR_INVALID_INPUT);
#undef RESET
    free(good);
    free(src);
    tu_rmtree(dir);
    free(path);
    free(dir);
}

/* Every truncation fails cleanly; every corrupted byte gives an error or a
 * valid mesh, never a crash (run under ASan). */
static void test_corrupt_files(void **state)
{
    (void)state;
    char *src = tu_src("tests/fixtures/meshes/wedge.spm");
    size_t len;
    unsigned char *good = read_bytes(src, &len);
    char *dir = tu_mkdtemp(), *path = join(dir, "c.spm");
    for (size_t n = 0; n < len; n++) {
        write_bytes(path, good, n);
        sp__mesh m;
        char *err = NULL;
        assert_int_not_equal(sp__mesh_load(path, 2, &m, &err), SP_OK);
        assert_non_null(err);
        assert_int_equal(strncmp(err, path, strlen(path)), 0);
        free(err);
    }
    for (size_t i = 0; i < len; i++)
        for (int pattern = 0; pattern < 3; pattern++) {
            unsigned char *bad = malloc(len);
            assert_non_null(bad);
            memcpy(bad, good, len);
            bad[i] = pattern == 0 ? (unsigned char)(bad[i] ^ 0xFF)
                                  : pattern == 1 ? (unsigned char)(bad[i] + 1) : 0x80;
            write_bytes(path, bad, len);
            sp__mesh m;
            char *err = NULL;
            sp_status st = sp__mesh_load(path, 2, &m, &err);
            if (st == SP_OK) {
                assert_null(err);
                for (uint32_t t = 0; t < 3 * m.triangle_count; t++)
                    assert_true(m.indices[t] < m.vertex_count);
                for (uint32_t t = 0; t < m.triangle_count; t++)
                    assert_true(m.slots[t] < m.slot_count);
                for (uint32_t t = 0; t < m.triangle_count; t++) {
                    sp__surface s;
                    sp__mesh_surface(&m, t, 0.3f, 0.3f, &s);
                    assert_true(isfinite(s.n.x) && isfinite(s.dpdu.x) && isfinite(s.dpdv.z));
                }
                sp__mesh_free(&m);
            } else {
                assert_non_null(err);
                free(err);
            }
            free(bad);
        }
    free(good);
    free(src);
    tu_rmtree(dir);
    free(path);
    free(dir);
}

/* scripts/obj_to_spm.py writes the fixture byte for byte (the fixtures
 * are its output: this keeps them reproducible), and reports bad input. */
static void test_converter(void **state)
{
    (void)state;
    if (tu_run("python3 --version", NULL) != 0)
        skip();
    char *dir = tu_mkdtemp(), *out = join(dir, "w.spm"), *log = NULL;
    char *script = tu_src("scripts/obj_to_spm.py"), *obj = tu_src("tests/fixtures/meshes/wedge.obj");
    char *fixture = tu_src("tests/fixtures/meshes/wedge.spm");
    char *cmd = sp__asprintf("python3 '%s' '%s' '%s' --slots top,side", script, obj, out);
    assert_int_equal(tu_run(cmd, &log), 0);
    free(log);
    free(cmd);
    size_t la, lb;
    unsigned char *a = read_bytes(fixture, &la), *b = read_bytes(out, &lb);
    assert_int_equal(la, lb);
    assert_memory_equal(a, b, la);
    free(a);
    free(b);
    cmd = sp__asprintf("python3 '%s' '%s' '%s' --slots seat,legs", script, obj, out);
    assert_int_equal(tu_run(cmd, &log), 1);
    assert_non_null(strstr(log, "wedge.obj:16: material 'top' is not one of the slots seat, legs"));
    free(log);
    free(cmd);
    free(script);
    free(obj);
    free(fixture);
    tu_rmtree(dir);
    free(out);
    free(dir);
}

static void test_write_errors(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp(), *path = join(dir, "w.spm");
    float pos[10] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0};
    uint32_t idx[3] = {0, 1, 9};
    uint16_t slots[1] = {0};
    sp__mesh m = {.vertex_count = 3, .triangle_count = 1, .slot_count = 1, .positions = pos,
                  .indices = idx, .slots = slots};
    char *err = NULL;
    assert_int_equal(sp__mesh_write(path, &m, &err), SP_ERROR_INVALID_ARGUMENT);
    char *want = sp__asprintf("%s: cannot write: triangle 0 refers to vertex 9 of 3", path);
    assert_string_equal(err, want);
    free(want);
    free(err);
    idx[2] = 2;
    slots[0] = 1;
    assert_int_equal(sp__mesh_write(path, &m, &err), SP_ERROR_INVALID_ARGUMENT);
    want = sp__asprintf("%s: cannot write: triangle 0 uses material slot 1 of 1", path);
    assert_string_equal(err, want);
    free(want);
    free(err);
    slots[0] = 0;
    pos[4] = NAN;
    assert_int_equal(sp__mesh_write(path, &m, &err), SP_ERROR_INVALID_ARGUMENT);
    free(err);
    pos[4] = 0;
    m.triangle_count = 0;
    assert_int_equal(sp__mesh_write(path, &m, &err), SP_ERROR_INVALID_ARGUMENT);
    free(err);
    m.triangle_count = 1;
    assert_int_equal(sp__path_exists(path), 0);
    char *nodir = join(dir, "no/such/dir.spm");
    assert_int_equal(sp__mesh_write(nodir, &m, &err), SP_ERROR_IO);
    want = sp__asprintf("%s: cannot write: No such file or directory", nodir);
    assert_string_equal(err, want);
    free(want);
    free(err);
    free(nodir);
    assert_int_equal(sp__mesh_write(path, &m, NULL), SP_OK);
    assert_int_equal(sp__path_exists(path), 1);
    assert_int_equal(sp__mesh_write(NULL, &m, &err), SP_ERROR_INVALID_ARGUMENT);
    free(err);
    tu_rmtree(dir);
    free(path);
    free(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plane),
        cmocka_unit_test(test_cube),
        cmocka_unit_test(test_sphere),
        cmocka_unit_test(test_cylinder),
        cmocka_unit_test(test_primitive_arguments),
        cmocka_unit_test(test_load_fixture),
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_colors),
        cmocka_unit_test(test_normalize),
        cmocka_unit_test(test_surface),
        cmocka_unit_test(test_bad_files),
        cmocka_unit_test(test_corrupt_files),
        cmocka_unit_test(test_converter),
        cmocka_unit_test(test_write_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
