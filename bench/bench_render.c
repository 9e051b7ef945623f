/*
 * bench_render - ray traversal and path-tracing throughput.  Prints figures;
 * never a test (the figures depend on the machine and the run).
 *
 * Part 1, traversal: one scene (a ground plane, a 262144-triangle displaced
 * sphere instanced 4 times and the built-in sphere, cube and cylinder
 * instanced 8 times each: 29 instances, about 1.1 M instanced triangles),
 * built once through our wrapper (sp__blas / sp__tlas, native/src/render/accel.h)
 * and once directly through the Embree 3 API, twice: with the wrapper's
 * settings (RTC_SCENE_FLAG_ROBUST | CONTEXT_FILTER_FUNCTION, high-quality
 * BLAS builds) and with Embree's defaults.  A fixed set of rays (camera rays
 * through a 1024x1024 pinhole in scanline order, then as many cosine-
 * distributed bounce rays from their hit points, in random order) is traced
 * by each, closest hit (rtcIntersect1) and any hit (rtcOccluded1, the
 * renderer's shadow rays), on one thread and on all threads.  Printed:
 * Mrays/s per configuration and the ratio ours / raw Embree; also how many
 * hits differ from the raw Embree run with the same settings (0 expected).
 *
 *   ours             sp__tlas_intersect / sp__tlas_occluded, no alpha callback
 *   ours+alpha       the same with an alpha callback doing what render.c's
 *                    alpha_test does for opaque slots (sp__mesh_surface per
 *                    candidate hit, slot lookup, "opaque"); render.c always
 *                    installs its callback, so this is what the renderer runs
 *   raw (same flags) rtcIntersect1/rtcOccluded1 on scenes built like ours
 *   raw (defaults)   the same on scenes with Embree's default flags/quality
 *
 * Part 2, path tracing: sample 0 of the split "train" of
 * scenarios/car-hdri.xml (bundled materials_db), resolved in memory, loaded
 * with sp_frame_load_memory and rendered with sp_frame_render at 320x240 and
 * 64 spp (the scenario's), with 1 thread and with all threads.  Printed: the
 * load time, seconds per frame and paths (camera samples) per second; the
 * same for sample 0 of scenarios/default.xml.
 *
 * Usage: bench_render [--quick]   (--quick: 4x fewer rays, 16 spp)
 */
#define _POSIX_C_SOURCE 200809L
#include <embree3/rtcore.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "render/accel.h"
#include "render/mesh.h"
#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "render/vecmath.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void die(const char *what, const char *msg)
{
    fprintf(stderr, "bench_render: %s%s%s\n", what, msg ? ": " : "", msg ? msg : "");
    exit(1);
}

/* --- deterministic random numbers (splitmix64) ----------------------------- */

static uint64_t rng_state = 0x9e3779b97f4a7c15ull;
static uint64_t rng_u64(void)
{
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}
static float rng_f(void) { return (float)(rng_u64() >> 40) * (1.0f / 16777216.0f); }

/* --- the scene --------------------------------------------------------------- */

/* A sphere of radius 1 with a radial displacement (bumps of a few
 * frequencies), rings x segments quads as two triangles each (poles
 * included as degenerate-free fans are not needed: the poles are rings of
 * coincident vertices, whose zero-area triangles Embree skips). */
