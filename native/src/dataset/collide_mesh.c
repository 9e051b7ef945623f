/*
 * collide_mesh.c - collision meshes, their hierarchies and the exact
 * mesh-against-mesh test of placement (collide_mesh.h).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "dataset/collide_mesh.h"
#include "dataset/placement.h"

/* --- small vector helpers --------------------------------------------------- */

static void sub3(const double a[3], const double b[3], double o[3])
{
    o[0] = a[0] - b[0];
    o[1] = a[1] - b[1];
    o[2] = a[2] - b[2];
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static double clamp01(double x) { return x < 0 ? 0 : (x > 1 ? 1 : x); }

static void xform(const double m[16], const double p[3], double o[3])
{
    for (int i = 0; i < 3; i++)
        o[i] = m[4 * i] * p[0] + m[4 * i + 1] * p[1] + m[4 * i + 2] * p[2] + m[4 * i + 3];
}

/* --- triangle tests ------------------------------------------------------------ */

/* Segment p..q against triangle t (Moller-Trumbore, closed). */
static int segment_hits(const double p[3], const double q[3], const double t[3][3])
{
    double d[3], e1[3], e2[3], h[3], s[3], qv[3];
    sub3(q, p, d);
    sub3(t[1], t[0], e1);
    sub3(t[2], t[0], e2);
    cross3(d, e2, h);
    double a = dot3(e1, h);
    double scale = dot3(e1, e1) * dot3(d, d);
    if (a * a <= 1e-24 * scale * dot3(e2, e2) || a == 0)
        return 0; /* parallel (a coplanar contact: measure zero) */
    double f = 1.0 / a;
    sub3(p, t[0], s);
    double u = f * dot3(s, h);
    if (u < 0 || u > 1)
        return 0;
    cross3(s, e1, qv);
    double v = f * dot3(d, qv);
    if (v < 0 || u + v > 1)
        return 0;
    double w = f * dot3(e2, qv);
    return w >= 0 && w <= 1;
}

int sp__tri_tri_cross(const double a[3][3], const double b[3][3])
{
    for (int k = 0; k < 3; k++) {
        if (segment_hits(a[k], a[(k + 1) % 3], b))
            return 1;
        if (segment_hits(b[k], b[(k + 1) % 3], a))
            return 1;
    }
    return 0;
}

/* The point of triangle t closest to p (by the Voronoi regions of the
 * vertices, edges and face). */
static void closest_on_triangle(const double p[3], const double t[3][3], double out[3])
{
    double ab[3], ac[3], ap[3], bp[3], cp[3];
    sub3(t[1], t[0], ab);
    sub3(t[2], t[0], ac);
    sub3(p, t[0], ap);
    double d1 = dot3(ab, ap), d2 = dot3(ac, ap);
    if (d1 <= 0 && d2 <= 0) {
        memcpy(out, t[0], 3 * sizeof *out);
        return;
    }
    sub3(p, t[1], bp);
    double d3 = dot3(ab, bp), d4 = dot3(ac, bp);
    if (d3 >= 0 && d4 <= d3) {
        memcpy(out, t[1], 3 * sizeof *out);
        return;
    }
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        double v = d1 / (d1 - d3);
        for (int i = 0; i < 3; i++)
            out[i] = t[0][i] + v * ab[i];
        return;
    }
    sub3(p, t[2], cp);
    double d5 = dot3(ab, cp), d6 = dot3(ac, cp);
    if (d6 >= 0 && d5 <= d6) {
        memcpy(out, t[2], 3 * sizeof *out);
        return;
    }
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        double w = d2 / (d2 - d6);
        for (int i = 0; i < 3; i++)
            out[i] = t[0][i] + w * ac[i];
        return;
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        for (int i = 0; i < 3; i++)
            out[i] = t[1][i] + w * (t[2][i] - t[1][i]);
        return;
    }
    double den = va + vb + vc;
    if (!(den > 0)) { /* a degenerate triangle: its first vertex */
        memcpy(out, t[0], 3 * sizeof *out);
        return;
    }
    double v = vb / den, w = vc / den;
    for (int i = 0; i < 3; i++)
        out[i] = t[0][i] + ab[i] * v + ac[i] * w;
}

