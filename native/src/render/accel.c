/*
 * accel.c - Embree 3 BLAS/TLAS and ray queries (accel.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "render/accel.h"

#include <embree3/rtcore.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"

struct sp__accel_device {
    RTCDevice device;
    pthread_mutex_t lock;   /* serialises builds and releases (memory accounting) */
    atomic_llong bytes;     /* Embree's current memory, from the memory monitor */
};

struct sp__blas {
    sp__accel_device *dev;
    RTCScene scene;
    const sp__mesh *mesh;
    size_t bytes;
};

struct sp__tlas {
    sp__accel_device *dev;
    RTCScene scene;
    size_t count;
    sp__alpha_fn alpha;
    void *alpha_user;
};

/* The intersection context handed to Embree, extended with the TLAS (Embree
 * passes the context pointer unchanged to the filter). */
typedef struct sp__context {
    struct RTCIntersectContext base;   /* first member */
    const sp__tlas *tlas;
} sp__context;

/* --- errors ---------------------------------------------------------------- */

/* The last message of Embree's error callback on this thread (Embree calls
 * it on the thread of the failing API call). */
static _Thread_local char embree_message[256];

static void on_embree_error(void *user, enum RTCError code, const char *str)
{
    (void)user;
    (void)code;
    snprintf(embree_message, sizeof embree_message, "%s", str ? str : "");
}

static const char *error_name(enum RTCError code)
{
    switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
    default: return "error";
    }
}

/* If Embree reported an error on this thread since the last check, turn it
 * into a status and "embree: WHAT: NAME (DETAIL)".  SP_OK otherwise. */
static sp_status check_embree(RTCDevice device, const char *what, char **error)
{
    enum RTCError code = rtcGetDeviceError(device);
    if (code == RTC_ERROR_NONE)
        return SP_OK;
    if (error) {
        free(*error);
        *error = embree_message[0]
                     ? sp__asprintf("embree: %s: %s (%s)", what, error_name(code), embree_message)
                     : sp__asprintf("embree: %s: %s", what, error_name(code));
    }
    embree_message[0] = '\0';
    return code == RTC_ERROR_OUT_OF_MEMORY ? SP_ERROR_OUT_OF_MEMORY : SP_ERROR_INVALID_INPUT;
}

static sp_status fail(char **error, sp_status status, const char *msg)
{
    if (error) {
        free(*error);
        *error = sp__asprintf("embree: %s", msg);
    }
    return status;
}

/* --- device ---------------------------------------------------------------- */

static bool on_memory(void *user, ssize_t bytes, bool post)
{
    (void)post;
    sp__accel_device *dev = user;
    atomic_fetch_add(&dev->bytes, (long long)bytes);
    return true;
}

sp_status sp__accel_device_new(sp__accel_device **out, char **error)
{
    return sp__accel_device_new_threads(0, out, error);
}

sp_status sp__accel_device_new_threads(unsigned threads, sp__accel_device **out, char **error)
{
    if (error)
        *error = NULL;
    if (!out)
        return fail(error, SP_ERROR_INVALID_ARGUMENT, "sp__accel_device_new: NULL argument");
    *out = NULL;
    sp__accel_device *dev = calloc(1, sizeof *dev);
    if (!dev)
        return fail(error, SP_ERROR_OUT_OF_MEMORY, "out of memory");
    if (pthread_mutex_init(&dev->lock, NULL) != 0) {
        free(dev);
        return fail(error, SP_ERROR_OUT_OF_MEMORY, "cannot create a mutex");
    }
    atomic_init(&dev->bytes, 0);
    embree_message[0] = '\0';
    char config[32] = "";
    if (threads)
        snprintf(config, sizeof config, "threads=%u", threads);
    dev->device = rtcNewDevice(config[0] ? config : NULL);
    if (!dev->device) {
        sp_status st = check_embree(NULL, "cannot create a device", error);
        if (st == SP_OK)
            st = fail(error, SP_ERROR_INVALID_INPUT, "cannot create a device");
        pthread_mutex_destroy(&dev->lock);
        free(dev);
        return st;
    }
    rtcSetDeviceErrorFunction(dev->device, on_embree_error, NULL);
    rtcSetDeviceMemoryMonitorFunction(dev->device, on_memory, dev);
    *out = dev;
    return SP_OK;
}

void sp__accel_device_free(sp__accel_device *dev)
{
    if (!dev)
        return;
    rtcReleaseDevice(dev->device);
    pthread_mutex_destroy(&dev->lock);
    free(dev);
}

/* --- BLAS ------------------------------------------------------------------ */