static void make_blob(uint32_t rings, uint32_t segments, sp__mesh *m)
{
    memset(m, 0, sizeof *m);
    uint32_t nv = (rings + 1) * (segments + 1);
    uint32_t nt = 2 * rings * segments;
    m->vertex_count = nv;
    m->triangle_count = nt;
    m->slot_count = 1;
    m->positions = calloc(3 * (size_t)nv + 1, sizeof(float));
    m->normals = calloc(3 * (size_t)nv, sizeof(float));
    m->uvs = calloc(2 * (size_t)nv, sizeof(float));
    m->indices = calloc(3 * (size_t)nt, sizeof(uint32_t));
    m->slots = calloc(nt, sizeof(uint16_t));
    if (!m->positions || !m->normals || !m->uvs || !m->indices || !m->slots)
        die("out of memory", NULL);
    for (int k = 0; k < 3; k++) {
        m->bounds_min[k] = INFINITY;
        m->bounds_max[k] = -INFINITY;
    }
    for (uint32_t r = 0; r <= rings; r++) {
        float th = SP__PI * (float)r / (float)rings;
        for (uint32_t s = 0; s <= segments; s++) {
            float ph = 2.0f * SP__PI * (float)s / (float)segments;
            sp__v3 d = sp__v3_make(sinf(th) * cosf(ph), sinf(th) * sinf(ph), cosf(th));
            float rad = 1.0f + 0.08f * sinf(7 * ph) * sinf(5 * th) +
                        0.03f * sinf(23 * ph + 1.0f) * sinf(19 * th);
            size_t i = (size_t)r * (segments + 1) + s;
            float p[3] = {rad * d.x, rad * d.y, rad * d.z};
            for (int k = 0; k < 3; k++) {
                m->positions[3 * i + k] = p[k];
                if (p[k] < m->bounds_min[k])
                    m->bounds_min[k] = p[k];
                if (p[k] > m->bounds_max[k])
                    m->bounds_max[k] = p[k];
            }
            m->normals[3 * i] = d.x;
            m->normals[3 * i + 1] = d.y;
            m->normals[3 * i + 2] = d.z;
            m->uvs[2 * i] = (float)s / (float)segments;
            m->uvs[2 * i + 1] = 1.0f - (float)r / (float)rings;
        }
    }
    size_t t = 0;
    for (uint32_t r = 0; r < rings; r++)
        for (uint32_t s = 0; s < segments; s++) {
            uint32_t a = r * (segments + 1) + s, b = a + 1, c = a + segments + 1, d = c + 1;
            /* counter-clockwise seen from outside */
            uint32_t tri[6] = {a, c, b, b, c, d};
            memcpy(&m->indices[3 * t], tri, sizeof tri);
            t += 2;
        }
    m->bytes = (3 * (size_t)nv + 1 + 3 * (size_t)nv + 2 * (size_t)nv) * sizeof(float) +
               3 * (size_t)nt * sizeof(uint32_t) + nt * sizeof(uint16_t);
}

static sp__xform xform_trs(float tx, float ty, float tz, float yaw_deg, float scale)
{
    float c = cosf(yaw_deg * SP__PI / 180), s = sinf(yaw_deg * SP__PI / 180);
    sp__xform x = {{c * scale, -s * scale, 0, tx, s * scale, c * scale, 0, ty, 0, 0, scale, tz}};
    return x;
}

enum { MESH_PLANE, MESH_BLOB, MESH_SPHERE, MESH_CUBE, MESH_CYLINDER, MESH_COUNT };
#define MAX_INSTANCES 64

typedef struct bscene {
    sp__mesh mesh[MESH_COUNT];
    size_t count;
    int which[MAX_INSTANCES];
    sp__xform to_world[MAX_INSTANCES], to_object[MAX_INSTANCES];
    uint64_t instanced_triangles;
} bscene;

static void build_scene(bscene *sc)
{
    memset(sc, 0, sizeof *sc);
    if (sp__mesh_primitive(SP_PRIMITIVE_PLANE, 40.0f, &sc->mesh[MESH_PLANE]) != SP_OK ||
        sp__mesh_primitive(SP_PRIMITIVE_SPHERE, 1.0f, &sc->mesh[MESH_SPHERE]) != SP_OK ||
        sp__mesh_primitive(SP_PRIMITIVE_CUBE, 1.0f, &sc->mesh[MESH_CUBE]) != SP_OK ||
        sp__mesh_primitive(SP_PRIMITIVE_CYLINDER, 1.0f, &sc->mesh[MESH_CYLINDER]) != SP_OK)
        die("sp__mesh_primitive failed", NULL);
    make_blob(256, 512, &sc->mesh[MESH_BLOB]);
    /* the ground */
    sc->which[sc->count] = MESH_PLANE;
    sc->to_world[sc->count++] = xform_trs(0, 0, 0, 0, 1);
    /* four blobs */
    const float bx[4] = {-2.2f, 2.2f, -2.2f, 2.2f}, by[4] = {-1.5f, -1.5f, 2.5f, 2.5f};
    for (int i = 0; i < 4; i++) {
        sc->which[sc->count] = MESH_BLOB;
        sc->to_world[sc->count++] = xform_trs(bx[i], by[i], 1.2f, 37.0f * (float)i, 1.1f);
    }
    /* 8 each of sphere, cube, cylinder on a ring */
    for (int i = 0; i < 24; i++) {
        float a = 2 * SP__PI * (float)i / 24.0f;
        float r = 6.0f + 0.7f * (float)(i % 3);
        sc->which[sc->count] = MESH_SPHERE + i % 3;
        sc->to_world[sc->count++] =
            xform_trs(r * cosf(a), r * sinf(a), 0.5f, 15.0f * (float)i, 1.0f);
    }
    for (size_t i = 0; i < sc->count; i++) {
        if (!sp__xform_inverse(&sc->to_world[i], &sc->to_object[i]))
            die("singular transform", NULL);
        sc->instanced_triangles += sc->mesh[sc->which[i]].triangle_count;
    }
}

