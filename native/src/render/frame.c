/*
 * frame.c - a frame: loading a scene description, building what the path
 * tracer needs (film, objects, materials and shader programs, lights,
 * BVH), its settings and accessors.
 */
#define _POSIX_C_SOURCE 200809L

#include <inttypes.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/sequence_internal.h"
#include "base/api_versions.h"
#include "render/shading.h"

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
    sp__frame_amodal_free(f);
    free(f->catcher_sum);
    free(f->shadow);
    f->crypto = NULL;
    f->catcher_sum = NULL;
    f->shadow = NULL;
    f->sum = NULL;
    f->beauty = f->depth = f->normal = f->albedo = f->instance = f->class_id = f->material = NULL;
}

/* Bytes per film pixel: the film (sum 4 doubles; beauty 4, depth, normal 3,
 * albedo 3, instance, class, material, the shadow catcher pass 3 floats;
 * Cryptomatte SP__CRYPTO_ENTRIES entries of 8 bytes), the beauty as the
 * picture sees it (4 floats, while the image processing runs) and what
 * writing the EXR adds (3 uint32 ids; the Cryptomatte channels, 3 types x 6
 * ranks x 2 floats).  A shadow catcher adds its 9 sums (9 doubles). */
#define SP__FRAME_BYTES_PER_PIXEL                                                      \
    (4 * 8 + 17 * 4 + SP__CRYPTO_ENTRIES * 8 + 4 * 4 + 3 * 4 + 3 * 6 * 2 * 4)
#define SP__FRAME_CATCHER_BYTES_PER_PIXEL (9 * 8)
/* Bytes per output pixel: the image processing's result (RGBA, depth,
 * normal, albedo, 3 ids: 14 floats), the picture's RGB floats and the
 * 16-bit ids written from it, and the source index and lens map of the
 * instance-alone labels under a geometric <post> (4 + 8). */
#define SP__FRAME_OUT_BYTES_PER_PIXEL (14 * 4 + 3 * 4 + 2 + 4 + 8)
/* What a frame with a <background> adds (sp__frame_memory_estimate). */
#define SP__FRAME_COMPOSITE_FILM_BYTES (3 * 8 + 2 * 4 * 4)
#define SP__FRAME_COMPOSITE_OUT_BYTES ((4 + 4 + 3 + 3 + 3 + 7) * 4)

uint64_t sp__frame_memory_estimate(const sp__scene_desc *d, uint32_t fw, uint32_t fh,
                                   uint32_t ow, uint32_t oh)
{
    uint64_t film = (uint64_t)fw * fh, out = (uint64_t)ow * oh;
    uint64_t need = film * SP__FRAME_BYTES_PER_PIXEL + out * SP__FRAME_OUT_BYTES_PER_PIXEL;
    if (d->ground_mode == SP__GROUND_CATCHER)
        need += film * SP__FRAME_CATCHER_BYTES_PER_PIXEL;
    /* the stage's working buffers */
    need += sp__post_scratch_bytes(&d->post, (size_t)out);
    /* the instance-alone masks under a geometric <post>: at most the film
     * per annotated object (a background's lens is one) */
    if (sp__post_is_geometric(&d->post) || (d->has_background && d->background.has_distortion))
        for (size_t i = 0; i < d->object_count; i++)
            need += d->objects[i].class_id >= 1 && d->objects[i].annotated ? film : 0;
    if (d->has_background) {
        /* a composite (composite.c): per film pixel the samples that hit no
         * object (3 doubles), the objects over the transparent film and
         * their half-float copy the lens step reads (2 x 4 floats); per
         * output pixel the photo and its depth (4 floats), the composited
         * layers (objects 4, shadow ratio 3, composite 3), the ground's
         * depth and the lens map (3), the lens step's working buffers, the
         * hook's picture, mask and output (7) */
        need += film * SP__FRAME_COMPOSITE_FILM_BYTES + out * SP__FRAME_COMPOSITE_OUT_BYTES;
        if (d->background.has_distortion) {
            sp__post_params lens;
            sp__post_params_default(&lens);
            lens.enabled = 1u << SP__POST_DISTORTION;
            lens.lens.model = SP__LENS_BROWN;
            need += sp__post_scratch_bytes(&lens, (size_t)out);
        }
    }
    /* the EXR writer's block: 16 rows of every channel of the raw EXR, at
     * most 4 bytes each (the composite's own EXR, written after it, has 10
     * channels at the picture's width: less) */
    need += (uint64_t)fw * 16 * sp__frame_exr_channel_count(d) * 4;
    return need;
}