/* The squared distance between segments p1..q1 and p2..q2. */
static double segment_segment2(const double p1[3], const double q1[3], const double p2[3],
                               const double q2[3])
{
    double d1[3], d2[3], r[3];
    sub3(q1, p1, d1);
    sub3(q2, p2, d2);
    sub3(p1, p2, r);
    double a = dot3(d1, d1), e = dot3(d2, d2), f = dot3(d2, r);
    double s, t;
    if (a <= 1e-300 && e <= 1e-300) {
        s = t = 0;
    } else if (a <= 1e-300) {
        s = 0;
        t = clamp01(f / e);
    } else {
        double c = dot3(d1, r);
        if (e <= 1e-300) {
            t = 0;
            s = clamp01(-c / a);
        } else {
            double b = dot3(d1, d2), den = a * e - b * b;
            s = den > 0 ? clamp01((b * f - c * e) / den) : 0;
            t = (b * s + f) / e;
            if (t < 0) {
                t = 0;
                s = clamp01(-c / a);
            } else if (t > 1) {
                t = 1;
                s = clamp01((b - c) / a);
            }
        }
    }
    double c1[3], c2[3], w[3];
    for (int i = 0; i < 3; i++) {
        c1[i] = p1[i] + d1[i] * s;
        c2[i] = p2[i] + d2[i] * t;
    }
    sub3(c1, c2, w);
    return dot3(w, w);
}

double sp__tri_tri_distance(const double a[3][3], const double b[3][3])
{
    if (sp__tri_tri_cross(a, b))
        return 0;
    double best = INFINITY;
    for (int k = 0; k < 3; k++) {
        double c[3], w[3];
        closest_on_triangle(a[k], b, c);
        sub3(a[k], c, w);
        best = fmin(best, dot3(w, w));
        closest_on_triangle(b[k], a, c);
        sub3(b[k], c, w);
        best = fmin(best, dot3(w, w));
        for (int l = 0; l < 3; l++)
            best = fmin(best, segment_segment2(a[k], a[(k + 1) % 3], b[l], b[(l + 1) % 3]));
    }
    return sqrt(best);
}

/* --- building ------------------------------------------------------------------ */

typedef struct key_idx {
    double key;
    uint32_t idx;
} key_idx;

static int cmp_key(const void *pa, const void *pb)
{
    const key_idx *a = pa, *b = pb;
    if (a->key < b->key)
        return -1;
    if (a->key > b->key)
        return 1;
    return (a->idx > b->idx) - (a->idx < b->idx);
}

enum { LEAF_SIZE = 4 };

static void tri_bounds(const sp__cmesh *m, uint32_t t, double lo[3], double hi[3])
{
    for (int k = 0; k < 3; k++) {
        const double *p = &m->v[3 * m->tri[3 * t + k]];
        for (int i = 0; i < 3; i++) {
            lo[i] = fmin(lo[i], p[i]);
            hi[i] = fmax(hi[i], p[i]);
        }
    }
}

static void build_node(sp__cmesh *m, size_t ni, uint32_t first, uint32_t count,
                       const double *cent, key_idx *scratch)
{
    sp__cnode *n = &m->node[ni];
    double clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < 3; i++) {
        n->lo[i] = INFINITY;
        n->hi[i] = -INFINITY;
    }
    for (uint32_t k = first; k < first + count; k++) {
        uint32_t t = m->order[k];
        tri_bounds(m, t, n->lo, n->hi);
        for (int i = 0; i < 3; i++) {
            clo[i] = fmin(clo[i], cent[3 * t + i]);
            chi[i] = fmax(chi[i], cent[3 * t + i]);
        }
    }
    if (count <= LEAF_SIZE) {
        n->first = first;
        n->count = count;
        n->left = 0;
        return;
    }
    int axis = 0;
    for (int i = 1; i < 3; i++)
        if (chi[i] - clo[i] > chi[axis] - clo[axis])
            axis = i;
    for (uint32_t k = 0; k < count; k++) {
        uint32_t t = m->order[first + k];
        scratch[k] = (key_idx){cent[3 * t + axis], t};
    }
    qsort(scratch, count, sizeof *scratch, cmp_key);
    for (uint32_t k = 0; k < count; k++)
        m->order[first + k] = scratch[k].idx;
    uint32_t half = count / 2;
    size_t left = m->nnode;
    m->nnode += 2;
    n->first = 0;
    n->count = 0;
    n->left = (uint32_t)left;
    build_node(m, left, first, half, cent, scratch);
    build_node(m, left + 1, first + half, count - half, cent, scratch);
}

