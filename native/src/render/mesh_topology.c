/*
 * Geometry Pointiness and Random Per Island (mesh.h, sp__mesh_topology):
 * Cycles 3.4's per-vertex convexity and per-island random value, computed
 * from a mesh's triangles the way Cycles computes them from a Blender mesh,
 * with hash tables and adjacency lists where Cycles sorts (the same bits:
 * tests/test_mesh_topology.c keeps the sorting code as its oracle).
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render/mesh.h"
#include "render/shader/hash.h"

static const float *vpos(const sp__mesh *m, uint32_t v) { return m->positions + 3 * (size_t)v; }

#define EMPTY UINT32_MAX

static uint64_t mix64(uint64_t h)
{
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdu;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53u;
    return h ^ (h >> 33);
}

/* An open-addressing table of at least 2 n slots (a power of two), EMPTY. */
static uint32_t *table_new(size_t n, size_t *mask)
{
    size_t slots = 16;
    while (slots < 2 * n)
        slots *= 2;
    uint32_t *t = malloc(slots * sizeof *t);
    if (t)
        memset(t, 0xff, slots * sizeof *t);
    *mask = slots - 1;
    return t;
}

static uint64_t pos_hash(const float *p)
{
    uint64_t h = 0x9e3779b97f4a7c15u;
    for (int k = 0; k < 3; k++) {
        float c = p[k] == 0.0f ? 0.0f : p[k];   /* -0 and +0 are one position */
        uint32_t w;
        memcpy(&w, &c, sizeof w);
        h = mix64(h ^ w);
    }
    return h;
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
 * vertices of one Blender vertex; -0 and +0 are equal), through a table of
 * the first vertex of each position. */
static sp_status exact_groups(const sp__mesh *m, uint32_t *ex)
{
    size_t mask;
    uint32_t *t = table_new(m->vertex_count, &mask);
    if (!t)
        return SP_ERROR_OUT_OF_MEMORY;
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        const float *p = vpos(m, v);
        size_t s = (size_t)pos_hash(p) & mask;
        for (;; s = (s + 1) & mask) {
            if (t[s] == EMPTY) {
                t[s] = ex[v] = v;
                break;
            }
            const float *q = vpos(m, t[s]);
            if (q[0] == p[0] && q[1] == p[1] && q[2] == p[2]) {
                ex[v] = t[s];
                break;
            }
        }
    }
    free(t);
    return SP_OK;
}

/* The weld's buckets: vertices grouped by floor(sum / (4 FLT_EPSILON)) of
 * their coordinate sum (clamped far out), each bucket's vertices in
 * increasing index, found through a table of bucket numbers. */
#define CELL_LIMIT ((int64_t)1 << 60)
static int64_t sum_cell(float sum)
{
    double c = floor((double)sum * (1.0 / (4.0 * FLT_EPSILON)));   /* exact: a power of 2 */
    return !(c < (double)CELL_LIMIT) ? CELL_LIMIT : c < -(double)CELL_LIMIT ? -CELL_LIMIT
                                                                           : (int64_t)c;
}

typedef struct buckets {
    int64_t *cell;      /* per bucket */
    uint32_t *start;    /* per bucket + 1: its vertices in vert[start[b] .. start[b + 1]) */
    uint32_t *vert;
    uint32_t *table;
    size_t mask;
} buckets;

static uint32_t bucket_of(const buckets *b, int64_t cell)
{
    size_t s = (size_t)mix64((uint64_t)cell) & b->mask;
    for (; b->table[s] != EMPTY; s = (s + 1) & b->mask)
        if (b->cell[b->table[s]] == cell)
            return b->table[s];
    return EMPTY;
}

/*
 * orig[v]: the welded representative of v (attr_create_pointiness step 1).
 * Cycles sorts the vertices by (x + y + z, index) and welds each vertex to
 * the first one after it in that order whose sum is within 3 FLT_EPSILON
 * and whose squared distance is below FLT_EPSILON, then follows the chains.
 * The same without the sort: a vertex's window lies in its own bucket and
 * the next (a float difference <= 3 FLT_EPSILON is an exact one below
 * 4 FLT_EPSILON), so the first such vertex is the least, in (sum, index),
 * of those candidates that come after it and pass both tests.
 */