uint32_t sp__frame_exr_channel_count(const sp__scene_desc *d)
{
    /* the passes (Combined 4, Depth, Normal 3, Albedo 3, 3 ids), the
     * Cryptomatte layers (3 types x 3 layers x RGBA), a catcher's Shadow
     * Catcher (3), a composite's ViewLayer.Objects RGBA (outputs.c) */
    return 14 + 36 + (d->ground_mode == SP__GROUND_CATCHER ? 3 : 0) +
           (d->has_background ? SP__COMPOSITE_EXR_CHANNELS : 0);
}

/* An image whose buffers cannot be had in this machine's memory is refused
 * up front, with the figure, before any resource is loaded. */
static sp_status film_check(const sp_frame *f, const char *path, sp_diagnostics *diag)
{
    uint64_t need = sp__frame_memory_estimate(&f->desc, f->width, f->height, f->out_width,
                                              f->out_height);
    uint64_t have = sp__physical_memory();
    if (have && need > have) {
        if (diag)
            sp__diag_addf(diag, path, 0,
                          "the image %" PRIu32 "x%" PRIu32 " (rendered %" PRIu32 "x%" PRIu32
                          " with its overscan) needs %.1f GiB of frame buffers, more than this "
                          "machine's memory (%.1f GiB)",
                          f->out_width, f->out_height, f->width, f->height,
                          (double)need / 1073741824.0, (double)have / 1073741824.0);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    return SP_OK;
}

void sp__frame_needed_overscan(const sp_frame *f, uint32_t margin[4])
{
    sp__pinhole k = {f->fx, f->fy, f->cx, f->cy, f->skew};
    const sp__scene_desc *d = &f->desc;
    if (d->has_background) {
        /* a composite frame: the background's lens, as a <post
         * type="distortion"> (docs/compositing.md; the scene's own
         * geometric <post> is refused, composite.c) */
        memset(margin, 0, 4 * sizeof *margin);
        if (d->background.has_distortion) {
            sp__lens lens;
            sp__lens_brown5(d->background.distortion, &lens);
            sp__lens_overscan(&lens, &k, NULL, 0, f->out_width, f->out_height, f->out_width,
                              f->out_height, margin);
        }
        return;
    }
    sp__post_overscan(&d->post, &k, f->out_width, f->out_height, margin);
}

/* The film size of margins m around the output (no allocation). */
static void film_size(sp_frame *f, const uint32_t m[4])
{
    f->os_left = m[0];
    f->os_top = m[1];
    f->width = f->out_width + m[0] + m[2];
    f->height = f->out_height + m[1] + m[3];
}

static sp_status film_alloc(sp_frame *f)
{
    film_free(f);
    sp__frame_post_free(f); /* of the old film */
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
    f->shadow = malloc(n * 3 * sizeof *f->shadow);
    if (f->shadow)
        for (size_t i = 0; i < 3 * n; i++)
            f->shadow[i] = 1.0f;
    if (f->ground_mode == SP__GROUND_CATCHER)
        f->catcher_sum = calloc(n * 9, sizeof *f->catcher_sum);
    if (f->composite && sp__composite_film(f) != SP_OK) {
        film_free(f);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    if (!f->sum || !f->beauty || !f->depth || !f->normal || !f->albedo || !f->instance ||
        !f->class_id || !f->material || !f->crypto || !f->shadow ||
        (f->ground_mode == SP__GROUND_CATCHER && !f->catcher_sum)) {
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
    sp__blas_free(f->ground_model.blas);
    sp__mesh_free(&f->ground_model.mesh);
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
    free(f->source_exr);
    sp__composite_free(f->composite);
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
        rs->images[i] = sp__frame_load_texture(f, &ref, diag, &ts);
        if (!rs->images[i] && st == SP_OK)
            st = ts;
    }
    if (p->uses_uv && ro->model && !ro->model->mesh.uvs && o->is_mesh) {
        sp__diag_addf(diag, path, s->line, "object '%s': material '%s' (slot '%s') needs UVs, but "
                      "the mesh '%s' has none", o->name, m->id, s->name, o->mesh_file);
        st = SP_ERROR_INVALID_INPUT;
    }
    if (p->uses_topology && ro->model) {
        /* Pointiness, Random Per Island: computed once per model, when a
         * material needs them, and counted in the model's cache entry */
        sp_status ts = sp__frame_model_topology(f, o, ro->model);
        if (ts != SP_OK)
            st = ts;
    }
    rs->prog = p;
    if (p->has_transparency)
        f->transparent_shadows = 1;
    rs->graph = g;
    rs->has_alpha = 0; /* graph transparency is a closure */
    return st;
}

/* The ground (desc.ground_mode): the square |x|, |y| <= size/2 of z = 0,
 * with UVs in metres (u = x, v = y), as objects[object_count] (instance and
 * class 0, no Cryptomatte item) over its own BLAS. */
static sp_status build_ground(sp_frame *f, sp_diagnostics *diag)
{
    sp_renderer *r = f->renderer;
    const sp__scene_desc *d = &f->desc;
    sp__rslot *rs = &f->ground_slot;
    sp_status st = SP_OK, worst = SP_OK;
    f->ground_mode = d->ground_mode;
    f->dome_radius = (float)d->ground_dome;
    f->dome_height = (float)d->ground_dome_height;
    if (d->has_ground_slot) {
        const sp__desc_slot *s = &d->ground_slot;
        size_t mi = 0;
        rs->params = s->params;
        if (sp_database_find_material(r->db, s->material, &mi) != SP_OK) {
            sp__diag_addf(diag, d->path, s->line, "ground: material '%s' not found in the "
                          "database", s->material ? s->material : "");
            return SP_ERROR_INVALID_INPUT;
        }
        rs->material_id = (uint32_t)mi + 1;
        if (s->is_graph || sp_database_material(r->db, mi)->graph) {
            sp__diag_addf(diag, d->path, s->line, "ground: material '%s' is a graph material; "
                          "the ground takes parameter materials", s->material);
            return SP_ERROR_INVALID_INPUT;
        }
        for (int t = 0; t < SP_PARAM_COUNT; t++) {
            if (!s->params.texture[t].file)
                continue;
            rs->texture[t] = sp__frame_load_texture(f, &s->params.texture[t], diag, &st);
            if (!rs->texture[t] && worst == SP_OK)
                worst = st;
        }
    } else {
        sp_material_params_default(&rs->params);
    }
    rs->has_alpha = rs->params.alpha < 1.0f || rs->texture[SP_PARAM_ALPHA] != NULL;
    if (worst != SP_OK)
        return worst;
    sp__mesh *m = &f->ground_model.mesh;
    if ((st = sp__mesh_primitive(SP_PRIMITIVE_PLANE, (float)d->ground_size, m)) != SP_OK)
        return st;
    if (m->uvs)
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            m->uvs[2 * (size_t)v] = m->positions[3 * (size_t)v];
            m->uvs[2 * (size_t)v + 1] = m->positions[3 * (size_t)v + 1];
        }
    /* a normal map on the ground reads the UV map's tangents */
    if (sp__rslot_needs_tangents(rs) && (st = sp__mesh_tangents(m)) != SP_OK)
        return st;
    char *err = NULL;
    st = sp__blas_new(r->device, m, &f->ground_model.blas, &err);
    if (st != SP_OK) {
        sp__diag_addf(diag, d->path, d->ground_line, "ground: %s",
                      err ? err : sp_status_string(st));
        free(err);
        return st;
    }
    free(err);
    sp__robject *g = &f->objects[f->object_count];
    g->model = &f->ground_model;
    static const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    xform_from(identity, &g->to_world);
    xform_from(identity, &g->to_object);
    g->slots = rs;
    g->slot_count = 1;
    return SP_OK;
}

/* The pixel sampler's seed of the scene of sample index `index` with the
 * frame settings' seed (0: the default numbers). */
static uint64_t sampler_seed(uint64_t index, uint64_t seed)
{
    uint64_t k = sp__hash64(index + 0x5eed);
    return seed ? sp__hash64(k ^ sp__hash64(seed ^ 0x73705f7365656400ull)) : k;
}

static sp_status frame_build(sp_frame *f, sp_diagnostics *diag)
{
    sp_renderer *r = f->renderer;
    const sp__scene_desc *d = &f->desc;
    sp_status st = SP_OK, worst = SP_OK;
    uint32_t crypto_items = 0;
    f->out_width = d->width;
    f->out_height = d->height;
    f->target_spp = d->spp;
    f->max_bounces = d->max_bounces;
    /* the output's K, then the film around it (overscan) */
    if (d->intrinsics) {
        f->fx = d->fx;
        f->fy = d->fy;
        f->cx = d->cx;
        f->cy = d->cy;
        f->skew = d->skew;
    } else {
        f->fx = f->fy = 0.5 * f->out_width / tan(0.5 * d->fov * (SP__PI_D / 180.0));
        f->cx = 0.5 * f->out_width;
        f->cy = 0.5 * f->out_height;
        f->skew = 0;
    }
    uint32_t margin[4];
    sp__frame_needed_overscan(f, margin);
    film_size(f, margin);
    if ((st = film_check(f, d->path, diag)) != SP_OK)
        return st;
    if (d->light_count > 63) {
        sp__diag_addf(diag, d->path, 0, "%zu lights: at most 63 are supported", d->light_count);
        return SP_ERROR_INVALID_INPUT;
    }
    /* one more: the ground's place (build_ground) */
    f->objects = calloc(d->object_count + 1, sizeof *f->objects);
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
        ro->model = sp__frame_load_model(f, o, diag, &st);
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
                rs->texture[t] = sp__frame_load_texture(f, &s->params.texture[t], diag, &st);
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
            /* the UV map's tangents: once per model, when a material reads
             * them, and counted in the model's cache entry */
            if (ro->model && sp__rslot_needs_tangents(rs) &&
                (st = sp__frame_model_tangents(f, o, ro->model)) != SP_OK)
                return st;
        }
        /* Cryptomatte items: every slot (the stand-in slot of an object
         * without slots too), objects in order */
        for (size_t k = 0; k < (o->slot_count ? o->slot_count : 1); k++)
            ro->slots[k].crypto_item = ++crypto_items;
        /* the scene's value (or Cycles' name hash, docs/format-scene.md); a
         * double just below 1 stays below 1 as a float */
        ro->random = (float)o->random;
        if (o->random_written && ro->random >= 1.0f)
            ro->random = 0x1.fffffep-1f;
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
    if (d->ground_mode != SP__GROUND_NONE && (st = build_ground(f, diag)) != SP_OK) {
        if (st == SP_ERROR_OUT_OF_MEMORY)
            return st;
        if (worst == SP_OK)
            worst = st;
    }
    if (d->has_environment) {
        f->env = sp__frame_load_env(f, diag, &st);
        if (!f->env && worst == SP_OK)
            worst = st;
        f->env_rotation = (float)d->env_rotation;
        f->env_intensity = (float)d->env_intensity;
        f->env_rot = sp__envmap_rotation_of(f->env_rotation);
    }
    if (d->has_background && (st = sp__composite_load(f, diag)) != SP_OK) {
        if (st == SP_ERROR_OUT_OF_MEMORY)
            return st;
        if (worst == SP_OK)
            worst = st;
    }
    sp__frame_build_lights(f);
    if (worst != SP_OK)
        return worst;
    if ((st = sp__frame_build_emitters(f)) != SP_OK)
        return st;
    sp__frame_light_picks(f);

    size_t ninst = f->object_count + (f->ground_mode != SP__GROUND_NONE);
    const sp__blas **blas = calloc(ninst ? ninst : 1, sizeof *blas);
    sp__xform *xf = calloc(ninst ? ninst : 1, sizeof *xf);
    if (!blas || !xf) {
        free(blas);
        free(xf);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < ninst; i++) {
        blas[i] = f->objects[i].model->blas;
        xf[i] = f->objects[i].to_world;
    }
    char *err = NULL;
    st = sp__tlas_new(r->device, blas, xf, ninst, &f->tlas, &err);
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
    if ((st = sp__pixel_sampler_init(&f->sampler, sampler_seed(d->index, 0))) != SP_OK)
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
    if (!f || !s || f->source_exr ||   /* a frame made from an EXR keeps its passes */
        sp__options_read(&given, sizeof given, &def, s, versions,
                         sizeof versions / sizeof *versions) != SP_OK)
        return SP_ERROR_INVALID_ARGUMENT;
    s = &given;
    if (s->width > 65536 || s->height > 65536 || s->max_bounces > 1024)
        return SP_ERROR_OUT_OF_RANGE;
    uint32_t w = s->width ? s->width : f->desc.width;
    uint32_t h = s->height ? s->height : f->desc.height;
    if (f->composite && (w != f->desc.width || h != f->desc.height))
        return SP_ERROR_INVALID_ARGUMENT;   /* the photo fixes the image size */
    /* the settings, restored when refused */
    const struct {
        uint32_t width, height, os_left, os_top, out_width, out_height, target_spp, max_bounces;
        double fx, fy, cx, cy, skew;
    } old = {f->width, f->height, f->os_left, f->os_top, f->out_width, f->out_height,
             f->target_spp, f->max_bounces, f->fx, f->fy, f->cx, f->cy, f->skew};
    if (w != f->out_width || h != f->out_height) {
        /* rescale the intrinsics with the image */
        double sx = (double)w / f->out_width, sy = (double)h / f->out_height;
        f->fx *= sx;
        f->cx *= sx;
        f->skew *= sx;
        f->fy *= sy;
        f->cy *= sy;
        f->out_width = w;
        f->out_height = h;
    }
    if (s->spp)
        f->target_spp = s->spp;
    if (s->max_bounces)
        f->max_bounces = s->max_bounces;
    uint64_t old_seed = f->sampler.seed;
    f->sampler.seed = sampler_seed(f->desc.index, s->seed); /* the tables do not depend on it */
    uint32_t margin[4];
    sp__frame_needed_overscan(f, margin);
    film_size(f, margin);
    if (film_check(f, f->desc.path, NULL) != SP_OK) {
        /* refused before allocating: the frame stays as it was */
        f->width = old.width;
        f->height = old.height;
        f->os_left = old.os_left;
        f->os_top = old.os_top;
        f->out_width = old.out_width;
        f->out_height = old.out_height;
        f->fx = old.fx;
        f->fy = old.fy;
        f->cx = old.cx;
        f->cy = old.cy;
        f->skew = old.skew;
        f->target_spp = old.target_spp;
        f->max_bounces = old.max_bounces;
        f->sampler.seed = old_seed;
        return SP_ERROR_OUT_OF_MEMORY;
    }
    return film_alloc(f);
}