typedef struct edge_key {
    uint32_t a, b;
} edge_key;

static int cmp_edge(const void *pa, const void *pb)
{
    const edge_key *a = pa, *b = pb;
    if (a->a != b->a)
        return a->a < b->a ? -1 : 1;
    return (a->b > b->b) - (a->b < b->b);
}

/* Every (undirected) edge exactly twice. */
static int mesh_closed(const sp__cmesh *m, int *oom)
{
    size_t ne = 3 * m->nt;
    edge_key *e = malloc((ne ? ne : 1) * sizeof *e);
    if (!e) {
        *oom = 1;
        return 0;
    }
    for (size_t t = 0; t < m->nt; t++)
        for (int k = 0; k < 3; k++) {
            uint32_t a = m->tri[3 * t + k], b = m->tri[3 * t + (k + 1) % 3];
            e[3 * t + k] = a < b ? (edge_key){a, b} : (edge_key){b, a};
        }
    qsort(e, ne, sizeof *e, cmp_edge);
    int closed = ne > 0;
    for (size_t i = 0; i < ne && closed;) {
        size_t j = i;
        while (j < ne && e[j].a == e[i].a && e[j].b == e[i].b)
            j++;
        if (j - i != 2)
            closed = 0;
        i = j;
    }
    free(e);
    return closed;
}

