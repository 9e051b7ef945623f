/*
 * planes.c - planes of a depth map (synthpipe/planes.h): back-projection,
 * voxel downsampling, statistical outlier removal, normals, RANSAC.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/api_versions.h"
#include "base/internal.h"
#include "synthpipe/planes.h"

typedef struct vec3 {
    double x, y, z;
} vec3;

typedef struct cell {
    int64_t a, b;
} cell;

struct sp_plane {
    vec3 n;              /* unit normal */
    double d;            /* n . p + d = 0 */
    vec3 c;              /* centroid of the inliers */
    vec3 e1, e2;         /* in-plane basis */
    double voxel;
    sp_plane_kind kind;
    size_t points;
    cell *cells;         /* occupied cells (sorted, unique) */
    size_t cell_count;
};

static vec3 v3(double x, double y, double z) { return (vec3){x, y, z}; }
static vec3 sub(vec3 a, vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static vec3 add(vec3 a, vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static vec3 scale(vec3 a, double s) { return v3(a.x * s, a.y * s, a.z * s); }
static double dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static vec3 cross(vec3 a, vec3 b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static vec3 normalize(vec3 a)
{
    double l = sqrt(dot(a, a));
    return l > 0 ? scale(a, 1 / l) : a;
}

/* splitmix64: the RANSAC draws, a pure function of their inputs. */
static uint64_t mix64(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

/* --- a uniform grid over points, for neighbour queries ----------------- */

typedef struct grid_entry {
    int64_t key[3];
    size_t index;
} grid_entry;

typedef struct grid {
    grid_entry *e;
    size_t n;
    double size;
} grid;

static int key_cmp(const int64_t *a, const int64_t *b)
{
    for (int i = 0; i < 3; i++)
        if (a[i] != b[i])
            return a[i] < b[i] ? -1 : 1;
    return 0;
}

static int entry_cmp(const void *pa, const void *pb)
{
    const grid_entry *a = pa, *b = pb;
    int c = key_cmp(a->key, b->key);
    return c ? c : (a->index > b->index) - (a->index < b->index);
}

static void cell_of(vec3 p, double size, int64_t key[3])
{
    key[0] = (int64_t)floor(p.x / size);
    key[1] = (int64_t)floor(p.y / size);
    key[2] = (int64_t)floor(p.z / size);
}

static int grid_build(grid *g, const vec3 *p, const size_t *idx, size_t n, double size)
{
    g->n = n;
    g->size = size;
    g->e = malloc((n ? n : 1) * sizeof *g->e);
    if (!g->e)
        return -1;
    for (size_t i = 0; i < n; i++) {
        cell_of(p[idx[i]], size, g->e[i].key);
        g->e[i].index = idx[i];
    }
    qsort(g->e, n, sizeof *g->e, entry_cmp);
    return 0;
}

/* The range [*lo, *hi) of entries in cell key. */
static void grid_cell(const grid *g, const int64_t key[3], size_t *lo, size_t *hi)
{
    size_t a = 0, b = g->n;
    while (a < b) {
        size_t m = a + (b - a) / 2;
        if (key_cmp(g->e[m].key, key) < 0)
            a = m + 1;
        else
            b = m;
    }
    *lo = a;
    b = g->n;
    while (a < b) {
        size_t m = a + (b - a) / 2;
        if (key_cmp(g->e[m].key, key) <= 0)
            a = m + 1;
        else
            b = m;
    }
    *hi = a;
}

/* The k nearest other points of point q among the 27 cells around it:
 * their indices into out (nearest first) and distances; the count found. */
static size_t knn(const grid *g, const vec3 *p, size_t q, size_t k, size_t *out, double *dist)
{
    int64_t key[3];
    cell_of(p[q], g->size, key);
    size_t n = 0;
    for (int dx = -1; dx <= 1; dx++)
        for (int dy = -1; dy <= 1; dy++)
            for (int dz = -1; dz <= 1; dz++) {
                int64_t kk[3] = {key[0] + dx, key[1] + dy, key[2] + dz};
                size_t lo, hi;
                grid_cell(g, kk, &lo, &hi);
                for (size_t e = lo; e < hi; e++) {
                    size_t j = g->e[e].index;
                    if (j == q)
                        continue;
                    vec3 d = sub(p[j], p[q]);
                    double r = sqrt(dot(d, d));
                    if (n == k && !(r < dist[k - 1]))
                        continue;
                    size_t at = n < k ? n++ : k - 1;
                    while (at > 0 && (dist[at - 1] > r || (dist[at - 1] == r && out[at - 1] > j))) {
                        dist[at] = dist[at - 1];
                        out[at] = out[at - 1];
                        at--;
                    }
                    dist[at] = r;
                    out[at] = j;
                }
            }
    return n;
}

/* --- principal axes ---------------------------------------------------- */

/* Eigen decomposition of a symmetric 3x3 matrix (cyclic Jacobi): values
 * ascending in w, vectors as columns of v. */
static void eigen3(double a[3][3], double w[3], double v[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            v[i][j] = i == j;
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = fabs(a[0][1]) + fabs(a[0][2]) + fabs(a[1][2]);
        if (off < 1e-300)
            break;
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                if (fabs(a[p][q]) < 1e-300)
                    continue;
                double th = (a[q][q] - a[p][p]) / (2 * a[p][q]);
                double t = (th >= 0 ? 1 : -1) / (fabs(th) + sqrt(th * th + 1));
                double c = 1 / sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < 3; k++) {
                    double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; k++) {
                    double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; k++) {
                    double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
    }
    int order[3] = {0, 1, 2};
    for (int i = 0; i < 3; i++)
        for (int j = i + 1; j < 3; j++)
            if (a[order[j]][order[j]] < a[order[i]][order[i]]) {
                int t = order[i];
                order[i] = order[j];
                order[j] = t;
            }
    double vv[3][3];
    for (int i = 0; i < 3; i++) {
        w[i] = a[order[i]][order[i]];
        for (int k = 0; k < 3; k++)
            vv[k][i] = v[k][order[i]];
    }
    memcpy(v, vv, sizeof vv);
}

/* The centroid and the smallest principal axis (unit) of points idx. */
static void fit(const vec3 *p, const size_t *idx, size_t n, vec3 *c, vec3 *normal)
{
    vec3 m = v3(0, 0, 0);
    for (size_t i = 0; i < n; i++)
        m = add(m, p[idx[i]]);
    m = scale(m, 1.0 / (double)n);
    double a[3][3] = {{0}};
    for (size_t i = 0; i < n; i++) {
        vec3 d = sub(p[idx[i]], m);
        double dv[3] = {d.x, d.y, d.z};
        for (int r = 0; r < 3; r++)
            for (int s = 0; s < 3; s++)
                a[r][s] += dv[r] * dv[s];
    }
    double w[3], v[3][3];
    eigen3(a, w, v);
    *c = m;
    *normal = normalize(v3(v[0][0], v[1][0], v[2][0]));
}

/* --- the pipeline ------------------------------------------------------ */

static int cell_cmp(const void *pa, const void *pb)
{
    const cell *a = pa, *b = pb;
    if (a->a != b->a)
        return a->a < b->a ? -1 : 1;
    return (a->b > b->b) - (a->b < b->b);
}

typedef struct work {
    vec3 *p;          /* points */
    vec3 *nrm;        /* normals */
    size_t n;
} work;

/* Steps 1-2: back-projected, voxel-averaged points into w->p. */
static sp_status voxel_points(const float *depth, uint32_t width, uint32_t height,
                              const sp_intrinsics *k, const double *m, double dscale,
                              double voxel, work *w)
{
    size_t total = (size_t)width * height, n = 0;
    vec3 *raw = malloc((total ? total : 1) * sizeof *raw);
    if (!raw)
        return SP_ERROR_OUT_OF_MEMORY;
    for (uint32_t j = 0; j < height; j++)
        for (uint32_t i = 0; i < width; i++) {
            double z = (double)depth[(size_t)j * width + i] * dscale;
            if (!isfinite(z) || !(z > 0))
                continue;
            double yc = (j + 0.5 - k->cy) / k->fy;
            double xc = (i + 0.5 - k->cx - k->skew * yc) / k->fx;
            vec3 c = v3(xc * z, -yc * z, -z);   /* OpenGL camera space */
            raw[n++] = v3(m[0] * c.x + m[1] * c.y + m[2] * c.z + m[3],
                          m[4] * c.x + m[5] * c.y + m[6] * c.z + m[7],
                          m[8] * c.x + m[9] * c.y + m[10] * c.z + m[11]);
        }
    size_t *idx = calloc(n ? n : 1, sizeof *idx);
    grid g = {0};
    if (!idx) {
        free(raw);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < n; i++)
        idx[i] = i;
    if (grid_build(&g, raw, idx, n, voxel) != 0) {
        free(raw);
        free(idx);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    free(idx);
    w->p = malloc((n ? n : 1) * sizeof *w->p);
    if (!w->p) {
        free(raw);
        free(g.e);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    w->n = 0;
    for (size_t a = 0; a < n;) {
        size_t b = a;
        vec3 s = v3(0, 0, 0);
        while (b < n && key_cmp(g.e[b].key, g.e[a].key) == 0)
            s = add(s, raw[g.e[b++].index]);
        w->p[w->n++] = scale(s, 1.0 / (double)(b - a));
        a = b;
    }
    free(raw);
    free(g.e);
    return SP_OK;
}

/* Steps 3-4: outliers dropped, normals of the rest (towards the camera). */
static sp_status clean_and_normals(work *w, size_t k, double ratio, double voxel, vec3 eye)
{
    size_t n = w->n;
    if (n == 0)
        return SP_OK;
    size_t *all = malloc(n * sizeof *all);
    size_t *nb = malloc((k + 1) * sizeof *nb);
    double *dist = malloc((k + 1) * sizeof *dist);
    double *mean = malloc(n * sizeof *mean);
    grid g = {0};
    sp_status st = SP_ERROR_OUT_OF_MEMORY;
    if (!all || !nb || !dist || !mean)
        goto done;
    for (size_t i = 0; i < n; i++)
        all[i] = i;
    double cellsz = 3 * voxel;
    if (grid_build(&g, w->p, all, n, cellsz) != 0)
        goto done;
    double sum = 0, sum2 = 0;
    size_t counted = 0;
    for (size_t i = 0; i < n; i++) {
        size_t f = knn(&g, w->p, i, k, nb, dist);
        double s = 0;
        for (size_t j = 0; j < f; j++)
            s += dist[j];
        mean[i] = f ? s / (double)f : INFINITY;
        if (f) {
            sum += mean[i];
            sum2 += mean[i] * mean[i];
            counted++;
        }
    }
    double mu = counted ? sum / (double)counted : 0;
    double var = counted ? sum2 / (double)counted - mu * mu : 0;
    double limit = mu + ratio * sqrt(var > 0 ? var : 0);
    size_t keep = 0;
    for (size_t i = 0; i < n; i++)
        if (mean[i] <= limit)
            w->p[keep++] = w->p[i];
    w->n = keep;
    free(g.e);
    g.e = NULL;
    for (size_t i = 0; i < keep; i++)
        all[i] = i;
    if (grid_build(&g, w->p, all, keep, cellsz) != 0)
        goto done;
    w->nrm = malloc((keep ? keep : 1) * sizeof *w->nrm);
    if (!w->nrm)
        goto done;
    for (size_t i = 0; i < keep; i++) {
        size_t f = knn(&g, w->p, i, k, nb, dist);
        nb[f++] = i;
        vec3 c, nr = v3(0, 0, 0);
        if (f >= 3)
            fit(w->p, nb, f, &c, &nr);
        if (dot(nr, sub(eye, w->p[i])) < 0)
            nr = scale(nr, -1);
        w->nrm[i] = nr;
    }
    st = SP_OK;
done:
    free(g.e);
    free(all);
    free(nb);
    free(dist);
    free(mean);
    return st;
}

static size_t inliers(const work *w, const size_t *live, size_t nlive, vec3 n, double d,
                      double maxd, double cosang, size_t *out)
{
    size_t c = 0;
    for (size_t i = 0; i < nlive; i++) {
        size_t j = live[i];
        if (fabs(dot(n, w->p[j]) + d) < maxd && fabs(dot(n, w->nrm[j])) > cosang) {
            if (out)
                out[c] = j;
            c++;
        }
    }
    return c;
}

/* Step 5: planes, largest first. */
static sp_status ransac(const work *w, const sp_plane_options *o, vec3 eye, sp_plane **out,
                        size_t *count)
{
    size_t n = w->n;
    size_t *live = malloc((n ? n : 1) * sizeof *live);
    size_t *in = malloc((n ? n : 1) * sizeof *in);
    sp_plane *planes = NULL;
    size_t np = 0, cap = 0;
    sp_status st = SP_ERROR_OUT_OF_MEMORY;
    if (!live || !in)
        goto fail;
    for (size_t i = 0; i < n; i++)
        live[i] = i;
    size_t nlive = n;
    double cosang = cos(o->normal_angle * (SP__PI_D / 180));
    double level = cos(o->level_angle * (SP__PI_D / 180));
    double vert = sin(o->level_angle * (SP__PI_D / 180));
    while (np < o->max_planes && nlive >= o->min_points && nlive >= 3) {
        size_t best = 0;
        vec3 bn = v3(0, 0, 1);
        double bd = 0;
        for (uint32_t it = 0; it < o->iterations; it++) {
            uint64_t h = mix64(o->seed ^ mix64(((uint64_t)np << 32) | it));
            size_t a = (size_t)(mix64(h + 1) % nlive), b = (size_t)(mix64(h + 2) % nlive),
                   c = (size_t)(mix64(h + 3) % nlive);
            if (a == b || b == c || a == c)
                continue;
            vec3 pa = w->p[live[a]], pb = w->p[live[b]], pc = w->p[live[c]];
            vec3 nr = cross(sub(pb, pa), sub(pc, pa));
            if (!(dot(nr, nr) > 1e-18))
                continue;
            nr = normalize(nr);
            double d = -dot(nr, pa);
            size_t cnt = inliers(w, live, nlive, nr, d, o->distance, cosang, NULL);
            if (cnt > best) {
                best = cnt;
                bn = nr;
                bd = d;
            }
        }
        if (best < o->min_points)
            break;
        size_t cnt = inliers(w, live, nlive, bn, bd, o->distance, cosang, in);
        vec3 c, nr;
        fit(w->p, in, cnt, &c, &nr);
        double d = -dot(nr, c);
        cnt = inliers(w, live, nlive, nr, d, o->distance, cosang, in);
        if (cnt < o->min_points)
            break;
        fit(w->p, in, cnt, &c, &nr);
        sp_plane pl;
        memset(&pl, 0, sizeof pl);
        pl.kind = fabs(nr.z) >= level ? SP_PLANE_HORIZONTAL
                  : fabs(nr.z) <= vert ? SP_PLANE_VERTICAL
                                       : SP_PLANE_OTHER;
        if (pl.kind == SP_PLANE_HORIZONTAL ? nr.z < 0 : dot(nr, sub(eye, c)) < 0)
            nr = scale(nr, -1);
        pl.n = nr;
        pl.d = -dot(nr, c);
        pl.c = c;
        pl.points = cnt;
        pl.voxel = o->voxel;
        vec3 ax = fabs(nr.z) < 0.9 ? v3(0, 0, 1) : v3(1, 0, 0);
        pl.e1 = normalize(cross(ax, nr));
        pl.e2 = cross(nr, pl.e1);
        pl.cells = malloc(cnt * sizeof *pl.cells);
        if (!pl.cells)
            goto fail;
        for (size_t i = 0; i < cnt; i++) {
            vec3 q = sub(w->p[in[i]], c);
            pl.cells[i].a = (int64_t)floor(dot(q, pl.e1) / o->voxel);
            pl.cells[i].b = (int64_t)floor(dot(q, pl.e2) / o->voxel);
        }
        qsort(pl.cells, cnt, sizeof *pl.cells, cell_cmp);
        size_t u = 0;
        for (size_t i = 0; i < cnt; i++)
            if (u == 0 || cell_cmp(&pl.cells[u - 1], &pl.cells[i]) != 0)
                pl.cells[u++] = pl.cells[i];
        pl.cell_count = u;
        if (sp__grow((void **)&planes, &cap, np + 1, sizeof *planes) != SP_OK) {
            free(pl.cells);
            goto fail;
        }
        planes[np++] = pl;
        /* remove the inliers (in is ascending in live order) */
        size_t wr = 0, r = 0;
        for (size_t i = 0; i < nlive; i++) {
            if (r < cnt && in[r] == live[i]) {
                r++;
                continue;
            }
            live[wr++] = live[i];
        }
        nlive = wr;
    }
    free(live);
    free(in);
    *out = planes;
    *count = np;
    return SP_OK;
fail:
    free(live);
    free(in);
    sp_planes_free(planes, np);
    return st;
}

sp_status sp_depth_planes(const float *depth, uint32_t width, uint32_t height,
                          const sp_intrinsics *k, const double cam_to_world[16],
                          const sp_plane_options *options, sp_plane **planes, size_t *count)
{
    if (!depth || !k || !cam_to_world || !planes || !count)
        return SP_ERROR_INVALID_ARGUMENT;
    *planes = NULL;
    *count = 0;
    static const sp_plane_options def = SP_PLANE_OPTIONS_DEFAULT;
    static const size_t versions[] = SP__PLANE_OPTIONS_SIZES;
    sp_plane_options o;
    sp_status st = sp__options_read(&o, sizeof o, &def, options, versions,
                                    sizeof versions / sizeof *versions);
    if (st != SP_OK)
        return st;
    if (sp_intrinsics_check(k, width, height) != SP_OK || sp_camera_pose_check(cam_to_world) != SP_OK ||
        !(o.depth_scale > 0) || !isfinite(o.depth_scale) || !(o.voxel > 0) ||
        !isfinite(o.voxel) || o.neighbours < 3 || !(o.outlier_ratio > 0) ||
        !(o.distance > 0) || !(o.normal_angle > 0 && o.normal_angle <= 90) ||
        !(o.level_angle > 0 && o.level_angle < 45) || o.min_points < 3)
        return SP_ERROR_INVALID_INPUT;
    work w = {0};
    vec3 eye = v3(cam_to_world[3], cam_to_world[7], cam_to_world[11]);
    st = voxel_points(depth, width, height, k, cam_to_world, o.depth_scale, o.voxel, &w);
    if (st == SP_OK)
        st = clean_and_normals(&w, o.neighbours, o.outlier_ratio, o.voxel, eye);
    if (st == SP_OK)
        st = ransac(&w, &o, eye, planes, count);
    free(w.p);
    free(w.nrm);
    return st;
}

const sp_plane *sp_planes_get(const sp_plane *planes, size_t count, size_t i)
{
    return planes && i < count ? &planes[i] : NULL;
}

void sp_planes_free(sp_plane *planes, size_t count)
{
    if (!planes)
        return;
    for (size_t i = 0; i < count; i++)
        free(planes[i].cells);
    free(planes);
}

void sp_plane_equation(const sp_plane *p, double normal[3], double *d)
{
    if (!p)
        return;
    if (normal) {
        normal[0] = p->n.x;
        normal[1] = p->n.y;
        normal[2] = p->n.z;
    }
    if (d)
        *d = p->d;
}

sp_plane_kind sp_plane_kind_of(const sp_plane *p) { return p ? p->kind : SP_PLANE_OTHER; }
size_t sp_plane_point_count(const sp_plane *p) { return p ? p->points : 0; }

void sp_plane_centroid(const sp_plane *p, double out[3])
{
    if (!p || !out)
        return;
    out[0] = p->c.x;
    out[1] = p->c.y;
    out[2] = p->c.z;
}

double sp_plane_area(const sp_plane *p)
{
    return p ? (double)p->cell_count * p->voxel * p->voxel : 0;
}

sp_status sp_plane_point(const sp_plane *p, double u, double v, double out[3])
{
    if (!p || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!(u >= 0 && u < 1 && v >= 0 && v < 1) || p->cell_count == 0)
        return SP_ERROR_OUT_OF_RANGE;
    double x = u * (double)p->cell_count;
    size_t i = (size_t)x;
    if (i >= p->cell_count)
        i = p->cell_count - 1;
    double fu = x - (double)i;
    vec3 q = add(p->c, add(scale(p->e1, ((double)p->cells[i].a + fu) * p->voxel),
                           scale(p->e2, ((double)p->cells[i].b + v) * p->voxel)));
    out[0] = q.x;
    out[1] = q.y;
    out[2] = q.z;
    return SP_OK;
}
