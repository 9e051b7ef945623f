/*
 * scene_desc.c - the public reading of scene descriptions (synthpipe/scene.h)
 * on top of the renderer's scene reader (scene_reader.c): the handle holds
 * the reader's plain structs and the public info structs made from them.
 */
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "dataset/effect_types.h"
#include "render/scene_reader.h"
#include "synthpipe/scene.h"

typedef struct desc_slot {
    sp_scene_slot_info info;
    sp_scene_effect_info *effects;
} desc_slot;

typedef struct desc_object {
    sp_scene_object_info info;
    desc_slot *slots;
} desc_object;

struct sp_scene_desc {
    sp__scene_desc d;
    sp_scene_desc_info header;
    sp_scene_camera_info camera;
    sp_scene_environment_info environment;
    sp_scene_ground_info ground;
    sp_scene_slot_info ground_slot;
    sp_scene_background_info background;
    sp_scene_param_info *params;
    double *param_numbers;          /* 16 per parameter */
    sp_scene_light_info *lights;
    desc_object *objects;
};

enum { MAX_PARAM_NUMBERS = 16 };

/* A parameter's value as 1 to 16 numbers separated by spaces, or 0. */
static size_t value_numbers(const char *v, double *out)
{
    if (!v)
        return 0;
    size_t n = 0;
    const char *s = v;
    while (*s == ' ')
        s++;
    while (*s) {
        if (n == MAX_PARAM_NUMBERS)
            return 0;
        const char *e = s;
        while (*e && *e != ' ')
            e++;
        char tok[64];
        size_t len = (size_t)(e - s);
        if (len >= sizeof tok)
            return 0;
        memcpy(tok, s, len);
        tok[len] = '\0';
        if (sp__parse_double(tok, &out[n]) != 0)
            return 0;
        n++;
        s = e;
        while (*s == ' ')
            s++;
    }
    return n;
}

static void copy3(double *dst, const double *src)
{
    memcpy(dst, src, 3 * sizeof *dst);
}

