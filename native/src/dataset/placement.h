/*
 * placement.h - where placed objects go (docs/format-scenario.md#place):
 * regions on the ground, oriented-box overlap tests, resting heights and the
 * deterministic rejection sequence.  Pure geometry: nothing here knows the
 * scenario or the database, so it is tested on its own
 * (tests/test_placement.c).
 *
 * Conventions: world space Z up, metres, angles in degrees; object matrices
 * are 4x4 row-major object-to-world, as in the scene files.
 */
#ifndef SP_PLACEMENT_H
#define SP_PLACEMENT_H

#include <stddef.h>
#include <stdint.h>

#include "synthpipe/status.h"

/* An oriented box: centre, unit axes (axis[i] is the box's i-th axis in
 * world space) and half extents along them. */
typedef struct sp__box {
    double c[3];
    double axis[3][3];
    double e[3];
} sp__box;

/* The oriented box of the local axis-aligned bounds lo..hi under the
 * object-to-world matrix m (rotation times uniform scale, translation). */
void sp__box_from_bounds(const double lo[3], const double hi[3], const double m[16],
                         sp__box *out);
/* 1 when the two boxes, each grown by gap/2 along each of its axes,
 * intersect with a positive volume (boxes that only touch do not);
 * separating-axis test over the 15 axes of two boxes. */
int sp__box_overlap(const sp__box *a, const sp__box *b, double gap);
/* The lowest z of the 8 corners of lo..hi under the rotation and scale of m
 * (its translation ignored). */
double sp__lowest_z(const double lo[3], const double hi[3], const double m[16]);
/* Object to world: T(x, y, z) * Rz(yaw) * Ry(pitch) * Rx(roll) * S(scale). */
void sp__pose_matrix(double yaw, double pitch, double roll, double scale,
                     double x, double y, double z, double m[16]);

typedef enum sp__region_kind {
    SP__REGION_RECT = 0,     /* min, max */
    SP__REGION_DISK,         /* center, radius, inner */
    SP__REGION_POLYGON,      /* pts (>= 3), a simple polygon */
    SP__REGION_POLYLINE      /* pts (>= 2), width; heading along the line */
} sp__region_kind;

typedef struct sp__region {
    sp__region_kind kind;
    double min[2], max[2];       /* RECT */
    double center[2];            /* DISK */
    double radius, inner;        /* DISK: inner radius (0: a full disk) */
    double *pts;                 /* POLYGON, POLYLINE: x y pairs, owned */
    size_t npts;
    double width;                /* POLYLINE: lateral spread, metres */
    /* built by sp__region_prepare */
    size_t *tri;                 /* POLYGON: 3 vertex indices per triangle */
    size_t ntri;
    double *cdf;                 /* POLYGON: triangle areas; POLYLINE: segment
                                    lengths (normalised prefix sums) */
    double area;                 /* POLYGON area, POLYLINE length */
} sp__region;

/* Check the region and build its tables.  Returns NULL when it is usable,
 * else a static reason ("a polygon needs at least 3 points", ...).  On
 * failure the tables are left empty; sp__region_free is still needed. */
const char *sp__region_prepare(sp__region *r);
void sp__region_free(sp__region *r);
/* Map (s, t) in [0,1)^2 to a point of the region, area-uniform (rect, disk,
 * polygon) or length-uniform along the line with t across its width
 * (polyline).  heading: degrees, the direction of the polyline's segment
 * at the point (atan2(dy, dx)); 0 for the other kinds. */
void sp__region_point(const sp__region *r, double s, double t, double xy[2],
                      double *heading);
/* 1 when xy is in the region (closed, within tol metres): used by checks
 * and tests. */
int sp__region_contains(const sp__region *r, const double xy[2], double tol);

/* The rejection sequence: extra coordinate `component` of try `attempt`
 * (>= 1) of instance slot `slot` (its 1-based instance id) of the sample
 * at sequence point `point` of a split with seed `seed`:
 *
 *   key = sp__hash64(seed ^ sp__hash64(point))
 *   u   = top 32 bits of sp__hash64(key ^ sp__hash64((slot << 32) | (attempt << 8) | component)) / 2^32
 *
 * a multiple of 2^-32 in [0, 1), a function of the sample alone. */
double sp__rejection_u(uint64_t seed, uint64_t point, uint32_t slot, uint32_t attempt,
                       uint32_t component);

/* A support surface: a horizontal rectangle at height z of a model's own
 * space (database <support>). */
typedef struct sp__surface {
    double min[2], max[2];
    double z;
} sp__surface;