sp_status sp__cmesh_new(const double *v, size_t nv, const uint32_t *tri, size_t nt,
                        sp__cmesh **out)
{
    *out = NULL;
    if (nt == 0 || nv == 0 || nt > UINT32_MAX / 4)
        return SP_ERROR_INVALID_INPUT;
    for (size_t k = 0; k < 3 * nt; k++)
        if (tri[k] >= nv)
            return SP_ERROR_INVALID_INPUT;
    sp__cmesh *m = calloc(1, sizeof *m);
    if (!m)
        return SP_ERROR_OUT_OF_MEMORY;
    m->nv = nv;
    m->nt = nt;
    m->v = malloc(3 * nv * sizeof *m->v);
    m->tri = malloc(3 * nt * sizeof *m->tri);
    m->order = malloc(nt * sizeof *m->order);
    m->node = calloc(2 * nt, sizeof *m->node);
    double *cent = malloc(3 * nt * sizeof *cent);
    key_idx *scratch = malloc(nt * sizeof *scratch);
    if (!m->v || !m->tri || !m->order || !m->node || !cent || !scratch) {
        free(cent);
        free(scratch);
        sp__cmesh_free(m);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    memcpy(m->v, v, 3 * nv * sizeof *m->v);
    memcpy(m->tri, tri, 3 * nt * sizeof *m->tri);
    for (size_t t = 0; t < nt; t++) {
        m->order[t] = (uint32_t)t;
        for (int i = 0; i < 3; i++)
            cent[3 * t + i] = (m->v[3 * tri[3 * t] + i] + m->v[3 * tri[3 * t + 1] + i] +
                               m->v[3 * tri[3 * t + 2] + i]) / 3.0;
    }
    m->nnode = 1;
    build_node(m, 0, 0, (uint32_t)nt, cent, scratch);
    free(cent);
    free(scratch);
    int oom = 0;
    m->closed = mesh_closed(m, &oom);
    if (oom) {
        sp__cmesh_free(m);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    *out = m;
    return SP_OK;
}

void sp__cmesh_free(sp__cmesh *m)
{
    if (!m)
        return;
    free(m->v);
    free(m->tri);
    free(m->order);
    free(m->node);
    free(m);
}

/* --- loading ------------------------------------------------------------------- */

static uint32_t le32(const unsigned char *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

static sp_status load_spm(const char *path, sp__cmesh **out, const char **why)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        *why = "cannot open the mesh file";
        return SP_ERROR_IO;
    }
    unsigned char head[28];
    if (fread(head, 1, sizeof head, f) != sizeof head || memcmp(head, "SPMESH1", 8) != 0 ||
        le32(head + 8) != 1) {
        fclose(f);
        *why = "not a .spm mesh file (version 1)";
        return SP_ERROR_INVALID_INPUT;
    }
    uint32_t flags = le32(head + 12), nv = le32(head + 16), nt = le32(head + 20);
    if (nv == 0 || nt == 0) {
        fclose(f);
        *why = "the mesh has no triangles";
        return SP_ERROR_INVALID_INPUT;
    }
    long skip = 12L * ((flags & 1) != 0) + 8L * ((flags & 2) != 0) + 16L * ((flags & 4) != 0);
    float *pos = malloc((size_t)nv * 12);
    uint32_t *tri = malloc((size_t)nt * 12);
    double *v = malloc((size_t)nv * 3 * sizeof *v);
    sp_status st = SP_OK;
    if (!pos || !tri || !v) {
        st = SP_ERROR_OUT_OF_MEMORY;
    } else if (fread(pos, 12, nv, f) != nv ||
               fseek(f, skip * (long)nv, SEEK_CUR) != 0 || fread(tri, 12, nt, f) != nt) {
        *why = "the mesh file is truncated";
        st = SP_ERROR_INVALID_INPUT;
    }
    fclose(f);
    if (st == SP_OK) {
        for (size_t k = 0; k < 3 * (size_t)nv; k++) {
            unsigned char *b = (unsigned char *)&pos[k];
            uint32_t u = le32(b);
            float x;
            memcpy(&x, &u, sizeof x);
            v[k] = (double)x;
            if (!isfinite(v[k])) {
                *why = "the mesh has a non-finite position";
                st = SP_ERROR_INVALID_INPUT;
                break;
            }
        }
        for (size_t k = 0; st == SP_OK && k < 3 * (size_t)nt; k++) {
            tri[k] = le32((unsigned char *)&tri[k]);
            if (tri[k] >= nv) {
                *why = "a triangle names a vertex beyond the vertex count";
                st = SP_ERROR_INVALID_INPUT;
            }
        }
    }
    if (st == SP_OK)
        st = sp__cmesh_new(v, nv, tri, nt, out);
    free(pos);
    free(tri);
    free(v);
    return st;
}

sp_status sp__cmesh_load(const sp_database *db, const sp_model_info *m, sp__cmesh **out,
                         const char **why)
{
    *out = NULL;
    *why = NULL;
    if (m->geometry == SP_GEOMETRY_PRIMITIVE) {
        double h = 0.5 * (double)m->primitive_size;
        if (m->primitive == SP_PRIMITIVE_CUBE) {
            double v[24];
            for (int k = 0; k < 8; k++)
                for (int i = 0; i < 3; i++)
                    v[3 * k + i] = (k >> i & 1) ? h : -h;
            /* two counter-clockwise triangles per face, seen from outside */
            static const uint32_t t[36] = {0, 2, 3, 0, 3, 1,   4, 5, 7, 4, 7, 6,
                                           0, 1, 5, 0, 5, 4,   2, 6, 7, 2, 7, 3,
                                           0, 4, 6, 0, 6, 2,   1, 3, 7, 1, 7, 5};
            return sp__cmesh_new(v, 8, t, 12, out);
        }
        if (m->primitive == SP_PRIMITIVE_PLANE) {
            double v[12] = {-h, -h, 0, h, -h, 0, h, h, 0, -h, h, 0};
            static const uint32_t t[6] = {0, 1, 2, 0, 2, 3};
            return sp__cmesh_new(v, 4, t, 2, out);
        }
        return SP_OK; /* sphere, cylinder: the box */
    }
    if (!m->mesh_file) {
        *why = "the model has no mesh file";
        return SP_ERROR_INVALID_INPUT;
    }
    char *path = sp__asprintf("%s/%s", sp_database_dir(db), m->mesh_file);
    if (!path)
        return SP_ERROR_OUT_OF_MEMORY;
    sp_status st = load_spm(path, out, why);
    free(path);
    if (st == SP_ERROR_INVALID_INPUT && !*why)
        *why = "the mesh's triangles are not usable";
    return st;
}

/* --- queries ------------------------------------------------------------------- */

static void tri_world(const sp__cmesh *m, const double mat[16], uint32_t t, double out[3][3])
{
    for (int k = 0; k < 3; k++)
        xform(mat, &m->v[3 * m->tri[3 * t + k]], out[k]);
}

static int ray_box(const double o[3], const double inv[3], const double lo[3], const double hi[3])
{
    double t0 = 0, t1 = INFINITY;
    for (int i = 0; i < 3; i++) {
        double a = (lo[i] - o[i]) * inv[i], b = (hi[i] - o[i]) * inv[i];
        if (a > b) {
            double s = a;
            a = b;
            b = s;
        }
        t0 = fmax(t0, a);
        t1 = fmin(t1, b);
    }
    return t0 <= t1;
}

int sp__cmesh_inside(const sp__cmesh *m, const double p[3])
{
    /* a fixed direction no axis-aligned face or edge is parallel to */
    static const double dir[3] = {0.5773502691896257, 0.5773502691896258 * 0.8211,
                                  0.5773502691896258 * 1.1497};
    double inv[3] = {1 / dir[0], 1 / dir[1], 1 / dir[2]};
    double far[3];
    double len = 0;
    for (int i = 0; i < 3; i++)
        len = fmax(len, fmax(fabs(m->node[0].lo[i] - p[i]), fabs(m->node[0].hi[i] - p[i])));
    for (int i = 0; i < 3; i++)
        far[i] = p[i] + dir[i] * 4 * (len + 1);
    uint32_t stack[128];
    int sp = 0, hits = 0;
    stack[sp++] = 0;
    while (sp > 0) {
        const sp__cnode *n = &m->node[stack[--sp]];
        if (!ray_box(p, inv, n->lo, n->hi))
            continue;
        if (n->count) {
            for (uint32_t k = n->first; k < n->first + n->count; k++) {
                uint32_t t = m->order[k];
                double tr[3][3];
                for (int c = 0; c < 3; c++)
                    memcpy(tr[c], &m->v[3 * m->tri[3 * t + c]], sizeof tr[c]);
                hits += segment_hits(p, far, tr);
            }
        } else if (sp + 2 <= 128) {
            stack[sp++] = n->left + 1;
            stack[sp++] = n->left;
        }
    }
    return hits & 1;
}

static double extent2(const sp__cnode *n)
{
    double d[3];
    sub3(n->hi, n->lo, d);
    return dot3(d, d);
}

/* The inverse of the affine matrix m (row-major 4x4) into inv. */
static int invert_affine(const double m[16], double inv[16])
{
    double a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9],
           i = m[10];
    double A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
    double det = a * A + b * B + c * C;
    if (det == 0 || !isfinite(det))
        return 0;
    double r = 1 / det;
    double R[9] = {A * r, -(b * i - c * h) * r, (b * f - c * e) * r,
                   B * r, (a * i - c * g) * r,  -(a * f - c * d) * r,
                   C * r, -(a * h - b * g) * r, (a * e - b * d) * r};
    for (int k = 0; k < 3; k++) {
        for (int l = 0; l < 3; l++)
            inv[4 * k + l] = R[3 * k + l];
        inv[4 * k + 3] = -(R[3 * k] * m[3] + R[3 * k + 1] * m[7] + R[3 * k + 2] * m[11]);
    }
    inv[12] = inv[13] = inv[14] = 0;
    inv[15] = 1;
    return 1;
}

