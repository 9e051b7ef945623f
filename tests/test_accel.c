/* test_accel.c - Embree BLAS/TLAS and ray queries (accel.h): hits on
 * instanced primitives with known transforms, misses, occlusion, the alpha
 * cut-out filter, and determinism across tracing and building threads. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/accel.h"
#include "render/mesh.h"
#include "testutil.h"

/* --- helpers ------------------------------------------------------------- */

static void assert_near(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol))
        fprintf(stderr, "got %.9g, want %.9g (tolerance %g)\n", got, want, tol);
    assert_true(fabs(got - want) <= tol);
}

static void assert_v3_near(sp__v3 a, sp__v3 b, double tol)
{
    assert_near(a.x, b.x, tol);
    assert_near(a.y, b.y, tol);
    assert_near(a.z, b.z, tol);
}

/* Rotation by `degrees` about z, uniform scale, then translation. */
static sp__xform xform(float degrees, float scale, float tx, float ty, float tz)
{
    double a = degrees * 3.14159265358979323846 / 180.0;
    float c = (float)cos(a) * scale, s = (float)sin(a) * scale;
    sp__xform x = {{c, -s, 0, tx, s, c, 0, ty, 0, 0, scale, tz}};
    return x;
}

static sp__v3 v3(float x, float y, float z)
{
    return sp__v3_make(x, y, z);
}

/* The test scene:
 *   0  cube (side 1) at (5, 0, 0)
 *   1  sphere (size 1), scaled 2 (radius 1), at (0, 5, 0)
 *   2  the same cube BLAS, rotated 45 degrees about z, scaled 2, at (-5, 0, 0)
 *   3  plane (side 1) at z = 2
 *   4  the cube again, at (0, 0, 4) (above the plane) */
enum { N_INST = 5 };
typedef struct scene {
    sp__accel_device *dev;
    sp__mesh cube, sphere, plane;
    sp__blas *cube_blas, *sphere_blas, *plane_blas;
    sp__xform xf[N_INST];
    const sp__mesh *mesh_of[N_INST];
    sp__tlas *tlas;
} scene;

static void scene_build(scene *s, unsigned threads)
{
    memset(s, 0, sizeof *s);
    char *err = NULL;
    assert_int_equal(sp__accel_device_new_threads(threads, &s->dev, &err), SP_OK);
    assert_null(err);
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_CUBE, 1.0f, &s->cube), SP_OK);
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_SPHERE, 1.0f, &s->sphere), SP_OK);
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_PLANE, 1.0f, &s->plane), SP_OK);
    assert_int_equal(sp__blas_new(s->dev, &s->cube, &s->cube_blas, &err), SP_OK);
    assert_int_equal(sp__blas_new(s->dev, &s->sphere, &s->sphere_blas, &err), SP_OK);
    assert_int_equal(sp__blas_new(s->dev, &s->plane, &s->plane_blas, &err), SP_OK);
    const sp__blas *b[N_INST] = {s->cube_blas, s->sphere_blas, s->cube_blas, s->plane_blas,
                                 s->cube_blas};
    const sp__mesh *m[N_INST] = {&s->cube, &s->sphere, &s->cube, &s->plane, &s->cube};
    s->xf[0] = xform(0, 1, 5, 0, 0);
    s->xf[1] = xform(0, 2, 0, 5, 0);
    s->xf[2] = xform(45, 2, -5, 0, 0);
    s->xf[3] = xform(0, 1, 0, 0, 2);
    s->xf[4] = xform(0, 1, 0, 0, 4);
    memcpy(s->mesh_of, m, sizeof m);
    assert_int_equal(sp__tlas_new(s->dev, b, s->xf, N_INST, &s->tlas, &err), SP_OK);
    assert_null(err);
}

static void scene_free(scene *s)
{
    sp__tlas_free(s->tlas);
    sp__blas_free(s->cube_blas);
    sp__blas_free(s->sphere_blas);
    sp__blas_free(s->plane_blas);
    sp__mesh_free(&s->cube);
    sp__mesh_free(&s->sphere);
    sp__mesh_free(&s->plane);
    sp__accel_device_free(s->dev);
}

