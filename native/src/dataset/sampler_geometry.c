/*
 * sampler_geometry.c - placement on a background's real geometry
 * (docs/format-scenario.md#place-on-real-geometry): the per-background cache
 * that binding builds (ground lengths of its trajectories, the planes of its
 * depth map, its occupancy map), and the `where` and `accept` callbacks of
 * placement.h that resolving a scene lends to sp__place_all.
 *
 * Binding reads every map and extracts every plane set once per candidate
 * background of the split, so a sampler stays immutable (several threads
 * resolve with it at once) and every problem of the photos is reported
 * before anything is written.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/sampler_geometry.h"
#include "dataset/sampler_internal.h"
#include "post/lens.h"
#include "synthpipe/planes.h"
#include "synthpipe/trajectory.h"

void sp__bg_geom_free(sp__bg_geom *g, size_t n)
{
    if (!g)
        return;
    for (size_t i = 0; i < n; i++) {
        if (g[i].traj_points)
            for (size_t k = 0; k < g[i].traj_count; k++)
                free(g[i].traj_points[k]);
        free(g[i].traj_points);
        free(g[i].traj_unseen);
        free(g[i].traj_length);
        free(g[i].traj_bad);
        sp_planes_free(g[i].planes, g[i].plane_count);
        free(g[i].occupancy);
    }
    free(g);
}

/* Does the background have a lens (a distortion not all zero)? */
static int has_lens(const sp_background_info *g)
{
    if (!g->has_distortion)
        return 0;
    for (int i = 0; i < 5; i++)
        if (g->distortion[i] != 0)
            return 1;
    return 0;
}

static void bg_lens(const sp_background_info *g, sp__lens *lens, sp__pinhole *k)
{
    sp__lens_brown5(g->distortion, lens);
    *k = (sp__pinhole){g->camera.fx, g->camera.fy, g->camera.cx, g->camera.cy, g->camera.skew};
}

/* Pinhole pixel (u, v) -> the pixel (*ud, *vd) where the lens records its
 * ray; -1 where it records none: beyond the fold of a strong barrel, where
 * the model maps rays back towards the centre (undistorting the distorted
 * pixel does not give (u, v) back). */
static int lens_pixel(const sp__lens *lens, const sp__pinhole *k, double u, double v, double *ud,
                      double *vd)
{
    double ub, vb;
    sp__lens_distort_pixel(lens, k, u, v, ud, vd);
    return sp__lens_undistort_pixel(lens, k, *ud, *vd, &ub, &vb) == 0 &&
                   fabs(ub - u) <= 1e-6 * (1 + fabs(u)) && fabs(vb - v) <= 1e-6 * (1 + fabs(v))
               ? 0
               : -1;
}

/* The n points (u v pairs) of the distorted photo, undistorted into the
 * pinhole image of K.  *out owned; 0, -1 out of memory, or 1 + the index of
 * the first point the lens does not record (beyond its fold). */
static size_t undistort_points(const sp_background_info *g, const double *pts, size_t n,
                               double **out, int *oom)
{
    sp__lens lens;
    sp__pinhole k;
    bg_lens(g, &lens, &k);
    *out = malloc(2 * n * sizeof **out);
    if (!*out) {
        *oom = 1;
        return 0;
    }
    for (size_t i = 0; i < n; i++)
        if (sp__lens_undistort_pixel(&lens, &k, pts[2 * i], pts[2 * i + 1], &(*out)[2 * i],
                                     &(*out)[2 * i + 1]) != 0) {
            free(*out);
            *out = NULL;
            return i + 1;
        }
    return 0;
}

/* A depth map of the distorted photo resampled into the pinhole image of K
 * (each pinhole pixel takes the depth of the photo's pixel where the lens
 * records its ray; NaN where the lens does not see it): the view-axis depth
 * of a ray does not depend on where the lens puts it.  NULL: out of memory. */
static float *undistort_depth(const sp_background_info *g, const float *depth)
{
    uint32_t w = g->width, h = g->height;
    float *out = malloc((size_t)w * h * sizeof *out);
    if (!out)
        return NULL;
    sp__lens lens;
    sp__pinhole k;
    bg_lens(g, &lens, &k);
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            double ud, vd;
            float d = NAN;
            if (lens_pixel(&lens, &k, x + 0.5, y + 0.5, &ud, &vd) == 0 && ud >= 0 && vd >= 0 &&
                ud < w && vd < h)
                d = depth[(size_t)floor(vd) * w + (size_t)floor(ud)];
            out[(size_t)y * w + x] = d;
        }
    return out;
}