sp_status sp__frame_set_overscan(sp_frame *f, const uint32_t margin[4])
{
    if (!f || margin[0] > f->out_width || margin[2] > f->out_width ||
        margin[1] > f->out_height || margin[3] > f->out_height)
        return SP_ERROR_INVALID_ARGUMENT;
    film_size(f, margin);
    if (film_check(f, f->desc.path, NULL) != SP_OK)
        return SP_ERROR_OUT_OF_MEMORY;
    return film_alloc(f);
}

void sp_frame_size(const sp_frame *f, uint32_t *w, uint32_t *h)
{
    if (w)
        *w = f ? f->width : 0;
    if (h)
        *h = f ? f->height : 0;
}

void sp_frame_picture(const sp_frame *f, uint32_t *w, uint32_t *h, uint32_t margin[4])
{
    if (w)
        *w = f ? f->out_width : 0;
    if (h)
        *h = f ? f->out_height : 0;
    if (margin) {
        margin[0] = f ? f->os_left : 0;
        margin[1] = f ? f->os_top : 0;
        margin[2] = f ? f->width - f->out_width - f->os_left : 0;
        margin[3] = f ? f->height - f->out_height - f->os_top : 0;
    }
}

uint32_t sp_frame_samples(const sp_frame *f) { return f ? f->samples : 0; }
uint32_t sp_frame_target_samples(const sp_frame *f) { return f ? f->target_spp : 0; }