/* --- raw Embree ---------------------------------------------------------------- */

typedef struct raw {
    RTCDevice dev;
    RTCScene blas[MESH_COUNT], tlas;
} raw;

static void raw_build(raw *r, RTCDevice dev, const bscene *sc, int same_flags)
{
    r->dev = dev;
    for (int k = 0; k < MESH_COUNT; k++) {
        const sp__mesh *m = &sc->mesh[k];
        RTCScene s = rtcNewScene(dev);
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
        if (same_flags) {
            rtcSetSceneFlags(s, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
            rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
            rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_HIGH);
        }
        rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, m->positions,
                                   0, 3 * sizeof(float), m->vertex_count);
        rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, m->indices, 0,
                                   3 * sizeof(uint32_t), m->triangle_count);
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(s, g, 0);
        rtcReleaseGeometry(g);
        rtcCommitScene(s);
        r->blas[k] = s;
    }
    r->tlas = rtcNewScene(dev);
    if (same_flags)
        rtcSetSceneFlags(r->tlas, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    for (size_t i = 0; i < sc->count; i++) {
        RTCGeometry inst = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(inst, r->blas[sc->which[i]]);
        rtcSetGeometryTimeStepCount(inst, 1);
        rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, sc->to_world[i].m);
        rtcCommitGeometry(inst);
        rtcAttachGeometryByID(r->tlas, inst, (unsigned)i);
        rtcReleaseGeometry(inst);
    }
    rtcCommitScene(r->tlas);
    if (rtcGetDeviceError(dev) != RTC_ERROR_NONE)
        die("raw Embree build failed", NULL);
}

static void raw_free(raw *r)
{
    rtcReleaseScene(r->tlas);
    for (int k = 0; k < MESH_COUNT; k++)
        rtcReleaseScene(r->blas[k]);
}

/* --- rays ---------------------------------------------------------------------- */

typedef struct ray {
    sp__v3 org, dir;
} ray;

typedef struct result {
    float t;
    uint32_t instance, prim;
} result;

typedef enum mode {
    OURS,
    OURS_ALPHA,
    RAW_SAME,
    RAW_DEFAULT,
    MODE_COUNT
} mode;
static const char *const mode_name[MODE_COUNT] = {"ours", "ours+alpha", "raw (same flags)",
                                                  "raw (defaults)"};

typedef struct job {
    mode m;
    int occluded;
    const ray *rays;
    size_t n;
    result *out;            /* closest hits, or NULL */
    const sp__tlas *tlas;
    RTCScene raw_scene;
    atomic_size_t next;
    atomic_ullong hits;
} job;

#define CHUNK 4096