static int traj_matches(const sp__place_decl *d, const sp_background_trajectory *t)
{
    return !d->trajectories.count || (t->name && sp__strlist_contains(&d->trajectories, t->name));
}

static int plane_matches(int want, const sp_plane *p)
{
    sp_plane_kind k = sp_plane_kind_of(p);
    switch (want) {
    case SP__PLANE_KIND_HORIZONTAL: return k == SP_PLANE_HORIZONTAL;
    case SP__PLANE_KIND_VERTICAL: return k == SP_PLANE_VERTICAL;
    default: return k == SP_PLANE_HORIZONTAL || k == SP_PLANE_VERTICAL;
    }
}

static const char *plane_kind_name(int k)
{
    return k == SP__PLANE_KIND_HORIZONTAL ? "horizontal" : k == SP__PLANE_KIND_VERTICAL ? "vertical"
                                                                                          : "";
}

/* Read the map `file` of background g, width x height as declared; errors
 * to diag.  Returns the pixels (owned) or NULL; *oom on memory failure. */
static float *read_map(const sp_sampler *s, const sp_background_info *g, const char *file,
                       const char *what, int line, sp_diagnostics *diag, const char *path,
                       int *errors, int *oom)
{
    if (!s->read_map) {
        sp__diag_addf(diag, path, line, "placement on background '%s' reads its %s: this "
                      "program gave the sampler no image reader (sp_sampler_options.read_map; "
                      "the synthpipe commands do)", g->id, what);
        (*errors)++;
        return NULL;
    }
    char *full = sp__path_join(sp_database_dir(s->db), file);
    if (!full) {
        *oom = 1;
        return NULL;
    }
    float *px = NULL;
    uint32_t w = 0, h = 0;
    char *why = NULL;
    sp_status st = s->read_map(s->read_map_ctx, full, &px, &w, &h, &why);
    free(full);
    if (st == SP_ERROR_OUT_OF_MEMORY) {
        free(why);
        *oom = 1;
        return NULL;
    }
    if (st != SP_OK) {
        sp__diag_addf(diag, g->source_file, g->source_line,
                      "background '%s': the %s '%s' is not a readable image: %s", g->id, what,
                      file, why ? why : sp_status_string(st));
        (*errors)++;
    } else if (w != g->width || h != g->height) {
        sp__diag_addf(diag, g->source_file, g->source_line,
                      "background '%s': the %s '%s' is %ux%u, but the background is declared "
                      "%ux%u", g->id, what, file, w, h, g->width, g->height);
        (*errors)++;
        free(px);
        px = NULL;
    }
    free(why);
    return st == SP_OK ? px : NULL;
}