static sp_status weld(const sp__mesh *m, uint32_t *orig)
{
    uint32_t n = m->vertex_count;
    float *sum = malloc((n ? n : 1) * sizeof *sum);
    uint32_t *vb = malloc((n ? n : 1) * sizeof *vb);   /* vertex -> bucket */
    buckets b;
    b.cell = malloc((n ? n : 1) * sizeof *b.cell);
    b.start = calloc((size_t)n + 2, sizeof *b.start);
    b.vert = malloc((n ? n : 1) * sizeof *b.vert);
    b.table = table_new(n, &b.mask);
    sp_status st = SP_ERROR_OUT_OF_MEMORY;
    if (!sum || !vb || !b.cell || !b.start || !b.vert || !b.table)
        goto done;
    uint32_t nb = 0;
    for (uint32_t v = 0; v < n; v++) {
        const float *p = vpos(m, v);
        sum[v] = p[0] + p[1] + p[2];
        int64_t c = sum_cell(sum[v]);
        size_t s = (size_t)mix64((uint64_t)c) & b.mask;
        while (b.table[s] != EMPTY && b.cell[b.table[s]] != c)
            s = (s + 1) & b.mask;
        if (b.table[s] == EMPTY) {
            b.cell[nb] = c;
            b.table[s] = nb++;
        }
        vb[v] = b.table[s];
        b.start[vb[v] + 2]++;
    }
    for (uint32_t i = 2; i <= nb; i++)   /* counts -> starts (shifted by one) */
        b.start[i] += b.start[i - 1];
    for (uint32_t v = 0; v < n; v++)
        b.vert[b.start[vb[v] + 1]++] = v;   /* now start[k + 1] ends bucket k */
    for (uint32_t v = 0; v < n; v++) {
        const float *p = vpos(m, v);
        uint32_t best = EMPTY;
        int64_t c = b.cell[vb[v]];
        uint32_t list[2] = {vb[v], c < CELL_LIMIT ? bucket_of(&b, c + 1) : EMPTY};
        for (int l = 0; l < 2; l++) {
            if (list[l] == EMPTY)
                continue;
            for (uint32_t i = b.start[list[l]]; i < b.start[list[l] + 1]; i++) {
                uint32_t j = b.vert[i];
                if (!(sum[j] > sum[v] || (sum[j] == sum[v] && j > v)))
                    continue;   /* not after v in the order */
                if (sum[j] - sum[v] > 3 * FLT_EPSILON)
                    continue;   /* beyond the window */
                if (best != EMPTY && !(sum[j] < sum[best] || (sum[j] == sum[best] && j < best)))
                    continue;   /* not the first */
                const float *q = vpos(m, j);
                float dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
                if (dx * dx + dy * dy + dz * dz < FLT_EPSILON)
                    best = j;
            }
        }
        orig[v] = best == EMPTY ? v : best;
    }
    for (uint32_t v = 0; v < n; v++) { /* each to the end of its chain */
        uint32_t o = orig[v];
        while (o != orig[o])
            o = orig[o];
        orig[v] = o;
    }
    st = SP_OK;
done:
    free(sum);
    free(vb);
    free(b.cell);
    free(b.start);
    free(b.vert);
    free(b.table);
    return st;
}