static void *run_job(void *arg)
{
    job *j = arg;
    unsigned long long hits = 0;
    for (;;) {
        size_t a = atomic_fetch_add(&j->next, CHUNK);
        if (a >= j->n)
            break;
        size_t b = a + CHUNK < j->n ? a + CHUNK : j->n;
        for (size_t i = a; i < b; i++) {
            const ray *r = &j->rays[i];
            if (j->m == OURS || j->m == OURS_ALPHA) {
                if (j->occluded) {
                    hits += (unsigned)sp__tlas_occluded(j->tlas, r->org, r->dir, 0, INFINITY);
                } else {
                    sp__hit h;
                    int hit = sp__tlas_intersect(j->tlas, r->org, r->dir, 0, INFINITY, &h);
                    hits += (unsigned)hit;
                    if (j->out) {
                        j->out[i].t = hit ? h.t : INFINITY;
                        j->out[i].instance = hit ? h.instance : UINT32_MAX;
                        j->out[i].prim = hit ? h.prim : UINT32_MAX;
                    }
                }
            } else {
                struct RTCIntersectContext ctx;
                rtcInitIntersectContext(&ctx);
                struct RTCRayHit rh;
                rh.ray.org_x = r->org.x;
                rh.ray.org_y = r->org.y;
                rh.ray.org_z = r->org.z;
                rh.ray.tnear = 0;
                rh.ray.dir_x = r->dir.x;
                rh.ray.dir_y = r->dir.y;
                rh.ray.dir_z = r->dir.z;
                rh.ray.time = 0;
                rh.ray.tfar = INFINITY;
                rh.ray.mask = 0xFFFFFFFFu;
                rh.ray.id = 0;
                rh.ray.flags = 0;
                if (j->occluded) {
                    rtcOccluded1(j->raw_scene, &ctx, &rh.ray);
                    hits += rh.ray.tfar == -INFINITY;
                } else {
                    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
                    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
                    rtcIntersect1(j->raw_scene, &ctx, &rh);
                    int hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
                    hits += (unsigned)hit;
                    if (j->out) {
                        j->out[i].t = hit ? rh.ray.tfar : INFINITY;
                        j->out[i].instance = hit ? rh.hit.instID[0] : UINT32_MAX;
                        j->out[i].prim = hit ? rh.hit.primID : UINT32_MAX;
                    }
                }
            }
        }
    }
    atomic_fetch_add(&j->hits, hits);
    return NULL;
}

/* Trace n rays with `threads` threads (the caller is one of them); seconds. */
static double trace(mode m, int occluded, const ray *rays, size_t n, result *out,
                    const sp__tlas *tlas, RTCScene raw_scene, unsigned threads,
                    unsigned long long *hits)
{
    job j;
    j.m = m;
    j.occluded = occluded;
    j.rays = rays;
    j.n = n;
    j.out = out;
    j.tlas = tlas;
    j.raw_scene = raw_scene;
    atomic_init(&j.next, 0);
    atomic_init(&j.hits, 0);
    pthread_t th[256];
    unsigned started = 0;
    double t0 = now();
    for (unsigned t = 1; t < threads && t < 256; t++)
        if (pthread_create(&th[started], NULL, run_job, &j) == 0)
            started++;
    run_job(&j);
    for (unsigned t = 0; t < started; t++)
        pthread_join(th[t], NULL);
    double dt = now() - t0;
    if (hits)
        *hits = atomic_load(&j.hits);
    return dt;
}

/* What render.c's alpha_test does for a slot without alpha. */
static int alpha_like_render(void *user, uint32_t instance, uint32_t prim, float u, float v)
{
    const bscene *sc = user;
    const sp__mesh *m = &sc->mesh[sc->which[instance]];
    sp__surface s;
    sp__mesh_surface(m, prim, u, v, &s);
    volatile uint32_t slot = s.slot < m->slot_count ? s.slot : 0;
    (void)slot;
    return 1;
}

static sp__v3 cosine_dir(sp__v3 n, float u1, float u2)
{
    float r = sqrtf(u1), phi = 2 * SP__PI * u2;
    sp__frame f = sp__frame_from_normal(n);
    return sp__v3_normalize(sp__frame_to_world(
        &f, sp__v3_make(r * cosf(phi), r * sinf(phi), sqrtf(fmaxf(0.0f, 1.0f - u1)))));
}