int sp__sampler_bind_geometry(sp_sampler *s, sp__place_bind *pb, sp_diagnostics *diag,
                              const char *path)
{
    const sp_scenario *sc = s->scenario;
    if (!sc->has_background)
        return 0;
    int need_traj = 0, need_planes = 0, need_occ = 0;
    for (size_t oi = 0; oi < sc->object_count; oi++) {
        const sp__place_decl *d = sc->objects[oi].place;
        if (sc->objects[oi].slot != 0 || !d)
            continue;
        need_traj |= d->geometry == SP__GEOM_TRAJECTORY;
        need_planes |= d->geometry == SP__GEOM_PLANE;
        need_occ |= d->occupancy;
    }
    size_t nb = sp_database_background_count(s->db);
    pb->bg = calloc(nb ? nb : 1, sizeof *pb->bg);
    if (!pb->bg)
        return -1;
    pb->bg_count = nb;
    int errors = 0, oom = 0;
    const sp__bound *bb = &s->bound[sc->background_param];
    for (size_t c = 0; c < bb->ncand && !oom; c++) {
        size_t gi = bb->cand[c];
        const sp_background_info *g = sp_database_background(s->db, gi);
        sp__bg_geom *geo = &pb->bg[gi];
        if (need_traj && g->trajectory_count) {
            geo->traj_length = calloc(g->trajectory_count, sizeof *geo->traj_length);
            geo->traj_bad = calloc(g->trajectory_count, sizeof *geo->traj_bad);
            if (!geo->traj_length || !geo->traj_bad) {
                free(geo->traj_bad);
                geo->traj_bad = NULL;
                return -1;
            }
            geo->traj_count = g->trajectory_count;
            if (has_lens(g)) {
                geo->traj_points = calloc(g->trajectory_count, sizeof *geo->traj_points);
                geo->traj_unseen = calloc(g->trajectory_count, sizeof *geo->traj_unseen);
                if (!geo->traj_points || !geo->traj_unseen)
                    return -1;
            }
            for (size_t k = 0; k < g->trajectory_count; k++) {
                const sp_background_trajectory *t = &g->trajectories[k];
                const double *pts = t->points;
                if (geo->traj_points) {
                    geo->traj_unseen[k] = undistort_points(g, t->points, t->point_count,
                                                           &geo->traj_points[k], &oom);
                    if (oom)
                        return -1;
                    if (geo->traj_unseen[k]) {
                        geo->traj_length[k] = -1;
                        continue;
                    }
                    pts = geo->traj_points[k];
                }
                size_t bad = 0;
                sp_status st = sp_trajectory_ground_length(&g->camera, g->cam_to_world, pts,
                                                           t->point_count, 0, &geo->traj_length[k],
                                                           &bad);
                if (st != SP_OK) {
                    geo->traj_length[k] = -1;
                    geo->traj_bad[k] = st == SP_ERROR_OUT_OF_RANGE ? bad + 1 : 0;
                }
            }
        }
        if (need_planes && g->depth) {
            float *depth = read_map(s, g, g->depth, "depth map", sc->background_line, diag, path,
                                    &errors, &oom);
            if (depth && has_lens(g)) {
                float *pinhole = undistort_depth(g, depth);
                free(depth);
                depth = pinhole;
                if (!depth)
                    oom = 1;
            }
            if (depth) {
                sp_plane_options po = SP_PLANE_OPTIONS_DEFAULT;
                po.depth_scale = g->depth_scale;
                sp_status st = sp_depth_planes(depth, g->width, g->height, &g->camera,
                                               g->cam_to_world, &po, &geo->planes,
                                               &geo->plane_count);
                free(depth);
                geo->planes_ok = st == SP_OK;
                if (st == SP_ERROR_OUT_OF_MEMORY)
                    oom = 1;
                else if (st != SP_OK) {
                    sp__diag_addf(diag, g->source_file, g->source_line,
                                  "background '%s': no planes can be taken from the depth map "
                                  "'%s' (%s)", g->id, g->depth, sp_status_string(st));
                    errors++;
                }
            }
        }
        if (need_occ && g->occupancy)
            geo->occupancy = read_map(s, g, g->occupancy, "occupancy map", sc->background_line,
                                      diag, path, &errors, &oom);
        /* what each placed object needs of this background */
        for (size_t oi = 0; oi < sc->object_count && !oom; oi++) {
            const sp__object *o = &sc->objects[oi];
            const sp__place_decl *d = o->place;
            if (o->slot != 0 || !d)
                continue;
            if (d->geometry == SP__GEOM_TRAJECTORY) {
                size_t matched = 0;
                for (size_t k = 0; k < g->trajectory_count; k++) {
                    const sp_background_trajectory *t = &g->trajectories[k];
                    if (!traj_matches(d, t))
                        continue;
                    matched++;
                    if (geo->traj_length[k] >= 0)
                        continue;
                    if (geo->traj_unseen && geo->traj_unseen[k]) {
                        size_t b = geo->traj_unseen[k] - 1;
                        sp__diag_addf(diag, g->source_file, t->source_line,
                                      "background '%s': trajectory '%s': point %zu (%g %g) is "
                                      "where the background's lens records nothing (beyond the "
                                      "fold of its distortion) (object '%s' is placed along it, "
                                      "%s:%d)", g->id, t->name ? t->name : "", b + 1,
                                      t->points[2 * b], t->points[2 * b + 1], o->name, path,
                                      d->geometry_line);
                    } else if (geo->traj_bad[k]) {
                        size_t b = geo->traj_bad[k] - 1;
                        sp__diag_addf(diag, g->source_file, t->source_line,
                                      "background '%s': trajectory '%s': point %zu (%g %g) is "
                                      "above the horizon: it does not reach the ground z = 0 "
                                      "(object '%s' is placed along it, %s:%d)", g->id,
                                      t->name ? t->name : "", b + 1, t->points[2 * b],
                                      t->points[2 * b + 1], o->name, path, d->geometry_line);
                    } else {
                        sp__diag_addf(diag, g->source_file, t->source_line,
                                      "background '%s': trajectory '%s' has no length on the "
                                      "ground (object '%s', %s:%d)", g->id, t->name ? t->name : "",
                                      o->name, path, d->geometry_line);
                    }
                    errors++;
                }
                if (!matched) {
                    sp__buf names = {0};
                    for (size_t k = 0; k < d->trajectories.count; k++)
                        sp__buf_printf(&names, "%s%s", k ? " or " : " named ",
                                       d->trajectories.items[k]);
                    sp__diag_addf(diag, path, d->geometry_line,
                                  "object '%s': <trajectory>: background '%s' (%s:%d) has no "
                                  "trajectory%s", o->name, g->id, g->source_file,
                                  g->source_line, names.data ? names.data : "");
                    sp__buf_free(&names);
                    errors++;
                }
            } else if (d->geometry == SP__GEOM_PLANE) {
                if (!g->depth) {
                    sp__diag_addf(diag, path, d->geometry_line,
                                  "object '%s': <plane>: background '%s' (%s:%d) has no depth "
                                  "map (<depth file>)", o->name, g->id, g->source_file,
                                  g->source_line);
                    errors++;
                } else if (geo->planes_ok) {
                    size_t m = 0;
                    for (size_t k = 0; k < geo->plane_count; k++)
                        m += (size_t)plane_matches(d->plane_kind,
                                                   sp_planes_get(geo->planes, geo->plane_count, k));
                    if (!m) {
                        sp__diag_addf(diag, path, d->geometry_line,
                                      "object '%s': <plane kind=\"%s\">: the depth map of "
                                      "background '%s' (%s:%d) has no %s plane", o->name,
                                      d->plane_kind == SP__PLANE_KIND_ANY ? "any"
                                                                          : plane_kind_name(d->plane_kind),
                                      g->id, g->source_file, g->source_line,
                                      d->plane_kind == SP__PLANE_KIND_ANY
                                          ? "horizontal or vertical"
                                          : plane_kind_name(d->plane_kind));
                        errors++;
                    }
                }
            }
            if (d->occupancy && !g->occupancy) {
                sp__diag_addf(diag, path, d->line,
                              "object '%s': <place occupancy=\"true\">: background '%s' (%s:%d) "
                              "has no occupancy map (<occupancy file>)", o->name, g->id,
                              g->source_file, g->source_line);
                errors++;
            }
        }
    }
    return oom ? -1 : errors;
}