static void sort_u32(uint32_t *a, uint32_t n)
{
    for (uint32_t i = 1; i < n; i++) {   /* insertion: a vertex has few neighbours */
        uint32_t x = a[i], j = i;
        for (; j > 0 && a[j - 1] > x; j--)
            a[j] = a[j - 1];
        a[j] = x;
    }
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

/*
 * The distinct neighbours of every welded vertex, in increasing index
 * (adjacency lists: nb[start[v] .. start[v] + deg[v])).  Cycles walks the
 * distinct edges sorted by (min, max) and adds each to both ends: a vertex
 * sees its neighbours in increasing index, the order of the lists.
 */
static sp_status neighbours(const sp__mesh *m, const uint32_t *orig, uint32_t **start_out,
                            uint32_t **deg_out, uint32_t **nb_out)
{
    uint32_t n = m->vertex_count;
    uint32_t *start = calloc((size_t)n + 1, sizeof *start);
    uint32_t *deg = calloc(n ? n : 1, sizeof *deg);
    uint32_t *nb = malloc((6 * (size_t)m->triangle_count + 1) * sizeof *nb);
    if (!start || !deg || !nb) {
        free(start);
        free(deg);
        free(nb);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (int pass = 0; pass < 2; pass++) {
        for (uint32_t t = 0; t < m->triangle_count; t++) {
            const uint32_t *ix = m->indices + 3 * (size_t)t;
            if (degenerate(ix))
                continue;
            for (int c = 0; c < 3; c++) {
                uint32_t a = orig[ix[c]], b = orig[ix[(c + 1) % 3]];
                if (a == b) /* a zero-length edge (no direction) */
                    continue;
                if (pass == 0) {
                    start[a + 1]++;
                    start[b + 1]++;
                } else {
                    nb[start[a] + deg[a]++] = b;
                    nb[start[b] + deg[b]++] = a;
                }
            }
        }
        if (pass == 0)
            for (uint32_t v = 0; v < n; v++)
                start[v + 1] += start[v];
    }
    for (uint32_t v = 0; v < n; v++) {
        uint32_t *l = nb + start[v], d = deg[v], u = 0;
        if (d > 32)
            qsort(l, d, sizeof *l, cmp_u32);
        else
            sort_u32(l, d);
        for (uint32_t i = 0; i < d; i++)
            if (u == 0 || l[i] != l[u - 1])
                l[u++] = l[i];
        deg[v] = u;
    }
    *start_out = start;
    *deg_out = deg;
    *nb_out = nb;
    return SP_OK;
}

static sp_status pointiness(const sp__mesh *m, const uint32_t *ex, float *out)
{
    uint32_t n = m->vertex_count;
    uint32_t *orig = malloc((n ? n : 1) * sizeof *orig);
    sp__v3 *vn = malloc((n ? n : 1) * sizeof *vn);
    float *raw = calloc(n ? n : 1, sizeof *raw);
    sp__v3 *wn = calloc(n ? n : 1, sizeof *wn);
    uint32_t *start = NULL, *deg = NULL, *nb = NULL;
    sp_status st = SP_ERROR_OUT_OF_MEMORY;
    if (!orig || !vn || !raw || !wn || weld(m, orig) != SP_OK ||
        neighbours(m, orig, &start, &deg, &nb) != SP_OK)
        goto done;
    /* step 2: the welded normals: the sum of the Blender vertices' normals */
    blender_vertex_normals(m, ex, vn);
    for (uint32_t v = 0; v < n; v++)
        if (ex[v] == v)
            wn[orig[v]] = sp__v3_add(wn[orig[v]], vn[v]);
    for (uint32_t v = 0; v < n; v++)
        if (orig[v] == v)
            vn[v] = sp__v3_normalize(wn[v]);
    /* step 3: the single-ring estimate: the mean direction to the distinct
     * welded neighbours (each edge's direction from its lower end to its
     * higher, added at the lower and subtracted at the higher) */
    for (uint32_t v = 0; v < n; v++) {
        if (orig[v] != v || deg[v] == 0)
            continue;
        sp__v3 acc = sp__v3_make(0, 0, 0);
        for (uint32_t i = start[v]; i < start[v] + deg[v]; i++) {
            uint32_t w = nb[i];
            if (w > v)
                acc = sp__v3_add(acc, sp__v3_normalize(sp__v3_sub(v3_at(vpos(m, w)),
                                                                  v3_at(vpos(m, v)))));
            else
                acc = sp__v3_sub(acc, sp__v3_normalize(sp__v3_sub(v3_at(vpos(m, v)),
                                                                  v3_at(vpos(m, w)))));
        }
        raw[v] = safe_acosf(sp__v3_dot(vn[v], sp__v3_scale(acc, 1.0f / (float)deg[v]))) *
                 (1.0f / SP__PI);
    }
    /* step 4: blurred over the edges, then copied to the duplicates */
    for (uint32_t v = 0; v < n; v++) {
        float o = raw[v];
        for (uint32_t i = start[v]; i < start[v] + deg[v]; i++)
            o += raw[nb[i]];
        out[v] = o / (float)(deg[v] + 1);
    }
    for (uint32_t v = 0; v < n; v++)
        out[v] = out[orig[v]];
    st = SP_OK;
done:
    free(orig);
    free(vn);
    free(raw);
    free(wn);
    free(start);
    free(deg);
    free(nb);
    return st;
}

/* Random Per Island: the union of the triangles' edges (Blender's edge
 * list joins each vertex pair once, at its first use; joining it again is
 * a no-op of the disjoint set, so every edge is joined as it comes), then
 * of the vertices at the same position. */
static sp_status islands(const sp__mesh *m, const uint32_t *ex, float *out)
{
    uint32_t n = m->vertex_count;
    uint32_t *parent = malloc((n ? n : 1) * sizeof *parent);
    uint8_t *rank = calloc(n ? n : 1, 1);
    if (!parent || !rank) {
        free(parent);
        free(rank);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (uint32_t v = 0; v < n; v++)
        parent[v] = v;
    for (uint32_t t = 0; t < m->triangle_count; t++) {
        const uint32_t *ix = m->indices + 3 * (size_t)t;
        if (degenerate(ix))
            continue;
        for (int c = 0; c < 3; c++)
            ds_join(parent, rank, ix[c], ix[(c + 1) % 3]);
    }
    /* the exporter's split vertices (seams, sharp edges) are one vertex in
     * the artist's mesh: join vertices at exactly the same position */
    for (uint32_t v = 0; v < n; v++)
        if (ex[v] != v)
            ds_join(parent, rank, ex[v], v);
    for (uint32_t t = 0; t < m->triangle_count; t++)
        out[t] = sp__hash_uint_to_float(ds_find(parent, m->indices[3 * (size_t)t]));
    free(parent);
    free(rank);
    return SP_OK;
}

sp_status sp__mesh_topology(sp__mesh *mesh)
{
    if (mesh->pointiness && mesh->island_random)
        return SP_OK;
    size_t pb = (size_t)mesh->vertex_count * sizeof(float);
    size_t ib = (size_t)mesh->triangle_count * sizeof(float);
    float *p = malloc(pb ? pb : 1), *r = malloc(ib ? ib : 1);
    uint32_t *ex = malloc(mesh->vertex_count ? mesh->vertex_count * sizeof *ex : 1);
    if (!p || !r || !ex || exact_groups(mesh, ex) != SP_OK ||
        pointiness(mesh, ex, p) != SP_OK || islands(mesh, ex, r) != SP_OK) {
        free(p);
        free(r);
        free(ex);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    free(ex);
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
