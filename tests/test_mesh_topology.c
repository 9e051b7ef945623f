/* test_mesh_topology.c - sp__mesh_topology (render/mesh_topology.c: Geometry
 * Pointiness and Random Per Island) against the implementation it replaced
 * (sorts of the vertices, the positions and the edges with qsort, kept here
 * verbatim as the oracle): the same bits on the bundled meshes, the
 * primitives, grids with welded seams (exactly duplicated vertices, -0
 * against +0, and copies nudged by less than the weld distance), degenerate
 * triangles, soups of duplicate and unrelated vertices on a few values,
 * vertices whose coordinate sums tie, and meshes with no triangles.  Cycles
 * itself is the oracle of the values (tests/topology.py). */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "render/mesh.h"
#include "render/shader/hash.h"
#include "testutil.h"

/* --- the oracle: sp__mesh_topology as of commit f195974 ------------------- */

typedef struct sortkey {
    float sum;       /* x + y + z, in that order (Cycles' VertexAverageComparator) */
    uint32_t index;
} sortkey;

static int cmp_sum(const void *a, const void *b)
{
    const sortkey *x = a, *y = b;
    if (x->sum != y->sum)
        return x->sum < y->sum ? -1 : 1;
    return x->index < y->index ? -1 : x->index > y->index;
}

static const float *vpos(const sp__mesh *m, uint32_t v) { return m->positions + 3 * (size_t)v; }

typedef struct poskey {
    float p[3];
    uint32_t index;
} poskey;

