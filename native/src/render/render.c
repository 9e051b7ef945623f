/*
 * render.c - the batch path tracer: frame loading (resources through the
 * cache), the camera, and a unidirectional path tracer with next-event
 * estimation and multiple importance sampling (power heuristic), Russian
 * roulette and a bounce limit.  Worker threads split the image into rows;
 * every pixel's samples are a pure function of (scene, pixel, sample index),
 * so the image does not depend on the thread count.
 */
#define _POSIX_C_SOURCE 200809L
#include <inttypes.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dataset/sequence_internal.h"
#include "io/image_io.h"
#include "base/api_versions.h"
#include "base/internal.h"
#include "dataset/graph.h"
#include "render/render_internal.h"
#include "render/shader/closure.h"
#include "render/shader/svm.h"

#define RAY_EPS 1e-4f

/* --- renderer --------------------------------------------------------------- */

sp_status sp_renderer_new(const sp_database *db, const sp_render_options *options,
                          sp_renderer **out)
{
    if (!db || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    static const sp_render_options def = SP_RENDER_OPTIONS_DEFAULT;
    static const size_t versions[] = SP__RENDER_OPTIONS_SIZES;
    sp_render_options opt;
    sp_status vst = sp__options_read(&opt, sizeof opt, &def, options, versions,
                                     sizeof versions / sizeof *versions);
    if (vst != SP_OK)
        return vst;
    options = &opt;
    sp_renderer *r = calloc(1, sizeof *r);
    if (!r)
        return SP_ERROR_OUT_OF_MEMORY;
    r->db = db;
    size_t nm = sp_database_material_count(db);
    r->programs = calloc(nm ? nm : 1, sizeof *r->programs);
    r->program_failed = calloc(nm ? nm : 1, 1);
    if (!r->programs || !r->program_failed) {
        free(r->programs);
        free(r->program_failed);
        free(r);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    r->threads = options->threads ? options->threads : (uint32_t)(cores > 0 ? cores : 1);
    if (r->threads > 256)
        r->threads = 256;
    uint64_t budget = options->cache_bytes ? options->cache_bytes : (uint64_t)2 << 30;
    char *err = NULL;
    r->cache_budget = budget;
    sp_status st = sp__cache_new(budget, &r->cache);
    if (st == SP_OK)
        st = sp__accel_device_new(&r->device, &err);
    free(err);
    if (st != SP_OK) {
        sp_renderer_free(r);
        return st;
    }
    *out = r;
    return SP_OK;
}

void sp_renderer_free(sp_renderer *r)
{
    if (!r)
        return;
    sp__cache_free(r->cache); /* before the device: BLASes belong to it */
    sp__accel_device_free(r->device);
    for (size_t i = 0; r->programs && i < sp_database_material_count(r->db); i++)
        sp__program_free(r->programs[i]);
    free(r->programs);
    free(r->program_failed);
    free(r);
}

void sp_renderer_cache_stats(const sp_renderer *r, sp_cache_stats *out)
{
    sp__cache_stats(r ? r->cache : NULL, out);
}

/* --- resources through the cache ------------------------------------------ */

static void free_model(void *v)
{
    sp__model_res *m = v;
    sp__blas_free(m->blas);
    sp__mesh_free(&m->mesh);
    free(m);
}

static void free_texture(void *v)
{
    sp__texture *t = v;
    sp__texture_free(t);
    free(t);
}

static void free_env(void *v)
{
    sp__env_res *e = v;
    sp__envmap_free(e->envmap);
    sp__texture_free(&e->texture);
    free(e);
}

static int pin(sp_frame *f, const char *key)
{
    char **np = realloc(f->pins, (f->pin_count + 1) * sizeof *np);
    if (!np)
        return -1;
    f->pins = np;
    if (!(np[f->pin_count] = sp__strdup(key)))
        return -1;
    f->pin_count++;
    return 0;
}

/* Record that this frame holds a pin of key (taken by the cache's get or
 * put) and hand the value on; on failure the pin is given back. */
static void *keep(sp_frame *f, const char *key, void *value, sp_status *st)
{
    if (pin(f, key) != 0) {
        sp__cache_release(f->renderer->cache, key);
        *st = SP_ERROR_OUT_OF_MEMORY;
        return NULL;
    }
    return value;
}

static uint64_t file_size(const char *path)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return 0;
    long n = fseek(fp, 0, SEEK_END) == 0 ? ftell(fp) : 0;
    fclose(fp);
    return n > 0 ? (uint64_t)n : 0;
}

/* Resolve a database-relative reference; diagnostics name the scene. */
static char *db_path(sp_frame *f, const char *rel, sp_diagnostics *diag, const char *what)
{
    const char *why = NULL;
    char *full = NULL;
    const char *root = sp_database_dir(f->renderer->db);
    if (sp__path_inside(root, rel, &full, &why) != 0) {
        sp__diag_addf(diag, f->desc.path, 0, "%s '%s': %s", what, rel, why);
        return NULL;
    }
    if (!sp__path_exists(full)) {
        sp__diag_addf(diag, full, 0, "the %s does not exist (referenced by %s)", what,
                      f->desc.path);
        free(full);
        return NULL;
    }
    return full;
}

/* A lower bound of the memory a mesh file needs once loaded, from its
 * header alone: its arrays (about the file's size) and Embree's BVH (at
 * least 32 bytes per triangle).  0 when the header is bad (the loader then
 * says what is wrong). */
#define SP__BVH_BYTES_PER_TRIANGLE 32u
static uint64_t mesh_memory_bound(const char *path, uint32_t *triangles)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return 0;
    sp__spm_header h;
    char *why = NULL;
    sp_status st = sp__spm_read_header(fp, UINT32_MAX, &h, &why);
    free(why);
    fclose(fp);
    if (st != SP_OK)
        return 0;
    *triangles = h.triangle_count;
    return h.file_bytes + (uint64_t)h.triangle_count * SP__BVH_BYTES_PER_TRIANGLE;
}

/* Cache keys are exact: the whole path (or parameters), never cut, so two
 * resources are never taken for one another. */
static const sp__model_res *load_model_key(sp_frame *f, const sp__desc_object *o,
                                           const char *key, sp_diagnostics *diag,
                                           sp_status *st)
{
    sp__model_res *m = sp__cache_get(f->renderer->cache, key);
    if (m)
        return keep(f, key, m, st);
    m = calloc(1, sizeof *m);
    if (!m) {
        *st = SP_ERROR_OUT_OF_MEMORY;
        return NULL;
    }
    char *err = NULL;
    uint64_t bytes_read = 0;
    if (o->is_mesh) {
        char *path = db_path(f, o->mesh_file, diag, "mesh file");
        if (!path) {
            free(m);
            *st = SP_ERROR_INVALID_INPUT;
            return NULL;
        }
        /* A mesh that needs more memory than the whole cache may hold is
         * refused before anything is allocated, with the figure. */
        uint32_t tris = 0;
        uint64_t need = mesh_memory_bound(path, &tris);
        if (need > f->renderer->cache_budget) {
            sp__diag_addf(diag, path, 0,
                          "the mesh has %" PRIu32 " triangles and needs at least %.1f GiB of "
                          "memory, more than the cache budget of %.0f MiB (--cache-mb)",
                          tris, (double)need / 1073741824.0,
                          (double)f->renderer->cache_budget / 1048576.0);
            free(path);
            free(m);
            *st = SP_ERROR_OUT_OF_MEMORY;
            return NULL;
        }
        *st = sp__mesh_load(path, (uint32_t)o->slot_count, &m->mesh, &err);
        bytes_read = file_size(path);
        if (*st != SP_OK) {
            sp__diag_addf(diag, path, 0, "%s", err ? err : sp_status_string(*st));
            if (*st != SP_ERROR_OUT_OF_MEMORY)
                *st = SP_ERROR_INVALID_INPUT;
        }
        free(path);
    } else {
        *st = sp__mesh_primitive(o->primitive, o->primitive_size, &m->mesh);
    }
    free(err);
    err = NULL;
    if (*st == SP_OK) {
        *st = sp__blas_new(f->renderer->device, &m->mesh, &m->blas, &err);
        if (*st != SP_OK)
            sp__diag_addf(diag, f->desc.path, 0, "model '%s': %s", o->model,
                          err ? err : sp_status_string(*st));
        free(err);
    }
    if (*st != SP_OK) {
        free_model(m);
        return NULL;
    }
    size_t bytes = m->mesh.bytes + sp__blas_bytes(m->blas) + sizeof *m;
    if ((*st = sp__cache_put(f->renderer->cache, key, m, bytes, bytes_read, free_model)) != SP_OK)
        return NULL;
    return keep(f, key, m, st);
}

static const sp__model_res *load_model(sp_frame *f, const sp__desc_object *o,
                                       sp_diagnostics *diag, sp_status *st)
{
    char *key = o->is_mesh ? sp__asprintf("model:%s", o->mesh_file)
                           : sp__asprintf("primitive:%d:%.9g", (int)o->primitive,
                                          (double)o->primitive_size);
    if (!key) {
        *st = SP_ERROR_OUT_OF_MEMORY;
        return NULL;
    }
    const sp__model_res *m = load_model_key(f, o, key, diag, st);
    free(key);
    return m;
}

static const sp__texture *load_texture_key(sp_frame *f, const sp_texture_ref *ref,
                                           const char *key, sp_diagnostics *diag,
                                           sp_status *st)
{
    sp__texture *t = sp__cache_get(f->renderer->cache, key);
    if (t)
        return keep(f, key, t, st);
    char *path = db_path(f, ref->file, diag, "texture file");
    if (!path) {
        *st = SP_ERROR_INVALID_INPUT;
        return NULL;
    }
    t = calloc(1, sizeof *t);
    char *err = NULL;
    *st = t ? sp__texture_load(path, ref->colorspace, t, &err) : SP_ERROR_OUT_OF_MEMORY;
    if (*st != SP_OK) {
        sp__diag_addf(diag, path, 0, "%s", err ? err : sp_status_string(*st));
        if (*st != SP_ERROR_OUT_OF_MEMORY)
            *st = SP_ERROR_INVALID_INPUT;
        free(err);
        free(path);
        free(t);
        return NULL;
    }
    free(err);
    uint64_t bytes_read = file_size(path);
    free(path);
    if ((*st = sp__cache_put(f->renderer->cache, key, t, t->bytes + sizeof *t, bytes_read,
                             free_texture)) != SP_OK)
        return NULL;
    return keep(f, key, t, st);
}