static void traversal(int quick, unsigned all_threads)
{
    bscene sc;
    build_scene(&sc);
    char *err = NULL;
    sp__accel_device *dev;
    if (sp__accel_device_new(&dev, &err) != SP_OK)
        die("sp__accel_device_new", err);
    double t0 = now();
    sp__blas *blas[MESH_COUNT];
    for (int k = 0; k < MESH_COUNT; k++)
        if (sp__blas_new(dev, &sc.mesh[k], &blas[k], &err) != SP_OK)
            die("sp__blas_new", err);
    const sp__blas *inst_blas[MAX_INSTANCES];
    for (size_t i = 0; i < sc.count; i++)
        inst_blas[i] = blas[sc.which[i]];
    sp__tlas *tlas;
    if (sp__tlas_new(dev, inst_blas, sc.to_world, sc.count, &tlas, &err) != SP_OK)
        die("sp__tlas_new", err);
    double t_ours = now() - t0;

    RTCDevice rdev = rtcNewDevice(NULL);
    if (!rdev)
        die("rtcNewDevice failed", NULL);
    raw same, def;
    t0 = now();
    raw_build(&same, rdev, &sc, 1);
    double t_same = now() - t0;
    t0 = now();
    raw_build(&def, rdev, &sc, 0);
    double t_def = now() - t0;

    printf("== traversal: %zu instances, %u + %u + %u + %u + %u triangles (plane, blob, sphere, "
           "cube, cylinder), %.2f M instanced triangles\n",
           sc.count, sc.mesh[MESH_PLANE].triangle_count, sc.mesh[MESH_BLOB].triangle_count,
           sc.mesh[MESH_SPHERE].triangle_count, sc.mesh[MESH_CUBE].triangle_count,
           sc.mesh[MESH_CYLINDER].triangle_count, (double)sc.instanced_triangles / 1e6);
    printf("build (all threads): ours %.3f s, raw same flags %.3f s, raw defaults %.3f s\n",
           t_ours, t_same, t_def);

    /* camera rays: a pinhole looking at the scene, scanline order */
    uint32_t side = quick ? 512 : 1024;
    size_t ncam = (size_t)side * side, n2 = ncam;
    ray *rays = malloc((ncam + n2) * sizeof *rays);
    result *res = malloc((ncam + n2) * sizeof *res);
    result *res2 = malloc((ncam + n2) * sizeof *res2);
    if (!rays || !res || !res2)
        die("out of memory", NULL);
    sp__v3 eye = sp__v3_make(0, -11, 5), at = sp__v3_make(0, 0, 0.8f);
    sp__v3 fwd = sp__v3_normalize(sp__v3_sub(at, eye));
    sp__v3 right = sp__v3_normalize(sp__v3_cross(fwd, sp__v3_make(0, 0, 1)));
    sp__v3 up = sp__v3_cross(right, fwd);
    float tanh = tanf(0.5f * 60.0f * SP__PI / 180);
    for (uint32_t y = 0; y < side; y++)
        for (uint32_t x = 0; x < side; x++) {
            float sx = (2 * ((float)x + 0.5f) / (float)side - 1) * tanh;
            float sy = (1 - 2 * ((float)y + 0.5f) / (float)side) * tanh;
            ray *r = &rays[(size_t)y * side + x];
            r->org = eye;
            r->dir = sp__v3_normalize(
                sp__v3_add(fwd, sp__v3_add(sp__v3_scale(right, sx), sp__v3_scale(up, sy))));
        }
    /* bounce rays: from the camera rays' hits (found with our traversal),
     * cosine-distributed about the geometric normal on the incoming side,
     * offset as render.c does; random order */
    trace(OURS, 0, rays, ncam, res, tlas, NULL, all_threads, NULL);
    size_t *hit_idx = malloc(ncam * sizeof *hit_idx), nhit = 0;
    if (!hit_idx)
        die("out of memory", NULL);
    for (size_t i = 0; i < ncam; i++)
        if (res[i].instance != UINT32_MAX)
            hit_idx[nhit++] = i;
    if (nhit == 0)
        die("no camera ray hits", NULL);
    for (size_t k = 0; k < n2; k++) {
        size_t i = hit_idx[rng_u64() % nhit];
        const result *h = &res[i];
        const sp__mesh *m = &sc.mesh[sc.which[h->instance]];
        /* barycentrics are not kept: take the hit point along the ray and
         * the triangle's geometric normal */
        sp__surface s;
        sp__mesh_surface(m, h->prim, 0.33f, 0.33f, &s);
        sp__v3 ng = sp__v3_normalize(sp__xform_normal(&sc.to_object[h->instance], s.ng));
        sp__v3 p = sp__v3_add(rays[i].org, sp__v3_scale(rays[i].dir, h->t));
        if (sp__v3_dot(ng, rays[i].dir) > 0)
            ng = sp__v3_neg(ng);
        sp__v3 d = cosine_dir(ng, rng_f(), rng_f());
        float eps = 1e-4f * fmaxf(1.0f, fmaxf(fabsf(p.x), fmaxf(fabsf(p.y), fabsf(p.z))));
        rays[ncam + k].org = sp__v3_add(p, sp__v3_scale(ng, eps));
        rays[ncam + k].dir = d;
    }
    free(hit_idx);
    printf("rays: %zu camera rays (%ux%u, %.1f%% hit) + %zu bounce rays = %.2f M\n", ncam, side,
           side, 100.0 * (double)nhit / (double)ncam, n2, (double)(ncam + n2) / 1e6);

    /* correctness: ours against raw with the same flags, closest hits */
    trace(OURS, 0, rays, ncam + n2, res, tlas, NULL, all_threads, NULL);
    trace(RAW_SAME, 0, rays, ncam + n2, res2, NULL, same.tlas, all_threads, NULL);
    size_t diff = 0;
    for (size_t i = 0; i < ncam + n2; i++)
        if (res[i].instance != res2[i].instance || res[i].prim != res2[i].prim ||
            res[i].t != res2[i].t)
            diff++;
    trace(RAW_DEFAULT, 0, rays, ncam + n2, res2, NULL, def.tlas, all_threads, NULL);
    size_t diff_def = 0;
    for (size_t i = 0; i < ncam + n2; i++)
        if (res[i].instance != res2[i].instance || res[i].prim != res2[i].prim)
            diff_def++;
    printf("closest hits differing from ours: raw same flags %zu, raw defaults %zu (of %zu)\n",
           diff, diff_def, ncam + n2);

    struct {
        const char *name;
        size_t first, n;
        int occluded;
    } sets[3] = {{"camera, closest hit", 0, ncam, 0},
                 {"bounce, closest hit", ncam, n2, 0},
                 {"bounce, any hit (shadow)", ncam, n2, 1}};
    unsigned thread_counts[2] = {1, all_threads};
    int reps = 3;
    printf("\n%-26s %-8s", "rays", "threads");
    for (int m = 0; m < MODE_COUNT; m++)
        printf(" %16s", mode_name[m]);
    printf("   ours/raw(same)  ours/raw(def)  ours+alpha/raw(same)\n");
    printf("%-26s %-8s", "", "");
    for (int m = 0; m < MODE_COUNT; m++)
        printf(" %16s", "Mrays/s");
    printf("\n");
    for (int s = 0; s < 3; s++)
        for (int tc = 0; tc < 2; tc++) {
            if (tc == 1 && all_threads == 1)
                continue;
            unsigned nt = thread_counts[tc];
            double rate[MODE_COUNT];
            for (int m = 0; m < MODE_COUNT; m++) {
                sp__tlas_set_alpha(tlas, m == OURS_ALPHA ? alpha_like_render : NULL, &sc);
                double best = INFINITY;
                for (int r = 0; r < reps; r++) {
                    double dt = trace((mode)m, sets[s].occluded, rays + sets[s].first, sets[s].n,
                                      NULL, tlas, m == RAW_SAME ? same.tlas : def.tlas, nt, NULL);
                    if (dt < best)
                        best = dt;
                }
                rate[m] = (double)sets[s].n / best / 1e6;
            }
            sp__tlas_set_alpha(tlas, NULL, NULL);
            printf("%-26s %-8u", sets[s].name, nt);
            for (int m = 0; m < MODE_COUNT; m++)
                printf(" %16.2f", rate[m]);
            printf("   %14.3f  %13.3f  %20.3f\n", rate[OURS] / rate[RAW_SAME],
                   rate[OURS] / rate[RAW_DEFAULT], rate[OURS_ALPHA] / rate[RAW_SAME]);
        }
    printf("(best of %d runs per figure; ratio > 1: ours faster)\n", reps);

    free(rays);
    free(res);
    free(res2);
    raw_free(&same);
    raw_free(&def);
    rtcReleaseDevice(rdev);
    sp__tlas_free(tlas);
    for (int k = 0; k < MESH_COUNT; k++)
        sp__blas_free(blas[k]);
    sp__accel_device_free(dev);
    for (int k = 0; k < MESH_COUNT; k++)
        sp__mesh_free(&sc.mesh[k]);
}

