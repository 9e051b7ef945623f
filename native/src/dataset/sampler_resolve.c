/*
 * sampler_resolve.c - resolving sample i into a scene: parameter values,
 * materials of every slot, camera, object and light transforms, effects and
 * post; the scene's accessors and its XML (scene_writer.c).
 */

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/sequence_internal.h"
#include "dataset/effect_types.h"
#include "dataset/sampler_internal.h"
#include "dataset/sampler_place.h"

/* geometry ------------------------------------------------------------------ */


/* Object Info Random of an object whose scenario declares <random>: the
 * drawn value's fractional part, in [0, 1) (docs/format-scenario.md). */
double sp__object_random_of(double v)
{
    double f = v - floor(v);
    return f >= 0.0 && f < 1.0 ? f : 0.0; /* -1e-20 - floor(...) rounds to 1 */
}

/* Undeclared: the high 24 bits of a hash of the sequence point and the
 * instance id (oi + 1), times 2^-24: a multiple of 2^-24 in [0, 1), exact
 * as a float.  The key is injective (point < 2^32 per sampler, see
 * sequence.c), the constant separates it from the effect seeds. */
double sp__object_random_hash(uint64_t point, size_t oi)
{
    uint64_t key = (point << 32) | (uint64_t)(uint32_t)(oi + 1);
    uint64_t h = sp__hash64(sp__hash64(key) ^ 0x4f424a52414e44ull); /* "OBJRAND" */
    return (double)(h >> 40) * 0x1p-24;
}

static void normalize3(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0) {
        v[0] /= l;
        v[1] /= l;
        v[2] /= l;
    }
}

