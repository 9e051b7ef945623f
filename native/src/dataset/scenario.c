/*
 * scenario.c - load a scenario file (docs/format-scenario.md): the steps in
 * order, freeing, and the public accessors.
 *
 * Parsing is kept apart from binding: nothing here looks at a database.  The
 * steps: safe XML read, explanations of common mistakes and RelaxNG
 * validation (scenario_explain.c), the walk that builds sp__param entries in
 * document order (scenario_parse.c), then coordinate assignment, name
 * resolution and value ranges (scenario_resolve.c).
 */

#include <stdlib.h>
#include <string.h>

#include "dataset/scenario_parser.h"

const char *const sp__obj_field_names[SP__OBJ_FIELDS] = {
    "yaw", "pitch", "roll", "x", "y", "z", "scale", "random"};
/* random: undeclared, a hash of the sample and the object instead
 * (sp__object_random, docs/format-scenario.md); the 0 is never used */
const double sp__obj_field_defaults[SP__OBJ_FIELDS] = {0, 0, 0, 0, 0, 0, 1, 0};
const char *const sp__cam_field_names[SP__CAM_FIELDS] = {
    "azimuth", "elevation", "distance", "target_x", "target_y", "target_z",
    "roll", "fov"};
const double sp__cam_field_defaults[SP__CAM_FIELDS] = {0, 15, 5, 0, 0, 0, 0, 50};
const char *const sp__light_field_names[SP__LIGHT_FIELDS] = {
    "azimuth", "elevation", "strength", "angle", "x", "y", "z",
    "power", "radius", "size", "temperature"};
const char *const sp__env_field_names[SP__ENV_FIELDS] = {"rotation", "intensity"};
const double sp__env_field_defaults[SP__ENV_FIELDS] = {0, 1};
const char *const sp__fx_field_names[SP__FX_FIELDS] = {
    "on", "amount", "scale", "contrast", "seed", "color-variation",
    "extent-min", "extent-max", "angle"};

int sp__scenario_field_index(const char *const *names, size_t n, const char *name)
{
    for (size_t i = 0; i < n; i++)
        if (strcmp(names[i], name) == 0)
            return (int)i;
    return -1;
}

long sp__scenario_find_param(const sp_scenario *s, const char *name)
{
    for (size_t i = 0; i < s->param_count; i++)
        if (strcmp(s->params[i].name, name) == 0)
            return (long)i;
    return -1;
}

void sp__selection_free(sp__selection *sel)
{
    sp__strlist_free(&sel->classes);
    sp__strlist_free(&sel->tags);
    sp__strlist_free(&sel->ids);
    for (size_t i = 0; i < sel->weight_count; i++)
        free(sel->weights[i].name);
    free(sel->weights);
    for (size_t i = 0; i < sel->palette_count; i++)
        free(sel->palette[i].name);
    free(sel->palette);
    memset(sel, 0, sizeof *sel);
}

static sp_status copy_strlist(sp__strlist *dst, const sp__strlist *src)
{
    for (size_t i = 0; i < src->count; i++) {
        sp_status st = sp__strlist_push(dst, src->items[i]);
        if (st != SP_OK)
            return st;
    }
    return SP_OK;
}

sp_status sp__selection_copy(sp__selection *dst, const sp__selection *src)
{
    memset(dst, 0, sizeof *dst);
    sp_status st = SP_OK;
    if ((st = copy_strlist(&dst->classes, &src->classes)) != SP_OK ||
        (st = copy_strlist(&dst->tags, &src->tags)) != SP_OK ||
        (st = copy_strlist(&dst->ids, &src->ids)) != SP_OK)
        goto fail;
    if (src->weight_count) {
        dst->weights = calloc(src->weight_count, sizeof *dst->weights);
        if (!dst->weights)
            goto oom;
        for (size_t i = 0; i < src->weight_count; i++) {
            dst->weights[i] = src->weights[i];
            dst->weights[i].name = sp__strdup(src->weights[i].name);
            dst->weight_count = i + 1;
            if (!dst->weights[i].name)
                goto oom;
        }
    }
    if (src->palette_count) {
        dst->palette = calloc(src->palette_count, sizeof *dst->palette);
        if (!dst->palette)
            goto oom;
        for (size_t i = 0; i < src->palette_count; i++) {
            dst->palette[i] = src->palette[i];
            dst->palette[i].name = NULL;
            dst->palette_count = i + 1;
            if (src->palette[i].name &&
                !(dst->palette[i].name = sp__strdup(src->palette[i].name)))
                goto oom;
        }
    }
    dst->palette_filter = src->palette_filter;
    dst->palette_tolerance = src->palette_tolerance;
    return SP_OK;
oom:
    st = SP_ERROR_OUT_OF_MEMORY;
fail:
    sp__selection_free(dst);
    return st;
}

static void scenario_free_split(sp__split *sp)
{
    free(sp->name);
    for (size_t j = 0; j < sp->override_count; j++) {
        free(sp->overrides[j].param_name);
        sp__dist_free(&sp->overrides[j].dist);
        sp__selection_free(&sp->overrides[j].sel);
    }
    free(sp->overrides);
    for (size_t j = 0; j < sp->disable_count; j++) {
        free(sp->disables[j].effect_name);
        free(sp->disables[j].post_name);
    }
    free(sp->disables);
}