/* the callbacks --------------------------------------------------------------- */

static int where_trajectory(const void *ctx, double s, double t, double r, sp__place_where *w)
{
    (void)r;
    const sp__geom_ctx *c = ctx;
    const sp_background_info *g = c->g;
    double total = 0;
    for (size_t k = 0; k < g->trajectory_count; k++)
        if (traj_matches(c->d, &g->trajectories[k]) && c->geo->traj_length[k] > 0)
            total += c->geo->traj_length[k];
    if (!(total > 0))
        return 0;
    /* s along the matched trajectories, end to end, by ground length */
    double target = s * total, acc = 0;
    size_t pick = SIZE_MAX;
    for (size_t k = 0; k < g->trajectory_count; k++) {
        if (!traj_matches(c->d, &g->trajectories[k]) || !(c->geo->traj_length[k] > 0))
            continue;
        pick = k;
        if (target < acc + c->geo->traj_length[k])
            break;
        acc += c->geo->traj_length[k];
    }
    double u = (target - acc) / c->geo->traj_length[pick];
    u = u < 0 ? 0 : (u >= 1 ? nextafter(1.0, 0.0) : u);
    const sp_background_trajectory *tr = &g->trajectories[pick];
    double heading = 0;
    const double *pts = c->geo->traj_points ? c->geo->traj_points[pick] : tr->points;
    if (sp_trajectory_ground_point(&g->camera, g->cam_to_world, pts, tr->point_count, 0, u,
                                   w->p, &heading, NULL) != SP_OK)
        return 0;
    double h = heading * (SP__PI_D / 180.0), off = (t - 0.5) * c->d->width;
    w->p[0] += -sin(h) * off;
    w->p[1] += cos(h) * off;
    w->p[2] = 0;
    w->has_heading = c->d->along;
    w->heading = heading;
    w->hang = 0;
    return 1;
}