/* The world-space point and object-space surface of a hit. */
static sp__surface hit_surface(const scene *s, const sp__hit *h, sp__v3 *world)
{
    sp__surface surf;
    sp__mesh_surface(s->mesh_of[h->instance], h->prim, h->u, h->v, &surf);
    *world = sp__xform_point(&s->xf[h->instance], surf.p);
    return surf;
}

/* --- hits ------------------------------------------------------------------ */

static void test_cube_hits(void **state)
{
    (void)state;
    scene s;
    scene_build(&s, 0);
    sp__hit h;
    sp__v3 world;
    /* The -x face of instance 0 is at x = 4.5; local (y, z) = (0.1, 0.2),
     * uv (0.4, 0.7): the face's second triangle (prim 3). */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 0, INFINITY, &h), 1);
    assert_near(h.t, 4.5, 1e-5);
    assert_int_equal(h.instance, 0);
    assert_int_equal(h.prim, 3);
    sp__surface surf = hit_surface(&s, &h, &world);
    assert_v3_near(surf.p, v3(-0.5f, 0.1f, 0.2f), 1e-5);
    assert_v3_near(world, v3(4.5f, 0.1f, 0.2f), 1e-5);
    assert_near(surf.uv[0], 0.4, 1e-5);
    assert_near(surf.uv[1], 0.7, 1e-5);
    assert_v3_near(surf.ng, v3(-1, 0, 0), 1e-6);
    /* a direction of length 2: t in units of |dir| */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.1f, 0.2f), v3(2, 0, 0), 0, INFINITY, &h), 1);
    assert_near(h.t, 2.25, 1e-5);
    /* beyond the front face: the back face (+x, uv (0.6, 0.7): prim 1) */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 4.6f, INFINITY, &h), 1);
    assert_near(h.t, 5.5, 1e-5);
    assert_int_equal(h.instance, 0);
    assert_int_equal(h.prim, 1);
    /* from inside */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(5, 0.1f, 0.2f), v3(1, 0, 0), 0, INFINITY, &h), 1);
    assert_near(h.t, 0.5, 1e-5);
    assert_int_equal(h.prim, 1);
    /* tfar short of the face: miss, hit untouched */
    sp__hit untouched = {-1, -1, -1, 77, 77};
    h = untouched;
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 0, 4.4f, &h), 0);
    assert_memory_equal(&h, &untouched, sizeof h);
    /* tfar exactly at the face still hits */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 0, 4.5f, &h), 1);
    scene_free(&s);
}

static void test_sphere_hit(void **state)
{
    (void)state;
    scene s;
    scene_build(&s, 0);
    sp__hit h;
    sp__v3 world;
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0, 0.05f), v3(0, 1, 0), 0, INFINITY, &h), 1);
    double exact = 5.0 - sqrt(1.0 - 0.05 * 0.05);
    /* the tessellated sphere lies inside the true one, by < 0.3% of r */
    assert_true(h.t >= exact - 1e-5 && h.t <= exact + 0.003);
    assert_int_equal(h.instance, 1);
    assert_true(h.prim < s.sphere.triangle_count);
    sp__surface surf = hit_surface(&s, &h, &world);
    assert_v3_near(world, v3(0, h.t, 0.05f), 1e-5);
    assert_true(sp__v3_dot(surf.n, v3(0, -1, 0)) > 0.99f);
    assert_true(sp__v3_dot(surf.ng, v3(0, -1, 0)) > 0.99f);
    scene_free(&s);
}

