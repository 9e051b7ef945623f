/*
 * placement.c - regions, oriented boxes and the deterministic rejection
 * placement of instances (placement.h, docs/format-scenario.md#place).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "dataset/collide_mesh.h"
#include "dataset/placement.h"
#include "dataset/sequence_internal.h"

static double rad(double deg) { return deg * (SP__PI_D / 180.0); }

void sp__pose_matrix(double yaw, double pitch, double roll, double scale,
                     double x, double y, double z, double m[16])
{
    double a = rad(yaw), p = rad(pitch), r = rad(roll);
    double cy = cos(a), sy = sin(a), cp = cos(p), sp = sin(p), cr = cos(r), sr = sin(r);
    double R[9] = {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
                   sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
                   -sp,     cp * sr,                cp * cr};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m[i * 4 + j] = R[i * 3 + j] * scale;
    m[3] = x;
    m[7] = y;
    m[11] = z;
    m[12] = m[13] = m[14] = 0;
    m[15] = 1;
}

void sp__box_from_bounds(const double lo[3], const double hi[3], const double m[16],
                         sp__box *out)
{
    double lc[3];
    for (int i = 0; i < 3; i++)
        lc[i] = 0.5 * (lo[i] + hi[i]);
    for (int i = 0; i < 3; i++)
        out->c[i] = m[i * 4] * lc[0] + m[i * 4 + 1] * lc[1] + m[i * 4 + 2] * lc[2] + m[i * 4 + 3];
    for (int j = 0; j < 3; j++) {
        /* column j of the matrix: the world image of local axis j */
        double v[3] = {m[j], m[4 + j], m[8 + j]};
        double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        for (int i = 0; i < 3; i++)
            out->axis[j][i] = len > 0 ? v[i] / len : (i == j);
        out->e[j] = 0.5 * (hi[j] - lo[j]) * len;
    }
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

int sp__box_overlap(const sp__box *a, const sp__box *b, double gap)
{
    double ea[3], eb[3];
    for (int i = 0; i < 3; i++) {
        ea[i] = a->e[i] + 0.5 * gap;
        eb[i] = b->e[i] + 0.5 * gap;
    }
    double d[3] = {b->c[0] - a->c[0], b->c[1] - a->c[1], b->c[2] - a->c[2]};
    double R[3][3], AR[3][3], AE[3][3], t[3];
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            R[i][j] = dot3(a->axis[i], b->axis[j]);
            AR[i][j] = fabs(R[i][j]);
            /* for the cross axes, a small epsilon keeps the (near-zero)
             * cross product of near-parallel axes from separating boxes
             * through rounding */
            AE[i][j] = AR[i][j] + 1e-12;
        }
        t[i] = dot3(d, a->axis[i]);
    }
    /* a's axes */
    for (int i = 0; i < 3; i++) {
        double rb = eb[0] * AR[i][0] + eb[1] * AR[i][1] + eb[2] * AR[i][2];
        if (fabs(t[i]) >= ea[i] + rb)
            return 0;
    }
    /* b's axes */
    for (int j = 0; j < 3; j++) {
        double ra = ea[0] * AR[0][j] + ea[1] * AR[1][j] + ea[2] * AR[2][j];
        double tj = t[0] * R[0][j] + t[1] * R[1][j] + t[2] * R[2][j];
        if (fabs(tj) >= ra + eb[j])
            return 0;
    }
    /* the 9 cross products a_i x b_j */
    for (int i = 0; i < 3; i++) {
        int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
        for (int j = 0; j < 3; j++) {
            int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
            double ra = ea[i1] * AE[i2][j] + ea[i2] * AE[i1][j];
            double rb = eb[j1] * AE[i][j2] + eb[j2] * AE[i][j1];
            double tl = t[i2] * R[i1][j] - t[i1] * R[i2][j];
            if (fabs(tl) >= ra + rb)
                return 0;
        }
    }
    return 1;
}