static sp_status build(sp_scene_desc *h)
{
    const sp__scene_desc *d = &h->d;
    h->header = (sp_scene_desc_info){
        .path = d->path, .scenario = d->scenario, .database = d->database,
        .split = d->split, .variant = d->variant, .index = d->index,
        .sequence = d->sequence, .seed = d->seed, .point = d->point,
        .vector = d->vector, .dimensions = d->dimensions, .width = d->width,
        .height = d->height, .spp = d->spp, .max_bounces = d->max_bounces};
    sp_scene_camera_info *c = &h->camera;
    c->intrinsics = d->intrinsics;
    c->fov = d->fov;
    c->fx = d->fx;
    c->fy = d->fy;
    c->cx = d->cx;
    c->cy = d->cy;
    c->skew = d->skew;
    copy3(c->position, d->cam_position);
    copy3(c->target, d->cam_target);
    copy3(c->up, d->cam_up);
    memcpy(c->matrix, d->cam_matrix, sizeof c->matrix);
    h->environment = (sp_scene_environment_info){d->env_id, d->env_file, d->env_rotation,
                                                 d->env_intensity};

    h->ground_slot = (sp_scene_slot_info){d->ground_slot.name, d->ground_slot.material,
                                          &d->ground_slot.params, d->ground_slot.effect_count};
    h->ground = (sp_scene_ground_info){
        (sp_ground_mode)d->ground_mode,
        d->ground_mode == SP__GROUND_CATCHER ? "catcher" : "surface", d->ground_size,
        d->has_ground_slot ? &h->ground_slot : NULL, d->ground_dome, d->ground_dome_height};

    const sp__desc_background *b = &d->background;
    h->background = (sp_scene_background_info){
        b->id, b->image, b->width, b->height, b->depth, b->depth_scale, b->occupancy,
        b->has_distortion, {0}, (sp_background_labels)b->labels, b->labels_file,
        b->labels_image,
        b->colour_match ? SP_COLOUR_MATCH_STATISTICS : SP_COLOUR_MATCH_NONE};
    memcpy(h->background.distortion, b->distortion, sizeof b->distortion);

    size_t np = d->param_count ? d->param_count : 1;
    h->params = calloc(np, sizeof *h->params);
    h->param_numbers = calloc(np * MAX_PARAM_NUMBERS, sizeof *h->param_numbers);
    h->lights = calloc(d->light_count ? d->light_count : 1, sizeof *h->lights);
    h->objects = calloc(d->object_count ? d->object_count : 1, sizeof *h->objects);
    if (!h->params || !h->param_numbers || !h->lights || !h->objects)
        return SP_ERROR_OUT_OF_MEMORY;
    for (size_t i = 0; i < d->param_count; i++) {
        const sp__desc_param *p = &d->params[i];
        double *nums = h->param_numbers + i * MAX_PARAM_NUMBERS;
        size_t n = value_numbers(p->value, nums);
        h->params[i] = (sp_scene_param_info){p->name, p->value, n ? nums : NULL, n, p->coord,
                                             p->u};
    }
    static const char *const light_names[] = {"sun", "point", "area"};
    for (size_t i = 0; i < d->light_count; i++) {
        const sp__desc_light *l = &d->lights[i];
        sp_scene_light_info *o = &h->lights[i];
        o->name = l->name;
        o->type = l->type == SP__DESC_SUN     ? SP_LIGHT_SUN
                  : l->type == SP__DESC_POINT ? SP_LIGHT_POINT
                                              : SP_LIGHT_AREA;
        o->type_name = light_names[o->type];
        copy3(o->color, l->color);
        o->has_temperature = l->has_temperature;
        o->temperature = l->temperature;
        copy3(o->direction, l->direction);
        copy3(o->position, l->position);
        o->strength = l->strength;
        o->angle = l->angle;
        o->power = l->power;
        o->radius = l->radius;
        o->size = l->size;
    }
    static const char *const prims[] = {"plane", "cube", "sphere", "cylinder"};
    for (size_t i = 0; i < d->object_count; i++) {
        const sp__desc_object *o = &d->objects[i];
        desc_object *t = &h->objects[i];
        sp_scene_object_info *oi = &t->info;
        oi->name = o->name;
        oi->instance = o->instance;
        oi->model = o->model;
        oi->class_name = o->class_name;
        oi->class_id = o->class_id;
        oi->geometry = o->is_mesh ? SP_GEOMETRY_MESH : SP_GEOMETRY_PRIMITIVE;
        oi->mesh_file = o->is_mesh ? o->mesh_file : NULL;
        oi->primitive = o->primitive;
        oi->primitive_name =
            o->is_mesh || (unsigned)o->primitive >= SP_PRIMITIVE_COUNT ? NULL
                                                                       : prims[o->primitive];
        oi->primitive_size = o->primitive_size;
        memcpy(oi->transform, o->transform, sizeof oi->transform);
        oi->random = o->random;
        oi->random_written = o->random_written;
        oi->annotated = o->annotated;
        oi->slot_count = o->slot_count;
        t->slots = calloc(o->slot_count ? o->slot_count : 1, sizeof *t->slots);
        if (!t->slots)
            return SP_ERROR_OUT_OF_MEMORY;
        for (size_t k = 0; k < o->slot_count; k++) {
            const sp__desc_slot *s = &o->slots[k];
            desc_slot *ts = &t->slots[k];
            ts->info = (sp_scene_slot_info){s->name, s->material, &s->params, s->effect_count};
            if (!s->effect_count)
                continue;
            ts->effects = calloc(s->effect_count, sizeof *ts->effects);
            if (!ts->effects)
                return SP_ERROR_OUT_OF_MEMORY;
            for (size_t e = 0; e < s->effect_count; e++) {
                const sp__effect_params *p = &s->effects[e];
                sp_scene_effect_info *x = &ts->effects[e];
                x->type = 1u << (unsigned)p->type;
                x->type_name = sp__effect_type_name(p->type);
                x->amount = p->amount;
                x->scale = p->scale;
                x->contrast = p->contrast;
                x->seed = p->seed;
                x->color_variation = p->color_variation;
                x->world_space = p->space == SP__EFFECT_SPACE_WORLD;
                x->extent[0] = p->extent[0];
                x->extent[1] = p->extent[1];
                for (int j = 0; j < 3; j++)
                    x->color[j] = p->color[j];
                x->angle = p->angle;
            }
        }
    }
    return SP_OK;
}