/* Two instances of one BLAS with different transforms. */
static void test_two_instances(void **state)
{
    (void)state;
    scene s;
    scene_build(&s, 0);
    sp__hit h;
    sp__v3 world;
    /* Instance 2 (cube scaled 2, rotated 45 degrees): its +x face is the
     * line x' + y' = sqrt 2 around (-5, 0). */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.2f, 0), v3(-1, 0, 0), 0, INFINITY, &h), 1);
    assert_near(h.t, 5.0 - sqrt(2.0) + 0.2, 1e-5);
    assert_int_equal(h.instance, 2);
    assert_int_equal(h.prim, 1);
    sp__surface surf = hit_surface(&s, &h, &world);
    assert_v3_near(world, v3(-5.0f + sqrtf(2.0f) - 0.2f, 0.2f, 0), 1e-5);
    assert_near(surf.p.x, 0.5, 1e-6);
    sp__v3 n_world = sp__v3_normalize(sp__xform_vector(&s.xf[2], surf.ng));
    assert_v3_near(n_world, v3(sqrtf(0.5f), sqrtf(0.5f), 0), 1e-6);
    /* ... and instance 0 of the same BLAS */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.2f, 0), v3(1, 0, 0), 0, INFINITY, &h), 1);
    assert_int_equal(h.instance, 0);
    assert_near(h.t, 4.5, 1e-5);
    /* one BLAS in two TLASes, freed in any order */
    const sp__blas *b[2] = {s.cube_blas, s.cube_blas};
    sp__xform xf[2] = {xform(0, 1, 0, 0, -3), xform(90, 0.5f, 0, 0, 3)};
    sp__tlas *t2 = NULL;
    char *err = NULL;
    assert_int_equal(sp__tlas_new(s.dev, b, xf, 2, &t2, &err), SP_OK);
    assert_int_equal(sp__tlas_intersect(t2, v3(0.1f, 0.1f, 0), v3(0, 0, 1), 0, INFINITY, &h), 1);
    assert_near(h.t, 2.75, 1e-5);
    assert_int_equal(h.instance, 1);
    assert_int_equal(sp__tlas_intersect(t2, v3(0.1f, 0.1f, 0), v3(0, 0, -1), 0, INFINITY, &h), 1);
    assert_near(h.t, 2.5, 1e-5);
    assert_int_equal(h.instance, 0);
    sp__tlas_free(s.tlas);
    s.tlas = NULL;
    assert_int_equal(sp__tlas_intersect(t2, v3(0.1f, 0.1f, 0), v3(0, 0, 1), 0, INFINITY, &h), 1);
    sp__tlas_free(t2);
    scene_free(&s);
}

static void test_misses(void **state)
{
    (void)state;
    scene s;
    scene_build(&s, 0);
    sp__hit h;
    /* just beside the cube */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.6f, 0), v3(1, 0, 0), 0, INFINITY, &h), 0);
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0, 0), v3(0, 0, -1), 0, INFINITY, &h), 0);
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0, 0), v3(1, 1, 0), 0, INFINITY, &h), 0);
    /* away from the cube */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(6, 0, 0), v3(1, 0, 0), 0, INFINITY, &h), 0);
    /* invalid rays miss */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.1f, 0.2f), v3(0, 0, 0), 0, INFINITY, &h), 0);
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(NAN, 0, 0), v3(1, 0, 0), 0, INFINITY, &h), 0);
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.1f, 0.2f), v3(INFINITY, 0, 0), 0, INFINITY, &h), 0);
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 5, 4, &h), 0);
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 0, NAN, &h), 0);
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(0, 0.1f, 0.2f), v3(0, 0, 0), 0, INFINITY), 0);
    assert_int_equal(sp__tlas_intersect(NULL, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 0, INFINITY, &h), 0);
    /* an empty TLAS */
    sp__tlas *empty = NULL;
    char *err = NULL;
    assert_int_equal(sp__tlas_new(s.dev, NULL, NULL, 0, &empty, &err), SP_OK);
    assert_int_equal(sp__tlas_intersect(empty, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 0, INFINITY, &h), 0);
    assert_int_equal(sp__tlas_occluded(empty, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 0, INFINITY), 0);
    sp__tlas_free(empty);
    scene_free(&s);
}