/* Why an instance could not be placed. */
typedef enum sp__place_fail {
    SP__PLACE_OK = 0,
    SP__PLACE_OVERLAP,       /* every try overlapped another object */
    SP__PLACE_NO_SUPPORT,    /* no instance of the support object is present */
    SP__PLACE_OCCUPIED,      /* the last try's footprint was not free floor */
    SP__PLACE_OUTSIDE        /* the last try was not inside the camera's view */
} sp__place_fail;

/* Where a try of a GEOMETRY item lands (real geometry: a background's
 * trajectories or depth-map planes), as the caller's `where` says. */
typedef struct sp__place_where {
    double p[3];             /* the contact point, world */
    int has_heading;         /* add heading to the yaw */
    double heading;          /* degrees */
    int hang;                /* 0: stand, the lowest point at p[2];
                                1: hang, the back on the plane through p */
    double normal[3];        /* hang: the plane's unit normal (out of the wall) */
} sp__place_where;

struct sp__place_item;
/* GEOMETRY: the landing point of coordinates (s, t, r); 0 when there is none. */
typedef int (*sp__place_where_fn)(const void *ctx, double s, double t, double r,
                                  sp__place_where *out);
/* Any mode but FIXED, optional: a check of the posed try (its matrix set);
 * SP__PLACE_OK accepts, SP__PLACE_OCCUPIED or SP__PLACE_OUTSIDE rejects it
 * and the next try of the rejection sequence is taken. */
typedef sp__place_fail (*sp__place_accept_fn)(const void *ctx, const struct sp__place_item *it);

/* One instance in a placement problem.  Fixed instances (mode FIXED) are
 * obstacles with their matrix given; the others are placed in array order. */
typedef struct sp__place_item {
    enum { SP__PLACE_FIXED, SP__PLACE_REGION, SP__PLACE_SUPPORT, SP__PLACE_GEOMETRY } mode;
    int present;                 /* 0: not in the scene (beyond the count) */
    uint32_t slot;               /* instance id, keys the rejection sequence */
    double lo[3], hi[3];         /* local bounds of the chosen model */
    double matrix[16];           /* FIXED: given; else: the result */
    /* REGION and SUPPORT */
    const sp__region *region;    /* REGION */
    const size_t *supports;      /* SUPPORT: indices of the items it may stand on */
    size_t support_count;
    double yaw, pitch, roll, scale;  /* the pose; yaw is added to the heading */
    int along;                   /* polyline: yaw relative to the line's heading */
    double z;                    /* rest: height above the resting position;
                                    else: the absolute z */
    int rest;                    /* 1: lowest corner on the ground / surface */
    double spacing;              /* gap to every other box, metres */
    double s, t;                 /* the sample's coordinates (try 0) */
    double r;                    /* GEOMETRY: a third coordinate (try 0; planes) */
    sp__place_where_fn where;    /* GEOMETRY */
    const void *where_ctx;
    sp__place_accept_fn accept;  /* NULL: every pose that does not overlap */
    const void *accept_ctx;
    unsigned max_attempts;       /* tries, >= 1 */
    /* surfaces of the items it may stand on: filled by the caller per item
     * (all items may carry them) */
    const sp__surface *surfaces;
    size_t surface_count;
    /* exact tests (collide_mesh.h): the model's mesh (any item, NULL: its box
     * only), and whether this item is tested against the others' meshes */
    const struct sp__cmesh *mesh;
    int collide_mesh;
    /* results */
    int placed;                  /* 1 when present and placed */
    sp__place_fail fail;
    unsigned attempts;           /* tries used */
    long on;                     /* SUPPORT: index of the item it stands on */
} sp__place_item;

/* Place items[0..n) in order: every fixed present item is an obstacle, then
 * each present REGION/SUPPORT/GEOMETRY item tries its sample's (s, t[, r])
 * and up to max_attempts - 1 points of the rejection sequence (components
 * 0, 1 and 2) until its pose passes `accept` and its box (grown by spacing)
 * overlaps no box placed so far (except the item it stands on).
 * GEOMETRY: standing, the lowest corner at the landing point's height (plus
 * z when rest, else z absolute); hanging, yaw turns +X along the plane's
 * normal (plus the item's yaw), the box's extreme point towards the plane
 * (its back) lies on it and the box's centre is in front of the landing
 * point, z added upwards.
 * With collide_mesh, boxes that overlap are then tested by their meshes
 * (when both have one: sp__cmesh_overlap with the same gap).
 * *placed: the number placed (fixed items included); SP_ERROR_OUT_OF_MEMORY. */
sp_status sp__place_all(sp__place_item *items, size_t n, uint64_t seed, uint64_t point,
                        size_t *placed);

#endif
