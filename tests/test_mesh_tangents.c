/* test_mesh_tangents.c - sp__mesh_tangents (render/mesh.c) against the
 * implementation it replaced (a sort of the corner keys, kept here verbatim
 * as the oracle): the tangents must be the same bits on the bundled meshes,
 * the primitives and generated meshes with shared, duplicated (seam),
 * degenerate and mirrored-UV vertices, flat and partly flat shading, -0 and
 * NaN values, and soups where unrelated vertices weld. */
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

/* --- the oracle: sp__mesh_tangents as of commit 30fec7f ------------------- */

static sp__v3 load3(const float *a, uint32_t i)
{
    return sp__v3_make(a[3 * (size_t)i], a[3 * (size_t)i + 1], a[3 * (size_t)i + 2]);
}

static int is_zero3(sp__v3 a)
{
    return a.x == 0 && a.y == 0 && a.z == 0;
}

typedef struct corner_key {
    float k[8];     /* position, normal, uv */
    int orient;     /* 1: the UV triangle is counter-clockwise */
    uint32_t corner;
} corner_key;

static int cmp_corner(const void *a, const void *b)
{
    const corner_key *x = a, *y = b;
    int c = memcmp(x->k, y->k, sizeof x->k);
    if (c)
        return c;
    if (x->orient != y->orient)
        return x->orient < y->orient ? -1 : 1;
    return x->corner < y->corner ? -1 : x->corner > y->corner;
}

static sp__v3 project_unit(sp__v3 v, sp__v3 n)
{
    return sp__v3_normalize(sp__v3_sub(v, sp__v3_scale(n, sp__v3_dot(n, v))));
}

/* The tangents (4 floats per corner, owned) or NULL without UVs. */
static float *oracle_tangents(const sp__mesh *mesh)
{
    if (!mesh->uvs || mesh->triangle_count == 0)
        return NULL;
    size_t nc = 3 * (size_t)mesh->triangle_count;
    float *tan = calloc(4 * nc, sizeof(float));
    corner_key *keys = malloc(nc * sizeof *keys);
    sp__v3 *contrib = malloc(nc * sizeof *contrib);
    assert_non_null(tan);
    assert_non_null(keys);
    assert_non_null(contrib);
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
        int orient = area > 0;
        sp__v3 os = sp__v3_sub(sp__v3_scale(d1, t31y), sp__v3_scale(d2, t21y));
        float los = sp__v3_length(os);
        int ok = area != 0 && los > 0 && isfinite(los);
        if (ok)
            os = sp__v3_scale(os, (orient ? 1.0f : -1.0f) / los);
        for (int j = 0; j < 3; j++) {
            size_t c = 3 * (size_t)t + j;
            corner_key *k = &keys[c];
            memset(k, 0, sizeof *k);
            k->k[0] = p[j].x, k->k[1] = p[j].y, k->k[2] = p[j].z;
            k->k[3] = n[j].x, k->k[4] = n[j].y, k->k[5] = n[j].z;
            k->k[6] = uv[j][0], k->k[7] = uv[j][1];
            for (int q = 0; q < 8; q++)
                if (k->k[q] == 0.0f)
                    k->k[q] = 0.0f; /* -0 and +0 weld */
            k->orient = orient;
            k->corner = (uint32_t)c;
            contrib[c] = sp__v3_make(0, 0, 0);
            if (!ok)
                continue;
            sp__v3 v1 = project_unit(sp__v3_sub(p[(j + 2) % 3], p[j]), n[j]);
            sp__v3 v2 = project_unit(sp__v3_sub(p[(j + 1) % 3], p[j]), n[j]);
            float cs = sp__v3_dot(v1, v2);
            cs = cs > 1.0f ? 1.0f : cs < -1.0f ? -1.0f : cs;
            contrib[c] = sp__v3_scale(project_unit(os, n[j]), acosf(cs));
        }
    }
    qsort(keys, nc, sizeof *keys, cmp_corner);
    for (size_t a = 0; a < nc;) {
        size_t b = a + 1;
        while (b < nc && memcmp(keys[a].k, keys[b].k, sizeof keys[a].k) == 0 &&
               keys[a].orient == keys[b].orient)
            b++;
        sp__v3 sum = sp__v3_make(0, 0, 0);
        for (size_t i = a; i < b; i++)
            sum = sp__v3_add(sum, contrib[keys[i].corner]);
        sum = sp__v3_normalize(sum);
        for (size_t i = a; i < b; i++) {
            float *o = tan + 4 * (size_t)keys[i].corner;
            o[0] = sum.x, o[1] = sum.y, o[2] = sum.z;
            o[3] = keys[i].orient ? 1.0f : -1.0f;
        }
        a = b;
    }
    free(keys);
    free(contrib);
    return tan;
}

/* --- comparing ----------------------------------------------------------- */

/* sp__mesh_tangents on m equals the oracle bit for bit, and counts its
 * bytes, and a second run gives the same. */