static void test_occlusion(void **state)
{
    (void)state;
    scene s;
    scene_build(&s, 0);
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 0, 10), 1);
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 0, INFINITY), 1);
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 0, 4.4f), 0);
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 5.6f, 100), 0);
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(0, 0.6f, 0), v3(1, 0, 0), 0, INFINITY), 0);
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(0, 0, 0.05f), v3(0, 1, 0), 0, INFINITY), 1);
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(0, 0, 0.05f), v3(0, 1, 0), 0, 3.9f), 0);
    /* a shadow ray from the sphere's surface to the plane above the origin */
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(0.2f, 0.1f, 0), v3(0, 0, 1), 0, 1.9f), 0);
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(0.2f, 0.1f, 0), v3(0, 0, 1), 0, 2.1f), 1);
    scene_free(&s);
}

/* --- alpha ------------------------------------------------------------------- */

typedef struct alpha_user {
    const scene *s;
    uint32_t cut_instance;   /* the plane: transparent where u >= 0.5 */
    int all_transparent;
    atomic_int calls;
} alpha_user;

static int alpha_cut(void *user, uint32_t instance, uint32_t prim, float u, float v)
{
    alpha_user *a = user;
    atomic_fetch_add(&a->calls, 1);
    if (a->all_transparent)
        return 0;
    if (instance != a->cut_instance)
        return 1;
    sp__surface surf;
    sp__mesh_surface(a->s->mesh_of[instance], prim, u, v, &surf);
    return surf.uv[0] < 0.5f;
}

static void test_alpha(void **state)
{
    (void)state;
    scene s;
    scene_build(&s, 0);
    sp__hit h;
    /* opaque plane: both rays stop at z = 2 */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0.25f, 0.1f, 0), v3(0, 0, 1), 0, INFINITY, &h), 1);
    assert_int_equal(h.instance, 3);
    assert_near(h.t, 2, 1e-6);
    alpha_user a = {.s = &s, .cut_instance = 3};
    atomic_init(&a.calls, 0);
    sp__tlas_set_alpha(s.tlas, alpha_cut, &a);
    /* the left half (u < 0.5, x < 0) stays */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(-0.25f, 0.1f, 0), v3(0, 0, 1), 0, INFINITY, &h), 1);
    assert_int_equal(h.instance, 3);
    assert_near(h.t, 2, 1e-6);
    /* the right half is cut out: the ray goes on to the cube above */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0.25f, 0.1f, 0), v3(0, 0, 1), 0, INFINITY, &h), 1);
    assert_int_equal(h.instance, 4);
    assert_near(h.t, 3.5, 1e-5);
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(0.25f, 0.1f, 0), v3(0, 0, 1), 0, 3), 0);
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(-0.25f, 0.1f, 0), v3(0, 0, 1), 0, 3), 1);
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(0.25f, 0.1f, 0), v3(0, 0, 1), 0, 4), 1);
    /* instances other than the plane are unaffected */
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 0, INFINITY, &h), 1);
    assert_int_equal(h.instance, 0);
    assert_near(h.t, 4.5, 1e-5);
    assert_true(atomic_load(&a.calls) > 0);
    /* everything transparent */
    a.all_transparent = 1;
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 0, INFINITY, &h), 0);
    assert_int_equal(sp__tlas_occluded(s.tlas, v3(0, 0.1f, 0.2f), v3(1, 0, 0), 0, INFINITY), 0);
    /* removed: the plane is opaque again, and the callback is not called */
    sp__tlas_set_alpha(s.tlas, NULL, NULL);
    int before = atomic_load(&a.calls);
    assert_int_equal(sp__tlas_intersect(s.tlas, v3(0.25f, 0.1f, 0), v3(0, 0, 1), 0, INFINITY, &h), 1);
    assert_int_equal(h.instance, 3);
    assert_int_equal(atomic_load(&a.calls), before);
    scene_free(&s);
}

/* --- determinism ------------------------------------------------------------- */

typedef struct ray_result {
    int hit, occluded;
    sp__hit h;
} ray_result;

enum { N_RAYS = 20000 };

static uint64_t lcg(uint64_t *state)
{
    *state = *state * 6364136223846793005ull + 1442695040888963407ull;
    return *state >> 11;
}