void sp_scene_desc_free(sp_scene_desc *h)
{
    if (!h)
        return;
    if (h->objects)
        for (size_t i = 0; i < h->d.object_count; i++) {
            desc_object *t = &h->objects[i];
            if (t->slots)
                for (size_t k = 0; k < h->d.objects[i].slot_count; k++)
                    free(t->slots[k].effects);
            free(t->slots);
        }
    free(h->objects);
    free(h->lights);
    free(h->params);
    free(h->param_numbers);
    sp__scene_desc_free(&h->d);
    free(h);
}

static sp_status finish(sp_status st, sp_scene_desc *h, sp_scene_desc **out)
{
    if (st == SP_OK)
        st = build(h);
    if (st != SP_OK) {
        sp_scene_desc_free(h);
        return st;
    }
    *out = h;
    return SP_OK;
}

sp_status sp_scene_desc_read(const char *path, sp_diagnostics *diag, sp_scene_desc **out)
{
    if (!out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    if (!path || !diag)
        return SP_ERROR_INVALID_ARGUMENT;
    sp_scene_desc *h = calloc(1, sizeof *h);
    if (!h)
        return SP_ERROR_OUT_OF_MEMORY;
    return finish(sp__scene_desc_read(path, diag, &h->d), h, out);
}

sp_status sp_scene_desc_read_memory(const char *data, size_t len, const char *name,
                                    sp_diagnostics *diag, sp_scene_desc **out)
{
    if (!out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    if (!data || !name || !diag)
        return SP_ERROR_INVALID_ARGUMENT;
    sp_scene_desc *h = calloc(1, sizeof *h);
    if (!h)
        return SP_ERROR_OUT_OF_MEMORY;
    return finish(sp__scene_desc_read_memory(data, len, name, diag, &h->d), h, out);
}

const sp_scene_desc_info *sp_scene_desc_header(const sp_scene_desc *h)
{
    return h ? &h->header : NULL;
}

size_t sp_scene_desc_param_count(const sp_scene_desc *h)
{
    return h ? h->d.param_count : 0;
}

const sp_scene_param_info *sp_scene_desc_param(const sp_scene_desc *h, size_t i)
{
    return h && i < h->d.param_count ? &h->params[i] : NULL;
}

const sp_scene_camera_info *sp_scene_desc_camera(const sp_scene_desc *h)
{
    return h ? &h->camera : NULL;
}

const sp_scene_environment_info *sp_scene_desc_environment(const sp_scene_desc *h)
{
    return h && h->d.has_environment ? &h->environment : NULL;
}

const sp_scene_background_info *sp_scene_desc_background(const sp_scene_desc *h)
{
    return h && h->d.has_background ? &h->background : NULL;
}

const sp_scene_ground_info *sp_scene_desc_ground(const sp_scene_desc *h)
{
    return h && h->d.ground_mode != SP__GROUND_NONE ? &h->ground : NULL;
}

const sp_scene_placement_info *sp_scene_desc_placement(const sp_scene_desc *h)
{
    return h && h->d.has_placement ? &h->d.placement : NULL;
}

size_t sp_scene_desc_light_count(const sp_scene_desc *h)
{
    return h ? h->d.light_count : 0;
}

const sp_scene_light_info *sp_scene_desc_light(const sp_scene_desc *h, size_t i)
{
    return h && i < h->d.light_count ? &h->lights[i] : NULL;
}

size_t sp_scene_desc_object_count(const sp_scene_desc *h)
{
    return h ? h->d.object_count : 0;
}

const sp_scene_object_info *sp_scene_desc_object(const sp_scene_desc *h, size_t i)
{
    return h && i < h->d.object_count ? &h->objects[i].info : NULL;
}

const sp_scene_slot_info *sp_scene_desc_slot(const sp_scene_desc *h, size_t object, size_t slot)
{
    if (!h || object >= h->d.object_count || slot >= h->d.objects[object].slot_count)
        return NULL;
    return &h->objects[object].slots[slot].info;
}

const sp_scene_effect_info *sp_scene_desc_effect(const sp_scene_desc *h, size_t object,
                                                 size_t slot, size_t effect)
{
    if (!h || object >= h->d.object_count || slot >= h->d.objects[object].slot_count ||
        effect >= h->d.objects[object].slots[slot].effect_count)
        return NULL;
    return &h->objects[object].slots[slot].effects[effect];
}