/* A vertex of `in` (under mi) inside closed `out` (under mo). */
static int vertex_inside(const sp__cmesh *in, const double mi[16], const sp__cmesh *out,
                         const double mo[16])
{
    if (!out->closed)
        return 0;
    double inv[16], w[3], l[3];
    if (!invert_affine(mo, inv))
        return 0;
    xform(mi, &in->v[0], w);
    xform(inv, w, l);
    return sp__cmesh_inside(out, l);
}

/* A mesh's matrix split once per query: unit axes and their lengths, so
 * that a node's box is its centre moved and its half extents scaled. */
typedef struct frame {
    const double *m;
    double axis[3][3];
    double len[3];
} frame;

static void frame_of(const double m[16], frame *f)
{
    f->m = m;
    for (int j = 0; j < 3; j++) {
        double v[3] = {m[j], m[4 + j], m[8 + j]};
        double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        f->len[j] = len;
        for (int i = 0; i < 3; i++)
            f->axis[j][i] = len > 0 ? v[i] / len : (i == j);
    }
}

/* The same box as sp__box_from_bounds(n->lo, n->hi, f->m). */
static void node_box(const sp__cnode *n, const frame *f, sp__box *b)
{
    double lc[3];
    for (int i = 0; i < 3; i++)
        lc[i] = 0.5 * (n->lo[i] + n->hi[i]);
    xform(f->m, lc, b->c);
    memcpy(b->axis, f->axis, sizeof b->axis);
    for (int j = 0; j < 3; j++)
        b->e[j] = 0.5 * (n->hi[j] - n->lo[j]) * f->len[j];
}