static float uniform(uint64_t *state, float lo, float hi)
{
    return lo + (hi - lo) * (float)((double)lcg(state) / (double)(1ull << 53));
}

typedef struct ray_set {
    sp__v3 org[N_RAYS], dir[N_RAYS];
} ray_set;

/* Rays from a box around the scene towards random points near the
 * objects, plus rays aimed exactly at vertices of the sphere and at cube
 * edges (ties between triangles). */
static void make_rays(ray_set *r, const scene *s)
{
    uint64_t st = 12345;
    for (int i = 0; i < N_RAYS; i++) {
        sp__v3 o = v3(uniform(&st, -8, 8), uniform(&st, -8, 8), uniform(&st, -8, 8));
        sp__v3 target;
        int kind = i % 4;
        if (kind == 3) {
            /* a vertex of the sphere instance */
            uint32_t k = (uint32_t)(lcg(&st) % s->sphere.vertex_count);
            sp__v3 p = v3(s->sphere.positions[3 * k], s->sphere.positions[3 * k + 1],
                          s->sphere.positions[3 * k + 2]);
            target = sp__xform_point(&s->xf[1], p);
        } else {
            const sp__xform *x = &s->xf[lcg(&st) % N_INST];
            target = sp__v3_make(x->m[3] + uniform(&st, -1.5f, 1.5f),
                                 x->m[7] + uniform(&st, -1.5f, 1.5f),
                                 x->m[11] + uniform(&st, -1.5f, 1.5f));
        }
        r->org[i] = o;
        r->dir[i] = sp__v3_sub(target, o);
    }
}

static void trace(const sp__tlas *tlas, const ray_set *r, ray_result *out, int from, int to)
{
    for (int i = from; i < to; i++) {
        memset(&out[i], 0, sizeof out[i]);
        out[i].hit = sp__tlas_intersect(tlas, r->org[i], r->dir[i], 0, INFINITY, &out[i].h);
        out[i].occluded = sp__tlas_occluded(tlas, r->org[i], r->dir[i], 0, 0.5f);
    }
}

typedef struct job {
    const sp__tlas *tlas;
    const ray_set *rays;
    ray_result *out;
    int start;   /* each thread traces every ray, starting at a different index */
} job;

static void *trace_thread(void *arg)
{
    job *j = arg;
    trace(j->tlas, j->rays, j->out, j->start, N_RAYS);
    trace(j->tlas, j->rays, j->out, 0, j->start);
    return NULL;
}

static void test_threads(void **state)
{
    (void)state;
    scene s;
    scene_build(&s, 0);
    alpha_user a = {.s = &s, .cut_instance = 3};
    atomic_init(&a.calls, 0);
    sp__tlas_set_alpha(s.tlas, alpha_cut, &a);
    ray_set *rays = malloc(sizeof *rays);
    ray_result *ref = calloc(N_RAYS, sizeof *ref);
    assert_non_null(rays);
    assert_non_null(ref);
    make_rays(rays, &s);
    trace(s.tlas, rays, ref, 0, N_RAYS);
    int hits = 0;
    for (int i = 0; i < N_RAYS; i++)
        hits += ref[i].hit;
    assert_true(hits > N_RAYS / 4);
    enum { T = 4 };
    pthread_t th[T];
    job jobs[T];
    ray_result *res[T];
    for (int t = 0; t < T; t++) {
        res[t] = calloc(N_RAYS, sizeof *res[t]);
        assert_non_null(res[t]);
        jobs[t] = (job){s.tlas, rays, res[t], t * (N_RAYS / T)};
        assert_int_equal(pthread_create(&th[t], NULL, trace_thread, &jobs[t]), 0);
    }
    for (int t = 0; t < T; t++) {
        assert_int_equal(pthread_join(th[t], NULL), 0);
        assert_memory_equal(res[t], ref, N_RAYS * sizeof *ref);
        free(res[t]);
    }
    free(ref);
    free(rays);
    scene_free(&s);
}

/* The same scene built by a one-thread device and by an all-threads device
 * traces identically, also with a large mesh (parallel BVH build). */