static const sp__texture *load_texture(sp_frame *f, const sp_texture_ref *ref,
                                       sp_diagnostics *diag, sp_status *st)
{
    char *key = sp__asprintf("texture:%s:%s",
                             ref->colorspace == SP_COLORSPACE_SRGB ? "srgb" : "linear",
                             ref->file);
    if (!key) {
        *st = SP_ERROR_OUT_OF_MEMORY;
        return NULL;
    }
    const sp__texture *t = load_texture_key(f, ref, key, diag, st);
    free(key);
    return t;
}

static const sp__env_res *load_env_key(sp_frame *f, const char *key, sp_diagnostics *diag,
                                       sp_status *st)
{
    sp__env_res *e = sp__cache_get(f->renderer->cache, key);
    if (e)
        return keep(f, key, e, st);
    char *path = db_path(f, f->desc.env_file, diag, "environment map");
    if (!path) {
        *st = SP_ERROR_INVALID_INPUT;
        return NULL;
    }
    e = calloc(1, sizeof *e);
    char *err = NULL;
    *st = e ? sp__texture_load(path, SP_COLORSPACE_LINEAR, &e->texture, &err)
            : SP_ERROR_OUT_OF_MEMORY;
    if (*st == SP_OK)
        *st = sp__envmap_new(&e->texture, &e->envmap, &err);
    if (*st != SP_OK) {
        sp__diag_addf(diag, path, 0, "%s", err ? err : sp_status_string(*st));
        if (*st != SP_ERROR_OUT_OF_MEMORY)
            *st = SP_ERROR_INVALID_INPUT;
        free(err);
        free(path);
        if (e)
            free_env(e);
        return NULL;
    }
    free(err);
    uint64_t bytes_read = file_size(path);
    free(path);
    size_t bytes = e->texture.bytes + sp__envmap_bytes(e->envmap) + sizeof *e;
    if ((*st = sp__cache_put(f->renderer->cache, key, e, bytes, bytes_read, free_env)) != SP_OK)
        return NULL;
    return keep(f, key, e, st);
}

static const sp__env_res *load_env(sp_frame *f, sp_diagnostics *diag, sp_status *st)
{
    char *key = sp__asprintf("environment:%s", f->desc.env_file);
    if (!key) {
        *st = SP_ERROR_OUT_OF_MEMORY;
        return NULL;
    }
    const sp__env_res *e = load_env_key(f, key, diag, st);
    free(key);
    return e;
}

/* --- lights ------------------------------------------------------------------ */

/* Linear Rec.709 color of a black body at temperature t (kelvin), scaled to
 * unit luminance: Planck's law integrated against the CIE 1931 2-degree
 * observer (the multi-lobe Gaussian fit of Wyman, Sloan and Shirley 2013),
 * 380..780 nm in 5 nm steps, XYZ to linear sRGB primaries, negatives
 * clipped. */
static sp__v3 blackbody_rgb(double t)
{
    double X = 0, Y = 0, Z = 0;
    for (double nm = 380; nm <= 780; nm += 5) {
        double l = nm * 1e-9;
        double planck = 1.0 / (pow(l, 5) * (exp(1.4387769e-2 / (l * t)) - 1.0));
        double t1 = (nm - 442.0) * (nm < 442.0 ? 0.0624 : 0.0374);
        double t2 = (nm - 599.8) * (nm < 599.8 ? 0.0264 : 0.0323);
        double t3 = (nm - 501.1) * (nm < 501.1 ? 0.0490 : 0.0382);
        double x = 0.362 * exp(-0.5 * t1 * t1) + 1.056 * exp(-0.5 * t2 * t2) -
                   0.065 * exp(-0.5 * t3 * t3);
        double y1 = (nm - 568.8) * (nm < 568.8 ? 0.0213 : 0.0247);
        double y2 = (nm - 530.9) * (nm < 530.9 ? 0.0613 : 0.0322);
        double y = 0.821 * exp(-0.5 * y1 * y1) + 0.286 * exp(-0.5 * y2 * y2);
        double z1 = (nm - 437.0) * (nm < 437.0 ? 0.0845 : 0.0278);
        double z2 = (nm - 459.0) * (nm < 459.0 ? 0.0385 : 0.0725);
        double z = 1.217 * exp(-0.5 * z1 * z1) + 0.681 * exp(-0.5 * z2 * z2);
        X += planck * x;
        Y += planck * y;
        Z += planck * z;
    }
    if (!(Y > 0))
        return sp__v3_make(1, 1, 1);
    X /= Y;
    Z /= Y;
    Y = 1;
    double r = 3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z;
    double g = -0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z;
    double b = 0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z;
    sp__v3 c = sp__v3_make((float)fmax(r, 0), (float)fmax(g, 0), (float)fmax(b, 0));
    float lum = sp__luminance(c);
    return lum > 0 ? sp__v3_scale(c, 1.0f / lum) : sp__v3_make(1, 1, 1);
}

static void build_lights(sp_frame *f)
{
    for (size_t i = 0; i < f->desc.light_count; i++) {
        const sp__desc_light *d = &f->desc.lights[i];
        sp__rlight *l = &f->lights[f->light_count++];
        memset(l, 0, sizeof *l);
        l->type = d->type;
        l->color = sp__v3_make((float)d->color[0], (float)d->color[1], (float)d->color[2]);
        if (d->has_temperature)
            l->color = sp__v3_mul(l->color, blackbody_rgb(d->temperature));
        l->direction = sp__v3_normalize(sp__v3_make((float)d->direction[0],
                                                    (float)d->direction[1],
                                                    (float)d->direction[2]));
        l->position = sp__v3_make((float)d->position[0], (float)d->position[1],
                                  (float)d->position[2]);
        switch (d->type) {
        case SP__DESC_SUN: {
            /* Blender's sun: strength = irradiance (W/m^2) on a surface
             * facing it, spread uniformly over a disc of angular diameter
             * `angle`. */
            double half = 0.5 * d->angle * (SP__PI_D / 180.0);
            if (half < 1e-4)
                half = 1e-4;
            l->cos_half_angle = (float)cos(half);
            l->solid_angle = (float)(2.0 * SP__PI_D * (1.0 - cos(half)));
            l->strength = (float)d->strength;
            break;
        }
        case SP__DESC_POINT:
            /* Blender's convention (Cycles 3.4, measured against it): a
             * point light of power P watts has the radiant intensity
             * P / (4 pi) W/sr. */
            l->intensity = (float)(d->power / (4.0 * SP__PI_D));
            break;
        case SP__DESC_AREA: {
            /* Blender's area light (Cycles 3.4, measured against it): power
             * P over area A, one-sided, gives the radiance P / (4 A). */
            double area = d->size * d->size;
            l->radiance = area > 0 ? (float)(d->power / (4.0 * area)) : 0;
            l->half_size = (float)(0.5 * d->size);
            l->frame = sp__frame_from_normal(l->direction);
            break;
        }
        }
    }
}

/* --- frames ------------------------------------------------------------------- */

static void film_free(sp_frame *f)
{
    free(f->sum);
    free(f->beauty);
    free(f->depth);
    free(f->normal);
    free(f->albedo);
    free(f->instance);
    free(f->class_id);
    free(f->material);
    free(f->crypto);
    f->crypto = NULL;
    f->sum = NULL;
    f->beauty = f->depth = f->normal = f->albedo = f->instance = f->class_id = f->material = NULL;
}

/* Bytes per pixel of a frame: the film (sum 4 doubles; beauty, depth,
 * normal, albedo, instance, class and material: 14 floats) and the buffers
 * of its outputs (3 ids, 16-bit ids, RGB). */
#define SP__FRAME_BYTES_PER_PIXEL (4 * 8 + 14 * 4 + 3 * 4 + 2 + 3 * 4)

/* An image whose buffers cannot be had in this machine's memory is refused
 * up front, with the figure, before any resource is loaded. */