sp_status sp__blas_new(sp__accel_device *dev, const sp__mesh *mesh, sp__blas **out,
                       char **error)
{
    if (error)
        *error = NULL;
    if (out)
        *out = NULL;
    if (!dev || !mesh || !out)
        return fail(error, SP_ERROR_INVALID_ARGUMENT, "sp__blas_new: NULL argument");
    if (mesh->triangle_count == 0 || mesh->vertex_count == 0 || !mesh->positions ||
        !mesh->indices)
        return fail(error, SP_ERROR_INVALID_ARGUMENT, "sp__blas_new: the mesh is empty");
    sp__blas *blas = calloc(1, sizeof *blas);
    if (!blas)
        return fail(error, SP_ERROR_OUT_OF_MEMORY, "out of memory");
    blas->dev = dev;
    blas->mesh = mesh;

    pthread_mutex_lock(&dev->lock);
    long long before = atomic_load(&dev->bytes);
    rtcGetDeviceError(dev->device); /* clear a stale error of this thread */
    embree_message[0] = '\0';
    sp_status st = SP_OK;
    RTCScene scene = rtcNewScene(dev->device);
    RTCGeometry geom = NULL;
    if ((st = check_embree(dev->device, "cannot create a scene", error)) != SP_OK)
        goto done;
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    geom = rtcNewGeometry(dev->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    if ((st = check_embree(dev->device, "cannot create a triangle geometry", error)) != SP_OK)
        goto done;
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               mesh->positions, 0, 3 * sizeof(float), mesh->vertex_count);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh->indices,
                               0, 3 * sizeof(uint32_t), mesh->triangle_count);
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(scene, geom, 0);
    if ((st = check_embree(dev->device, "cannot set up the triangle geometry", error)) != SP_OK)
        goto done;
    rtcCommitScene(scene);
    if ((st = check_embree(dev->device, "cannot build the BVH of a mesh", error)) != SP_OK)
        goto done;
done:
    if (geom)
        rtcReleaseGeometry(geom); /* the scene holds it */
    if (st != SP_OK) {
        if (scene)
            rtcReleaseScene(scene);
        pthread_mutex_unlock(&dev->lock);
        free(blas);
        return st;
    }
    long long after = atomic_load(&dev->bytes);
    pthread_mutex_unlock(&dev->lock);
    blas->scene = scene;
    /* A floor in case Embree's monitor missed something: about 64 bytes per
     * triangle is the least any of its BVH layouts needs. */
    size_t floor_bytes = (size_t)mesh->triangle_count * 64;
    blas->bytes = after - before > (long long)floor_bytes ? (size_t)(after - before) : floor_bytes;
    *out = blas;
    return SP_OK;
}

void sp__blas_free(sp__blas *blas)
{
    if (!blas)
        return;
    pthread_mutex_lock(&blas->dev->lock);
    rtcReleaseScene(blas->scene);
    pthread_mutex_unlock(&blas->dev->lock);
    free(blas);
}

size_t sp__blas_bytes(const sp__blas *blas)
{
    return blas ? blas->bytes + sizeof *blas : 0;
}

/* --- TLAS ------------------------------------------------------------------ */

static int xform_ok(const sp__xform *x)
{
    for (int k = 0; k < 12; k++)
        if (!isfinite(x->m[k]))
            return 0;
    sp__xform inv;
    if (!sp__xform_inverse(x, &inv))
        return 0;
    for (int k = 0; k < 12; k++)
        if (!isfinite(inv.m[k]))
            return 0;
    return 1;
}

sp_status sp__tlas_new(sp__accel_device *dev, const sp__blas *const *blas,
                       const sp__xform *object_to_world, size_t count, sp__tlas **out,
                       char **error)
{
    if (error)
        *error = NULL;
    if (out)
        *out = NULL;
    if (!dev || !out || (count && (!blas || !object_to_world)))
        return fail(error, SP_ERROR_INVALID_ARGUMENT, "sp__tlas_new: NULL argument");
    if (count >= RTC_INVALID_GEOMETRY_ID)
        return fail(error, SP_ERROR_OUT_OF_RANGE, "too many instances");
    for (size_t i = 0; i < count; i++) {
        if (!blas[i] || blas[i]->dev != dev) {
            if (error)
                *error = sp__asprintf("embree: instance %zu: %s", i,
                                      blas[i] ? "the BLAS belongs to another device" : "no BLAS");
            return SP_ERROR_INVALID_ARGUMENT;
        }
        if (!xform_ok(&object_to_world[i])) {
            if (error)
                *error = sp__asprintf("embree: instance %zu: the object-to-world transform is "
                                      "singular or not finite",
                                      i);
            return SP_ERROR_INVALID_ARGUMENT;
        }
    }
    sp__tlas *tlas = calloc(1, sizeof *tlas);
    if (!tlas)
        return fail(error, SP_ERROR_OUT_OF_MEMORY, "out of memory");
    tlas->dev = dev;
    tlas->count = count;

    pthread_mutex_lock(&dev->lock);
    rtcGetDeviceError(dev->device);
    embree_message[0] = '\0';
    sp_status st = SP_OK;
    RTCScene scene = rtcNewScene(dev->device);
    if ((st = check_embree(dev->device, "cannot create a scene", error)) != SP_OK)
        goto done;
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    for (size_t i = 0; i < count; i++) {
        RTCGeometry inst = rtcNewGeometry(dev->device, RTC_GEOMETRY_TYPE_INSTANCE);
        if ((st = check_embree(dev->device, "cannot create an instance", error)) != SP_OK)
            goto done;
        rtcSetGeometryInstancedScene(inst, blas[i]->scene);
        rtcSetGeometryTimeStepCount(inst, 1);
        rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, object_to_world[i].m);
        rtcCommitGeometry(inst);
        rtcAttachGeometryByID(scene, inst, (unsigned)i);
        rtcReleaseGeometry(inst);
        if ((st = check_embree(dev->device, "cannot set up an instance", error)) != SP_OK)
            goto done;
    }
    rtcCommitScene(scene);
    st = check_embree(dev->device, "cannot build the BVH of the instances", error);
