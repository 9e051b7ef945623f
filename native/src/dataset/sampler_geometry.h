/*
 * sampler_geometry.h - placement on a background's real geometry
 * (sampler_geometry.c): the per-background cache of binding and the
 * callbacks of a placed object in a scene.
 */
#ifndef SP_SAMPLER_GEOMETRY_H
#define SP_SAMPLER_GEOMETRY_H

#include "dataset/placement.h"
#include "dataset/sampler_place.h"
#include "dataset/scenario_internal.h"
#include "synthpipe/database.h"
#include "synthpipe/planes.h"

/* What binding keeps of one candidate background (indexed by database
 * background index; backgrounds that are no candidate stay empty). */
typedef struct sp__bg_geom {
    double *traj_length;     /* per trajectory: its ground length, -1: none */
    size_t *traj_bad;        /* per trajectory: 1 + the point above the horizon, 0 */
    /* per trajectory, when the background has a lens: its points undistorted
     * into the pinhole image (the photo's marks are in the distorted one;
     * the ground is reached through K), NULL without a lens */
    double **traj_points;
    size_t traj_count;       /* the trajectories of the arrays above */
    size_t *traj_unseen;     /* per trajectory: 1 + the point the lens does not record, 0 */
    int planes_ok;           /* the depth map was read and its planes taken */
    sp_plane *planes;        /* the depth map's planes (owned) */
    size_t plane_count;
    float *occupancy;        /* width x height, > 0: free floor; NULL: not read */
} sp__bg_geom;

void sp__bg_geom_free(sp__bg_geom *g, size_t n);

struct sp_sampler;
/* Binding: fill pb->bg for every candidate background of the split (the
 * maps placement needs, read through the sampler's map reader) and check
 * what each placed object asks of each (file:line to diag).  Returns the
 * number of errors, -1 when out of memory. */
int sp__sampler_bind_geometry(struct sp_sampler *s, sp__place_bind *pb, sp_diagnostics *diag,
                              const char *path);

/* One placed object of a scene with a background: the context of its
 * callbacks (lives while sp__place_all runs). */
typedef struct sp__geom_ctx {
    const sp_background_info *g;
    const sp__bg_geom *geo;
    const sp__place_decl *d;
    int inside, occupancy;
} sp__geom_ctx;

/* Set it's mode and callbacks for declaration d on background g. */
void sp__geom_setup(sp__geom_ctx *c, const sp_background_info *g, const sp__bg_geom *geo,
                    const sp__place_decl *d, sp__place_item *it);

#endif