double sp__lowest_z(const double lo[3], const double hi[3], const double m[16])
{
    double z = INFINITY;
    for (int k = 0; k < 8; k++) {
        double p[3] = {(k & 1) ? hi[0] : lo[0], (k & 2) ? hi[1] : lo[1], (k & 4) ? hi[2] : lo[2]};
        double pz = m[8] * p[0] + m[9] * p[1] + m[10] * p[2];
        if (pz < z)
            z = pz;
    }
    return z;
}

/* regions ------------------------------------------------------------------ */

static double cross2(const double *o, const double *a, const double *b)
{
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

static int segments_cross(const double *a, const double *b, const double *c, const double *d)
{
    double d1 = cross2(c, d, a), d2 = cross2(c, d, b), d3 = cross2(a, b, c), d4 = cross2(a, b, d);
    return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) &&
           ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

static int point_in_triangle(const double *p, const double *a, const double *b, const double *c)
{
    return cross2(a, b, p) >= 0 && cross2(b, c, p) >= 0 && cross2(c, a, p) >= 0;
}

/* Ear clipping of a simple polygon, counter-clockwise order of idx. */
static const char *triangulate(sp__region *r)
{
    size_t n = r->npts;
    size_t *idx = malloc(n * sizeof *idx);
    r->tri = malloc(3 * (n - 2) * sizeof *r->tri);
    if (!idx || !r->tri) {
        free(idx);
        return "out of memory";
    }
    double area2 = 0;
    for (size_t i = 0; i < n; i++) {
        const double *a = &r->pts[2 * i], *b = &r->pts[2 * ((i + 1) % n)];
        area2 += a[0] * b[1] - b[0] * a[1];
    }
    for (size_t i = 0; i < n; i++)
        idx[i] = area2 > 0 ? i : n - 1 - i;
    size_t m = n, guard = 0;
    while (m > 3 && guard < 2 * n * n) {
        int clipped = 0;
        for (size_t k = 0; k < m && !clipped; k++) {
            size_t ia = idx[(k + m - 1) % m], ib = idx[k], ic = idx[(k + 1) % m];
            const double *a = &r->pts[2 * ia], *b = &r->pts[2 * ib], *c = &r->pts[2 * ic];
            if (cross2(a, b, c) <= 0)
                continue;  /* reflex or flat */
            int ear = 1;
            for (size_t q = 0; q < m && ear; q++) {
                size_t iq = idx[q];
                if (iq == ia || iq == ib || iq == ic)
                    continue;
                if (point_in_triangle(&r->pts[2 * iq], a, b, c))
                    ear = 0;
            }
            if (!ear)
                continue;
            r->tri[3 * r->ntri] = ia;
            r->tri[3 * r->ntri + 1] = ib;
            r->tri[3 * r->ntri + 2] = ic;
            r->ntri++;
            memmove(&idx[k], &idx[k + 1], (m - k - 1) * sizeof *idx);
            m--;
            clipped = 1;
        }
        if (!clipped)
            break;
        guard++;
    }
    if (m == 3) {
        const double *a = &r->pts[2 * idx[0]], *b = &r->pts[2 * idx[1]], *c = &r->pts[2 * idx[2]];
        if (cross2(a, b, c) > 0) {
            r->tri[3 * r->ntri] = idx[0];
            r->tri[3 * r->ntri + 1] = idx[1];
            r->tri[3 * r->ntri + 2] = idx[2];
            r->ntri++;
        }
        m = 0;
    }
    free(idx);
    if (m != 0 || r->ntri == 0)
        return "the polygon cannot be triangulated (is it simple?)";
    return NULL;
}

static const char *build_cdf(double *w, size_t n, double *total)
{
    double sum = 0;
    for (size_t i = 0; i < n; i++)
        sum += w[i];
    if (!(sum > 0) || !isfinite(sum))
        return "the region has no area (or length)";
    double acc = 0;
    for (size_t i = 0; i < n; i++) {
        acc += w[i];
        w[i] = acc / sum;
    }
    /* exactly 1 from the last positive weight on */
    for (size_t i = n; i-- > 0;) {
        w[i] = 1.0;
        if (i == 0 || w[i - 1] < 1.0)
            break;
    }
    *total = sum;
    return NULL;
}

const char *sp__region_prepare(sp__region *r)
{
    switch (r->kind) {
    case SP__REGION_RECT:
        if (!(r->min[0] <= r->max[0] && r->min[1] <= r->max[1]))
            return "a rectangle's min must not exceed its max";
        r->area = (r->max[0] - r->min[0]) * (r->max[1] - r->min[1]);
        return NULL;
    case SP__REGION_DISK:
        if (!(r->radius > 0))
            return "a disk needs a radius > 0";
        if (!(r->inner >= 0 && r->inner < r->radius))
            return "a disk's inner radius must be in [0, radius)";
        r->area = SP__PI_D * (r->radius * r->radius - r->inner * r->inner);
        return NULL;
    case SP__REGION_POLYGON: {
        if (r->npts < 3)
            return "a polygon needs at least 3 points";
        for (size_t i = 0; i < r->npts; i++)
            for (size_t j = i + 1; j < r->npts; j++) {
                const double *a = &r->pts[2 * i], *b = &r->pts[2 * ((i + 1) % r->npts)];
                const double *c = &r->pts[2 * j], *d = &r->pts[2 * ((j + 1) % r->npts)];
                if (segments_cross(a, b, c, d))
                    return "the polygon's edges cross (it must be simple)";
            }
        const char *why = triangulate(r);
        if (why)
            return why;
        r->cdf = malloc(r->ntri * sizeof *r->cdf);
        if (!r->cdf)
            return "out of memory";
        for (size_t k = 0; k < r->ntri; k++)
            r->cdf[k] = 0.5 * cross2(&r->pts[2 * r->tri[3 * k]], &r->pts[2 * r->tri[3 * k + 1]],
                                     &r->pts[2 * r->tri[3 * k + 2]]);
        return build_cdf(r->cdf, r->ntri, &r->area);
    }
    case SP__REGION_POLYLINE: {
        if (r->npts < 2)
            return "a polyline needs at least 2 points";
        if (!(r->width >= 0))
            return "a polyline's width must not be negative";
        r->cdf = malloc((r->npts - 1) * sizeof *r->cdf);
        if (!r->cdf)
            return "out of memory";
        for (size_t k = 0; k + 1 < r->npts; k++)
            r->cdf[k] = hypot(r->pts[2 * k + 2] - r->pts[2 * k], r->pts[2 * k + 3] - r->pts[2 * k + 1]);
        return build_cdf(r->cdf, r->npts - 1, &r->area);
    }
    }
    return "unknown region";
}

void sp__region_free(sp__region *r)
{
    if (!r)
        return;
    free(r->pts);
    free(r->tri);
    free(r->cdf);
    r->pts = NULL;
    r->tri = NULL;
    r->cdf = NULL;
    r->npts = r->ntri = 0;
}

/* Choose an interval of a cdf with u and return u rescaled into it. */
static size_t pick(const double *cdf, size_t n, double u, double *rest)
{
    size_t i = 0;
    while (i + 1 < n && !(u < cdf[i]))
        i++;
    double lo = i ? cdf[i - 1] : 0, hi = cdf[i];
    double v = hi > lo ? (u - lo) / (hi - lo) : 0;
    *rest = v < 0 ? 0 : (v >= 1 ? nextafter(1.0, 0.0) : v);
    return i;
}

void sp__region_point(const sp__region *r, double s, double t, double xy[2], double *heading)
{
    *heading = 0;
    switch (r->kind) {
    case SP__REGION_RECT:
        xy[0] = r->min[0] + s * (r->max[0] - r->min[0]);
        xy[1] = r->min[1] + t * (r->max[1] - r->min[1]);
        return;
    case SP__REGION_DISK: {
        double r2 = r->inner * r->inner + s * (r->radius * r->radius - r->inner * r->inner);
        double rr = sqrt(r2), a = 2 * SP__PI_D * t;
        xy[0] = r->center[0] + rr * cos(a);
        xy[1] = r->center[1] + rr * sin(a);
        return;
    }
    case SP__REGION_POLYGON: {
        double s2;
        size_t k = pick(r->cdf, r->ntri, s, &s2);
        const double *a = &r->pts[2 * r->tri[3 * k]], *b = &r->pts[2 * r->tri[3 * k + 1]],
                     *c = &r->pts[2 * r->tri[3 * k + 2]];
        double q = sqrt(s2);
        for (int i = 0; i < 2; i++)
            xy[i] = (1 - q) * a[i] + q * (1 - t) * b[i] + q * t * c[i];
        return;
    }
    case SP__REGION_POLYLINE: {
        double s2;
        size_t k = pick(r->cdf, r->npts - 1, s, &s2);
        const double *a = &r->pts[2 * k], *b = &r->pts[2 * k + 2];
        double dx = b[0] - a[0], dy = b[1] - a[1], len = hypot(dx, dy);
        double nx = len > 0 ? -dy / len : 0, ny = len > 0 ? dx / len : 0;
        double off = (t - 0.5) * r->width;
        xy[0] = a[0] + s2 * dx + off * nx;
        xy[1] = a[1] + s2 * dy + off * ny;
        *heading = atan2(dy, dx) * (180.0 / SP__PI_D);
        return;
    }
    }
}

static double seg_distance(const double *p, const double *a, const double *b)
{
    double dx = b[0] - a[0], dy = b[1] - a[1], l2 = dx * dx + dy * dy;
    double u = l2 > 0 ? ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2 : 0;
    u = u < 0 ? 0 : (u > 1 ? 1 : u);
    return hypot(p[0] - (a[0] + u * dx), p[1] - (a[1] + u * dy));
}

int sp__region_contains(const sp__region *r, const double xy[2], double tol)
{
    switch (r->kind) {
    case SP__REGION_RECT:
        return xy[0] >= r->min[0] - tol && xy[0] <= r->max[0] + tol &&
               xy[1] >= r->min[1] - tol && xy[1] <= r->max[1] + tol;
    case SP__REGION_DISK: {
        double d = hypot(xy[0] - r->center[0], xy[1] - r->center[1]);
        return d <= r->radius + tol && d >= r->inner - tol;
    }
    case SP__REGION_POLYGON: {
        int in = 0;
        for (size_t i = 0, j = r->npts - 1; i < r->npts; j = i++) {
            const double *a = &r->pts[2 * i], *b = &r->pts[2 * j];
            if (seg_distance(xy, a, b) <= tol)
                return 1;
            if ((a[1] > xy[1]) != (b[1] > xy[1]) &&
                xy[0] < (b[0] - a[0]) * (xy[1] - a[1]) / (b[1] - a[1]) + a[0])
                in = !in;
        }
        return in;
    }
    case SP__REGION_POLYLINE:
        for (size_t k = 0; k + 1 < r->npts; k++)
            if (seg_distance(xy, &r->pts[2 * k], &r->pts[2 * k + 2]) <= 0.5 * r->width + tol)
                return 1;
        return 0;
    }
    return 0;
}

/* the rejection sequence ------------------------------------------------------ */

double sp__rejection_u(uint64_t seed, uint64_t point, uint32_t slot, uint32_t attempt,
                       uint32_t component)
{
    uint64_t key = sp__hash64(seed ^ sp__hash64(point));
    uint64_t h = sp__hash64(key ^ sp__hash64(((uint64_t)slot << 32) |
                                             ((uint64_t)attempt << 8) | (component & 0xff)));
    return (double)(uint32_t)(h >> 32) / 4294967296.0;
}

/* placing ----------------------------------------------------------------------- */

static void item_box(const sp__place_item *it, sp__box *b)
{
    sp__box_from_bounds(it->lo, it->hi, it->matrix, b);
}

/* The pose of try (s, t) of item it; 0 when it cannot stand anywhere. */
/* GEOMETRY: the pose of the landing point w. */
static void geometry_pose(sp__place_item *it, const sp__place_where *w)
{
    double yaw = it->yaw + (w->has_heading ? w->heading : 0);
    if (!w->hang) {
        sp__pose_matrix(yaw, it->pitch, it->roll, it->scale, w->p[0], w->p[1], 0, it->matrix);
        it->matrix[11] = it->rest ? w->p[2] - sp__lowest_z(it->lo, it->hi, it->matrix) + it->z
                                  : it->z;
        return;
    }
    const double *n = w->normal;
    yaw += atan2(n[1], n[0]) * (180.0 / SP__PI_D);
    sp__pose_matrix(yaw, it->pitch, it->roll, it->scale, 0, 0, 0, it->matrix);
    const double *m = it->matrix;
    double c[3], a = INFINITY;
    double lc[3] = {0.5 * (it->lo[0] + it->hi[0]), 0.5 * (it->lo[1] + it->hi[1]),
                    0.5 * (it->lo[2] + it->hi[2])};
    for (int i = 0; i < 3; i++)
        c[i] = m[i * 4] * lc[0] + m[i * 4 + 1] * lc[1] + m[i * 4 + 2] * lc[2];
    for (int k = 0; k < 8; k++) {
        double q[3] = {k & 1 ? it->hi[0] : it->lo[0], k & 2 ? it->hi[1] : it->lo[1],
                       k & 4 ? it->hi[2] : it->lo[2]};
        double d = 0;
        for (int i = 0; i < 3; i++)
            d += n[i] * (m[i * 4] * q[0] + m[i * 4 + 1] * q[1] + m[i * 4 + 2] * q[2]);
        if (d < a)
            a = d;
    }
    double nc = n[0] * c[0] + n[1] * c[1] + n[2] * c[2];
    for (int i = 0; i < 3; i++)
        it->matrix[i * 4 + 3] = w->p[i] - c[i] + n[i] * (nc - a);
    it->matrix[11] += it->z;
}

static int try_pose(sp__place_item *it, const sp__place_item *items, double s, double t,
                    double r)
{
    double xy[2], heading = 0, base = 0;
    double yaw = it->yaw;
    if (it->mode == SP__PLACE_GEOMETRY) {
        sp__place_where w;
        memset(&w, 0, sizeof w);
        if (!it->where || !it->where(it->where_ctx, s, t, r, &w))
            return 0;
        it->on = -1;
        geometry_pose(it, &w);
        return 1;
    }
    if (it->mode == SP__PLACE_REGION) {
        sp__region_point(it->region, s, t, xy, &heading);
        if (it->along)
            yaw += heading;
        it->on = -1;
    } else {
        /* the support: one of the present, placed candidates, chosen by s;
         * then one of its model's surfaces, weighted by area, then the
         * point in it */
        size_t live = 0;
        for (size_t k = 0; k < it->support_count; k++)
            live += items[it->supports[k]].placed;
        if (live == 0)
            return 0;
        double f = s * (double)live;
        size_t pick_k = (size_t)f;
        if (pick_k >= live)
            pick_k = live - 1;
        s = f - (double)pick_k;
        size_t which = 0;
        for (size_t k = 0; k < it->support_count; k++)
            if (items[it->supports[k]].placed && which++ == pick_k) {
                it->on = (long)it->supports[k];
                break;
            }
        const sp__place_item *sup = &items[it->on];
        double total = 0;
        for (size_t k = 0; k < sup->surface_count; k++)
            total += (sup->surfaces[k].max[0] - sup->surfaces[k].min[0]) *
                     (sup->surfaces[k].max[1] - sup->surfaces[k].min[1]);
        size_t si = 0;
        if (total > 0) {
            double acc = 0, target = s * total;
            for (si = 0; si + 1 < sup->surface_count; si++) {
                const sp__surface *f2 = &sup->surfaces[si];
                double a = (f2->max[0] - f2->min[0]) * (f2->max[1] - f2->min[1]);
                if (target < acc + a) {
                    s = a > 0 ? (target - acc) / a : 0;
                    break;
                }
                acc += a;
            }
            if (si + 1 == sup->surface_count) {
                const sp__surface *f2 = &sup->surfaces[si];
                double a = (f2->max[0] - f2->min[0]) * (f2->max[1] - f2->min[1]);
                s = a > 0 ? (target - acc) / a : 0;
            }
            s = s < 0 ? 0 : (s >= 1 ? nextafter(1.0, 0.0) : s);
        }
        const sp__surface *f2 = &sup->surfaces[si];
        double lp[3] = {f2->min[0] + s * (f2->max[0] - f2->min[0]),
                        f2->min[1] + t * (f2->max[1] - f2->min[1]), f2->z};
        const double *m = sup->matrix;
        xy[0] = m[0] * lp[0] + m[1] * lp[1] + m[2] * lp[2] + m[3];
        xy[1] = m[4] * lp[0] + m[5] * lp[1] + m[6] * lp[2] + m[7];
        base = m[8] * lp[0] + m[9] * lp[1] + m[10] * lp[2] + m[11];
    }
    sp__pose_matrix(yaw, it->pitch, it->roll, it->scale, xy[0], xy[1], 0, it->matrix);
    double z = it->rest ? base - sp__lowest_z(it->lo, it->hi, it->matrix) + it->z : it->z;
    it->matrix[11] = z;
    return 1;
}

sp_status sp__place_all(sp__place_item *items, size_t n, uint64_t seed, uint64_t point,
                        size_t *placed_out)
{
    size_t placed = 0;
    sp__box *boxes = malloc((n ? n : 1) * sizeof *boxes);
    if (!boxes)
        return SP_ERROR_OUT_OF_MEMORY;
    for (size_t i = 0; i < n; i++) {
        items[i].placed = 0;
        items[i].fail = SP__PLACE_OK;
        items[i].attempts = 0;
        items[i].on = -1;
        if (items[i].present && items[i].mode == SP__PLACE_FIXED) {
            items[i].placed = 1;
            placed++;
            item_box(&items[i], &boxes[i]);
        }
    }
    for (size_t i = 0; i < n; i++) {
        sp__place_item *it = &items[i];
        if (!it->present || it->mode == SP__PLACE_FIXED)
            continue;
        unsigned tries = it->max_attempts ? it->max_attempts : 1;
        it->fail = SP__PLACE_OVERLAP;
        for (unsigned a = 0; a < tries; a++) {
            double s = a == 0 ? it->s : sp__rejection_u(seed, point, it->slot, a, 0);
            double t = a == 0 ? it->t : sp__rejection_u(seed, point, it->slot, a, 1);
            double r = a == 0 ? it->r : sp__rejection_u(seed, point, it->slot, a, 2);
            it->attempts = a + 1;
            if (!try_pose(it, items, s, t, r)) {
                it->fail = SP__PLACE_NO_SUPPORT;
                break;
            }
            if (it->accept) {
                sp__place_fail why = it->accept(it->accept_ctx, it);
                if (why != SP__PLACE_OK) {
                    it->fail = why;
                    continue;
                }
            }
            it->fail = SP__PLACE_OVERLAP;
            sp__box b;
            item_box(it, &b);
            int clash = 0;
            for (size_t j = 0; j < n && !clash; j++) {
                if (j == i || !items[j].placed || (long)j == it->on)
                    continue;
                double gap = it->spacing > items[j].spacing ? it->spacing : items[j].spacing;
                /* fixed obstacles keep their own spacing only from placed
                 * instances: the larger of the two applies */
                clash = sp__box_overlap(&b, &boxes[j], gap);
                if (clash && it->collide_mesh && it->mesh && items[j].mesh)
                    clash = sp__cmesh_overlap(it->mesh, it->matrix, items[j].mesh,
                                              items[j].matrix, gap);
            }
            if (!clash) {
                boxes[i] = b;
                it->placed = 1;
                it->fail = SP__PLACE_OK;
                placed++;
                break;
            }
        }
        if (!it->placed)
            it->on = -1;
    }
    free(boxes);
    if (placed_out)
        *placed_out = placed;
    return SP_OK;
}
