/*
 * Geometry Pointiness and Random Per Island (mesh.h, sp__mesh_topology):
 * Cycles 3.4's per-vertex convexity and per-island random value, computed
 * from a mesh's triangles the way Cycles computes them from a Blender mesh.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render/mesh.h"
#include "render/shader/hash.h"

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

sp_status sp__mesh_topology(sp__mesh *mesh)
{
    if (mesh->pointiness && mesh->island_random)
        return SP_OK;
    size_t pb = (size_t)mesh->vertex_count * sizeof(float);
    size_t ib = (size_t)mesh->triangle_count * sizeof(float);
    float *p = malloc(pb ? pb : 1), *r = malloc(ib ? ib : 1);
    if (!p || !r || pointiness(mesh, p) != SP_OK || islands(mesh, r) != SP_OK) {
        free(p);
        free(r);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    free(mesh->pointiness);
    free(mesh->island_random);
    mesh->pointiness = p;
    mesh->island_random = r;
    mesh->bytes += pb + ib;
    return SP_OK;
}

void sp__mesh_topology_at(const sp__mesh *mesh, uint32_t prim, float u, float v,
                          float *pointiness, float *island_random)
{
    if (!mesh->pointiness || !mesh->island_random || prim >= mesh->triangle_count) {
        *pointiness = 0.5f;
        *island_random = 0.0f;
        return;
    }
    const uint32_t *ix = mesh->indices + 3 * (size_t)prim;
    *pointiness = (1.0f - u - v) * mesh->pointiness[ix[0]] + u * mesh->pointiness[ix[1]] +
                  v * mesh->pointiness[ix[2]];
    *island_random = mesh->island_random[prim];
}