/* --- path tracing ---------------------------------------------------------------- */

static void path_tracing(const char *scenario_file, const char *split, int quick,
                         unsigned all_threads)
{
    sp_diagnostics *diag;
    sp_database *db;
    sp_scenario *scn;
    sp_sampler *smp;
    sp_diagnostics_new(&diag);
    char path[1024];
    snprintf(path, sizeof path, "%s/scenarios/%s", SP_SOURCE_DIR, scenario_file);
    sp_sampler_options so = SP_SAMPLER_OPTIONS_DEFAULT;
    so.split = split;
    if (sp_database_open(SP_SOURCE_DIR "/materials_db", diag, &db) != SP_OK ||
        sp_scenario_load(path, diag, &scn) != SP_OK ||
        sp_sampler_new(scn, db, &so, diag, &smp) != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        die("cannot sample", path);
    }
    sp_scene *scene;
    const char *xml;
    size_t len;
    if (sp_sampler_resolve(smp, 0, &scene) != SP_OK || sp_scene_xml(scene, &xml, &len) != SP_OK)
        die("cannot resolve sample 0", path);

    const uint32_t W = 320, H = 240, spp = quick ? 16 : 64;
    printf("\n== path tracing: %s%s%s sample 0, %ux%u, %u spp (paths = pixels x spp = %.3g)\n",
           scenario_file, split ? " split " : "", split ? split : "", W, H, spp,
           (double)W * H * spp);
    unsigned tcs[2] = {1, all_threads};
    double rate1 = 0;
    for (int tc = 0; tc < 2; tc++) {
        if (tc == 1 && all_threads == 1)
            break;
        sp_render_options ro = SP_RENDER_OPTIONS_DEFAULT;
        ro.threads = tcs[tc];
        sp_renderer *r;
        if (sp_renderer_new(db, &ro, &r) != SP_OK)
            die("sp_renderer_new", NULL);
        double best = INFINITY, load_cold = 0, load_warm = INFINITY;
        for (int rep = 0; rep < 2; rep++) {
            sp_frame *f;
            double t0 = now();
            if (sp_frame_load_memory(r, xml, len, "bench", diag, &f) != SP_OK) {
                sp_diagnostics_print(diag, stderr);
                die("sp_frame_load_memory", NULL);
            }
            double tl = now() - t0;
            if (rep == 0)
                load_cold = tl;
            else if (tl < load_warm)
                load_warm = tl;
            sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
            fs.width = W;
            fs.height = H;
            fs.spp = spp;
            if (sp_frame_configure(f, &fs) != SP_OK)
                die("sp_frame_configure", NULL);
            t0 = now();
            if (sp_frame_render(f, 0, NULL, NULL) != SP_OK)
                die("sp_frame_render", NULL);
            double dt = now() - t0;
            if (dt < best)
                best = dt;
            sp_frame_free(f);
        }
        double rate = (double)W * H * spp / best;
        if (tc == 0)
            rate1 = rate;
        printf("threads %-3u load %.3f s (cold) %.4f s (cached)   render %.3f s/frame   "
               "%.3g paths/s",
               tcs[tc], load_cold, load_warm, best, rate);
        if (tc == 1)
            printf("   (x%.2f of 1 thread)", rate / rate1);
        printf("\n");
        sp_renderer_free(r);
    }
    sp_scene_free(scene);
    sp_sampler_free(smp);
    sp_scenario_free(scn);
    sp_database_free(db);
    sp_diagnostics_free(diag);
}

/* The 1-minute load average: other work on the machine skews the figures. */
static double loadavg(void)
{
    double l = -1;
    FILE *fp = fopen("/proc/loadavg", "r");
    if (fp) {
        if (fscanf(fp, "%lf", &l) != 1)
            l = -1;
        fclose(fp);
    }
    return l;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    if (argc > 1 && !quick) {
        fprintf(stderr, "usage: bench_render [--quick]\n");
        return 2;
    }
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    unsigned all = cores > 0 ? (unsigned)cores : 1;
    printf("bench_render: %u hardware threads, Embree %s, load average %.2f\n", all,
           RTC_VERSION_STRING, loadavg());
    traversal(quick, all);
    path_tracing("car-hdri.xml", "train", quick, all);
    path_tracing("default.xml", NULL, quick, all);
    printf("\nload average at the end %.2f\n", loadavg());
    return 0;
}