static void cross3(const double a[3], const double b[3], double r[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

static double rad(double deg) { return deg * (SP__PI_D / 180.0); }

/* Camera on an orbit around the target; camera space looks down -Z with +Y
 * up (OpenGL and Blender convention). */
void sp__scene_build_camera(sp_scene *sc)
{
    double az = rad(sc->cam[SP__CAM_AZIMUTH]), el = rad(sc->cam[SP__CAM_ELEVATION]);
    double d = sc->cam[SP__CAM_DISTANCE];
    double t[3] = {sc->cam[SP__CAM_TX], sc->cam[SP__CAM_TY], sc->cam[SP__CAM_TZ]};
    double dir[3] = {cos(el) * cos(az), cos(el) * sin(az), sin(el)};
    double pos[3] = {t[0] + d * dir[0], t[1] + d * dir[1], t[2] + d * dir[2]};
    double fwd[3] = {-dir[0], -dir[1], -dir[2]};
    double up0[3] = {0, 0, 1};
    if (fabs(fwd[2]) > 0.999999)
        up0[1] = 1, up0[2] = 0;
    double right[3], up[3];
    cross3(fwd, up0, right);
    normalize3(right);
    cross3(right, fwd, up);
    double r = rad(sc->cam[SP__CAM_ROLL]), cr = cos(r), sr = sin(r);
    double right2[3], up2[3];
    for (int i = 0; i < 3; i++) {
        right2[i] = cr * right[i] + sr * up[i];
        up2[i] = -sr * right[i] + cr * up[i];
    }
    memcpy(sc->cam_position, pos, sizeof pos);
    memcpy(sc->cam_target, t, sizeof t);
    memcpy(sc->cam_up, up2, sizeof up2);
    double *m = sc->cam_matrix;
    for (int i = 0; i < 3; i++) {
        m[i * 4 + 0] = right2[i];
        m[i * 4 + 1] = up2[i];
        m[i * 4 + 2] = -fwd[i];
        m[i * 4 + 3] = pos[i];
    }
    m[12] = m[13] = m[14] = 0;
    m[15] = 1;
}

/* Object to world: T * Rz(yaw) * Ry(pitch) * Rx(roll) * S (degrees). */
static void build_object_matrix(sp__object_res *o)
{
    double y = rad(o->field[SP__OBJ_YAW]), p = rad(o->field[SP__OBJ_PITCH]),
           r = rad(o->field[SP__OBJ_ROLL]), s = o->field[SP__OBJ_SCALE];
    double cy = cos(y), sy = sin(y), cp = cos(p), sp = sin(p), cr = cos(r), sr = sin(r);
    double R[9] = {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
                   sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
                   -sp,     cp * sr,                cp * cr};
    double *m = o->matrix;
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            m[i * 4 + j] = R[i * 3 + j] * s;
    }
    m[3] = o->field[SP__OBJ_X];
    m[7] = o->field[SP__OBJ_Y];
    m[11] = o->field[SP__OBJ_Z];
    m[12] = m[13] = m[14] = 0;
    m[15] = 1;
}

/* The chosen background: its camera (the pose of the photo: position,
 * a target one metre ahead, up, camera to world) and its lighting, which
 * wins over the scenario's <environment> (docs/format-scenario.md#background). */
static void scene_background(sp_scene *scene)
{
    const sp_sampler *s = scene->sampler;
    const sp_scenario *sc = s->scenario;
    scene->has_bg = 1;
    scene->bg = scene->values[sc->background_param].item;
    const sp_background_info *g = sp_database_background(s->db, scene->bg);
    memcpy(scene->cam_matrix, g->cam_to_world, sizeof scene->cam_matrix);
    for (int i = 0; i < 3; i++) {
        scene->cam_position[i] = g->cam_to_world[i * 4 + 3];
        scene->cam_up[i] = g->cam_to_world[i * 4 + 1];
        scene->cam_target[i] = scene->cam_position[i] - g->cam_to_world[i * 4 + 2];
    }
    size_t e;
    if (g->environment && sp_database_find_environment(s->db, g->environment, &e) == SP_OK) {
        scene->has_env = 1;
        scene->bg_env = 1;
        scene->env = e;
        scene->env_field[SP__ENV_ROTATION] = g->environment_rotation;
        scene->env_field[SP__ENV_INTENSITY] = 1;
    } else if (g->has_sun) {
        scene->bg_sun = 1;
        scene->has_env = 0;   /* the photo's sun is its light */
    }
}

static const double light_defaults[3][SP__LIGHT_FIELDS] = {
    /* azimuth elevation strength angle x y z power radius size temperature */
    {0, 45, 3, 0.53, 0, 0, 0, 0, 0, 0, 6500},     /* sun */
    {0, 0, 0, 0, 0, 0, 5, 1000, 0.1, 0, 6500},    /* point */
    {0, 0, 0, 0, 0, 0, 5, 500, 0, 1, 6500},       /* area */
};

void sp_scene_free(sp_scene *scene)
{
    if (!scene)
        return;
    const sp_scenario *sc = scene->sampler->scenario;
    if (scene->objects)
        for (size_t i = 0; i < sc->object_count; i++) {
            for (size_t k = 0; scene->objects[i].slots && k < scene->objects[i].slot_count; k++)
                free(scene->objects[i].slots[k].effects);
            free(scene->objects[i].slots);
            free(scene->objects[i].effect_seed);
        }
    free(scene->objects);
    sp__scene_place_free(scene->place);
    free(scene->effect_field);
    free(scene->post_field);
    free(scene->post_on);
    free(scene->lights);
    free(scene->values);
    free(scene->u);
    sp__buf_free(&scene->xml);
    free(scene);
}

static double field_value(const sp_scene *scene, int param, double def)
{
    return param >= 0 ? scene->values[param].value : def;
}

/* The image processing effects of the scene and their values
 * (docs/format-scenario.md#post).  A seed that is not declared is derived
 * from the scene's sequence point and the type, so every scene has its own
 * noise and a variant that changes something else keeps it. */
static sp_status resolve_posts(const sp_sampler *s, sp_scene *scene)
{
    const sp_scenario *sc = s->scenario;
    size_t n = sc->post_count;
    if (n == 0)
        return SP_OK;
    scene->post_field = malloc(n * SP__POST_MAX_FIELDS * sizeof *scene->post_field);
    scene->post_on = malloc(n);
    if (!scene->post_field || !scene->post_on)
        return SP_ERROR_OUT_OF_MEMORY;
    for (size_t i = 0; i < n; i++) {
        const sp__post_decl *d = &sc->posts[i];
        const sp__post_type *t = sp__post_type_of((sp__post_kind)d->kind);
        double *f = scene->post_field + i * SP__POST_MAX_FIELDS;
        for (size_t k = 0; k < SP__POST_MAX_FIELDS; k++)
            f[k] = k < t->field_count ? field_value(scene, d->field[k], t->fields[k].def) : 0;
        int sf = sp__post_field_index((sp__post_kind)d->kind, "seed");
        if (sf >= 0) {
            uint64_t base = d->field[sf] >= 0 ? (uint64_t)floor(f[sf]) : scene->point;
            f[sf] = (double)(uint32_t)(sp__hash64((base << 8) ^ (uint64_t)d->kind) >> 32);
        }
        scene->post_on[i] = (unsigned char)(!s->post_disabled[i] &&
                                            field_value(scene, d->on, 1) >= 0.5);
    }
    return SP_OK;
}

/* The effects of every slot, their values and per-object seeds
 * (docs/format-scenario.md#effect). */
static sp_status resolve_effects(const sp_sampler *s, sp_scene *scene)
{
    const sp_scenario *sc = s->scenario;
    size_t ne = sc->effect_count;
    if (ne == 0)
        return SP_OK;
    scene->effect_field = malloc(ne * SP__FX_FIELDS * sizeof *scene->effect_field);
    unsigned char *on = malloc(ne);
    if (!scene->effect_field || !on) {
        free(on);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t e = 0; e < ne; e++) {
        const sp__effect *fx = &sc->effects[e];
        sp__effect_params def;
        sp__effect_params_default((sp__effect_type)fx->type, &def);
        const float defaults[SP__FX_FIELDS] = {
            1, def.amount, def.scale, def.contrast, (float)def.seed, def.color_variation,
            def.extent[0], def.extent[1], def.angle};
        double *f = scene->effect_field + e * SP__FX_FIELDS;
        for (int k = 0; k < SP__FX_FIELDS; k++)
            f[k] = field_value(scene, fx->field[k], sp__float_decimal(defaults[k]));
        on[e] = !s->effects[e].disabled && f[SP__FX_ON] >= 0.5;
    }
    sp_status st = SP_OK;
    for (size_t oi = 0; oi < sc->object_count && st == SP_OK; oi++) {
        sp__object_res *r = &scene->objects[oi];
        const sp_model_info *m = sp_database_model(s->db, r->model);
        const sp_class_info *cls = sp_database_class(s->db, m->class_index);
        r->effect_seed = malloc(ne * sizeof *r->effect_seed);
        if (!r->effect_seed) {
            st = SP_ERROR_OUT_OF_MEMORY;
            break;
        }
        for (size_t e = 0; e < ne; e++) {
            /* the drawn seed (or, undeclared, the sequence point) mixed with
             * the instance id and the effect's position */
            int sf = sc->effects[e].field[SP__FX_SEED];
            uint32_t base = sf >= 0 ? (uint32_t)floor(scene->effect_field[e * SP__FX_FIELDS + SP__FX_SEED])
                                    : (uint32_t)scene->point;
            uint64_t h = sp__hash64(((uint64_t)base << 32) | (uint64_t)(uint32_t)(oi + 1));
            r->effect_seed[e] = (uint32_t)(sp__hash64(h + (uint64_t)e) >> 32);
        }
        for (size_t si = 0; si < r->slot_count && st == SP_OK; si++) {
            sp__slot_choice *c = &r->slots[si];
            const sp_material_info *mat = sp_database_material(s->db, c->material);
            unsigned accepted = sp_database_effects_accepted(mat, cls);
            for (size_t e = 0; e < ne; e++) {
                const sp__effect_bind *eb = &s->effects[e];
                if (!on[e] || !eb->object_ok[oi] || !eb->class_ok[m->class_index] ||
                    !eb->material_ok[c->material] ||
                    !(accepted & (1u << sc->effects[e].type)))
                    continue;
                if (!c->effects && !(c->effects = malloc(ne * sizeof *c->effects))) {
                    st = SP_ERROR_OUT_OF_MEMORY;
                    break;
                }
                c->effects[c->effect_count++] = e;
            }
        }
    }
    free(on);
    return st;
}

sp_status sp_sampler_resolve(const sp_sampler *s, uint64_t index, sp_scene **out)
{
    if (!s || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    if (index >= s->count)
        return SP_ERROR_OUT_OF_RANGE;
    const sp_scenario *sc = s->scenario;
    sp_scene *scene = calloc(1, sizeof *scene);
    if (!scene)
        return SP_ERROR_OUT_OF_MEMORY;
    scene->sampler = s;
    scene->index = index;
    scene->u = malloc(s->dims * sizeof *scene->u);
    scene->values = calloc(sc->param_count ? sc->param_count : 1, sizeof *scene->values);
    scene->objects = calloc(sc->object_count ? sc->object_count : 1, sizeof *scene->objects);
    scene->lights = calloc(sc->light_count ? sc->light_count : 1, sizeof *scene->lights);
    if (!scene->u || !scene->values || !scene->objects || !scene->lights) {
        sp_scene_free(scene);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    long rp;
    scene->point = sp__sampler_point_of(s, index, &rp);
    sp_status st = sp_sequence_point(s->sequence, scene->point, scene->u);
    if (st != SP_OK) {
        sp_scene_free(scene);
        return st;
    }
    sp__sampler_map_values(s, scene->u, rp, scene->values);

    for (int f = 0; f < SP__CAM_FIELDS; f++)
        scene->cam[f] = field_value(scene, sc->camera_field[f], sp__cam_field_defaults[f]);
    sp__scene_build_camera(scene);

    if (sc->has_environment) {
        scene->has_env = 1;
        scene->env = scene->values[sc->environment_param].item;
        for (int f = 0; f < SP__ENV_FIELDS; f++)
            scene->env_field[f] = field_value(scene, sc->env_field[f], sp__env_field_defaults[f]);
    }
    if (sc->has_background)
        scene_background(scene);

    if (sc->has_ground_material) {
        const sp__bound *gb = &s->bound[sc->ground_material_param];
        size_t pos = sp__sampler_choose(scene->values[sc->ground_material_param].u, gb->cdf, gb->ncand);
        scene->has_ground_material = 1;
        scene->ground_position = pos;
        scene->ground_material = gb->cand[pos];
    }

    for (size_t li = 0; li < sc->light_count; li++) {
        const sp__light *l = &sc->lights[li];
        sp__light_res *r = &scene->lights[li];
        for (int f = 0; f < SP__LIGHT_FIELDS; f++)
            r->field[f] = field_value(scene, l->field[f], light_defaults[l->type][f]);
        r->has_temperature = l->field[SP__LIGHT_TEMPERATURE] >= 0;
        if (l->type == SP__LIGHT_SUN) {
            /* towards the sun */
            double az = rad(r->field[SP__LIGHT_AZIMUTH]), el = rad(r->field[SP__LIGHT_ELEVATION]);
            r->direction[0] = cos(el) * cos(az);
            r->direction[1] = cos(el) * sin(az);
            r->direction[2] = sin(el);
        } else {
            /* an area light faces the world origin (straight down when it
             * is at the origin) */
            double d[3] = {-r->field[SP__LIGHT_X], -r->field[SP__LIGHT_Y], -r->field[SP__LIGHT_Z]};
            if (d[0] == 0 && d[1] == 0 && d[2] == 0)
                d[2] = -1;
            normalize3(d);
            memcpy(r->direction, d, sizeof d);
        }
    }

    for (size_t oi = 0; oi < sc->object_count; oi++) {
        const sp__object *o = &sc->objects[oi];
        sp__object_res *r = &scene->objects[oi];
        const sp__value *mv = &scene->values[o->model_param];
        size_t pos = (size_t)mv->value;
        r->model = mv->item;
        for (int f = 0; f < SP__OBJ_FIELDS; f++)
            r->field[f] = field_value(scene, o->field[f], sp__obj_field_defaults[f]);
        r->field[SP__OBJ_RANDOM] = o->field[SP__OBJ_RANDOM] >= 0
                                       ? sp__object_random_of(r->field[SP__OBJ_RANDOM])
                                       : sp__object_random_hash(scene->point, oi);
        build_object_matrix(r);
        const sp_model_info *m = sp_database_model(s->db, r->model);
        r->slots = calloc(m->slot_count ? m->slot_count : 1, sizeof *r->slots);
        if (!r->slots) {
            sp_scene_free(scene);
            return SP_ERROR_OUT_OF_MEMORY;
        }
        r->slot_count = m->slot_count;
        const sp__model_bind *mb = &s->objects[oi].models[pos];
        size_t d = 0;
        for (size_t si = 0; si < m->slot_count; si++) {
            sp__slot_choice *c = &r->slots[si];
            c->slot = &m->slots[si];
            c->rule = -1;
            if (m->slots[si].kind == SP_SLOT_FIXED) {
                c->material = m->slots[si].material;
                continue;
            }
            const sp__slot_bind *sb = &mb->slots[d++];
            const sp__param *q = &sc->params[sb->rule];
            double u = scene->u[q->coord];
            if (sb->catch_all) {
                uint32_t x = (uint32_t)(u * 4294967296.0) + sb->rotation;
                u = (double)x / 4294967296.0;
            }
            c->rule = (int)sb->rule;
            c->u = u;
            c->position = sp__sampler_choose(u, sb->cdf, sb->ncand);
            c->material = sb->cand[c->position];
            if (q->has_color_param) {
                size_t ci = (size_t)scene->values[q->color_param].value;
                const sp__palette_color *pc = &s->bound[sb->rule].sel->palette[ci];
                c->has_color = 1;
                memcpy(c->color, pc->rgb, sizeof c->color);
                c->color_name = pc->name;
            }
        }
    }
    if (sp__scene_resolve_place(scene) != SP_OK || resolve_effects(s, scene) != SP_OK ||
        resolve_posts(s, scene) != SP_OK) {
        sp_scene_free(scene);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    *out = scene;
    return SP_OK;
}

uint64_t sp_scene_index(const sp_scene *scene) { return scene ? scene->index : 0; }

sp_status sp_scene_xml(sp_scene *scene, const char **xml, size_t *len)
{
    if (!scene || !xml)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!scene->xml.data) {
        sp_status st = sp__scene_write(scene, &scene->xml);
        if (st != SP_OK) {
            sp__buf_free(&scene->xml);
            return st;
        }
    }
    *xml = scene->xml.data;
    if (len)
        *len = scene->xml.len;
    return SP_OK;
}

sp_status sp_scene_param(const sp_scene *scene, const char *name, double *value,
                         const char **id)
{
    if (!scene || !name)
        return SP_ERROR_INVALID_ARGUMENT;
    const sp_sampler *s = scene->sampler;
    long i = sp__scenario_find_param(s->scenario, name);
    if (i < 0)
        return SP_ERROR_NOT_FOUND;
    const sp__param *q = &s->scenario->params[i];
    const sp__value *v = &scene->values[i];
    const char *rid = NULL;
    double val = v->value;
    if (q->kind == SP__PARAM_MODEL)
        rid = sp_database_model(s->db, v->item)->id;
    else if (q->kind == SP__PARAM_ENVIRONMENT)
        rid = sp_database_environment(s->db, v->item)->id;
    else if (q->kind == SP__PARAM_BACKGROUND)
        rid = sp_database_background(s->db, v->item)->id;
    else if (q->kind == SP__PARAM_MATERIAL) {
        /* the first slot this rule filled */
        rid = NULL;
        if (s->scenario->has_ground_material && (size_t)i == s->scenario->ground_material_param &&
            scene->has_ground_material) {
            rid = sp_database_material(s->db, scene->ground_material)->id;
            val = (double)scene->ground_position;
        }
        for (size_t oi = 0; oi < s->scenario->object_count && !rid; oi++)
            for (size_t k = 0; k < scene->objects[oi].slot_count; k++)
                if (scene->objects[oi].slots[k].rule == (int)i) {
                    rid = sp_database_material(s->db, scene->objects[oi].slots[k].material)->id;
                    val = (double)scene->objects[oi].slots[k].position;
                    break;
                }
    }
    if (value)
        *value = val;
    if (id)
        *id = rid;
    return SP_OK;
}