static void test_build_threads(void **state)
{
    (void)state;
    scene one, all;
    scene_build(&one, 1);
    scene_build(&all, 0);
    ray_set *rays = malloc(sizeof *rays);
    ray_result *r1 = calloc(N_RAYS, sizeof *r1), *r2 = calloc(N_RAYS, sizeof *r2);
    assert_non_null(rays);
    assert_non_null(r1);
    assert_non_null(r2);
    make_rays(rays, &one);
    trace(one.tlas, rays, r1, 0, N_RAYS);
    trace(all.tlas, rays, r2, 0, N_RAYS);
    assert_memory_equal(r1, r2, N_RAYS * sizeof *r1);

    /* a soup of 200000 small random triangles in the unit cube */
    enum { NT = 200000 };
    sp__mesh soup = {.vertex_count = 3 * NT, .triangle_count = NT, .slot_count = 1};
    soup.positions = malloc((9 * (size_t)NT + 1) * sizeof(float));
    soup.indices = malloc(3 * (size_t)NT * sizeof(uint32_t));
    soup.slots = calloc(NT, sizeof(uint16_t));
    assert_non_null(soup.positions);
    assert_non_null(soup.indices);
    assert_non_null(soup.slots);
    uint64_t st = 99;
    for (uint32_t t = 0; t < NT; t++) {
        float c[3] = {uniform(&st, -1, 1), uniform(&st, -1, 1), uniform(&st, -1, 1)};
        for (int k = 0; k < 3; k++) {
            for (int a = 0; a < 3; a++)
                soup.positions[9 * (size_t)t + 3 * k + a] = c[a] + uniform(&st, -0.03f, 0.03f);
            soup.indices[3 * t + k] = 3 * t + k;
        }
    }
    soup.positions[9 * (size_t)NT] = 0;
    sp__blas *b1 = NULL, *b2 = NULL;
    sp__tlas *t1 = NULL, *t2 = NULL;
    char *err = NULL;
    assert_int_equal(sp__blas_new(one.dev, &soup, &b1, &err), SP_OK);
    assert_int_equal(sp__blas_new(all.dev, &soup, &b2, &err), SP_OK);
    assert_true(sp__blas_bytes(b1) >= (size_t)NT * 64);
    sp__xform id = xform(0, 1, 0, 0, 0);
    const sp__blas *l1[1] = {b1}, *l2[1] = {b2};
    assert_int_equal(sp__tlas_new(one.dev, l1, &id, 1, &t1, &err), SP_OK);
    assert_int_equal(sp__tlas_new(all.dev, l2, &id, 1, &t2, &err), SP_OK);
    uint64_t rs = 7;
    for (int i = 0; i < N_RAYS; i++) {
        rays->org[i] = v3(uniform(&rs, -3, 3), uniform(&rs, -3, 3), uniform(&rs, -3, 3));
        /* aimed at a random triangle's vertex or edge midpoint: ties */
        uint32_t t = (uint32_t)(lcg(&rs) % NT);
        sp__v3 p0 = v3(soup.positions[9 * t], soup.positions[9 * t + 1], soup.positions[9 * t + 2]);
        sp__v3 p1 = v3(soup.positions[9 * t + 3], soup.positions[9 * t + 4], soup.positions[9 * t + 5]);
        sp__v3 target = i % 2 ? p0 : sp__v3_scale(sp__v3_add(p0, p1), 0.5f);
        rays->dir[i] = sp__v3_sub(target, rays->org[i]);
    }
    trace(t1, rays, r1, 0, N_RAYS);
    trace(t2, rays, r2, 0, N_RAYS);
    int hits = 0, diff = 0;
    for (int i = 0; i < N_RAYS; i++) {
        hits += r1[i].hit;
        diff += memcmp(&r1[i], &r2[i], sizeof r1[i]) != 0;
    }
    if (diff)
        fprintf(stderr, "%d of %d rays differ between 1-thread and all-thread builds\n", diff,
                N_RAYS);
    assert_true(hits > N_RAYS / 2);
    assert_int_equal(diff, 0);
    sp__tlas_free(t1);
    sp__tlas_free(t2);
    sp__blas_free(b1);
    sp__blas_free(b2);
    sp__mesh_free(&soup);
    free(r1);
    free(r2);
    free(rays);
    scene_free(&one);
    scene_free(&all);
}

