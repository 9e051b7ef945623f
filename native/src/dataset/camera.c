/*
 * camera.c - calibrated pinhole cameras (synthpipe/camera.h): K, its OpenGL
 * frustum, projection, rays, a camera above a ground plane.
 */
#include <math.h>
#include <stddef.h>

#include "base/internal.h"
#include "synthpipe/camera.h"

static int finite_all(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

static int k_ok(const sp_intrinsics *k)
{
    return k && isfinite(k->fx) && isfinite(k->fy) && k->fx > 0 && k->fy > 0 &&
           isfinite(k->cx) && isfinite(k->cy) && isfinite(k->skew);
}

sp_status sp_intrinsics_from_opencv(const double K[9], sp_intrinsics *out)
{
    if (!K || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!finite_all(K, 9) || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1)
        return SP_ERROR_INVALID_INPUT;
    sp_intrinsics k = {K[0], K[4], K[2] + 0.5, K[5] + 0.5, K[1]};
    if (!k_ok(&k))
        return SP_ERROR_INVALID_INPUT;
    *out = k;
    return SP_OK;
}

sp_status sp_intrinsics_to_opencv(const sp_intrinsics *k, double K[9])
{
    if (!k || !K)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!k_ok(k))
        return SP_ERROR_INVALID_INPUT;
    const double m[9] = {k->fx, k->skew, k->cx - 0.5, 0, k->fy, k->cy - 0.5, 0, 0, 1};
    for (int i = 0; i < 9; i++)
        K[i] = m[i];
    return SP_OK;
}

sp_status sp_intrinsics_check(const sp_intrinsics *k, uint32_t width, uint32_t height)
{
    if (!k)
        return SP_ERROR_INVALID_ARGUMENT;
    return k_ok(k) && width > 0 && height > 0 ? SP_OK : SP_ERROR_INVALID_INPUT;
}

sp_status sp_camera_frustum(const sp_intrinsics *k, uint32_t width, uint32_t height,
                            double n, double f, double P[16])
{
    if (!k || !P)
        return SP_ERROR_INVALID_ARGUMENT;
    if (sp_intrinsics_check(k, width, height) != SP_OK || !isfinite(n) || !isfinite(f) ||
        !(n > 0) || !(f > n))
        return SP_ERROR_INVALID_INPUT;
    double W = width, H = height;
    const double m[16] = {2 * k->fx / W, -2 * k->skew / W, 1 - 2 * k->cx / W, 0,
                          0, 2 * k->fy / H, 2 * k->cy / H - 1, 0,
                          0, 0, -(f + n) / (f - n), -2 * f * n / (f - n),
                          0, 0, -1, 0};
    for (int i = 0; i < 16; i++)
        P[i] = m[i];
    return SP_OK;
}

sp_status sp_camera_project(const sp_intrinsics *k, const double p[3], double px[2])
{
    if (!k || !p || !px)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!k_ok(k) || !finite_all(p, 3))
        return SP_ERROR_INVALID_INPUT;
    double zc = -p[2];
    if (!(zc > 0))
        return SP_ERROR_OUT_OF_RANGE;
    double xc = p[0] / zc, yc = -p[1] / zc;   /* calibration axes, y down */
    px[0] = k->fx * xc + k->skew * yc + k->cx;
    px[1] = k->fy * yc + k->cy;
    return SP_OK;
}

sp_status sp_camera_ray(const sp_intrinsics *k, const double px[2], double dir[3])
{
    if (!k || !px || !dir)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!k_ok(k) || !finite_all(px, 2))
        return SP_ERROR_INVALID_INPUT;
    double yc = (px[1] - k->cy) / k->fy;
    double xc = (px[0] - k->cx - k->skew * yc) / k->fx;
    double len = sqrt(xc * xc + yc * yc + 1);
    dir[0] = xc / len;
    dir[1] = -yc / len;
    dir[2] = -1 / len;
    return SP_OK;
}