static void check_mesh(sp__mesh *m, const char *what)
{
    float *want = oracle_tangents(m);
    size_t bytes = m->bytes;
    assert_int_equal(sp__mesh_tangents(m), SP_OK);
    if (!want) {
        assert_null(m->tangents);
        assert_int_equal(m->bytes, bytes);
        return;
    }
    assert_non_null(m->tangents);
    size_t nc = 3 * (size_t)m->triangle_count;
    assert_int_equal(m->bytes, bytes + 4 * nc * sizeof(float));
    if (memcmp(want, m->tangents, 4 * nc * sizeof(float)) != 0) {
        for (size_t c = 0; c < nc; c++)
            if (memcmp(want + 4 * c, m->tangents + 4 * c, 4 * sizeof(float)) != 0) {
                fprintf(stderr, "%s: corner %zu: (%.9g %.9g %.9g %g), oracle (%.9g %.9g %.9g %g)\n",
                        what, c, m->tangents[4 * c], m->tangents[4 * c + 1],
                        m->tangents[4 * c + 2], m->tangents[4 * c + 3], want[4 * c],
                        want[4 * c + 1], want[4 * c + 2], want[4 * c + 3]);
                break;
            }
        fail_msg("%s: the tangents differ from the oracle's", what);
    }
    /* A second run replaces the tangents with the same bits. */
    assert_int_equal(sp__mesh_tangents(m), SP_OK);
    assert_memory_equal(want, m->tangents, 4 * nc * sizeof(float));
    assert_int_equal(m->bytes, bytes + 2 * 4 * nc * sizeof(float));
    free(want);
}

/* --- tests --------------------------------------------------------------- */

static void test_grids(void **state)
{
    (void)state;
    for (int mirror = 0; mirror < 2; mirror++)
        for (int split = 0; split < 2; split++) {
            sp__mesh m;
            tu_mesh_grid(&m, 41, mirror, split);
            char what[64];
            snprintf(what, sizeof what, "grid mirror %d split %d", mirror, split);
            check_mesh(&m, what);
            sp__mesh_free(&m);
        }
    /* Larger than the groups' first guess and the table's first size. */
    sp__mesh m;
    tu_mesh_grid(&m, 300, 1, 1);
    check_mesh(&m, "grid 300");
    sp__mesh_free(&m);
}

static void test_flat_and_degenerate(void **state)
{
    (void)state;
    sp__mesh m;
    /* Flat shading (no normals): keys carry the face normal. */
    tu_mesh_grid(&m, 20, 1, 0);
    free(m.normals);
    m.normals = NULL;
    check_mesh(&m, "grid without normals");
    sp__mesh_free(&m);
    /* Some zero vertex normals: those triangles are flat, their neighbours not. */
    tu_mesh_grid(&m, 20, 0, 1);
    for (uint32_t v = 0; v < m.vertex_count; v += 7)
        memset(m.normals + 3 * (size_t)v, 0, 3 * sizeof(float));
    check_mesh(&m, "grid with zero normals");
    sp__mesh_free(&m);
    /* Degenerate triangles: a repeated vertex, collinear points, no UV area. */
    tu_mesh_grid(&m, 10, 0, 0);
    for (uint32_t t = 0; t < m.triangle_count; t += 5)
        m.indices[3 * (size_t)t + 2] = m.indices[3 * (size_t)t];
    for (uint32_t v = 0; v < m.vertex_count; v += 11)
        m.uvs[2 * (size_t)v] = m.uvs[2 * (size_t)v + 1] = 0.5f;
    check_mesh(&m, "grid with degenerate triangles");
    sp__mesh_free(&m);
    /* No UVs: no tangents. */
    tu_mesh_grid(&m, 4, 0, 0);
    free(m.uvs);
    m.uvs = NULL;
    check_mesh(&m, "grid without UVs");
    sp__mesh_free(&m);
}

static void test_soups(void **state)
{
    (void)state;
    static const struct { uint32_t nv, nt; int normals; } cases[] = {
        {3, 1, 1}, {4, 50, 1}, {64, 2000, 1}, {64, 2000, 0}, {5000, 3000, 1},
        {20000, 60000, 1}, {300, 60000, 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        sp__mesh m;
        tu_mesh_soup(&m, cases[i].nv, cases[i].nt, cases[i].normals, 1000 + i);
        char what[64];
        snprintf(what, sizeof what, "soup %zu", i);
        check_mesh(&m, what);
        sp__mesh_free(&m);
    }
}

static void test_primitives(void **state)
{
    (void)state;
    for (int s = 0; s < SP_PRIMITIVE_COUNT; s++) {
        sp__mesh m;
        assert_int_equal(sp__mesh_primitive((sp_primitive)s, 1.5f, &m), SP_OK);
        free(m.tangents); /* whatever the primitive came with: computed again below */
        m.tangents = NULL;
        char what[32];
        snprintf(what, sizeof what, "primitive %d", s);
        check_mesh(&m, what);
        sp__mesh_free(&m);
    }
}

static void test_bundled_meshes(void **state)
{
    (void)state;
    /* every .spm of the bundled database and of the test fixtures */
    assert_true(tu_each_spm("materials_db/meshes", check_mesh) >= 15);
    assert_true(tu_each_spm("tests/fixtures/meshes", check_mesh) >= 2);
    assert_true(tu_each_spm("tests/fixtures/physics_db/meshes", check_mesh) >= 3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grids),
        cmocka_unit_test(test_flat_and_degenerate),
        cmocka_unit_test(test_soups),
        cmocka_unit_test(test_primitives),
        cmocka_unit_test(test_bundled_meshes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
