/*
 * frame_resources.c - a frame's resources through the renderer's cache:
 * models (meshes and primitives with their BVHs), textures and environment
 * maps, loaded once and pinned while a frame uses them; file paths from the
 * scene stay inside the database folder.
 */

#include <inttypes.h>
#include <stdlib.h>

#include "render/render_internal.h"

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

void *sp__frame_keep(sp_frame *f, const char *key, void *value, sp_status *st)
{
    return keep(f, key, value, st);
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
 * least 32 bytes per triangle; the UV tangents and the topology come later,
 * only for materials that read them).  0 when the header is bad (the loader
 * then says what is wrong). */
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

/* What a model holds: its mesh's arrays (with the tangents and, once
 * computed, the topology: sp__mesh counts them in bytes), its BVH and
 * itself. */
static size_t model_bytes(const sp__model_res *m)
{
    return m->mesh.bytes + sp__blas_bytes(m->blas) + sizeof *m;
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
    /* the UV map's tangents are computed when a material needs them
     * (sp__frame_model_tangents), as the topology is */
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
    if ((*st = sp__cache_put(f->renderer->cache, key, m, model_bytes(m), bytes_read,
                             free_model)) != SP_OK)
        return NULL;
    return keep(f, key, m, st);
}

static char *model_key(const sp__desc_object *o)
{
    return o->is_mesh ? sp__asprintf("model:%s", o->mesh_file)
                      : sp__asprintf("primitive:%d:%.9g", (int)o->primitive,
                                     (double)o->primitive_size);
}

const sp__model_res *sp__frame_load_model(sp_frame *f, const sp__desc_object *o,
                                          sp_diagnostics *diag, sp_status *st)
{
    char *key = model_key(o);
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

const sp__texture *sp__frame_load_texture(sp_frame *f, const sp_texture_ref *ref,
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

const sp__env_res *sp__frame_load_env(sp_frame *f, sp_diagnostics *diag, sp_status *st)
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

/* A model's cache entry counted again after its mesh grew. */
static sp_status recount_model(sp_frame *f, const sp__desc_object *o, const sp__model_res *m)
{
    char *key = model_key(o);
    if (!key)
        return SP_ERROR_OUT_OF_MEMORY;
    sp_status st = sp__cache_resize(f->renderer->cache, key, model_bytes(m));
    free(key);
    return st;
}

int sp__rslot_needs_tangents(const sp__rslot *rs)
{
    /* sp__material_textured's normal map, the graph VM's tangent readers */
    return (rs->texture[SP_PARAM_NORMAL] && rs->params.normal_strength > 0) ||
           (rs->prog && rs->prog->uses_tangent);
}

sp_status sp__frame_model_tangents(sp_frame *f, const sp__desc_object *o,
                                   const sp__model_res *m)
{
    if (m->mesh.tangents || !m->mesh.uvs || m->mesh.triangle_count == 0)
        return SP_OK;
    /* shared through the cache; frames are set up one at a time and the
     * render threads only read the model after this */
    sp_status st = sp__mesh_tangents((sp__mesh *)&m->mesh);
    return st == SP_OK ? recount_model(f, o, m) : st;
}

sp_status sp__frame_model_topology(sp_frame *f, const sp__desc_object *o,
                                   const sp__model_res *m)
{
    if (m->mesh.pointiness && m->mesh.island_random)
        return SP_OK;
    /* The model is shared through the cache, but frames are set up one at a
     * time and the render threads only read it after this. */
    sp_status st = sp__mesh_topology((sp__mesh *)&m->mesh);
    return st == SP_OK ? recount_model(f, o, m) : st;
}