static int where_plane(const void *ctx, double s, double t, double r, sp__place_where *w)
{
    const sp__geom_ctx *c = ctx;
    const sp__bg_geom *geo = c->geo;
    double total = 0;
    for (size_t k = 0; k < geo->plane_count; k++) {
        const sp_plane *p = sp_planes_get(geo->planes, geo->plane_count, k);
        if (plane_matches(c->d->plane_kind, p))
            total += sp_plane_area(p);
    }
    if (!(total > 0))
        return 0;
    /* r chooses the plane, weighted by its occupied area */
    double target = r * total, acc = 0;
    const sp_plane *pick = NULL;
    for (size_t k = 0; k < geo->plane_count; k++) {
        const sp_plane *p = sp_planes_get(geo->planes, geo->plane_count, k);
        if (!plane_matches(c->d->plane_kind, p))
            continue;
        pick = p;
        if (target < acc + sp_plane_area(p))
            break;
        acc += sp_plane_area(p);
    }
    if (sp_plane_point(pick, s, t, w->p) != SP_OK)
        return 0;
    w->has_heading = 0;
    w->hang = sp_plane_kind_of(pick) == SP_PLANE_VERTICAL;
    if (w->hang) {
        double n[3], d;
        sp_plane_equation(pick, n, &d);
        double l = hypot(n[0], n[1]);
        w->normal[0] = n[0] / l;
        w->normal[1] = n[1] / l;
        w->normal[2] = 0;
    }
    return 1;
}

/* The point of the box [lo, hi] at fractions f[0..2] of its sides, through
 * m (corner k is fractions k & 1, k & 2, k & 4). */
static void box_point(const double lo[3], const double hi[3], const double m[16],
                      const double f[3], double out[3])
{
    double q[3];
    for (int i = 0; i < 3; i++)   /* the corners exactly */
        q[i] = f[i] == 0 ? lo[i] : f[i] == 1 ? hi[i] : lo[i] + f[i] * (hi[i] - lo[i]);
    for (int i = 0; i < 3; i++)
        out[i] = m[i * 4] * q[0] + m[i * 4 + 1] * q[1] + m[i * 4 + 2] * q[2] + m[i * 4 + 3];
}

/*
 * The pixel of the photo where world point p is seen: the pinhole
 * projection through the background's K (sp_camera_world_to_pixel), then,
 * when the background has a distortion, its Brown-Conrady lens (the model
 * of post/lens.c that the composite warps the rendered layers through).
 * 0, or -1 behind the camera, and -1 where the lens does not see the point
 * one-to-one: beyond the fold of a strong barrel, where the model maps rays
 * back towards the centre that the lens does not record (undistorting the
 * distorted pixel does not give the pinhole pixel back).
 */
static int photo_pixel(const sp_background_info *g, const double p[3], double px[2])
{
    if (sp_camera_world_to_pixel(&g->camera, g->cam_to_world, p, px) != SP_OK)
        return -1;
    if (!g->has_distortion)
        return 0;
    sp__lens lens;
    sp__pinhole k;
    bg_lens(g, &lens, &k);
    double ud, vd;
    if (lens_pixel(&lens, &k, px[0], px[1], &ud, &vd) != 0)
        return -1;
    px[0] = ud;
    px[1] = vd;
    return 0;
}

/* Points per box edge (and footprint cells per side) checked through a
 * lens: its image of a straight edge is curved. */
#define SP__LENS_EDGE_STEPS 8

/* 1 when the whole box of the try is inside the photo: every corner (a
 * pinhole maps the box's edges to segments, so its image lies inside the
 * hull of the corners'); through a lens every corner and SP__LENS_EDGE_STEPS
 * - 1 points inside each of the 12 edges. */
static int box_inside(const sp_background_info *g, const sp__place_item *it)
{
    int steps = g->has_distortion ? SP__LENS_EDGE_STEPS : 1;
    for (int a = 0; a < 3; a++)          /* the edges along axis a */
        for (int e = 0; e < 4; e++)      /* the other two sides at 0 or 1 */
            for (int j = 0; j <= steps; j++) {
                if (a > 0 && (j == 0 || j == steps))
                    continue;            /* each corner once (along axis 0) */
                double f[3], p[3], px[2];
                f[a] = (double)j / steps;
                f[(a + 1) % 3] = e & 1;
                f[(a + 2) % 3] = (e >> 1) & 1;
                box_point(it->lo, it->hi, it->matrix, f, p);
                if (photo_pixel(g, p, px) != 0 ||
                    !(px[0] >= 0 && px[0] <= g->width && px[1] >= 0 && px[1] <= g->height))
                    return 0;
            }
    return 1;
}