static void tri_aabb(const double t[3][3], double lo[3], double hi[3])
{
    for (int i = 0; i < 3; i++) {
        lo[i] = fmin(t[0][i], fmin(t[1][i], t[2][i]));
        hi[i] = fmax(t[0][i], fmax(t[1][i], t[2][i]));
    }
}

/* Leaf against leaf: every triangle pair whose world bounds come closer
 * than the gap. */
static int leaves_hit(const sp__cmesh *a, const double ma[16], const sp__cnode *na,
                      const sp__cmesh *b, const double mb[16], const sp__cnode *nb, double gap)
{
    double tb[LEAF_SIZE][3][3], blo[LEAF_SIZE][3], bhi[LEAF_SIZE][3];
    for (uint32_t j = 0; j < nb->count; j++) {
        tri_world(b, mb, b->order[nb->first + j], tb[j]);
        tri_aabb(tb[j], blo[j], bhi[j]);
    }
    for (uint32_t i = 0; i < na->count; i++) {
        double ta[3][3], alo[3], ahi[3];
        tri_world(a, ma, a->order[na->first + i], ta);
        tri_aabb(ta, alo, ahi);
        for (uint32_t j = 0; j < nb->count; j++) {
            int apart = 0;
            for (int k = 0; k < 3 && !apart; k++)
                apart = alo[k] > bhi[j][k] + gap || blo[j][k] > ahi[k] + gap;
            if (apart)
                continue;
            if (gap > 0 ? sp__tri_tri_distance(ta, tb[j]) < gap : sp__tri_tri_cross(ta, tb[j]))
                return 1;
        }
    }
    return 0;
}

int sp__cmesh_overlap(const sp__cmesh *a, const double ma[16], const sp__cmesh *b,
                      const double mb[16], double gap)
{
    /* node boxes grown by a micrometre, so that flat nodes are not lost */
    const double grow = gap + 1e-6;
    frame fa, fb;
    frame_of(ma, &fa);
    frame_of(mb, &fb);
    size_t cap = 256, sp = 0;
    uint32_t *stack = malloc(2 * cap * sizeof *stack);
    if (!stack)
        return 1; /* out of memory: say they collide (the placement retries) */
    stack[0] = stack[1] = 0;
    sp = 1;
    int hit = 0;
    while (sp > 0 && !hit) {
        sp--;
        const sp__cnode *na = &a->node[stack[2 * sp]], *nb = &b->node[stack[2 * sp + 1]];
        sp__box ba, bb;
        node_box(na, &fa, &ba);
        node_box(nb, &fb, &bb);
        if (!sp__box_overlap(&ba, &bb, grow))
            continue;
        if (na->count && nb->count) {
            hit = leaves_hit(a, ma, na, b, mb, nb, gap);
            continue;
        }
        if (sp + 2 > cap) {
            cap *= 2;
            uint32_t *grown = realloc(stack, 2 * cap * sizeof *stack);
            if (!grown) {
                free(stack);
                return 1;
            }
            stack = grown;
        }
        uint32_t ia = stack[2 * sp], ib = stack[2 * sp + 1];
        int split_a = !na->count && (nb->count || extent2(na) >= extent2(nb));
        for (uint32_t c = 2; c-- > 0;) {
            stack[2 * sp] = split_a ? na->left + c : ia;
            stack[2 * sp + 1] = split_a ? ib : nb->left + c;
            sp++;
        }
    }
    free(stack);
    if (hit)
        return 1;
    return vertex_inside(b, mb, a, ma) || vertex_inside(a, ma, b, mb);
}