static sp_status film_check(uint32_t w, uint32_t h, const char *path, sp_diagnostics *diag)
{
    uint64_t need = (uint64_t)w * h * SP__FRAME_BYTES_PER_PIXEL;
    uint64_t have = sp__physical_memory();
    if (have && need > have) {
        sp__diag_addf(diag, path, 0,
                      "the image %" PRIu32 "x%" PRIu32 " needs %.1f GiB of frame buffers (%u "
                      "bytes per pixel), more than this machine's memory (%.1f GiB)",
                      w, h, (double)need / 1073741824.0, (unsigned)SP__FRAME_BYTES_PER_PIXEL,
                      (double)have / 1073741824.0);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    return SP_OK;
}

static sp_status film_alloc(sp_frame *f)
{
    film_free(f);
    size_t n = (size_t)f->width * f->height;
    f->sum = calloc(n * 4, sizeof *f->sum);
    f->beauty = calloc(n * 4, sizeof *f->beauty);
    f->depth = calloc(n, sizeof(float));
    f->normal = calloc(n * 3, sizeof(float));
    f->albedo = calloc(n * 3, sizeof(float));
    f->instance = calloc(n, sizeof(float));
    f->class_id = calloc(n, sizeof(float));
    f->material = calloc(n, sizeof(float));
    f->crypto = calloc(n * SP__CRYPTO_ENTRIES, sizeof *f->crypto);
    if (!f->sum || !f->beauty || !f->depth || !f->normal || !f->albedo || !f->instance ||
        !f->class_id || !f->material || !f->crypto) {
        film_free(f);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    f->samples = 0;
    f->aovs_done = 0;
    f->pending = 0;
    f->pending_rows = 0;
    f->pending_count = 0;
    return SP_OK;
}

/* The emission of a slot before its texture: what its triangles weigh. */
static float slot_emission_weight(const sp__rslot *s)
{
    if (s->prog) { /* a graph: its constant emission; 1 at least when it varies */
        if (!s->prog->has_emission)
            return 0;
        sp__v3 g = sp__v3_make(s->prog->emission_rgb[0], s->prog->emission_rgb[1],
                               s->prog->emission_rgb[2]);
        float l = sp__luminance(g);
        if (!(l > 0))
            l = sp__v3_max_component(g);
        if (!isfinite(l) || !(l > 0))
            l = 0;
        return s->prog->emission_varies ? sp__fmaxf(l, 1.0f) : l;
    }
    const sp_material_params *p = &s->params;
    sp__v3 e = sp__v3_scale(
        sp__v3_make(p->emission_color[0], p->emission_color[1], p->emission_color[2]),
        p->emission_strength);
    if (!(sp__v3_max_component(e) > 0) || !isfinite(e.x) || !isfinite(e.y) || !isfinite(e.z))
        return 0;
    float l = sp__luminance(e);
    return l > 0 ? l : sp__v3_max_component(e);
}

/* The emitter entries (render_internal.h): every triangle of each object
 * with an emitting slot.  Nothing emits (emit_count 0) when no slot emits,
 * when the weights add up to 0 or when there would be more entries than a
 * distribution holds: emitters are then only found by BSDF rays. */
static sp_status build_emitters(sp_frame *f)
{
    f->emit_count = 0;
    size_t n = 0;
    f->emit_base = malloc((f->object_count ? f->object_count : 1) * sizeof *f->emit_base);
    if (!f->emit_base)
        return SP_ERROR_OUT_OF_MEMORY;
    for (size_t i = 0; i < f->object_count; i++) {
        const sp__robject *o = &f->objects[i];
        int emits = 0;
        for (size_t k = 0; k < o->slot_count; k++)
            emits |= slot_emission_weight(&o->slots[k]) > 0;
        f->emit_base[i] = emits ? n : SIZE_MAX;
        if (emits)
            n += o->model->mesh.triangle_count;
    }
    if (n == 0 || n > ((size_t)1 << 28))
        return SP_OK;
    float *weight = malloc(n * sizeof *weight);
    f->emit_object = malloc(n * sizeof *f->emit_object);
    f->emit_area = malloc(n * sizeof *f->emit_area);
    if (!weight || !f->emit_object || !f->emit_area) {
        free(weight);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < f->object_count; i++) {
        if (f->emit_base[i] == SIZE_MAX)
            continue;
        const sp__robject *o = &f->objects[i];
        const sp__mesh *m = &o->model->mesh;
        for (uint32_t t = 0; t < m->triangle_count; t++) {
            size_t e = f->emit_base[i] + t;
            sp__v3 p[3];
            for (int c = 0; c < 3; c++) {
                const float *q = m->positions + 3 * (size_t)m->indices[3 * (size_t)t + (size_t)c];
                p[c] = sp__xform_point(&o->to_world, sp__v3_make(q[0], q[1], q[2]));
            }
            float area = 0.5f * sp__v3_length(sp__v3_cross(sp__v3_sub(p[1], p[0]),
                                                           sp__v3_sub(p[2], p[0])));
            uint32_t k = m->slots[t];
            const sp__rslot *slot = k < o->slot_count ? &o->slots[k] : &o->slots[0];
            f->emit_object[e] = (uint32_t)i;
            f->emit_area[e] = area;
            weight[e] = isfinite(area) && area > 0 ? area * slot_emission_weight(slot) : 0;
        }
    }
    sp_status st = sp__distribution1d_init(&f->emit_dist, weight, (int)n);
    free(weight);
    if (st != SP_OK)
        return st;
    if (f->emit_dist.sum > 0)
        f->emit_count = n;
    return SP_OK;
}

void sp_frame_free(sp_frame *f)
{
    if (!f)
        return;
    sp__tlas_free(f->tlas);
    for (size_t i = 0; i < f->object_count; i++) {
        for (size_t k = 0; f->objects[i].slots && k < f->objects[i].slot_count; k++) {
            free(f->objects[i].slots[k].consts);
            free(f->objects[i].slots[k].images);
        }
        free(f->objects[i].slots);
    }
    free(f->objects);
    free(f->lights);
    sp__distribution1d_free(&f->emit_dist);
    free(f->emit_object);
    free(f->emit_area);
    free(f->emit_base);
    for (size_t i = 0; i < f->pin_count; i++) {
        sp__cache_release(f->renderer->cache, f->pins[i]);
        free(f->pins[i]);
    }
    free(f->pins);
    sp__pixel_sampler_free(&f->sampler);
    sp__frame_post_free(f);
    film_free(f);
    sp__scene_desc_free(&f->desc);
    free(f);
}

static void xform_from(const double m[16], sp__xform *x)
{
    for (int i = 0; i < 12; i++)
        x->m[i] = (float)m[i];
}

/* The compiled program of graph material mi (compiled on first use). */
static const sp__program *material_program(sp_renderer *r, size_t mi, sp_diagnostics *diag,
                                           sp_status *st)
{
    static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
    const sp_material_info *m = sp_database_material(r->db, mi);
    pthread_mutex_lock(&lock);
    const sp__program *p = r->programs[mi];
    if (!p && !r->program_failed[mi]) {
        sp__program *np = NULL;
        *st = sp__program_compile(m->graph, m->id, diag, &np);
        if (*st == SP_OK)
            p = r->programs[mi] = np;
        else if (*st != SP_ERROR_OUT_OF_MEMORY)
            r->program_failed[mi] = 1;
    } else if (!p) {
        sp__diag_addf(diag, m->source_file, m->graph->line,
                      "material '%s': its graph could not be compiled (see above)", m->id);
        *st = SP_ERROR_INVALID_INPUT;
    }
    pthread_mutex_unlock(&lock);
    return p;
}

/* A slot whose material is a shader graph: its program, its constants
 * with the slot's <set> values, its images; every problem reported. */
static sp_status graph_slot(sp_frame *f, const sp__desc_object *o, const sp__desc_slot *s,
                            sp__rslot *rs, const sp__robject *ro, sp_diagnostics *diag)
{
    sp_renderer *r = f->renderer;
    const char *path = f->desc.path;
    const sp_material_info *m = sp_database_material(r->db, rs->material_id - 1);
    if (!m->graph) {
        if (s->is_graph) {
            sp__diag_addf(diag, path, s->line, "slot '%s': material '%s' is not a graph material, "
                          "but the slot holds <graph>", s->name, m->id);
            return SP_ERROR_INVALID_INPUT;
        }
        return SP_OK;
    }
    if (!s->is_graph) {
        sp__diag_addf(diag, path, s->line, "slot '%s': material '%s' is a graph material: the "
                      "slot must hold <graph> (sample the scene again)", s->name, m->id);
        return SP_ERROR_INVALID_INPUT;
    }
    sp_status st = SP_OK;
    const sp__program *p = material_program(r, rs->material_id - 1, diag, &st);
    if (!p)
        return st;
    const sp__graph *g = m->graph;
    const char **names = calloc(s->set_count ? s->set_count : 1, sizeof *names);
    float (*vals)[4] = calloc(s->set_count ? s->set_count : 1, sizeof *vals);
    rs->consts = malloc((p->constant_count ? p->constant_count : 1) * sizeof *rs->consts);
    rs->images = calloc(p->image_count ? p->image_count : 1, sizeof *rs->images);
    if (!names || !vals || !rs->consts || !rs->images) {
        free(names);
        free(vals);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < s->set_count; i++) {
        const sp__desc_set *q = &s->sets[i];
        long x = sp__graph_find_expose(g, q->input);
        if (x < 0) {
            sp__diag_addf(diag, path, q->line, "<set input=\"%s\">: material '%s' has no exposed "
                          "input '%s'", q->input ? q->input : "", m->id, q->input ? q->input : "");
            st = SP_ERROR_INVALID_INPUT;
            continue;
        }
        int size = sp__socket_type_size(g->exposes[x].type);
        if (q->count != size) {
            sp__diag_addf(diag, path, q->line, "<set input=\"%s\">: a %s input takes %d number%s, "
                          "not %d", q->input, sp__socket_type_name(g->exposes[x].type), size,
                          size > 1 ? "s" : "", q->count);
            st = SP_ERROR_INVALID_INPUT;
            continue;
        }
        names[i] = q->input;
        memcpy(vals[i], g->exposes[x].value, sizeof vals[i]);
        memcpy(vals[i], q->value, (size_t)size * sizeof(float));
    }
    if (st == SP_OK)
        sp__program_constants(p, g, names, (const float (*)[4])vals, s->set_count, rs->consts);
    free(names);
    free(vals);
    for (size_t i = 0; i < p->image_count; i++) {
        sp_texture_ref ref;
        memset(&ref, 0, sizeof ref);
        ref.file = p->images[i].file;
        ref.colorspace = p->images[i].colorspace == SP__GRAPH_CS_SRGB ? SP_COLORSPACE_SRGB
                                                                       : SP_COLORSPACE_LINEAR;
        ref.scale[0] = ref.scale[1] = 1;
        sp_status ts = SP_OK;
        rs->images[i] = load_texture(f, &ref, diag, &ts);
        if (!rs->images[i] && st == SP_OK)
            st = ts;
    }
    if (p->uses_uv && ro->model && !ro->model->mesh.uvs && o->is_mesh) {
        sp__diag_addf(diag, path, s->line, "object '%s': material '%s' (slot '%s') needs UVs, but "
                      "the mesh '%s' has none", o->name, m->id, s->name, o->mesh_file);
        st = SP_ERROR_INVALID_INPUT;
    }
    rs->prog = p;
    rs->graph = g;
    rs->has_alpha = 0; /* graph transparency is a closure */
    return st;
}

static sp_status frame_build(sp_frame *f, sp_diagnostics *diag)
{
    sp_renderer *r = f->renderer;
    const sp__scene_desc *d = &f->desc;
    sp_status st = SP_OK, worst = SP_OK;
    uint32_t crypto_items = 0;
    f->width = d->width;
    f->height = d->height;
    f->target_spp = d->spp;
    f->max_bounces = d->max_bounces;
    if ((st = film_check(f->width, f->height, d->path, diag)) != SP_OK)
        return st;
    if (d->light_count > 63) {
        sp__diag_addf(diag, d->path, 0, "%zu lights: at most 63 are supported", d->light_count);
        return SP_ERROR_INVALID_INPUT;
    }
    f->objects = calloc(d->object_count ? d->object_count : 1, sizeof *f->objects);
    f->lights = calloc(d->light_count ? d->light_count : 1, sizeof *f->lights);
    if (!f->objects || !f->lights)
        return SP_ERROR_OUT_OF_MEMORY;
    /* every resource is loaded (or found) before anything is rendered, and
     * every problem is reported */
    for (size_t i = 0; i < d->object_count; i++) {
        const sp__desc_object *o = &d->objects[i];
        sp__robject *ro = &f->objects[f->object_count++];
        ro->instance = o->instance;
        ro->class_id = o->class_id;
        xform_from(o->transform, &ro->to_world);
        if (!sp__xform_inverse(&ro->to_world, &ro->to_object)) {
            sp__diag_addf(diag, d->path, 0, "object '%s': its transform is singular", o->name);
            worst = SP_ERROR_INVALID_INPUT;
            continue;
        }
        ro->model = load_model(f, o, diag, &st);
        if (!ro->model && worst == SP_OK)
            worst = st;
        ro->slots = calloc(o->slot_count ? o->slot_count : 1, sizeof *ro->slots);
        if (!ro->slots)
            return SP_ERROR_OUT_OF_MEMORY;
        ro->slot_count = o->slot_count;
        for (size_t k = 0; k < o->slot_count; k++) {
            const sp__desc_slot *s = &o->slots[k];
            sp__rslot *rs = &ro->slots[k];
            rs->params = s->params;
            size_t mi = 0;
            rs->material_id = sp_database_find_material(r->db, s->material, &mi) == SP_OK
                                  ? (uint32_t)mi + 1 : 0;
            for (int t = 0; t < SP_PARAM_COUNT; t++) {
                if (!s->params.texture[t].file)
                    continue;
                rs->texture[t] = load_texture(f, &s->params.texture[t], diag, &st);
                if (!rs->texture[t] && worst == SP_OK)
                    worst = st;
            }
            rs->has_alpha = s->params.alpha < 1.0f || rs->texture[SP_PARAM_ALPHA] != NULL;
            rs->effects = s->effects;
            rs->effect_count = s->effect_count;
            if (rs->material_id && (st = graph_slot(f, o, s, rs, ro, diag)) != SP_OK) {
                if (st == SP_ERROR_OUT_OF_MEMORY)
                    return st;
                if (worst == SP_OK)
                    worst = st;
            }
        }
        /* Cryptomatte items: every slot (the stand-in slot of an object
         * without slots too), objects in order */
        for (size_t k = 0; k < (o->slot_count ? o->slot_count : 1); k++)
            ro->slots[k].crypto_item = ++crypto_items;
        ro->random = sp__svm_object_random(o->name);
        if (ro->model) { /* the world z range of the model's box, for effects */
            const sp__mesh *m = &ro->model->mesh;
            ro->world_zmin = INFINITY;
            ro->world_zmax = -INFINITY;
            for (int c = 0; c < 8; c++) {
                sp__v3 q = sp__v3_make(c & 1 ? m->bounds_max[0] : m->bounds_min[0],
                                       c & 2 ? m->bounds_max[1] : m->bounds_min[1],
                                       c & 4 ? m->bounds_max[2] : m->bounds_min[2]);
                float z = sp__xform_point(&ro->to_world, q).z;
                ro->world_zmin = fminf(ro->world_zmin, z);
                ro->world_zmax = fmaxf(ro->world_zmax, z);
            }
        }
    }
    if (d->has_environment) {
        f->env = load_env(f, diag, &st);
        if (!f->env && worst == SP_OK)
            worst = st;
        f->env_rotation = (float)d->env_rotation;
        f->env_intensity = (float)d->env_intensity;
        f->env_rot = sp__envmap_rotation_of(f->env_rotation);
    }
    build_lights(f);
    if (worst != SP_OK)
        return worst;
    if ((st = build_emitters(f)) != SP_OK)
        return st;

    const sp__blas **blas = calloc(f->object_count ? f->object_count : 1, sizeof *blas);
    sp__xform *xf = calloc(f->object_count ? f->object_count : 1, sizeof *xf);
    if (!blas || !xf) {
        free(blas);
        free(xf);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < f->object_count; i++) {
        blas[i] = f->objects[i].model->blas;
        xf[i] = f->objects[i].to_world;
    }
    char *err = NULL;
    st = sp__tlas_new(r->device, blas, xf, f->object_count, &f->tlas, &err);
    free(blas);
    free(xf);
    if (st != SP_OK) {
        sp__diag_addf(diag, d->path, 0, "%s", err ? err : sp_status_string(st));
        free(err);
        return st;
    }
    free(err);

    /* camera */
    xform_from(d->cam_matrix, &f->cam_to_world);
    if (!sp__xform_inverse(&f->cam_to_world, &f->world_to_cam))
        memset(&f->world_to_cam, 0, sizeof f->world_to_cam);
    if (d->intrinsics) {
        f->fx = d->fx;
        f->fy = d->fy;
        f->cx = d->cx;
        f->cy = d->cy;
        f->skew = d->skew;
    } else {
        f->fx = f->fy = 0.5 * f->width / tan(0.5 * d->fov * (SP__PI_D / 180.0));
        f->cx = 0.5 * f->width;
        f->cy = 0.5 * f->height;
        f->skew = 0;
    }
    if ((st = sp__pixel_sampler_init(&f->sampler, sp__hash64(d->index + 0x5eed))) != SP_OK)
        return st;
    return film_alloc(f);
}

static sp_status frame_load(sp_renderer *r, sp_frame **out, sp_diagnostics *diag,
                            sp_status read_status, sp__scene_desc *desc)
{
    if (read_status != SP_OK)
        return read_status;
    sp_frame *f = calloc(1, sizeof *f);
    if (!f) {
        sp__scene_desc_free(desc);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    f->renderer = r;
    atomic_init(&f->cancel, 0);
    f->desc = *desc;
    sp_status st = frame_build(f, diag);
    if (st != SP_OK) {
        sp_frame_free(f);
        return st;
    }
    *out = f;
    return SP_OK;
}

sp_status sp_frame_load(sp_renderer *r, const char *path, sp_diagnostics *diag, sp_frame **out)
{
    if (!r || !path || !diag || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    sp__scene_desc desc;
    sp_status st = sp__scene_desc_read(path, diag, &desc);
    return frame_load(r, out, diag, st, &desc);
}

sp_status sp_frame_load_memory(sp_renderer *r, const char *xml, size_t len, const char *name,
                               sp_diagnostics *diag, sp_frame **out)
{
    if (!r || !xml || !name || !diag || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    sp__scene_desc desc;
    sp_status st = sp__scene_desc_read_memory(xml, len, name, diag, &desc);
    return frame_load(r, out, diag, st, &desc);
}

sp_status sp_frame_configure(sp_frame *f, const sp_frame_settings *s)
{
    static const sp_frame_settings def = SP_FRAME_SETTINGS_DEFAULT;
    static const size_t versions[] = SP__FRAME_SETTINGS_SIZES;
    sp_frame_settings given;
    if (!f || !s ||
        sp__options_read(&given, sizeof given, &def, s, versions,
                         sizeof versions / sizeof *versions) != SP_OK)
        return SP_ERROR_INVALID_ARGUMENT;
    s = &given;
    if (s->width > 65536 || s->height > 65536 || s->max_bounces > 1024)
        return SP_ERROR_OUT_OF_RANGE;
    uint32_t w = s->width ? s->width : f->desc.width;
    uint32_t h = s->height ? s->height : f->desc.height;
    if (w != f->width || h != f->height) {
        /* rescale the intrinsics with the image */
        double sx = (double)w / f->width, sy = (double)h / f->height;
        f->fx *= sx;
        f->cx *= sx;
        f->skew *= sx;
        f->fy *= sy;
        f->cy *= sy;
        f->width = w;
        f->height = h;
    }
    if (s->spp)
        f->target_spp = s->spp;
    if (s->max_bounces)
        f->max_bounces = s->max_bounces;
    uint64_t have = sp__physical_memory();
    if (have && (uint64_t)f->width * f->height * SP__FRAME_BYTES_PER_PIXEL > have)
        return SP_ERROR_OUT_OF_MEMORY; /* refused before allocating */
    return film_alloc(f);
}

void sp_frame_size(const sp_frame *f, uint32_t *w, uint32_t *h)
{
    if (w)
        *w = f ? f->width : 0;
    if (h)
        *h = f ? f->height : 0;
}

uint32_t sp_frame_samples(const sp_frame *f) { return f ? f->samples : 0; }
uint32_t sp_frame_target_samples(const sp_frame *f) { return f ? f->target_spp : 0; }

/* --- shading -------------------------------------------------------------- */

typedef struct hitinfo {
    sp__v3 p, ng, ns;       /* world; ng faces the side the ray came from? no: outward */
    sp__v3 dpdu, dpdv;
    sp__v3 p_obj, n_obj;    /* object space: position, shading normal (effects) */
    float uv[2];
    const sp__robject *obj;
    const sp__rslot *slot;
} hitinfo;

static void lookup(const sp__rslot *s, int param, const float uv[2], float out[4])
{
    sp__texture_lookup(s->texture[param], &s->params.texture[param], uv, out);
}

static void surface_at(const sp_frame *f, const sp__hit *hit, hitinfo *h)
{
    const sp__robject *o = &f->objects[hit->instance];
    sp__surface s;
    sp__mesh_surface(&o->model->mesh, hit->prim, hit->u, hit->v, &s);
    h->obj = o;
    h->slot = s.slot < o->slot_count ? &o->slots[s.slot] : &o->slots[0];
    h->p = sp__xform_point(&o->to_world, s.p);
    h->ng = sp__v3_normalize(sp__xform_normal(&o->to_object, s.ng));
    h->ns = sp__v3_normalize(sp__xform_normal(&o->to_object, s.n));
    h->dpdu = sp__xform_vector(&o->to_world, s.dpdu);
    h->dpdv = sp__xform_vector(&o->to_world, s.dpdv);
    h->uv[0] = s.uv[0];
    h->uv[1] = s.uv[1];
    h->p_obj = s.p;
    h->n_obj = s.n;
}

/* The slot's surface effects (effects.h), after the textures: they read the
 * textured material and the (normal-mapped) shading normal. */
static float apply_effects(const hitinfo *h, sp__bsdf_params *bp, sp__v3 *ns, int *mapped)
{
    const sp__robject *o = h->obj;
    const sp__mesh *m = &o->model->mesh;
    sp__effect_hit eh;
    eh.p_object = h->p_obj;
    eh.p_world = h->p;
    eh.n_object = sp__v3_normalize(h->n_obj);
    eh.ng_world = h->ng;
    eh.ns_world = *ns;
    eh.height_object = sp__effect_height(h->p_obj.z, m->bounds_min[2], m->bounds_max[2]);
    eh.height_world = sp__effect_height(h->p.z, o->world_zmin, o->world_zmax);
    eh.uv[0] = h->uv[0];
    eh.uv[1] = h->uv[1];
    eh.to_world = &o->to_world;
    eh.to_object = &o->to_object;
    return sp__effects_apply(h->slot->effects, h->slot->effect_count, &eh, bp, ns, mapped);
}

/* Material parameters at the hit, textures applied (not the effects). */
static void material_textured(const hitinfo *h, sp__bsdf_params *bp, sp__v3 *emission,
                              sp__v3 *ns, int *mapped)
{
    *mapped = 0;
    const sp__rslot *s = h->slot;
    const sp_material_params *p = &s->params;
    float t[4];
    bp->base_color = sp__v3_make(p->base_color[0], p->base_color[1], p->base_color[2]);
    if (s->texture[SP_PARAM_BASE_COLOR]) {
        lookup(s, SP_PARAM_BASE_COLOR, h->uv, t);
        bp->base_color = sp__v3_mul(bp->base_color, sp__v3_make(t[0], t[1], t[2]));
    }
    bp->metallic = p->metallic;
    bp->roughness = p->roughness;
    bp->specular = p->specular;
    bp->ior = p->ior;
    bp->transmission = p->transmission;
    float *scal[] = {&bp->metallic, &bp->roughness, &bp->specular, &bp->ior, &bp->transmission};
    int idx[] = {SP_PARAM_METALLIC, SP_PARAM_ROUGHNESS, SP_PARAM_SPECULAR, SP_PARAM_IOR,
                 SP_PARAM_TRANSMISSION};
    for (int k = 0; k < 5; k++)
        if (s->texture[idx[k]]) {
            lookup(s, idx[k], h->uv, t);
            *scal[k] = t[0];
        }
    *emission = sp__v3_scale(
        sp__v3_make(p->emission_color[0], p->emission_color[1], p->emission_color[2]),
        p->emission_strength);
    if (s->texture[SP_PARAM_EMISSION]) {
        lookup(s, SP_PARAM_EMISSION, h->uv, t);
        *emission = sp__v3_mul(*emission, sp__v3_make(t[0], t[1], t[2]));
    }
    *ns = h->ns;
    if (s->texture[SP_PARAM_NORMAL] && p->normal_strength > 0) {
        lookup(s, SP_PARAM_NORMAL, h->uv, t);
        sp__v3 tn = sp__v3_make(2 * t[0] - 1, 2 * t[1] - 1, 2 * t[2] - 1);
        sp__v3 T = sp__v3_normalize(sp__v3_sub(h->dpdu, sp__v3_scale(h->ns, sp__v3_dot(h->dpdu, h->ns))));
        sp__v3 B = sp__v3_cross(h->ns, T);
        sp__v3 nm = sp__v3_normalize(sp__v3_add(sp__v3_add(sp__v3_scale(T, tn.x), sp__v3_scale(B, tn.y)),
                                                sp__v3_scale(h->ns, tn.z)));
        *ns = sp__v3_normalize(sp__v3_lerp(h->ns, nm, fminf(p->normal_strength, 1.0f)));
        if (!(sp__v3_length(*ns) > 0.5f))
            *ns = h->ns;
        else
            *mapped = 1;
    }
}

/* Material parameters at the hit: textures, then the slot's effects. */
static void material_at(const hitinfo *h, sp__bsdf_params *bp, sp__v3 *emission, sp__v3 *ns,
                        int *mapped)
{
    material_textured(h, bp, emission, ns, mapped);
    if (h->slot->effect_count)
        apply_effects(h, bp, ns, mapped);
}

/* --- shader-graph materials --------------------------------------------- */

/* The ray that found a point, for the Light Path node. */
typedef struct pathinfo {
    unsigned flags;          /* SP__PATH_* */
    float length;
    int depth, diffuse, glossy, transmission;
} pathinfo;

/* Effects on a graph material: each Principled closure takes them as a
 * parameter material does; any other closure c is covered by the effect's
 * deposit: c's weight times (1 - coverage), plus a Principled closure with
 * the effect applied to c's colour and roughness, weighted by the coverage. */
static void graph_effects(const hitinfo *h, sp__svm_result *r, int backfacing)
{
    int n = r->closure_count;
    for (int i = 0; i < n; i++) {
        sp__closure_desc *d = &r->closures[i];
        sp__v3 nsd = backfacing ? sp__v3_neg(d->N) : d->N;
        if (d->type == SP__CL_PRINCIPLED) {
            apply_effects(h, &d->p, &nsd, &d->mapped);
            d->N = backfacing ? sp__v3_neg(nsd) : nsd;
            continue;
        }
        if (d->type == SP__CL_TRANSPARENT)
            continue;
        float w = sp__v3_max_component(d->weight);
        if (!(w > 0))
            continue;
        sp__bsdf_params bp;
        bp.base_color = sp__v3_scale(d->weight, 1.0f / w);
        bp.metallic = d->type == SP__CL_GLOSSY ? 1.0f : 0.0f;
        bp.roughness = d->p.roughness;
        bp.specular = 0.5f;
        bp.ior = d->p.ior;
        bp.transmission = d->type == SP__CL_GLASS || d->type == SP__CL_REFRACTION ? 1.0f : 0.0f;
        int mapped = d->mapped;
        float c = apply_effects(h, &bp, &nsd, &mapped);
        if (!(c > 0) || r->closure_count == SP__SVM_MAX_CLOSURES)
            continue;
        sp__closure_desc *e = &r->closures[r->closure_count++];
        *e = *d;
        e->type = SP__CL_PRINCIPLED;
        e->p = bp;
        e->N = backfacing ? sp__v3_neg(nsd) : nsd;
        e->mapped = mapped;
        e->weight = sp__v3_make(w * c, w * c, w * c);
        d->weight = sp__v3_scale(d->weight, 1.0f - c);
    }
}

/* Evaluate a graph slot at h seen from wo.  Returns 0 when the result is
 * one Principled closure of weight 1 (then bp, ns, mapped are set and the
 * plain Principled path renders it, exactly as a parameter material), 1
 * when it is a mixture (mix set; ns the outward shading normal).  Always
 * sets emission and *holdout. */
static int graph_material(const sp_frame *f, const hitinfo *h, sp__v3 wo, const pathinfo *pi,
                          sp__bsdf_params *bp, sp__v3 *emission, sp__v3 *ns, int *mapped,
                          sp__mix *mix, float *holdout)
{
    const sp__rslot *s = h->slot;
    const sp__robject *o = h->obj;
    const sp__mesh *mesh = &o->model->mesh;
    sp__svm_ctx c;
    int back = sp__v3_dot(h->ng, wo) < 0;
    c.P = h->p;
    c.N = back ? sp__v3_neg(h->ns) : h->ns;
    c.Ng = back ? sp__v3_neg(h->ng) : h->ng;
    c.I = wo;
    c.backfacing = back;
    c.dpdu = h->dpdu;
    c.dpdv = h->dpdv;
    c.uv[0] = h->uv[0];
    c.uv[1] = h->uv[1];
    c.to_world = &o->to_world;
    c.to_object = &o->to_object;
    c.bbox_min = sp__v3_make(mesh->bounds_min[0], mesh->bounds_min[1], mesh->bounds_min[2]);
    c.bbox_max = sp__v3_make(mesh->bounds_max[0], mesh->bounds_max[1], mesh->bounds_max[2]);
    c.object_location = sp__v3_make(o->to_world.m[3], o->to_world.m[7], o->to_world.m[11]);
    c.object_random = o->random;
    c.object_index = 0;
    c.material_index = 0;
    c.world_to_camera = &f->world_to_cam;
    c.fx = f->fx;
    c.fy = f->fy;
    c.cx = f->cx;
    c.cy = f->cy;
    c.width = f->width;
    c.height = f->height;
    c.path = pi->flags;
    c.ray_length = pi->length;
    c.ray_depth = pi->depth;
    c.diffuse_depth = pi->diffuse;
    c.glossy_depth = pi->glossy;
    c.transmission_depth = pi->transmission;
    c.transparent_depth = 0;
    c.bump_step = 1e-3f * sp__fmaxf(1.0f, sp__fmaxf(fabsf(h->p.x), sp__fmaxf(fabsf(h->p.y), fabsf(h->p.z))));
    c.constants = s->consts;
    c.images = s->images;
    sp__svm_result r;
    sp__svm_eval(s->prog, &c, &r);
    *emission = r.emission;
    *holdout = r.holdout;
    if (s->effect_count)
        graph_effects(h, &r, back);
    const sp__closure_desc *d0 = &r.closures[0];
    if (r.closure_count == 1 && d0->type == SP__CL_PRINCIPLED && d0->weight.x == 1.0f &&
        d0->weight.y == 1.0f && d0->weight.z == 1.0f) {
        *bp = d0->p;
        *ns = back ? sp__v3_neg(d0->N) : d0->N;
        *mapped = d0->mapped;
        return 0;
    }
    *ns = back ? sp__v3_neg(r.normal) : r.normal;
    *mapped = 0;
    sp__mix_build(mix, r.closures, r.closure_count, h->ng, wo);
    return 1;
}

/* The surface's scattering: the plain Principled BSDF (b) or a graph's
 * mixture (mix).  Evaluation as sp__bsdf_eval: f without the cosine of
 * the shading frame (sf) whose local directions are passed too. */
typedef struct surf {
    const sp__bsdf *b;
    const sp__mix *mix;
} surf;

static inline sp__v3 surf_eval(const surf *s, sp__v3 wo_l, sp__v3 wi_l, sp__v3 wo_w, sp__v3 wi_w,
                               float *pdf)
{
    if (!s->mix)
        return sp__bsdf_eval(s->b, wo_l, wi_l, pdf);
    float c = fabsf(wi_l.z);
    if (!(c >= 1e-7f)) {
        *pdf = 0;
        return sp__v3_make(0, 0, 0);
    }
    return sp__v3_scale(sp__mix_eval(s->mix, wo_w, wi_w, pdf), 1.0f / c);
}

/* Alpha cut-out at 0.5: a surface point with alpha below it is not there. */
static int alpha_test(void *user, uint32_t instance, uint32_t prim, float u, float v)
{
    const sp_frame *f = user;
    const sp__robject *o = &f->objects[instance];
    uint32_t k = o->model->mesh.slots[prim];
    const sp__rslot *slot = k < o->slot_count ? &o->slots[k] : &o->slots[0];
    if (!slot->has_alpha)
        return 1;
    float a = slot->params.alpha;
    if (slot->texture[SP_PARAM_ALPHA]) { /* the texture replaces the constant */
        sp__surface s;
        sp__mesh_surface(&o->model->mesh, prim, u, v, &s);
        float t[4];
        sp__texture_lookup(slot->texture[SP_PARAM_ALPHA], &slot->params.texture[SP_PARAM_ALPHA],
                           s.uv, t);
        a = t[0];
    }
    return a >= 0.5f;
}

static float power_heuristic(float a, float b)
{
    float a2 = a * a, b2 = b * b;
    return a2 + b2 > 0 ? a2 / (a2 + b2) : 0;
}

static int finite3(sp__v3 v)
{
    return isfinite(v.x) && isfinite(v.y) && isfinite(v.z);
}

static sp__v3 offset_point(sp__v3 p, sp__v3 ng, sp__v3 dir)
{
    float s = sp__v3_dot(ng, dir) >= 0 ? 1.0f : -1.0f;
    float scale = RAY_EPS * sp__fmaxf(1.0f, sp__fmaxf(fabsf(p.x), sp__fmaxf(fabsf(p.y), fabsf(p.z))));
    return sp__v3_add(p, sp__v3_scale(ng, s * scale));
}

/* Radiance of directions that escape: the environment, plus the sun discs
 * for rays that are not camera rays (a sun is not seen directly). */
static sp__v3 escaped(const sp_frame *f, sp__v3 dir, int camera_ray, float bsdf_pdf, int specular)
{
    sp__v3 L = sp__v3_make(0, 0, 0);
    if (f->env) {
        int mis = !camera_ray && !specular;
        float lp;
        sp__v3 e = sp__envmap_eval_pdf(f->env->envmap, dir, &f->env_rot, f->env_intensity,
                                       mis ? &lp : NULL);
        if (mis)
            e = sp__v3_scale(e, power_heuristic(bsdf_pdf, lp));
        L = sp__v3_add(L, e);
    }
    if (!camera_ray)
        for (size_t i = 0; i < f->light_count; i++) {
            const sp__rlight *l = &f->lights[i];
            if (l->type != SP__DESC_SUN || sp__v3_dot(dir, l->direction) < l->cos_half_angle)
                continue;
            float lp = 1.0f / l->solid_angle;
            float w = specular ? 1.0f : power_heuristic(bsdf_pdf, lp);
            L = sp__v3_add(L, sp__v3_scale(l->color, l->strength / l->solid_angle * w));
        }
    return L;
}

/* A direction in the cone around axis with cos(half angle) = cmax. */
static sp__v3 sample_cone(sp__v3 axis, float cmax, float u1, float u2)
{
    float c = 1.0f - u1 * (1.0f - cmax);
    float s = sqrtf(sp__fmaxf(0.0f, 1.0f - c * c));
    float phi = 2.0f * SP__PI * u2;
    sp__frame fr = sp__frame_from_normal(axis);
    return sp__frame_to_world(&fr, sp__v3_make(cosf(phi) * s, sinf(phi) * s, c));
}

/* Next-event estimation from one surface point: every light once, and the
 * environment by importance sampling, with MIS against the BSDF. */
/* A direction is reflected or transmitted by the geometric surface, as in
 * Cycles (which picks reflection or transmission by the side of the true
 * normal): with a shading (interpolated or normal-mapped) normal the two
 * can disagree, and such directions carry no light: no light leaks through
 * the surface from below. */
static int same_side(const hitinfo *h, sp__v3 dir, sp__v3 wi_local, sp__v3 wo_world,
                     sp__v3 wo_local)
{
    float geo = sp__v3_dot(dir, h->ng) * sp__v3_dot(wo_world, h->ng);
    float shading = wi_local.z * wo_local.z;
    return (geo > 0) == (shading > 0);
}

/* The solid-angle density with which emitter_light samples the point of
 * hit (a hit of an emitting triangle at distance hit->t along the unit dir,
 * geometric normal ng), for the MIS weight of a BSDF ray that found it. */
static float emitter_pdf(const sp_frame *f, const sp__hit *hit, sp__v3 ng, sp__v3 dir)
{
    size_t base = f->emit_base[hit->instance];
    if (base == SIZE_MAX)
        return 0;
    size_t e = base + hit->prim;
    float prob = sp__distribution1d_bin_probability(&f->emit_dist, (int)e);
    float cl = fabsf(sp__v3_dot(ng, dir));
    if (!(prob > 0) || !(f->emit_area[e] > 0))
        return 0;
    return prob / f->emit_area[e] * hit->t * hit->t / cl; /* cl = 0: infinite, weight 0 */
}

/* One light sample of the emitting triangles: a triangle by its weight
 * (u[0]), a uniform point on it (u[1], u[2]), its emission (both sides, as
 * where a path hits it) towards the shading point, MIS against the BSDF. */
static sp__v3 emitter_light(const sp_frame *f, const hitinfo *h, const surf *b,
                            const sp__frame *sf, sp__v3 wo_local, sp__v3 wo_world,
                            const float u[3])
{
    sp__v3 zero = sp__v3_make(0, 0, 0);
    float prob;
    int e = sp__distribution1d_sample_discrete(&f->emit_dist, u[0], &prob);
    if (!(prob > 0) || !(f->emit_area[e] > 0))
        return zero;
    sp__hit lh;
    lh.instance = f->emit_object[e];
    lh.prim = (uint32_t)((size_t)e - f->emit_base[lh.instance]);
    float r = sqrtf(u[1]);
    lh.u = r * (1.0f - u[2]);
    lh.v = r * u[2];
    lh.t = 0;
    if (!alpha_test((void *)f, lh.instance, lh.prim, lh.u, lh.v))
        return zero; /* a hole: no surface there */
    hitinfo l;
    surface_at(f, &lh, &l);
    sp__bsdf_params lbp;
    sp__v3 Le, lns;
    int lmapped;
    if (l.slot->prog) { /* a graph: its emission towards the shading point */
        static const pathinfo lp = {0, 0, 0, 0, 0, 0};
        sp__mix lmix;
        float lhold;
        sp__v3 to = sp__v3_normalize(sp__v3_sub(h->p, l.p));
        graph_material(f, &l, to, &lp, &lbp, &Le, &lns, &lmapped, &lmix, &lhold);
    } else {
        material_at(&l, &lbp, &Le, &lns, &lmapped);
    }
    if (!(sp__v3_max_component(Le) > 0))
        return zero;
    sp__v3 d = sp__v3_sub(l.p, h->p);
    float d2 = sp__v3_dot(d, d);
    if (!(d2 > 0))
        return zero;
    float dist = sqrtf(d2);
    sp__v3 dir = sp__v3_scale(d, 1.0f / dist);
    float cl = fabsf(sp__v3_dot(l.ng, dir));
    if (!(cl > 0))
        return zero;
    float pdf = prob / f->emit_area[e] * d2 / cl;
    sp__v3 wi = sp__frame_to_local(sf, dir);
    if (!isfinite(pdf) || !same_side(h, dir, wi, wo_world, wo_local))
        return zero;
    float bpdf;
    sp__v3 fv = surf_eval(b, wo_local, wi, wo_world, dir, &bpdf);
    if (!(sp__v3_max_component(fv) > 0))
        return zero;
    /* the shadow ray from the offset origin to the light point itself, so
     * that it stops short of the emitter by its own margin */
    sp__v3 o = offset_point(h->p, h->ng, dir);
    sp__v3 od = sp__v3_sub(l.p, o);
    float odist = sp__v3_length(od);
    if (!(odist > 0) ||
        sp__tlas_occluded(f->tlas, o, sp__v3_scale(od, 1.0f / odist), 0, odist * (1.0f - 1e-4f)))
        return zero;
    float w = power_heuristic(pdf, bpdf);
    return sp__v3_scale(sp__v3_mul(fv, Le), fabsf(wi.z) * w / pdf);
}

static sp__v3 direct_light(const sp_frame *f, const hitinfo *h, const surf *b,
                           const sp__frame *sf, sp__v3 wo_local, sp__v3 wo_world,
                           const float *u, int *ucount)
{
    sp__v3 L = sp__v3_make(0, 0, 0);
    int k = 0;
    if (f->env) {
        sp__v3 dir;
        float pdf;
        sp__v3 e = sp__envmap_sample_rotated(f->env->envmap, u[k], u[k + 1], &f->env_rot,
                                             f->env_intensity, &dir, &pdf);
        k += 2;
        if (pdf > 0 && sp__v3_max_component(e) > 0 &&
            same_side(h, dir, sp__frame_to_local(sf, dir), wo_world, wo_local)) {
            sp__v3 wi = sp__frame_to_local(sf, dir);
            float bpdf;
            sp__v3 fv = surf_eval(b, wo_local, wi, wo_world, dir, &bpdf);
            if (sp__v3_max_component(fv) > 0 &&
                !sp__tlas_occluded(f->tlas, offset_point(h->p, h->ng, dir), dir, 0, INFINITY)) {
                float w = power_heuristic(pdf, bpdf);
                L = sp__v3_add(L, sp__v3_scale(sp__v3_mul(fv, e), fabsf(wi.z) * w / pdf));
            }
        }
    }
    for (size_t i = 0; i < f->light_count; i++) {
        const sp__rlight *l = &f->lights[i];
        float u1 = u[k], u2 = u[k + 1];
        k += 2;
        sp__v3 dir, Li;
        float dist, pdf = 0;
        int delta = 0;
        if (l->type == SP__DESC_SUN) {
            if (l->strength <= 0)
                continue;
            dir = sample_cone(l->direction, l->cos_half_angle, u1, u2);
            pdf = 1.0f / l->solid_angle;
            Li = sp__v3_scale(l->color, l->strength / l->solid_angle);
            dist = INFINITY;
        } else if (l->type == SP__DESC_POINT) {
            sp__v3 d = sp__v3_sub(l->position, h->p);
            float d2 = sp__v3_dot(d, d);
            if (!(d2 > 0) || l->intensity <= 0)
                continue;
            dist = sqrtf(d2);
            dir = sp__v3_scale(d, 1.0f / dist);
            Li = sp__v3_scale(l->color, l->intensity / d2);
            delta = 1;
        } else {
            if (l->radiance <= 0)
                continue;
            sp__v3 q = sp__v3_add(l->position,
                                  sp__v3_add(sp__v3_scale(l->frame.t, (2 * u1 - 1) * l->half_size),
                                             sp__v3_scale(l->frame.b, (2 * u2 - 1) * l->half_size)));
            sp__v3 d = sp__v3_sub(q, h->p);
            float d2 = sp__v3_dot(d, d);
            if (!(d2 > 0))
                continue;
            dist = sqrtf(d2);
            dir = sp__v3_scale(d, 1.0f / dist);
            float cl = -sp__v3_dot(dir, l->direction);
            if (cl <= 0)
                continue;
            float area = 4 * l->half_size * l->half_size;
            /* solid-angle pdf of uniform area sampling; no MIS: BSDF rays
             * do not hit lights */
            pdf = d2 / (cl * area);
            Li = sp__v3_scale(l->color, l->radiance);
            delta = 1; /* weight 1 */
        }
        sp__v3 wi = sp__frame_to_local(sf, dir);
        if (!same_side(h, dir, wi, wo_world, wo_local))
            continue;
        float bpdf;
        sp__v3 fv = surf_eval(b, wo_local, wi, wo_world, dir, &bpdf);
        if (!(sp__v3_max_component(fv) > 0))
            continue;
        float tmax = isfinite(dist) ? dist * (1.0f - 1e-4f) : INFINITY;
        if (sp__tlas_occluded(f->tlas, offset_point(h->p, h->ng, dir), dir, 0, tmax))
            continue;
        float w = delta ? 1.0f : power_heuristic(pdf, bpdf);
        float scale = fabsf(wi.z) * w / (l->type == SP__DESC_POINT ? 1.0f : pdf);
        L = sp__v3_add(L, sp__v3_scale(sp__v3_mul(fv, Li), scale));
    }
    if (f->emit_count) {
        L = sp__v3_add(L, emitter_light(f, h, b, sf, wo_local, wo_world, u + k));
        k += 3;
    }
    *ucount = k;
    return L;
}

/* Dimensions per bounce: 2 BSDF + 1 lobe + 1 roulette, then 2 per light. */
static float sample_dim(const sp_frame *f, sp__pixel_seeds *seeds, uint32_t index, uint32_t dim,
                        float cache[4], uint32_t *cached_group)
{
    uint32_t g = dim / 4;
    if (g != *cached_group) {
        sp__pixel_sample4_seeded(&f->sampler, seeds, index, g, cache);
        *cached_group = g;
    }
    return cache[dim % 4];
}

static void camera_ray(const sp_frame *f, double px, double py, sp__v3 *org, sp__v3 *dir)
{
    double yc = (py - f->cy) / f->fy;
    double xc = (px - f->cx - f->skew * yc) / f->fx;
    sp__v3 d = sp__v3_normalize(sp__v3_make((float)xc, (float)-yc, -1.0f));
    *dir = sp__v3_normalize(sp__xform_vector(&f->cam_to_world, d));
    *org = sp__v3_make(f->cam_to_world.m[3], f->cam_to_world.m[7], f->cam_to_world.m[11]);
}

/* One path: returns radiance; *alpha: the camera ray's coverage (0 missed,
 * 1 hit, 1 - holdout for a holdout); *item: 0 when it missed, else the
 * crypto_item of the slot it hit first. */
static sp__v3 trace_path(const sp_frame *f, sp__pixel_seeds *seeds, uint32_t index, sp__v3 org,
                         sp__v3 dir, float *alpha, uint32_t *item)
{
    sp__v3 L = sp__v3_make(0, 0, 0), beta = sp__v3_make(1, 1, 1);
    float last_pdf = 0;
    int specular = 0;
    uint32_t dim = 2, group = UINT32_MAX;
    float cache[4];
    size_t nlights = f->light_count + (f->env ? 1 : 0);
    pathinfo pi = {SP__PATH_CAMERA, 0, 0, 0, 0, 0};
    *alpha = 0;
    *item = 0;
    for (uint32_t bounce = 0;; bounce++) {
        sp__hit hit;
        if (!sp__tlas_intersect(f->tlas, org, dir, 0, INFINITY, &hit)) {
            L = sp__v3_add(L, sp__v3_mul(beta, escaped(f, dir, bounce == 0, last_pdf, specular)));
            break;
        }
        hitinfo h;
        surface_at(f, &hit, &h);
        if (bounce == 0) {
            *alpha = 1;
            *item = h.slot->crypto_item;
        }
        sp__bsdf_params bp;
        sp__v3 emission, ns;
        int mapped;
        sp__v3 wo = sp__v3_neg(dir);
        int use_mix = 0;
        sp__mix mix;
        if (h.slot->prog) {
            float holdout;
            pi.length = hit.t;
            pi.depth = (int)bounce;
            use_mix = graph_material(f, &h, wo, &pi, &bp, &emission, &ns, &mapped, &mix, &holdout);
            if (bounce == 0 && holdout > 0) /* a holdout: transparent in alpha, black */
                *alpha = sp__fmaxf(0.0f, 1.0f - holdout);
        } else {
            material_at(&h, &bp, &emission, &ns, &mapped);
        }
        /* emission counts where hit, on both sides as Cycles does; after a
         * non-specular bounce with the MIS weight against its light
         * sampling (direct_light) */
        if (sp__v3_max_component(emission) > 0) {
            if (bounce > 0 && !specular && f->emit_count)
                emission = sp__v3_scale(
                    emission, power_heuristic(last_pdf, emitter_pdf(f, &hit, h.ng, dir)));
            L = sp__v3_add(L, sp__v3_mul(beta, emission));
        }
        if (bounce >= f->max_bounces)
            break;
        /* shading normal on the side of the geometric normal */
        if (sp__v3_dot(ns, h.ng) < 0)
            ns = sp__v3_neg(ns);
        sp__frame sf = sp__frame_from_normal(ns);
        sp__v3 wo_local = sp__frame_to_local(&sf, wo);
        sp__bsdf b;
        if (!use_mix) {
            sp__bsdf_init(&b, &bp);
            if (mapped) /* Cycles' bump shadowing of the diffuse lobe */
                sp__bsdf_set_geometric_normal(&b, sp__frame_to_local(&sf, h.ng));
        }
        surf sb = {&b, use_mix ? &mix : NULL};
        /* the dimensions of a bounce, in order: the BSDF sample (3), the
         * roulette (1), then two per light (the environment first) */
        float u[3] = {sample_dim(f, seeds, index, dim, cache, &group),
                      sample_dim(f, seeds, index, dim + 1, cache, &group),
                      sample_dim(f, seeds, index, dim + 2, cache, &group)};
        float rr = sample_dim(f, seeds, index, dim + 3, cache, &group);
        dim += 4;
        /* light sampling: 2 per light, then 3 for the emitting triangles */
        float lu[2 * 64 + 3];
        size_t nl = nlights < 64 ? nlights : 64;
        size_t nu = 2 * nl + (f->emit_count ? 3 : 0);
        for (size_t i = 0; i < nu; i++)
            lu[i] = sample_dim(f, seeds, index, dim + (uint32_t)i, cache, &group);
        dim += (uint32_t)nu;
        int used;
        sp__v3 Ld = direct_light(f, &h, &sb, &sf, wo_local, wo, lu, &used);
        if (finite3(Ld))
            L = sp__v3_add(L, sp__v3_mul(beta, Ld));
        /* continue the path */
        sp__v3 wi;
        float pdf;
        unsigned flags;
        sp__v3 w, next;
        if (!use_mix) {
            w = sp__bsdf_sample(&b, wo_local, u, &wi, &pdf, &flags);
            if (!(sp__v3_max_component(w) > 0) || !finite3(w))
                break;
            next = sp__v3_normalize(sp__frame_to_world(&sf, wi));
        } else {
            w = sp__mix_sample(&mix, wo, u, &next, &pdf, &flags);
            if (!(sp__v3_max_component(w) > 0) || !finite3(w))
                break;
        }
        /* what the next hit's Light Path node sees */
        pi.flags = (flags & SP__BSDF_TRANSMIT) ? SP__PATH_TRANSMIT : SP__PATH_REFLECT;
        if (flags & SP__BSDF_DIFFUSE) {
            pi.flags |= SP__PATH_DIFFUSE;
            pi.diffuse++;
        } else {
            pi.flags |= SP__PATH_GLOSSY | ((flags & SP__BSDF_SPECULAR) ? SP__PATH_SINGULAR : 0u);
            pi.glossy++;
        }
        if (flags & SP__BSDF_TRANSMIT)
            pi.transmission++;
        beta = sp__v3_mul(beta, w);
        specular = (flags & SP__BSDF_SPECULAR) != 0;
        last_pdf = pdf;
        dir = next;
        org = offset_point(h.p, h.ng, dir);
        if (bounce >= 3) {
            float q = sp__fminf(0.95f, sp__v3_max_component(beta));
            if (rr >= q)
                break;
            beta = sp__v3_scale(beta, 1.0f / q);
        }
    }
    return L;
}

/* The ground-truth passes, from the ray through the pixel centre. */
static void pixel_aovs(sp_frame *f, uint32_t x, uint32_t y)
{
    size_t i = (size_t)y * f->width + x;
    sp__v3 org, dir;
    camera_ray(f, x + 0.5, y + 0.5, &org, &dir);
    sp__hit hit;
    f->depth[i] = INFINITY;
    if (!sp__tlas_intersect(f->tlas, org, dir, 0, INFINITY, &hit))
        return;
    hitinfo h;
    surface_at(f, &hit, &h);
    sp__bsdf_params bp;
    sp__v3 emission, ns;
    int mapped, use_mix = 0;
    sp__mix mix;
    if (h.slot->prog) {
        static const pathinfo pi = {SP__PATH_CAMERA, 0, 0, 0, 0, 0};
        pathinfo p = pi;
        float holdout;
        p.length = hit.t;
        use_mix = graph_material(f, &h, sp__v3_neg(dir), &p, &bp, &emission, &ns, &mapped, &mix,
                                 &holdout);
    } else {
        material_at(&h, &bp, &emission, &ns, &mapped);
    }
    sp__v3 view = sp__v3_make(-f->cam_to_world.m[2], -f->cam_to_world.m[6], -f->cam_to_world.m[10]);
    f->depth[i] = hit.t * sp__v3_dot(dir, sp__v3_normalize(view));
    f->normal[3 * i] = ns.x;
    f->normal[3 * i + 1] = ns.y;
    f->normal[3 * i + 2] = ns.z;
    sp__v3 a;
    if (use_mix) {
        a = sp__mix_albedo(&mix, sp__v3_neg(dir));
    } else {
        sp__bsdf b;
        sp__bsdf_init(&b, &bp);
        sp__v3 n = sp__v3_dot(ns, h.ng) < 0 ? sp__v3_neg(ns) : ns;
        sp__frame sf = sp__frame_from_normal(n);
        a = sp__bsdf_albedo(&b, sp__frame_to_local(&sf, sp__v3_neg(dir)));
    }
    f->albedo[3 * i] = a.x;
    f->albedo[3 * i + 1] = a.y;
    f->albedo[3 * i + 2] = a.z;
    f->instance[i] = (float)h.obj->instance;
    f->class_id[i] = (float)h.obj->class_id;
    f->material[i] = (float)h.slot->material_id;
}

float sp__frame_effect_coverage(const sp_frame *f, double px, double py)
{
    sp__v3 org, dir;
    camera_ray(f, px, py, &org, &dir);
    sp__hit hit;
    if (!sp__tlas_intersect(f->tlas, org, dir, 0, INFINITY, &hit))
        return 0.0f;
    hitinfo h;
    surface_at(f, &hit, &h);
    if (!h.slot->effect_count)
        return 0.0f;
    sp__bsdf_params bp;
    sp__v3 emission, ns;
    int mapped;
    if (h.slot->prog) { /* a graph: the coverage over its first closure */
        static const pathinfo pi = {SP__PATH_CAMERA, 0, 0, 0, 0, 0};
        sp__mix mix;
        float holdout;
        sp__rslot tmp = *h.slot;
        tmp.effect_count = 0; /* evaluate without effects, then measure them */
        hitinfo h2 = h;
        h2.slot = &tmp;
        if (graph_material(f, &h2, sp__v3_neg(dir), &pi, &bp, &emission, &ns, &mapped, &mix,
                           &holdout)) {
            bp.base_color = mix.count ? mix.c[0].weight : sp__v3_make(0, 0, 0);
            bp.metallic = 0;
            bp.roughness = 0.5f;
            bp.specular = 0.5f;
            bp.ior = 1.45f;
            bp.transmission = 0;
        }
    } else {
        material_textured(&h, &bp, &emission, &ns, &mapped);
    }
    return apply_effects(&h, &bp, &ns, &mapped);
}

/* One more sample of `item` in a pixel's Cryptomatte entries. */
static void crypto_count(sp__crypto_entry *e, uint32_t item)
{
    for (int k = 0; k < SP__CRYPTO_ENTRIES; k++) {
        if (e[k].item == item) {
            e[k].count++;
            return;
        }
        if (e[k].item == 0) {
            e[k].item = item;
            e[k].count = 1;
            return;
        }
    }
}

typedef struct work {
    sp_frame *f;
    uint32_t first, count;       /* sample indices of this pass */
    atomic_uint next_row;
} work;

static void *worker(void *arg)
{
    work *w = arg;
    sp_frame *f = w->f;
    sp__pixel_seeds seeds; /* the current pixel's, across its samples */
    for (;;) {
        /* sp_frame_cancel(): stop claiming rows; the claimed ones finish, so
         * the rows done are always a prefix of the pass */
        if (atomic_load_explicit(&f->cancel, memory_order_relaxed))
            break;
        unsigned y = atomic_fetch_add(&w->next_row, 1);
        if (y >= f->height)
            break;
        for (uint32_t x = 0; x < f->width; x++) {
            uint32_t pixel = y * f->width + x;
            sp__pixel_seeds_reset(&seeds, pixel);
            if (!f->aovs_done)
                pixel_aovs(f, x, y);
            double *acc = &f->sum[4 * (size_t)pixel];
            for (uint32_t s = w->first; s < w->first + w->count; s++) {
                float j[4];
                sp__pixel_sample4_seeded(&f->sampler, &seeds, s, 0, j);
                sp__v3 org, dir;
                camera_ray(f, x + j[0], y + j[1], &org, &dir);
                float covered;
                uint32_t item;
                sp__v3 L = trace_path(f, &seeds, s, org, dir, &covered, &item);
                if (!finite3(L))
                    L = sp__v3_make(0, 0, 0);
                acc[0] += L.x;
                acc[1] += L.y;
                acc[2] += L.z;
                acc[3] += covered;
                if (item)
                    crypto_count(&f->crypto[(size_t)pixel * SP__CRYPTO_ENTRIES], item);
            }
        }
    }
    return NULL;
}

/* Samples first .. first + count - 1 for rows first_row .. height - 1.
 * Returns the end of the rows done: height, or less when cancelled. */
static uint32_t run_pass(sp_frame *f, uint32_t first, uint32_t count, uint32_t first_row)
{
    work w;
    w.f = f;
    w.first = first;
    w.count = count;
    atomic_init(&w.next_row, first_row);
    uint32_t nt = f->renderer->threads;
    if (nt > f->height)
        nt = f->height ? f->height : 1;
    pthread_t *th = nt > 1 ? calloc(nt - 1, sizeof *th) : NULL;
    uint32_t started = 0;
    for (uint32_t t = 0; th && t + 1 < nt; t++)
        if (pthread_create(&th[t], NULL, worker, &w) == 0)
            started++;
        else
            break;
    worker(&w);
    for (uint32_t t = 0; t < started; t++)
        pthread_join(th[t], NULL);
    free(th);
    unsigned end = atomic_load(&w.next_row);
    if (end >= f->height) {
        f->aovs_done = 1;
        return f->height;
    }
    return end;
}

/* Run a pass; a cancelled one is kept pending (rows done: a prefix) and
 * completed first by the next sp_frame_render().  Returns 0 when cancelled. */
static int pass(sp_frame *f, uint32_t count, uint32_t first_row)
{
    uint32_t end = run_pass(f, f->samples, count, first_row);
    if (end < f->height) {
        /* the request stopped this pass: it is used up (one that comes after
         * every row was taken stays set and stops the next pass) */
        atomic_store(&f->cancel, 0);
        f->pending = 1;
        f->pending_rows = end;
        f->pending_count = count;
        return 0;
    }
    f->pending = 0;
    f->pending_rows = 0;
    f->pending_count = 0;
    f->samples += count;
    return 1;
}

static void normalize(sp_frame *f)
{
    /* rows of a pending pass hold its samples too */
    size_t row = 4 * (size_t)f->width;
    for (uint32_t y = 0; y < f->height; y++) {
        uint32_t n = f->samples + (f->pending && y < f->pending_rows ? f->pending_count : 0);
        double inv = n ? 1.0 / n : 0;
        for (size_t i = row * y; i < row * (y + 1); i++)
            f->beauty[i] = (float)(f->sum[i] * inv);
    }
}

void sp_frame_cancel(sp_frame *f)
{
    if (f)
        atomic_store(&f->cancel, 1);
}

sp_status sp_frame_render(sp_frame *f, uint32_t samples, sp_progress_fn progress, void *user)
{
    if (!f)
        return SP_ERROR_INVALID_ARGUMENT;
    /* the cut-out filter costs every hit: only where some slot has alpha */
    int any_alpha = 0;
    for (size_t i = 0; i < f->object_count; i++)
        for (size_t k = 0; k < f->objects[i].slot_count; k++)
            any_alpha |= f->objects[i].slots[k].has_alpha;
    sp__tlas_set_alpha(f->tlas, any_alpha ? alpha_test : NULL, any_alpha ? f : NULL);
    sp_status st = SP_OK;
    /* first the rest of a pass that sp_frame_cancel() interrupted */
    if (f->pending && !pass(f, f->pending_count, f->pending_rows))
        st = SP_ERROR_CANCELLED;
    if (samples == 0)
        samples = f->target_spp > f->samples ? f->target_spp - f->samples : 0;
    if (st == SP_OK && samples == 0 && f->aovs_done) {
        normalize(f);
        return sp__frame_post(f);
    }
    /* passes of a few samples (at most 16, so that a row of a pass, the
     * unit of sp_frame_cancel(), stays short), so progress and cancellation
     * come often */
    uint32_t done = 0;
    uint32_t chunk = samples / 8 ? samples / 8 : 1;
    if (chunk > 16)
        chunk = 16;
    if (st == SP_OK && samples == 0 && !pass(f, 0, 0))
        st = SP_ERROR_CANCELLED;
    while (st == SP_OK && done < samples) {
        uint32_t n = samples - done < chunk ? samples - done : chunk;
        if (!pass(f, n, 0)) {
            st = SP_ERROR_CANCELLED;
            break;
        }
        done += n;
        if (progress && progress(user, (double)done / samples) && done < samples) {
            st = SP_ERROR_CANCELLED;
            break;
        }
    }
    normalize(f);
    if (st == SP_OK)
        st = sp__frame_post(f);
    return st;
}

sp_status sp_frame_pass(const sp_frame *f, sp_pass pass, const float **pixels, int *channels)
{
    if (!f || !pixels)
        return SP_ERROR_INVALID_ARGUMENT;
    static const int ch[SP_PASS_COUNT] = {4, 1, 3, 3, 1, 1, 1};
    const float *p[SP_PASS_COUNT] = {f->beauty, f->depth, f->normal, f->albedo,
                                     f->instance, f->class_id, f->material};
    if ((int)pass < 0 || pass >= SP_PASS_COUNT)
        return SP_ERROR_INVALID_ARGUMENT;
    *pixels = p[pass];
    if (channels)
        *channels = ch[pass];
    return SP_OK;
}

sp_status sp_frame_write(const sp_frame *f, const char *out_dir, sp_diagnostics *diag)
{
    if (!f || !out_dir || !diag)
        return SP_ERROR_INVALID_ARGUMENT;
    return sp__frame_write_outputs(f, out_dir, diag);
}