/* 1 when the convex quad q (4 pixel positions, in order) and the square of
 * pixel (i, j) overlap (separating axes: the square's two, the quad's four
 * edge normals; touching is not overlapping). */
static int quad_touches_pixel(const double q[4][2], double i, double j)
{
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (int k = 0; k < 4; k++)
        for (int a = 0; a < 2; a++) {
            lo[a] = fmin(lo[a], q[k][a]);
            hi[a] = fmax(hi[a], q[k][a]);
        }
    if (hi[0] <= i || lo[0] >= i + 1 || hi[1] <= j || lo[1] >= j + 1)
        return 0;
    for (int k = 0; k < 4; k++) {
        const double *a = q[k], *b = q[(k + 1) % 4];
        double n[2] = {a[1] - b[1], b[0] - a[0]};
        double qmin = INFINITY, qmax = -INFINITY, smin = INFINITY, smax = -INFINITY;
        for (int c = 0; c < 4; c++) {
            double d = n[0] * q[c][0] + n[1] * q[c][1];
            qmin = fmin(qmin, d);
            qmax = fmax(qmax, d);
            double x = i + (c & 1), y = j + (c >> 1);
            d = n[0] * x + n[1] * y;
            smin = fmin(smin, d);
            smax = fmax(smax, d);
        }
        if (qmax <= smin || smax <= qmin)
            return 0;
    }
    return 1;
}

/* 1 when every pixel the convex quad q (4 pixel positions, in order)
 * touches is free floor; pixels outside the photo are not known to be. */
static int footprint_free(const float *occ, uint32_t W, uint32_t H, const double q[4][2])
{
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (int k = 0; k < 4; k++)
        for (int i = 0; i < 2; i++) {
            lo[i] = fmin(lo[i], q[k][i]);
            hi[i] = fmax(hi[i], q[k][i]);
        }
    if (!(lo[0] >= 0 && lo[1] >= 0 && hi[0] <= W && hi[1] <= H))
        return 0;
    long i0 = (long)floor(lo[0]), i1 = (long)floor(hi[0]);
    long j0 = (long)floor(lo[1]), j1 = (long)floor(hi[1]);
    for (long j = j0; j <= j1 && j < (long)H; j++)
        for (long i = i0; i <= i1 && i < (long)W; i++)
            if (!(occ[(size_t)j * W + (size_t)i] > 0) &&
                quad_touches_pixel(q, (double)i, (double)j))
                return 0;
    return 1;
}

static sp__place_fail accept_pose(const void *ctx, const sp__place_item *it)
{
    const sp__geom_ctx *c = ctx;
    const sp_background_info *g = c->g;
    if (c->inside && !box_inside(g, it))
        return SP__PLACE_OUTSIDE;
    if (c->occupancy && c->geo->occupancy) {
        /* the footprint: the bottom face of the model's box, on the ground;
         * through a lens, as n x n cells (the lens bends its edges) */
        int n = g->has_distortion ? SP__LENS_EDGE_STEPS : 1;
        for (int cj = 0; cj < n; cj++)
            for (int ci = 0; ci < n; ci++) {
                static const int order[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
                double q[4][2];
                for (int k = 0; k < 4; k++) {
                    double f[3] = {(double)(ci + order[k][0]) / n,
                                   (double)(cj + order[k][1]) / n, 0}, p[3];
                    box_point(it->lo, it->hi, it->matrix, f, p);
                    p[2] = 0;
                    if (photo_pixel(g, p, q[k]) != 0)
                        return SP__PLACE_OCCUPIED;
                }
                if (!footprint_free(c->geo->occupancy, g->width, g->height,
                                    (const double(*)[2])q))
                    return SP__PLACE_OCCUPIED;
            }
    }
    return SP__PLACE_OK;
}

void sp__geom_setup(sp__geom_ctx *c, const sp_background_info *g, const sp__bg_geom *geo,
                    const sp__place_decl *d, sp__place_item *it)
{
    c->g = g;
    c->geo = geo;
    c->d = d;
    c->inside = d->inside != 0;   /* -1: the default, true */
    c->occupancy = d->occupancy;
    if (d->geometry) {
        it->mode = SP__PLACE_GEOMETRY;
        it->where = d->geometry == SP__GEOM_TRAJECTORY ? where_trajectory : where_plane;
        it->where_ctx = c;
    }
    if (c->inside || c->occupancy) {
        it->accept = accept_pose;
        it->accept_ctx = c;
    }
}