void sp_scenario_free(sp_scenario *s)
{
    if (!s)
        return;
    for (size_t i = 0; i < s->param_count; i++) {
        free(s->params[i].name);
        free(s->params[i].slot);
        sp__dist_free(&s->params[i].dist);
        sp__selection_free(&s->params[i].sel);
    }
    free(s->params);
    for (size_t i = 0; i < s->object_count; i++) {
        free(s->objects[i].name);
        free(s->objects[i].material_params);
        if (s->objects[i].place && s->objects[i].slot == 0) {
            sp__region_free(&s->objects[i].place->region);
            free(s->objects[i].place->support_object);
            sp__strlist_free(&s->objects[i].place->support_surfaces);
            sp__strlist_free(&s->objects[i].place->trajectories);
            free(s->objects[i].place);
        }
    }
    free(s->objects);
    free(s->aim_object);
    for (size_t i = 0; i < s->light_count; i++)
        free(s->lights[i].name);
    free(s->lights);
    for (size_t i = 0; i < s->effect_count; i++) {
        sp__effect *e = &s->effects[i];
        free(e->name);
        sp__strlist_free(&e->classes);
        sp__strlist_free(&e->objects);
        sp__strlist_free(&e->materials);
        sp__strlist_free(&e->tags);
    }
    free(s->effects);
    for (size_t i = 0; i < s->post_count; i++)
        free(s->posts[i].name);
    free(s->posts);
    for (size_t i = 0; i < s->split_count; i++)
        scenario_free_split(&s->splits[i]);
    free(s->splits);
    for (size_t i = 0; i < s->variant_count; i++)
        scenario_free_split(&s->variants[i]);
    free(s->variants);
    free(s->order_params);
    free(s->path);
    free(s->name);
    free(s->description);
    free(s);
}

sp_status sp_scenario_load(const char *path, sp_diagnostics *diag,
                           sp_scenario **out)
{
    if (!path || !diag || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    xmlDocPtr doc = sp__xml_read(path, diag);
    if (!doc)
        return SP_ERROR_INVALID_INPUT;
    if (sp__scenario_explain_and_validate(doc, path, diag) != 0) {
        sp__xml_free(doc);
        return SP_ERROR_INVALID_INPUT;
    }
    sp_scenario *s = calloc(1, sizeof *s);
    if (!s) {
        sp__xml_free(doc);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    sp__scenario_parser p = {s, diag, path, 0, 0, 0};
    s->path = sp__strdup(path);
    xmlNodePtr root = sp__xml_root(doc);
    s->name = sp__xml_attr(root, "name");
    s->description = sp__xml_attr(root, "description");
    s->sequence = SP_SEQUENCE_SOBOL;
    s->width = 640;
    s->height = 480;
    s->spp = 64;
    s->max_bounces = 8;
    for (int f = 0; f < SP__CAM_FIELDS; f++)
        s->camera_field[f] = -1;
    s->aim_param = -1;
    s->ground_size_param = -1;
    for (int f = 0; f < SP__ENV_FIELDS; f++)
        s->env_field[f] = -1;
    if (!s->path || !s->name)
        p.oom = 1;

    sp__scenario_parse_document(&p, root);
    if (!p.oom) {
        sp__scenario_assign_coordinates(&p);
        sp__scenario_resolve_names(&p, root);
    }
    if (!p.oom)
        sp__scenario_check_ranges(&p);
    sp__xml_free(doc);
    if (p.oom) {
        sp_scenario_free(s);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    if (p.errors) {
        sp_scenario_free(s);
        return SP_ERROR_INVALID_INPUT;
    }
    *out = s;
    return SP_OK;
}

const char *sp_scenario_name(const sp_scenario *s) { return s ? s->name : NULL; }
const char *sp_scenario_path(const sp_scenario *s) { return s ? s->path : NULL; }
uint32_t sp_scenario_dimensions(const sp_scenario *s) { return s ? s->dims : 0; }
sp_sequence_kind sp_scenario_sequence(const sp_scenario *s)
{
    return s ? s->sequence : SP_SEQUENCE_SOBOL;
}
uint64_t sp_scenario_seed(const sp_scenario *s) { return s ? s->seed : 0; }
size_t sp_scenario_param_count(const sp_scenario *s) { return s ? s->param_count : 0; }
const char *sp_scenario_param_name(const sp_scenario *s, size_t i)
{
    return s && i < s->param_count ? s->params[i].name : NULL;
}
uint32_t sp_scenario_param_coordinate(const sp_scenario *s, size_t i)
{
    return s && i < s->param_count ? s->params[i].coord : 0;
}
size_t sp_scenario_split_count(const sp_scenario *s)
{
    return s && !s->implicit_split ? s->split_count : 0;
}
const char *sp_scenario_split_name(const sp_scenario *s, size_t i)
{
    return s && !s->implicit_split && i < s->split_count ? s->splits[i].name : NULL;
}
size_t sp_scenario_variant_count(const sp_scenario *s) { return s ? s->variant_count : 0; }
const char *sp_scenario_variant_name(const sp_scenario *s, size_t i)
{
    return s && i < s->variant_count ? s->variants[i].name : NULL;
}
