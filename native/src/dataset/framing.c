/*
 * framing.c - visible and in-frame fractions of boxes (framing.h).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/framing.h"

/* Entry distance of the ray o + t d (t > 0) into box b, or INFINITY. */
static double ray_box(const double o[3], const double d[3], const sp__box *b)
{
    double t0 = 0, t1 = INFINITY;
    for (int i = 0; i < 3; i++) {
        const double *a = b->axis[i];
        double oc = (o[0] - b->c[0]) * a[0] + (o[1] - b->c[1]) * a[1] + (o[2] - b->c[2]) * a[2];
        double dd = d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
        if (dd == 0) {
            if (fabs(oc) > b->e[i])
                return INFINITY;
            continue;
        }
        double ta = (-b->e[i] - oc) / dd, tb = (b->e[i] - oc) / dd;
        if (ta > tb) {
            double x = ta;
            ta = tb;
            tb = x;
        }
        if (ta > t0)
            t0 = ta;
        if (tb < t1)
            t1 = tb;
        if (t0 > t1)
            return INFINITY;
    }
    return t0;
}

void sp__frame_visibility(const sp__frame_camera *cam, const sp__box *boxes, size_t n,
                          double *visible, double *inside)
{
    size_t *hit = calloc(n ? 3 * n : 1, sizeof *hit);
    if (!hit) {
        for (size_t i = 0; i < n; i++)
            visible[i] = inside[i] = 0;
        return;
    }
    size_t *vis = hit + n, *in = hit + 2 * n;
    const double *m = cam->m;
    double o[3] = {m[3], m[7], m[11]};
    double W = cam->width, H = cam->height;
    /* per box, the grid cells its projection can cover (all when a corner
     * is behind the camera): only those rays are intersected with it */
    int *cells = malloc((n ? n : 1) * 4 * sizeof *cells);
    if (!cells) {
        free(hit);
        for (size_t i = 0; i < n; i++)
            visible[i] = inside[i] = 0;
        return;
    }
    for (size_t k = 0; k < n; k++) {
        double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
        int behind = 0;
        for (int c = 0; c < 8 && !behind; c++) {
            double p[3], q[3];
            for (int i = 0; i < 3; i++)
                p[i] = boxes[k].c[i] + ((c & 1) ? 1 : -1) * boxes[k].e[0] * boxes[k].axis[0][i] +
                       ((c & 2) ? 1 : -1) * boxes[k].e[1] * boxes[k].axis[1][i] +
                       ((c & 4) ? 1 : -1) * boxes[k].e[2] * boxes[k].axis[2][i] - o[i];
            /* camera space: the rotation's transpose */
            for (int j = 0; j < 3; j++)
                q[j] = m[j] * p[0] + m[4 + j] * p[1] + m[8 + j] * p[2];
            if (!(q[2] < -1e-9)) {
                behind = 1;
                break;
            }
            double yn = -q[1] / -q[2], xn = q[0] / -q[2];
            double px = cam->fx * xn + cam->skew * yn + cam->cx, py = cam->fy * yn + cam->cy;
            x0 = fmin(x0, px);
            x1 = fmax(x1, px);
            y0 = fmin(y0, py);
            y1 = fmax(y1, py);
        }
        int *r = &cells[4 * k];
        if (behind) {
            r[0] = 0, r[1] = SP__FRAME_GX - 1, r[2] = 0, r[3] = SP__FRAME_GY - 1;
            continue;
        }
        /* cell g covers x in [-W + g*3W/GX, -W + (g+1)*3W/GX) */
        double gx0 = floor((x0 + W) * SP__FRAME_GX / (3 * W)) - 1,
               gx1 = floor((x1 + W) * SP__FRAME_GX / (3 * W)) + 1,
               gy0 = floor((y0 + H) * SP__FRAME_GY / (3 * H)) - 1,
               gy1 = floor((y1 + H) * SP__FRAME_GY / (3 * H)) + 1;
        r[0] = gx0 < 0 ? 0 : (gx0 > SP__FRAME_GX ? SP__FRAME_GX : (int)gx0);
        r[1] = gx1 < -1 ? -1 : (gx1 > SP__FRAME_GX - 1 ? SP__FRAME_GX - 1 : (int)gx1);
        r[2] = gy0 < 0 ? 0 : (gy0 > SP__FRAME_GY ? SP__FRAME_GY : (int)gy0);
        r[3] = gy1 < -1 ? -1 : (gy1 > SP__FRAME_GY - 1 ? SP__FRAME_GY - 1 : (int)gy1);
    }
    for (int gy = 0; gy < SP__FRAME_GY; gy++) {
        double y = -H + (gy + 0.5) * (3 * H / SP__FRAME_GY);
        int fy_in = y >= 0 && y < H;
        for (int gx = 0; gx < SP__FRAME_GX; gx++) {
            double x = -W + (gx + 0.5) * (3 * W / SP__FRAME_GX);
            int in_frame = fy_in && x >= 0 && x < W;
            double yn = (y - cam->cy) / cam->fy;
            double xn = (x - cam->cx - cam->skew * yn) / cam->fx;
            double dc[3] = {xn, -yn, -1};
            double d[3];
            for (int i = 0; i < 3; i++)
                d[i] = m[i * 4] * dc[0] + m[i * 4 + 1] * dc[1] + m[i * 4 + 2] * dc[2];
            double best = INFINITY;
            size_t first = n;
            for (size_t k = 0; k < n; k++) {
                const int *r = &cells[4 * k];
                if (gx < r[0] || gx > r[1] || gy < r[2] || gy > r[3])
                    continue;
                double t = ray_box(o, d, &boxes[k]);
                if (t == INFINITY)
                    continue;
                hit[k]++;
                in[k] += (size_t)in_frame;
                if (t < best) {
                    best = t;
                    first = k;
                }
            }
            if (first < n && in_frame)
                vis[first]++;
        }
    }
    for (size_t k = 0; k < n; k++) {
        visible[k] = hit[k] ? (double)vis[k] / (double)hit[k] : 0;
        inside[k] = hit[k] ? (double)in[k] / (double)hit[k] : 0;
    }
    free(cells);
    free(hit);
}