done:
    if (st != SP_OK) {
        if (scene)
            rtcReleaseScene(scene);
        pthread_mutex_unlock(&dev->lock);
        free(tlas);
        return st;
    }
    pthread_mutex_unlock(&dev->lock);
    tlas->scene = scene;
    *out = tlas;
    return SP_OK;
}

void sp__tlas_free(sp__tlas *tlas)
{
    if (!tlas)
        return;
    pthread_mutex_lock(&tlas->dev->lock);
    rtcReleaseScene(tlas->scene);
    pthread_mutex_unlock(&tlas->dev->lock);
    free(tlas);
}

void sp__tlas_set_alpha(sp__tlas *tlas, sp__alpha_fn fn, void *user)
{
    if (!tlas)
        return;
    tlas->alpha = fn;
    tlas->alpha_user = fn ? user : NULL;
}

/* --- queries --------------------------------------------------------------- */

/* The context filter (intersection and occlusion): asks the TLAS's alpha
 * callback about each valid candidate.  RTCHitN is a structure of arrays of
 * N: Ng.x, Ng.y, Ng.z, u, v, primID, geomID, instID[0] (rtcore_ray.h; the
 * C++ accessors RTCHitN_* are not available in C). */
static void alpha_filter(const struct RTCFilterFunctionNArguments *args)
{
    const sp__context *ctx = (const sp__context *)args->context;
    const sp__tlas *tlas = ctx->tlas;
    unsigned n = args->N;
    const float *hf = (const float *)args->hit;
    const unsigned *hu = (const unsigned *)args->hit;
    for (unsigned i = 0; i < n; i++) {
        if (args->valid[i] == 0)
            continue;
        float u = hf[3 * n + i], v = hf[4 * n + i];
        unsigned prim = hu[5 * n + i], inst = hu[7 * n + i];
        if (inst == RTC_INVALID_GEOMETRY_ID)
            inst = args->context->instID[0];
        if (!tlas->alpha(tlas->alpha_user, inst, prim, u, v))
            args->valid[i] = 0;
    }
}

static int ray_ok(sp__v3 org, sp__v3 dir, float tnear, float tfar)
{
    return isfinite(org.x) && isfinite(org.y) && isfinite(org.z) && isfinite(dir.x) &&
           isfinite(dir.y) && isfinite(dir.z) &&
           (dir.x != 0.0f || dir.y != 0.0f || dir.z != 0.0f) && tnear >= 0.0f && tnear <= tfar &&
           !isnan(tfar);
}

static void init_context(sp__context *ctx, const sp__tlas *tlas)
{
    rtcInitIntersectContext(&ctx->base);
    ctx->tlas = tlas;
    if (tlas->alpha)
        ctx->base.filter = alpha_filter;
}

static void init_ray(struct RTCRay *ray, sp__v3 org, sp__v3 dir, float tnear, float tfar)
{
    ray->org_x = org.x;
    ray->org_y = org.y;
    ray->org_z = org.z;
    ray->tnear = tnear;
    ray->dir_x = dir.x;
    ray->dir_y = dir.y;
    ray->dir_z = dir.z;
    ray->time = 0.0f;
    ray->tfar = tfar;
    ray->mask = 0xFFFFFFFFu;
    ray->id = 0;
    ray->flags = 0;
}

int sp__tlas_intersect(const sp__tlas *tlas, sp__v3 org, sp__v3 dir, float tnear, float tfar,
                       sp__hit *hit)
{
    if (!tlas || tlas->count == 0 || !ray_ok(org, dir, tnear, tfar))
        return 0;
    sp__context ctx;
    init_context(&ctx, tlas);
    struct RTCRayHit rh;
    init_ray(&rh.ray, org, dir, tnear, tfar);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(tlas->scene, &ctx.base, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return 0;
    hit->t = rh.ray.tfar;
    hit->u = rh.hit.u;
    hit->v = rh.hit.v;
    hit->instance = rh.hit.instID[0];
    hit->prim = rh.hit.primID;
    return 1;
}

int sp__tlas_occluded(const sp__tlas *tlas, sp__v3 org, sp__v3 dir, float tnear, float tfar)
{
    if (!tlas || tlas->count == 0 || !ray_ok(org, dir, tnear, tfar))
        return 0;
    sp__context ctx;
    init_context(&ctx, tlas);
    struct RTCRay ray;
    init_ray(&ray, org, dir, tnear, tfar);
    rtcOccluded1(tlas->scene, &ctx.base, &ray);
    return ray.tfar == -INFINITY;
}