static int cmp_pos(const void *a, const void *b)
{
    const poskey *x = a, *y = b;
    for (int k = 0; k < 3; k++)
        if (x->p[k] != y->p[k])
            return x->p[k] < y->p[k] ? -1 : 1;
    return x->index < y->index ? -1 : x->index > y->index;
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static int degenerate(const uint32_t *t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

/* Cycles' DisjointSet (util/disjoint_set.h): path compression, union by rank */
static uint32_t ds_find(uint32_t *parent, uint32_t x)
{
    uint32_t root = x;
    while (parent[root] != root)
        root = parent[root];
    while (parent[x] != root) {
        uint32_t next = parent[x];
        parent[x] = root;
        x = next;
    }
    return root;
}

static void ds_join(uint32_t *parent, uint8_t *rank, uint32_t x, uint32_t y)
{
    uint32_t rx = ds_find(parent, x), ry = ds_find(parent, y);
    if (rx == ry)
        return;
    if (rank[rx] < rank[ry]) {
        uint32_t t = rx;
        rx = ry;
        ry = t;
    }
    parent[ry] = rx;
    if (rank[rx] == rank[ry])
        rank[rx]++;
}

static float safe_acosf(float x) { return x >= 1.0f ? 0.0f : x <= -1.0f ? SP__PI : acosf(x); }

static sp__v3 v3_at(const float *p) { return sp__v3_make(p[0], p[1], p[2]); }

/* Blender 3.4's vertex normals: each face normal weighted by the corner's
 * angle, normalised; a zero sum takes the normalised position.  The vertices
 * of a Blender vertex split by the export (ex[v], same position) share it. */
static void blender_vertex_normals(const sp__mesh *m, const uint32_t *ex, sp__v3 *vn)
{
    for (uint32_t v = 0; v < m->vertex_count; v++)
        vn[v] = sp__v3_make(0, 0, 0);
    for (uint32_t t = 0; t < m->triangle_count; t++) {
        const uint32_t *ix = m->indices + 3 * (size_t)t;
        if (degenerate(ix))
            continue;
        sp__v3 p[3] = {v3_at(vpos(m, ix[0])), v3_at(vpos(m, ix[1])), v3_at(vpos(m, ix[2]))};
        sp__v3 n = sp__v3_cross(sp__v3_sub(p[0], p[1]), sp__v3_sub(p[1], p[2]));
        float len = sp__v3_length(n);
        if (len > 0)
            n = sp__v3_scale(n, 1.0f / len);
        for (int c = 0; c < 3; c++) {
            sp__v3 a = sp__v3_sub(p[(c + 2) % 3], p[c]), b = sp__v3_sub(p[(c + 1) % 3], p[c]);
            float la = sp__v3_length(a), lb = sp__v3_length(b);
            if (la > 0)
                a = sp__v3_scale(a, 1.0f / la);
            if (lb > 0)
                b = sp__v3_scale(b, 1.0f / lb);
            float fac = safe_acosf(sp__v3_dot(a, b));
            uint32_t r = ex[ix[c]];
            vn[r] = sp__v3_add(vn[r], sp__v3_scale(n, fac));
        }
    }
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        if (ex[v] != v)
            continue;
        float len = sp__v3_length(vn[v]);
        if (len > 0) {
            vn[v] = sp__v3_scale(vn[v], 1.0f / len);
        } else {
            sp__v3 p = v3_at(vpos(m, v));
            float lp = sp__v3_length(p);
            vn[v] = lp > 0 ? sp__v3_scale(p, 1.0f / lp) : p;
        }
    }
}

/* ex[v]: the first vertex at exactly v's position (the export's split
 * vertices of one Blender vertex) */
static sp_status exact_groups(const sp__mesh *m, uint32_t *ex)
{
    uint32_t n = m->vertex_count;
    poskey *k = malloc((n ? n : 1) * sizeof *k);
    if (!k)
        return SP_ERROR_OUT_OF_MEMORY;
    for (uint32_t v = 0; v < n; v++) {
        memcpy(k[v].p, vpos(m, v), sizeof k[v].p);
        k[v].index = v;
    }
    qsort(k, n, sizeof *k, cmp_pos);
    for (uint32_t i = 0; i < n; i++) {
        int same = i > 0 && k[i - 1].p[0] == k[i].p[0] && k[i - 1].p[1] == k[i].p[1] &&
                   k[i - 1].p[2] == k[i].p[2];
        ex[k[i].index] = same ? ex[k[i - 1].index] : k[i].index;
    }
    free(k);
    return SP_OK;
}

/* orig[v]: the welded representative of v (attr_create_pointiness step 1) */
static sp_status weld(const sp__mesh *m, uint32_t *orig)
{
    uint32_t n = m->vertex_count;
    sortkey *k = malloc((n ? n : 1) * sizeof *k);
    if (!k)
        return SP_ERROR_OUT_OF_MEMORY;
    for (uint32_t v = 0; v < n; v++) {
        const float *p = vpos(m, v);
        k[v].sum = p[0] + p[1] + p[2];
        k[v].index = v;
    }
    qsort(k, n, sizeof *k, cmp_sum);
    for (uint32_t i = 0; i < n; i++) {
        uint32_t v = k[i].index;
        const float *p = vpos(m, v);
        orig[v] = v;
        for (uint32_t j = i + 1; j < n; j++) {
            if (k[j].sum - k[i].sum > 3 * FLT_EPSILON)
                break;
            const float *q = vpos(m, k[j].index);
            float dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
            if (dx * dx + dy * dy + dz * dz < FLT_EPSILON) {
                orig[v] = k[j].index;
                break;
            }
        }
    }
    free(k);
    for (uint32_t v = 0; v < n; v++) { /* each to the end of its chain */
        uint32_t o = orig[v];
        while (o != orig[o])
            o = orig[o];
        orig[v] = o;
    }
    return SP_OK;
}

static sp_status pointiness(const sp__mesh *m, float *out)
{
    uint32_t n = m->vertex_count;
    size_t ne = 3 * (size_t)m->triangle_count;
    uint32_t *orig = malloc((n ? n : 1) * sizeof *orig);
    sp__v3 *vn = malloc((n ? n : 1) * sizeof *vn);
    sp__v3 *acc = calloc(n ? n : 1, sizeof *acc);
    uint32_t *count = calloc(n ? n : 1, sizeof *count);
    float *raw = calloc(n ? n : 1, sizeof *raw);
    uint64_t *edges = malloc((ne ? ne : 1) * sizeof *edges);
    uint32_t *ex = malloc((n ? n : 1) * sizeof *ex);
    sp__v3 *wn = calloc(n ? n : 1, sizeof *wn);
    sp_status st = SP_ERROR_OUT_OF_MEMORY;
    if (!orig || !vn || !acc || !count || !raw || !edges || !ex || !wn ||
        weld(m, orig) != SP_OK || exact_groups(m, ex) != SP_OK)
        goto done;
    /* step 2: the welded normals: the sum of the Blender vertices' normals */
    blender_vertex_normals(m, ex, vn);
    for (uint32_t v = 0; v < n; v++)
        if (ex[v] == v)
            wn[orig[v]] = sp__v3_add(wn[orig[v]], vn[v]);
    for (uint32_t v = 0; v < n; v++)
        if (orig[v] == v)
            vn[v] = sp__v3_normalize(wn[v]);
    /* the distinct edges between welded vertices */
    size_t e = 0;
    for (uint32_t t = 0; t < m->triangle_count; t++) {
        const uint32_t *ix = m->indices + 3 * (size_t)t;
        if (degenerate(ix))
            continue;
        for (int c = 0; c < 3; c++) {
            uint32_t a = orig[ix[c]], b = orig[ix[(c + 1) % 3]];
            if (a == b) /* a zero-length edge (no direction) */
                continue;
            edges[e++] = a < b ? (uint64_t)a << 32 | b : (uint64_t)b << 32 | a;
        }
    }
    qsort(edges, e, sizeof *edges, cmp_u64);
    size_t u = 0;
    for (size_t i = 0; i < e; i++)
        if (u == 0 || edges[i] != edges[u - 1])
            edges[u++] = edges[i];
    /* step 3: the single-ring estimate */
    for (size_t i = 0; i < u; i++) {
        uint32_t a = (uint32_t)(edges[i] >> 32), b = (uint32_t)edges[i];
        sp__v3 d = sp__v3_normalize(sp__v3_sub(v3_at(vpos(m, b)), v3_at(vpos(m, a))));
        acc[a] = sp__v3_add(acc[a], d);
        acc[b] = sp__v3_sub(acc[b], d);
        count[a]++;
        count[b]++;
    }
    for (uint32_t v = 0; v < n; v++)
        if (orig[v] == v && count[v] > 0)
            raw[v] = safe_acosf(sp__v3_dot(vn[v], sp__v3_scale(acc[v], 1.0f / (float)count[v]))) *
                     (1.0f / SP__PI);
    /* step 4: blurred over the edges, then copied to the duplicates */
    memcpy(out, raw, (size_t)n * sizeof *out);
    memset(count, 0, (size_t)n * sizeof *count);
    for (size_t i = 0; i < u; i++) {
        uint32_t a = (uint32_t)(edges[i] >> 32), b = (uint32_t)edges[i];
        out[a] += raw[b];
        out[b] += raw[a];
        count[a]++;
        count[b]++;
    }
    for (uint32_t v = 0; v < n; v++)
        out[v] /= (float)(count[v] + 1);
    for (uint32_t v = 0; v < n; v++)
        out[v] = out[orig[v]];
    st = SP_OK;
done:
    free(orig);
    free(vn);
    free(acc);
    free(count);
    free(raw);
    free(edges);
    free(ex);
    free(wn);
    return st;
}

/* An edge of a triangle, for the first-use order of the island joins. */
typedef struct tri_edge {
    uint64_t key;    /* min << 32 | max */
    uint32_t a, b;   /* as the triangle names them */
    size_t order;    /* position in the triangles' edge sequence */
} tri_edge;

static int cmp_edge_key(const void *x, const void *y)
{
    const tri_edge *p = x, *q = y;
    if (p->key != q->key)
        return p->key < q->key ? -1 : 1;
    return p->order < q->order ? -1 : p->order > q->order;
}

static int cmp_edge_order(const void *x, const void *y)
{
    const tri_edge *p = x, *q = y;
    return p->order < q->order ? -1 : p->order > q->order;
}

static sp_status islands(const sp__mesh *m, float *out)
{
    uint32_t n = m->vertex_count;
    size_t ne = 3 * (size_t)m->triangle_count;
    uint32_t *parent = malloc((n ? n : 1) * sizeof *parent);
    uint8_t *rank = calloc(n ? n : 1, 1);
    uint32_t *ex = malloc((n ? n : 1) * sizeof *ex);
    tri_edge *e = malloc((ne ? ne : 1) * sizeof *e);
    if (!parent || !rank || !ex || !e || exact_groups(m, ex) != SP_OK) {
        free(parent);
        free(rank);
        free(ex);
        free(e);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    size_t k = 0;
    for (uint32_t t = 0; t < m->triangle_count; t++) {
        const uint32_t *ix = m->indices + 3 * (size_t)t;
        if (degenerate(ix))
            continue;
        for (int c = 0; c < 3; c++) {
            uint32_t a = ix[c], b = ix[(c + 1) % 3];
            e[k].key = a < b ? (uint64_t)a << 32 | b : (uint64_t)b << 32 | a;
            e[k].a = a;
            e[k].b = b;
            e[k].order = k;
            k++;
        }
    }
    /* one edge per vertex pair, at its first use, as Blender's edge list */
    qsort(e, k, sizeof *e, cmp_edge_key);
    size_t u = 0;
    for (size_t i = 0; i < k; i++)
        if (u == 0 || e[i].key != e[u - 1].key)
            e[u++] = e[i];
    qsort(e, u, sizeof *e, cmp_edge_order);
    for (uint32_t v = 0; v < n; v++)
        parent[v] = v;
    for (size_t i = 0; i < u; i++)
        ds_join(parent, rank, e[i].a, e[i].b);
    /* the exporter's split vertices (seams, sharp edges) are one vertex in
     * the artist's mesh: join vertices at exactly the same position */
    for (uint32_t v = 0; v < n; v++)
        if (ex[v] != v)
            ds_join(parent, rank, ex[v], v);
    for (uint32_t t = 0; t < m->triangle_count; t++)
        out[t] = sp__hash_uint_to_float(ds_find(parent, m->indices[3 * (size_t)t]));
    free(parent);
    free(rank);
    free(ex);
    free(e);
    return SP_OK;
}

/* sp__mesh_topology as of commit f195974: both arrays (owned), NULL on out of
 * memory. */
static int oracle_topology(const sp__mesh *mesh, float **pointiness_out, float **islands_out)
{
    size_t pb = (size_t)mesh->vertex_count * sizeof(float);
    size_t ib = (size_t)mesh->triangle_count * sizeof(float);
    float *p = malloc(pb ? pb : 1), *r = malloc(ib ? ib : 1);
    if (!p || !r || pointiness(mesh, p) != SP_OK || islands(mesh, r) != SP_OK) {
        free(p);
        free(r);
        return -1;
    }
    *pointiness_out = p;
    *islands_out = r;
    return 0;
}

/* --- the comparison ------------------------------------------------------ */

/* sp__mesh_topology on m equals the oracle bit for bit and counts its bytes;
 * run again on a fresh copy of the results, it gives the same. */
static void check_mesh(sp__mesh *m, const char *what)
{
    float *want_p = NULL, *want_r = NULL;
    assert_int_equal(oracle_topology(m, &want_p, &want_r), 0);
    free(m->pointiness);
    free(m->island_random);
    m->pointiness = m->island_random = NULL;
    size_t bytes = m->bytes;
    assert_int_equal(sp__mesh_topology(m), SP_OK);
    assert_non_null(m->pointiness);
    assert_non_null(m->island_random);
    size_t nv = m->vertex_count, nt = m->triangle_count;
    assert_int_equal(m->bytes, bytes + (nv + nt) * sizeof(float));
    for (size_t v = 0; v < nv; v++)
        if (memcmp(&want_p[v], &m->pointiness[v], sizeof(float)) != 0)
            fail_msg("%s: vertex %zu: pointiness %.9g, oracle %.9g", what, v,
                     (double)m->pointiness[v], (double)want_p[v]);
    for (size_t t = 0; t < nt; t++)
        if (memcmp(&want_r[t], &m->island_random[t], sizeof(float)) != 0)
            fail_msg("%s: triangle %zu: random per island %.9g, oracle %.9g", what, t,
                     (double)m->island_random[t], (double)want_r[t]);
    free(want_p);
    free(want_r);
}

/* What a test mesh is: its counts and its islands (up to 64 counted). */
static void describe(const sp__mesh *m, const char *what)
{
    size_t islands = 0;
    float *seen = malloc(((size_t)m->triangle_count + 1) * sizeof *seen);
    assert_non_null(seen);
    for (uint32_t t = 0; t < m->triangle_count; t++) {
        size_t k = 0;
        while (k < islands && memcmp(&seen[k], &m->island_random[t], sizeof(float)) != 0)
            k++;
        if (k == islands && islands < 64)
            seen[islands++] = m->island_random[t];
    }
    printf("%s: %u vertices, %u triangles, %zu%s islands\n", what, m->vertex_count,
           m->triangle_count, islands, islands == 64 ? "+" : "");
    free(seen);
}

/* --- meshes -------------------------------------------------------------- */

/* A flat n x n grid on exact binary fractions (n a power of two): the
 * vertices of each diagonal have the same coordinate sum, bit for bit (the
 * weld's sort key ties across the whole mesh). */
static void flat_grid(sp__mesh *m, uint32_t n, int split)
{
    tu_mesh_grid(m, n, 0, split);
    for (uint32_t v = 0; v < m->vertex_count; v++)
        m->positions[3 * (size_t)v + 2] = 0.0f;
}

/* The seam copies of a split grid moved by `dx` in x (nextafter steps when
 * dx is 0 and steps > 0): within the weld distance but not at the same
 * position, or apart. */
static void nudge_seam(sp__mesh *m, uint32_t n, float dx, int steps)
{
    uint32_t row = n + 1;
    for (uint32_t j = 0; j <= n; j++) {
        float *p = m->positions + 3 * ((size_t)row * row + j);
        if (steps)
            for (int s = 0; s < steps; s++)
                p[0] = nextafterf(p[0], 1.0f);
        else
            p[0] += dx;
    }
}

/* A fan: one centre vertex and a ring of n, closed (the centre has n
 * neighbours), plus the ring's copy welded onto it (every ring vertex twice). */
static void fan(sp__mesh *m, uint32_t n)
{
    tu_mesh_alloc(m, 1 + 2 * n, 2 * n, 1, 0);
    m->positions[2] = 0.3f;
    m->normals[2] = 1.0f;
    for (uint32_t k = 0; k < n; k++) {
        float a = 6.2831853f * (float)k / (float)n;
        for (uint32_t c = 0; c < 2; c++) {
            float *p = m->positions + 3 * (size_t)(1 + k + c * n);
            p[0] = cosf(a);
            p[1] = sinf(a);
            p[2] = 0.1f * (float)(k % 3);
            m->normals[3 * (size_t)(1 + k + c * n) + 2] = 1.0f;
        }
        uint32_t next = (k + 1) % n;
        uint32_t *t = m->indices + 6 * (size_t)k;
        t[0] = 0, t[1] = 1 + k, t[2] = 1 + next;           /* the top */
        t[3] = 1 + next + n, t[4] = 1 + k + n, t[5] = 0;   /* the copy, reversed */
    }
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
            describe(&m, what);
            sp__mesh_free(&m);
        }
    sp__mesh m;
    tu_mesh_grid(&m, 300, 1, 1);
    check_mesh(&m, "grid 300");
    sp__mesh_free(&m);
}

static void test_welded_seams(void **state)
{
    (void)state;
    static const struct { float dx; int steps; const char *what; } cases[] = {
        {0.0f, 1, "seam one ulp apart (welded, not the same position)"},
        {0.0f, 3, "seam three ulps apart"},
        {1e-5f, 0, "seam 1e-5 apart (the sums differ by more than the weld's window)"},
        {0.01f, 0, "seam 1 cm apart (not welded: two islands)"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        sp__mesh m;
        tu_mesh_grid(&m, 40, 0, 1);
        nudge_seam(&m, 40, cases[i].dx, cases[i].steps);
        check_mesh(&m, cases[i].what);
        describe(&m, cases[i].what);
        sp__mesh_free(&m);
    }
}

static void test_tied_sums(void **state)
{
    (void)state;
    for (int split = 0; split < 2; split++) {
        sp__mesh m;
        flat_grid(&m, 64, split);
        check_mesh(&m, split ? "flat grid with a seam" : "flat grid");
        sp__mesh_free(&m);
    }
    /* Clusters of vertices on a lattice of 2^-15 steps about the size of the weld
     * distance: many sums tie, and a vertex is within the weld
     * distance of several later ones that are not within it of each other
     * (which one it welds to decides its chain). */
    for (int k = 0; k < 3; k++) {
        sp__mesh c;
        uint32_t nv = 3000, nt = 4000;
        tu_mesh_alloc(&c, nv, nt, 0, 0);
        uint64_t r = 77 + (uint64_t)k;
        for (uint32_t v = 0; v < nv; v++)
            for (int q = 0; q < 3; q++) {
                r = r * 6364136223846793005u + 1442695040888963407u;
                uint32_t x = (uint32_t)(r >> 33);
                c.positions[3 * (size_t)v + q] =
                    0.5f * (float)(x % 3) + (float)((x >> 8) % 16) * (1.0f / 32768.0f);
            }
        for (uint32_t t = 0; t < 3 * nt; t++) {
            r = r * 6364136223846793005u + 1442695040888963407u;
            c.indices[t] = (uint32_t)(r >> 33) % nv;
        }
        check_mesh(&c, "lattice clusters");
        sp__mesh_free(&c);
    }
    /* Permuted coordinates: the same sum at other positions. */
    sp__mesh m;
    tu_mesh_alloc(&m, 12, 4, 0, 0);
    static const float p[12][3] = {
        {0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {1, 0, 2}, {0, 2, 1}, {2, 1, 0},
        {0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {1, 0, 2}, {0, 2, 1}, {2, 1, 0},
    };
    memcpy(m.positions, p, sizeof p);
    static const uint32_t t[12] = {0, 1, 2, 3, 4, 5, 6, 8, 7, 9, 10, 11};
    memcpy(m.indices, t, sizeof t);
    check_mesh(&m, "permuted coordinates");
    sp__mesh_free(&m);
}

static void test_degenerate_and_duplicates(void **state)
{
    (void)state;
    sp__mesh m;
    /* Repeated vertices in triangles, and triangles between the seam's
     * copies (zero-length welded edges). */
    tu_mesh_grid(&m, 20, 0, 1);
    for (uint32_t t = 0; t < m.triangle_count; t += 5)
        m.indices[3 * (size_t)t + 2] = m.indices[3 * (size_t)t];
    uint32_t row = 21;
    for (uint32_t j = 0; j + 1 <= 20; j += 3) {
        uint32_t *ix = m.indices + 3 * (size_t)(7 * j + 1);
        ix[0] = j * row + 10;          /* a seam vertex */
        ix[1] = row * row + j;         /* its copy */
        ix[2] = row * row + j + 1;
    }
    check_mesh(&m, "grid with degenerate triangles");
    sp__mesh_free(&m);
    /* Every vertex duplicated, the copies unused or used by other triangles. */
    fan(&m, 7);
    check_mesh(&m, "fan of 7");
    sp__mesh_free(&m);
    fan(&m, 300);
    check_mesh(&m, "fan of 300 (a vertex of 600 edges)");
    sp__mesh_free(&m);
    /* No triangles; no vertices. */
    tu_mesh_alloc(&m, 5, 0, 0, 0);
    check_mesh(&m, "no triangles");
    sp__mesh_free(&m);
    tu_mesh_alloc(&m, 0, 0, 0, 0);
    check_mesh(&m, "empty");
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
        tu_mesh_soup(&m, cases[i].nv, cases[i].nt, cases[i].normals, 2000 + i);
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
        cmocka_unit_test(test_welded_seams),
        cmocka_unit_test(test_tied_sums),
        cmocka_unit_test(test_degenerate_and_duplicates),
        cmocka_unit_test(test_soups),
        cmocka_unit_test(test_primitives),
        cmocka_unit_test(test_bundled_meshes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