sp_status sp_camera_pose_check(const double m[16])
{
    if (!m)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!finite_all(m, 16) || m[12] != 0 || m[13] != 0 || m[14] != 0 || m[15] != 1)
        return SP_ERROR_INVALID_INPUT;
    for (int a = 0; a < 3; a++)   /* the columns of R are orthonormal */
        for (int b = 0; b < 3; b++) {
            double d = 0;
            for (int r = 0; r < 3; r++)
                d += m[4 * r + a] * m[4 * r + b];
            if (fabs(d - (a == b)) > 1e-9)
                return SP_ERROR_INVALID_INPUT;
        }
    return SP_OK;
}

/* cam_to_world must be rigid: its upper 3x3 is a rotation R, the
 * translation the camera's position o. */
static int rigid_ok(const double m[16]) { return sp_camera_pose_check(m) == SP_OK; }

sp_status sp_camera_world_to_pixel(const sp_intrinsics *k, const double cam_to_world[16],
                                   const double p[3], double px[2])
{
    if (!k || !cam_to_world || !p || !px)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!rigid_ok(cam_to_world) || !finite_all(p, 3))
        return SP_ERROR_INVALID_INPUT;
    const double *m = cam_to_world;
    double d[3] = {p[0] - m[3], p[1] - m[7], p[2] - m[11]};
    double c[3];
    for (int a = 0; a < 3; a++)   /* R^T d */
        c[a] = m[a] * d[0] + m[4 + a] * d[1] + m[8 + a] * d[2];
    return sp_camera_project(k, c, px);
}

sp_status sp_camera_pixel_to_plane(const sp_intrinsics *k, const double cam_to_world[16],
                                   const double px[2], double plane_z, double out[3],
                                   double *t)
{
    if (!k || !cam_to_world || !px || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!rigid_ok(cam_to_world) || !isfinite(plane_z))
        return SP_ERROR_INVALID_INPUT;
    double dc[3];
    sp_status st = sp_camera_ray(k, px, dc);
    if (st != SP_OK)
        return st;
    const double *m = cam_to_world;
    double d[3];
    for (int r = 0; r < 3; r++)
        d[r] = m[4 * r] * dc[0] + m[4 * r + 1] * dc[1] + m[4 * r + 2] * dc[2];
    double o[3] = {m[3], m[7], m[11]};
    if (d[2] == 0)
        return SP_ERROR_OUT_OF_RANGE;
    double s = (plane_z - o[2]) / d[2];
    if (!(s > 0) || !isfinite(s))
        return SP_ERROR_OUT_OF_RANGE;
    for (int r = 0; r < 3; r++)
        out[r] = o[r] + s * d[r];
    out[2] = plane_z;
    if (t)
        *t = s;
    return SP_OK;
}

sp_status sp_camera_ground_pose(double height, double pitch, double roll,
                                double cam_to_world[16])
{
    if (!cam_to_world)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!isfinite(height) || !(height > 0) || !isfinite(pitch) || !isfinite(roll) ||
        !(pitch > -90 && pitch < 90))
        return SP_ERROR_INVALID_INPUT;
    double th = pitch * (SP__PI_D / 180), ph = roll * (SP__PI_D / 180);
    double ct = cos(th), st = sin(th), cr = cos(ph), sr = sin(ph);
    /* level camera looking along +Y: right +X, up +Z; pitched down by th */
    double right[3] = {1, 0, 0};
    double up[3] = {0, st, ct};
    double fwd[3] = {0, ct, -st};
    double r2[3], u2[3];
    for (int i = 0; i < 3; i++) {   /* roll: the right side up for roll > 0 */
        r2[i] = cr * right[i] + sr * up[i];
        u2[i] = -sr * right[i] + cr * up[i];
    }
    const double m[16] = {r2[0], u2[0], -fwd[0], 0,
                          r2[1], u2[1], -fwd[1], 0,
                          r2[2], u2[2], -fwd[2], height,
                          0, 0, 0, 1};
    for (int i = 0; i < 16; i++)
        cam_to_world[i] = m[i];
    return SP_OK;
}