/* --- errors ------------------------------------------------------------------ */

static void test_errors(void **state)
{
    (void)state;
    scene s;
    scene_build(&s, 0);
    char *err = NULL;
    sp__tlas *t = (sp__tlas *)&err;   /* must be reset to NULL on failure */
    const sp__blas *b[2] = {s.cube_blas, s.sphere_blas};
    sp__xform xf[2] = {xform(0, 1, 0, 0, 0), xform(0, 0, 0, 0, 0)};
    assert_int_equal(sp__tlas_new(s.dev, b, xf, 2, &t, &err), SP_ERROR_INVALID_ARGUMENT);
    assert_null(t);
    assert_string_equal(err,
                        "embree: instance 1: the object-to-world transform is singular or not finite");
    free(err);
    xf[1] = xform(0, 1, 0, 0, 0);
    xf[1].m[3] = NAN;
    assert_int_equal(sp__tlas_new(s.dev, b, xf, 2, &t, &err), SP_ERROR_INVALID_ARGUMENT);
    assert_non_null(strstr(err, "instance 1"));
    free(err);
    xf[1] = xform(0, 1, 0, 0, 0);
    b[1] = NULL;
    assert_int_equal(sp__tlas_new(s.dev, b, xf, 2, &t, &err), SP_ERROR_INVALID_ARGUMENT);
    assert_string_equal(err, "embree: instance 1: no BLAS");
    free(err);
    assert_int_equal(sp__tlas_new(s.dev, NULL, xf, 2, &t, &err), SP_ERROR_INVALID_ARGUMENT);
    free(err);
    assert_int_equal(sp__tlas_new(s.dev, b, xf, 1, NULL, NULL), SP_ERROR_INVALID_ARGUMENT);

    /* a BLAS of another device */
    sp__accel_device *other = NULL;
    assert_int_equal(sp__accel_device_new(&other, &err), SP_OK);
    b[1] = s.sphere_blas;
    assert_int_equal(sp__tlas_new(other, b, xf, 2, &t, &err), SP_ERROR_INVALID_ARGUMENT);
    assert_string_equal(err, "embree: instance 0: the BLAS belongs to another device");
    free(err);
    sp__accel_device_free(other);

    /* empty meshes */
    sp__mesh empty = {0};
    sp__blas *blas = (sp__blas *)&err;
    assert_int_equal(sp__blas_new(s.dev, &empty, &blas, &err), SP_ERROR_INVALID_ARGUMENT);
    assert_null(blas);
    assert_string_equal(err, "embree: sp__blas_new: the mesh is empty");
    free(err);
    assert_int_equal(sp__blas_new(NULL, &s.cube, &blas, &err), SP_ERROR_INVALID_ARGUMENT);
    free(err);
    assert_int_equal(sp__accel_device_new(NULL, NULL), SP_ERROR_INVALID_ARGUMENT);

    /* memory estimates */
    assert_true(sp__blas_bytes(s.cube_blas) >= 12 * 64);
    assert_true(sp__blas_bytes(s.sphere_blas) >= (size_t)s.sphere.triangle_count * 64);
    assert_true(sp__blas_bytes(s.sphere_blas) > sp__blas_bytes(s.cube_blas));
    assert_int_equal(sp__blas_bytes(NULL), 0);
    sp__blas_free(NULL);
    sp__tlas_free(NULL);
    sp__accel_device_free(NULL);
    sp__tlas_set_alpha(NULL, NULL, NULL);
    scene_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cube_hits),
        cmocka_unit_test(test_sphere_hit),
        cmocka_unit_test(test_two_instances),
        cmocka_unit_test(test_misses),
        cmocka_unit_test(test_occlusion),
        cmocka_unit_test(test_alpha),
        cmocka_unit_test(test_threads),
        cmocka_unit_test(test_build_threads),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
