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

/* The projected bounding rectangle of box b in pixels, clipped to the
 * overscanned image [-W, 2W] x [-H, 2H]; the whole of it when a corner is
 * behind the camera.  0 when it is empty. */
static int box_rect(const sp__frame_camera *cam, const sp__box *b, double r[4])
{
    const double *m = cam->m;
    double W = cam->width, H = cam->height;
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    int behind = 0;
    for (int c = 0; c < 8 && !behind; c++) {
        double p[3], q[3];
        for (int i = 0; i < 3; i++)
            p[i] = b->c[i] + ((c & 1) ? 1 : -1) * b->e[0] * b->axis[0][i] +
                   ((c & 2) ? 1 : -1) * b->e[1] * b->axis[1][i] +
                   ((c & 4) ? 1 : -1) * b->e[2] * b->axis[2][i] - m[4 * i + 3];
        /* camera space: the rotation's transpose */
        for (int j = 0; j < 3; j++)
            q[j] = m[j] * p[0] + m[4 + j] * p[1] + m[8 + j] * p[2];
        if (!(q[2] < -1e-9)) {
            behind = 1;
            break;
        }
        double xn = q[0] / -q[2], yn = q[1] / q[2];
        double px = cam->fx * xn + cam->skew * yn + cam->cx, py = cam->fy * yn + cam->cy;
        x0 = fmin(x0, px);
        x1 = fmax(x1, px);
        y0 = fmin(y0, py);
        y1 = fmax(y1, py);
    }
    if (behind) {
        x0 = -W, x1 = 2 * W, y0 = -H, y1 = 2 * H;
    }
    r[0] = fmax(x0, -W);
    r[1] = fmin(x1, 2 * W);
    r[2] = fmax(y0, -H);
    r[3] = fmin(y1, 2 * H);
    return r[0] < r[1] && r[2] < r[3];
}

void sp__frame_visibility(const sp__frame_camera *cam, const sp__box *boxes, size_t n,
                          double *visible, double *inside)
{
    const double *m = cam->m;
    double o[3] = {m[3], m[7], m[11]};
    double W = cam->width, H = cam->height;
    /* every box's rectangle: an occluder is only intersected by the rays
     * through it */
    double *rects = malloc((n ? n : 1) * 4 * sizeof *rects);
    unsigned char *some = malloc(n ? n : 1);
    if (!rects || !some) {
        free(rects);
        free(some);
        for (size_t k = 0; k < n; k++)
            visible[k] = inside[k] = 0;
        return;
    }
    for (size_t k = 0; k < n; k++)
        some[k] = (unsigned char)box_rect(cam, &boxes[k], &rects[4 * k]);
    for (size_t k = 0; k < n; k++) {
        visible[k] = inside[k] = 0;
        const double *r = &rects[4 * k];
        if (!some[k])
            continue;
        size_t hit = 0, vis = 0, in = 0;
        for (int gy = 0; gy < SP__FRAME_GRID; gy++) {
            double y = r[2] + (gy + 0.5) * (r[3] - r[2]) / SP__FRAME_GRID;
            for (int gx = 0; gx < SP__FRAME_GRID; gx++) {
                double x = r[0] + (gx + 0.5) * (r[1] - r[0]) / SP__FRAME_GRID;
                double yn = (y - cam->cy) / cam->fy;
                double xn = (x - cam->cx - cam->skew * yn) / cam->fx;
                double dc[3] = {xn, -yn, -1}, d[3];
                for (int i = 0; i < 3; i++)
                    d[i] = m[i * 4] * dc[0] + m[i * 4 + 1] * dc[1] + m[i * 4 + 2] * dc[2];
                double t = ray_box(o, d, &boxes[k]);
                if (t == INFINITY)
                    continue;
                hit++;
                int in_frame = x >= 0 && x < W && y >= 0 && y < H;
                in += (size_t)in_frame;
                if (!in_frame)
                    continue;
                int first = 1;
                for (size_t j = 0; j < n && first; j++) {
                    const double *rj = &rects[4 * j];
                    if (j == k || !some[j] || x < rj[0] || x > rj[1] || y < rj[2] || y > rj[3])
                        continue;
                    if (ray_box(o, d, &boxes[j]) < t)
                        first = 0;
                }
                vis += (size_t)first;
            }
        }
        if (hit) {
            visible[k] = (double)vis / (double)hit;
            inside[k] = (double)in / (double)hit;
        }
    }
    free(rects);
    free(some);
}
