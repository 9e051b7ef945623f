/*
 * scene_writer.c - write a resolved scene as the scene-description XML that the
 * renderer reads (docs/format-scene.md, docs/schemas/scene.rng).
 *
 * Numbers are written in the shortest decimal form that reads back to the
 * same double, so the text is exact and byte-identical for identical inputs.
 */
#include <stdlib.h>
#include <string.h>

#include "dataset/effect_types.h"
#include "dataset/post_types.h"
#include "dataset/sampler_internal.h"
#include "dataset/sampler_place.h"

static void num(sp__buf *b, double v)
{
    char t[32];
    sp__format_double(t, v);
    sp__buf_puts(b, t);
}

static void nums(sp__buf *b, const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        if (i)
            sp__buf_puts(b, " ");
        num(b, v[i]);
    }
}

static void fnums(sp__buf *b, const float *v, size_t n)
{
    char t[32];
    for (size_t i = 0; i < n; i++) {
        if (i)
            sp__buf_puts(b, " ");
        sp__format_float(t, v[i]);
        sp__buf_puts(b, t);
    }
}

static void attr(sp__buf *b, const char *name, const char *value)
{
    sp__buf_printf(b, " %s=\"", name);
    sp__buf_xml_escaped(b, value ? value : "");
    sp__buf_puts(b, "\"");
}

static void attr_num(sp__buf *b, const char *name, double v)
{
    sp__buf_printf(b, " %s=\"", name);
    num(b, v);
    sp__buf_puts(b, "\"");
}

static void attr_nums(sp__buf *b, const char *name, const double *v, size_t n)
{
    sp__buf_printf(b, " %s=\"", name);
    nums(b, v, n);
    sp__buf_puts(b, "\"");
}

static const char *sequence_name(sp_sequence_kind k)
{
    switch (k) {
    case SP_SEQUENCE_SOBOL: return "sobol";
    case SP_SEQUENCE_SOBOL_OWEN: return "sobol-owen";
    case SP_SEQUENCE_RANDOM: return "random";
    }
    return "sobol";
}

static const char *primitive_name(sp_primitive p)
{
    switch (p) {
    case SP_PRIMITIVE_PLANE: return "plane";
    case SP_PRIMITIVE_CUBE: return "cube";
    case SP_PRIMITIVE_SPHERE: return "sphere";
    case SP_PRIMITIVE_CYLINDER: return "cylinder";
    default: return "cube";
    }
}

static void texture(sp__buf *b, const sp_texture_ref *t)
{
    if (!t->file)
        return;
    sp__buf_puts(b, "<texture");
    attr(b, "file", t->file);
    attr(b, "colorspace", t->colorspace == SP_COLORSPACE_SRGB ? "srgb" : "linear");
    sp__buf_puts(b, " scale=\"");
    fnums(b, t->scale, 2);
    sp__buf_puts(b, "\" offset=\"");
    fnums(b, t->offset, 2);
    sp__buf_puts(b, "\" rotation=\"");
    fnums(b, &t->rotation, 1);
    sp__buf_puts(b, "\"");
    sp__buf_puts(b, "/>");
}

/* One material parameter element: <NAME ATTR="v">[<texture/>]</NAME>. */
static void mparam(sp__buf *b, const char *indent, const char *name,
                   const char *attr_name, const float *v, size_t n,
                   const sp_texture_ref *t)
{
    sp__buf_printf(b, "%s<%s %s=\"", indent, name, attr_name);
    fnums(b, v, n);
    if (t && t->file) {
        sp__buf_puts(b, "\">");
        texture(b, t);
        sp__buf_printf(b, "</%s>\n", name);
    } else {
        sp__buf_puts(b, "\"/>\n");
    }
}

/* A graph material's slot: <graph> with every exposed input's value (its
 * own, or the palette colour for the palette input). */
/* Parameter pi (a slot-1 parameter) as instance slot k of its object sees
 * it. */
static long instance_param(const sp_scenario *sc, long pi, uint32_t k)
{
    if (pi < 0 || k == 0)
        return pi;
    for (size_t j = (size_t)pi + 1; j < sc->param_count; j++)
        if (sc->params[j].group == pi && sc->params[j].instance == k)
            return (long)j;
    return pi;
}

static void graph_sets(sp__buf *b, const sp_graph *g, const float *palette_color,
                       const sp_scene *scene, const char *object, const char *slot,
                       uint32_t islot)
{
    const sp_scenario *sc = scene->sampler->scenario;
    size_t n = sp_graph_expose_count(g);
    if (!n) {
        sp__buf_puts(b, "      <graph/>\n");
        return;
    }
    sp__buf_puts(b, "      <graph>\n");
    for (size_t i = 0; i < n; i++) {
        sp_graph_expose_info x;
        if (sp_graph_expose(g, i, &x) != SP_OK)
            continue;
        if (x.palette && palette_color)
            for (int k = 0; k < 3; k++)
                x.value[k] = palette_color[k];
        /* a scenario parameter OBJECT.material.SLOT.input.NAME (or the
         * slot="*" rule's): its number, in every component of a vector or
         * colour (not the alpha) */
        for (int star = 0; star < 2; star++) {
            char *pn = sp__asprintf("%s.material.%s.input.%s", object, star ? "*" : slot, x.name);
            long pi = instance_param(sc, pn ? sp__scenario_find_param(sc, pn) : -1, islot);
            free(pn);
            if (pi < 0 || sc->params[pi].kind != SP__PARAM_NUMBER)
                continue;
            float v = (float)scene->values[pi].value;
            for (int k = 0; k < (x.size == 4 ? 3 : x.size); k++)
                x.value[k] = v;
            break;
        }
        sp__buf_puts(b, "        <set");
        attr(b, "input", x.name);
        sp__buf_puts(b, " value=\"");
        fnums(b, x.value, (size_t)x.size);
        sp__buf_puts(b, "\"/>\n");
    }
    sp__buf_puts(b, "      </graph>\n");
}

static void material_params(sp__buf *b, const sp_material_params *p,
                            const float *base_color)
{
    const char *in = "      ";
    const sp_texture_ref *t = p->texture;
    mparam(b, in, "base_color", "value", base_color, 3, &t[SP_PARAM_BASE_COLOR]);
    mparam(b, in, "metallic", "value", &p->metallic, 1, &t[SP_PARAM_METALLIC]);
    mparam(b, in, "roughness", "value", &p->roughness, 1, &t[SP_PARAM_ROUGHNESS]);
    mparam(b, in, "specular", "value", &p->specular, 1, &t[SP_PARAM_SPECULAR]);
    mparam(b, in, "ior", "value", &p->ior, 1, &t[SP_PARAM_IOR]);
    mparam(b, in, "transmission", "value", &p->transmission, 1, &t[SP_PARAM_TRANSMISSION]);
    sp__buf_printf(b, "%s<emission color=\"", in);
    fnums(b, p->emission_color, 3);
    sp__buf_puts(b, "\" strength=\"");
    fnums(b, &p->emission_strength, 1);
    if (t[SP_PARAM_EMISSION].file) {
        sp__buf_puts(b, "\">");
        texture(b, &t[SP_PARAM_EMISSION]);
        sp__buf_puts(b, "</emission>\n");
    } else {
        sp__buf_puts(b, "\"/>\n");
    }
    mparam(b, in, "alpha", "value", &p->alpha, 1, &t[SP_PARAM_ALPHA]);
    mparam(b, in, "normal", "strength", &p->normal_strength, 1, &t[SP_PARAM_NORMAL]);
}

/* One resolved effect inside a <slot>: every attribute, in the order of the
 * contract (effect_types.h, docs/format-scene.md). */
static void effect(sp__buf *b, const sp_scene *scene, size_t oi, size_t e)
{
    const sp__effect *fx = &scene->sampler->scenario->effects[e];
    const double *f = scene->effect_field + e * SP__FX_FIELDS;
    sp__effect_params def;
    sp__effect_params_default((sp__effect_type)fx->type, &def);
    sp__buf_puts(b, "      <effect");
    attr(b, "type", sp__effect_type_name((sp__effect_type)fx->type));
    attr_num(b, "amount", f[SP__FX_AMOUNT]);
    attr_num(b, "scale", f[SP__FX_SCALE]);
    attr_num(b, "contrast", f[SP__FX_CONTRAST]);
    sp__buf_printf(b, " seed=\"%u\"", (unsigned)scene->objects[oi].effect_seed[e]);
    attr_num(b, "color-variation", f[SP__FX_COLOR_VARIATION]);
    attr(b, "space", fx->space == SP__EFFECT_SPACE_WORLD ? "world" : "object");
    attr_num(b, "extent-min", f[SP__FX_EXTENT_MIN]);
    attr_num(b, "extent-max", f[SP__FX_EXTENT_MAX]);
    double color[3];
    for (int k = 0; k < 3; k++)
        color[k] = fx->has_color ? fx->color[k] : sp__float_decimal(def.color[k]);
    attr_nums(b, "color", color, 3);
    attr_num(b, "angle", f[SP__FX_ANGLE]);
    sp__buf_puts(b, "/>\n");
}

/* <placement> (when the scenario places anything) and <framing> (when
 * the camera aims or frames): docs/format-scene.md#placement. */
static void placement_record(sp__buf *b, const sp_scene *scene)
{
    const sp_scenario *sc = scene->sampler->scenario;
    const sp__scene_place *pl = scene->place;
    if (!pl)
        return;
    int places = 0;
    for (size_t oi = 0; oi < sc->object_count; oi++)
        places |= sc->objects[oi].place != NULL;
    if (places) {
        sp__buf_printf(b, "  <placement requested=\"%zu\" placed=\"%zu\"", pl->requested,
                       pl->placed);
        if (pl->requested == pl->placed) {
            sp__buf_puts(b, "/>\n");
        } else {
            sp__buf_puts(b, ">\n");
            for (size_t oi = 0; oi < sc->object_count; oi++) {
                const sp__place_item *it = &pl->items[oi];
                if (!sc->objects[oi].place || !it->present || it->placed)
                    continue;
                sp__buf_puts(b, "    <failed");
                attr(b, "object", sc->objects[oi].name);
                sp__buf_printf(b, " instance=\"%zu\"", oi + 1);
                attr(b, "reason", it->fail == SP__PLACE_NO_SUPPORT ? "no-support"
                                  : it->fail == SP__PLACE_OCCUPIED ? "occupied"
                                  : it->fail == SP__PLACE_OUTSIDE  ? "outside"
                                                                   : "overlap");
                sp__buf_printf(b, " attempts=\"%u\"/>\n", it->attempts);
            }
            sp__buf_puts(b, "  </placement>\n");
        }
    }
    if (pl->settled) { /* docs/format-scene.md#settle */
        sp__buf_printf(b, "  <settle engine=\"ode\" bodies=\"%zu\" colliders=\"%zu\"",
                       pl->settle_bodies, pl->settle_colliders);
        attr_num(b, "step", pl->settle_step);
        sp__buf_printf(b, " steps=\"%u\" iterations=\"%u\"", pl->settle_steps,
                       pl->settle_iterations);
        attr(b, "resting", pl->settle_resting ? "true" : "false");
        attr_num(b, "speed", pl->settle_speed);
        sp__buf_puts(b, "/>\n");
    }
    if (pl->framing) {
        sp__buf_puts(b, "  <framing");
        attr(b, "aim", sc->cam_aim == SP__AIM_GROUP      ? "group"
                       : sc->cam_aim == SP__AIM_INSTANCE ? "instance"
                                                         : "target");
        if (pl->aim >= 0)
            sp__buf_printf(b, " instance=\"%ld\"", pl->aim + 1);
        sp__buf_printf(b, " attempts=\"%u\" chosen=\"%u\"", pl->frame_attempts,
                       pl->frame_chosen);
        if (sc->has_framing) {
            attr(b, "satisfied", pl->frame_ok ? "true" : "false");
            attr_num(b, "visible", pl->frame_visible);
            attr_num(b, "inside", pl->frame_inside);
        }
        sp__buf_puts(b, "/>\n");
    }
}

sp_status sp__scene_write(sp_scene *scene, sp__buf *b)
{
    const sp_sampler *s = scene->sampler;
    const sp_scenario *sc = s->scenario;
    const sp_database *db = s->db;

    sp__buf_puts(b, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<scene format=\"1\"");
    attr(b, "scenario", sc->name);
    attr(b, "database", sp_database_name(db));
    sp__buf_printf(b, " index=\"%llu\"", (unsigned long long)scene->index);
    if (!sc->implicit_split)
        attr(b, "split", s->split->name);
    if (s->variant)
        attr(b, "variant", s->variant->name);
    sp__buf_puts(b, ">\n");

    sp__buf_puts(b, "  <sample");
    attr(b, "sequence", sequence_name(sc->sequence));
    sp__buf_printf(b, " seed=\"%llu\" point=\"%llu\" dimensions=\"%u\">",
                   (unsigned long long)s->split->seed,
                   (unsigned long long)scene->point, s->dims);
    nums(b, scene->u, s->dims);
    sp__buf_puts(b, "</sample>\n");

    sp__buf_puts(b, "  <parameters>\n");
    for (size_t i = 0; i < sc->param_count; i++) {
        const sp__param *q = &sc->params[i];
        const sp__value *v = &scene->values[i];
        sp__buf_puts(b, "    <param");
        attr(b, "name", q->name);
        if (q->group >= 0 || q->span > 1)
            sp__buf_printf(b, " instance=\"%u\"", (unsigned)q->instance + 1);
        sp__buf_printf(b, " coord=\"%u\"", q->coord);
        if (scene->place && scene->place->attempt[i])
            sp__buf_printf(b, " attempt=\"%u\"", scene->place->attempt[i]);
        attr_num(b, "u", v->u);
        switch (q->kind) {
        case SP__PARAM_NUMBER:
            attr_num(b, "value", v->value);
            break;
        case SP__PARAM_MODEL:
            attr(b, "value", sp_database_model(db, v->item)->id);
            attr_num(b, "candidate", v->value);
            break;
        case SP__PARAM_ENVIRONMENT:
            attr(b, "value", sp_database_environment(db, v->item)->id);
            attr_num(b, "candidate", v->value);
            break;
        case SP__PARAM_BACKGROUND:
            attr(b, "value", sp_database_background(db, v->item)->id);
            attr_num(b, "candidate", v->value);
            break;
        case SP__PARAM_COLOR: {
            const sp__selection *sel = s->bound[q->material_param].sel;
            const sp__palette_color *pc = &sel->palette[(size_t)v->value];
            attr_nums(b, "value", pc->rgb, 3);
            attr_num(b, "candidate", v->value);
            if (pc->name)
                attr(b, "label", pc->name);
            break;
        }
        case SP__PARAM_MATERIAL:
            break; /* the choices are per slot, in the objects */
        }
        sp__buf_puts(b, "/>\n");
    }
    sp__buf_puts(b, "  </parameters>\n");

    const sp_background_info *bg = scene->has_bg ? sp_database_background(db, scene->bg) : NULL;
    /* with a background: the photo's size, K and pose */
    sp__buf_printf(b, "  <image width=\"%u\" height=\"%u\" spp=\"%u\" max_bounces=\"%u\"/>\n",
                   bg ? bg->width : sc->width, bg ? bg->height : sc->height, sc->spp,
                   sc->max_bounces);

    sp__buf_puts(b, "  <camera");
    if (bg) {
        sp__buf_puts(b, " projection=\"intrinsics\"");
        attr_num(b, "fx", bg->camera.fx);
        attr_num(b, "fy", bg->camera.fy);
        attr_num(b, "cx", bg->camera.cx);
        attr_num(b, "cy", bg->camera.cy);
        attr_num(b, "skew", bg->camera.skew);
    } else if (sc->has_intrinsics) {
        sp__buf_puts(b, " projection=\"intrinsics\"");
        attr_num(b, "fx", sc->fx);
        attr_num(b, "fy", sc->fy);
        attr_num(b, "cx", sc->cx);
        attr_num(b, "cy", sc->cy);
        attr_num(b, "skew", sc->skew);
    } else {
        sp__buf_puts(b, " projection=\"perspective\"");
        attr_num(b, "fov", scene->cam[SP__CAM_FOV]);
    }
    sp__buf_puts(b, ">\n    <position>");
    nums(b, scene->cam_position, 3);
    sp__buf_puts(b, "</position>\n    <target>");
    nums(b, scene->cam_target, 3);
    sp__buf_puts(b, "</target>\n    <up>");
    nums(b, scene->cam_up, 3);
    sp__buf_puts(b, "</up>\n    <matrix>");
    nums(b, scene->cam_matrix, 16);
    sp__buf_puts(b, "</matrix>\n  </camera>\n");

    if (scene->has_env) {
        const sp_environment_info *e = sp_database_environment(db, scene->env);
        sp__buf_puts(b, "  <environment");
        attr(b, "id", e->id);
        attr(b, "file", e->file);
        attr_num(b, "rotation", scene->env_field[SP__ENV_ROTATION]);
        attr_num(b, "intensity",
                 sp__float_decimal(e->intensity) * scene->env_field[SP__ENV_INTENSITY]);
        sp__buf_puts(b, "/>\n");
    }

    /* the ground's mode: the scenario's, or its variant's <ground mode> */
    int ground_mode = s->variant && s->variant->ground_mode >= 0 ? s->variant->ground_mode
                                                                 : sc->ground_mode;
    if (ground_mode != 0) {
        sp__buf_puts(b, "  <ground");
        attr(b, "mode", ground_mode == 2 ? "catcher" : "surface");
        attr_num(b, "size", sc->ground_size_param >= 0
                                ? scene->values[sc->ground_size_param].value
                                : sc->ground_size);
        if (sc->ground_dome > 0 && ground_mode == 2) {
            attr_num(b, "dome", sc->ground_dome);
            attr_num(b, "dome_height", sc->ground_dome_height);
        }
        if (!scene->has_ground_material) {
            sp__buf_puts(b, "/>\n");
        } else {
            const sp__param *q = &sc->params[sc->ground_material_param];
            const sp_material_info *mat = sp_database_material(db, scene->ground_material);
            sp__buf_puts(b, ">\n    <slot name=\"ground\"");
            attr(b, "material", mat->id);
            attr(b, "rule", q->name);
            attr_num(b, "u", scene->values[sc->ground_material_param].u);
            sp__buf_printf(b, " candidate=\"%zu\">\n", scene->ground_position);
            material_params(b, &mat->params, mat->params.base_color);
            sp__buf_puts(b, "    </slot>\n  </ground>\n");
        }
    }

    if (bg) {
        sp__buf_puts(b, "  <background");
        attr(b, "id", bg->id);
        attr(b, "image", bg->image);
        sp__buf_printf(b, " width=\"%u\" height=\"%u\"", bg->width, bg->height);
        if (bg->depth) {
            attr(b, "depth", bg->depth);
            attr_num(b, "depth_scale", bg->depth_scale);
        }
        if (bg->occupancy)
            attr(b, "occupancy", bg->occupancy);
        if (bg->has_distortion)
            attr_nums(b, "distortion", bg->distortion, 5);
        if (bg->labels != SP_BACKGROUND_LABELS_NONE && bg->labels_file) {
            attr(b, "labels", bg->labels == SP_BACKGROUND_LABELS_COCO ? "coco" : "kitti");
            attr(b, "labels_file", bg->labels_file);
            if (bg->labels_image)
                attr(b, "labels_image", bg->labels_image);
        }
        attr(b, "colour_match", sc->colour_match ? "statistics" : "none");
        sp__buf_puts(b, "/>\n");
        if (scene->bg_sun) {
            /* the photo's sun; '.' keeps its name apart from the scenario's lights */
            double white[3] = {1, 1, 1};
            sp__buf_puts(b, "  <light name=\"background.sun\" type=\"sun\"");
            attr_nums(b, "color", white, 3);
            attr_nums(b, "direction", bg->sun_direction, 3);
            attr_num(b, "strength", bg->sun_strength);
            attr_num(b, "angle", 0.53);
            sp__buf_puts(b, "/>\n");
        }
    }

    for (size_t li = 0; li < sc->light_count; li++) {
        const sp__light *l = &sc->lights[li];
        const sp__light_res *r = &scene->lights[li];
        sp__buf_puts(b, "  <light");
        attr(b, "name", l->name);
        attr(b, "type", l->type == SP__LIGHT_SUN ? "sun" : l->type == SP__LIGHT_POINT ? "point" : "area");
        attr_nums(b, "color", l->color, 3);
        if (r->has_temperature)
            attr_num(b, "temperature", r->field[SP__LIGHT_TEMPERATURE]);
        if (l->type == SP__LIGHT_SUN) {
            attr_nums(b, "direction", r->direction, 3);
            attr_num(b, "strength", r->field[SP__LIGHT_STRENGTH]);
            attr_num(b, "angle", r->field[SP__LIGHT_ANGLE]);
        } else {
            double pos[3] = {r->field[SP__LIGHT_X], r->field[SP__LIGHT_Y], r->field[SP__LIGHT_Z]};
            attr_nums(b, "position", pos, 3);
            if (l->type == SP__LIGHT_AREA)
                attr_nums(b, "direction", r->direction, 3);
            attr_num(b, "power", r->field[SP__LIGHT_POWER]);
            if (l->type == SP__LIGHT_POINT)
                attr_num(b, "radius", r->field[SP__LIGHT_RADIUS]);
            else
                attr_num(b, "size", r->field[SP__LIGHT_SIZE]);
        }
        sp__buf_puts(b, "/>\n");
    }

    for (size_t oi = 0; oi < sc->object_count; oi++) {
        const sp__object *o = &sc->objects[oi];
        const sp__object_res *r = &scene->objects[oi];
        const sp_model_info *m = sp_database_model(db, r->model);
        const sp_class_info *cl = sp_database_class(db, m->class_index);
        const sp__scene_place *pl = scene->place;
        if (pl && !pl->present[oi])
            continue; /* beyond the count, or not placed */
        sp__buf_puts(b, "  <object");
        attr(b, "name", o->name);
        sp__buf_printf(b, " instance=\"%zu\"", oi + 1);
        attr(b, "model", m->id);
        attr(b, "class", cl->name);
        sp__buf_printf(b, " class_id=\"%u\"", (unsigned)cl->id);
        if (!o->annotated)
            sp__buf_puts(b, " annotated=\"false\"");
        if (pl && pl->items[oi].on >= 0)
            sp__buf_printf(b, " support=\"%ld\"", pl->items[oi].on + 1);
        attr_num(b, "random", r->field[SP__OBJ_RANDOM]); /* Object Info Random */
        sp__buf_puts(b, ">\n");
        if (m->geometry == SP_GEOMETRY_MESH) {
            sp__buf_puts(b, "    <mesh");
            attr(b, "file", m->mesh_file);
            sp__buf_puts(b, "/>\n");
        } else {
            sp__buf_puts(b, "    <primitive");
            attr(b, "shape", primitive_name(m->primitive));
            sp__buf_puts(b, " size=\"");
            fnums(b, &m->primitive_size, 1);
            sp__buf_puts(b, "\"");
            sp__buf_puts(b, "/>\n");
        }
        sp__buf_puts(b, "    <transform>");
        nums(b, r->matrix, 16);
        sp__buf_puts(b, "</transform>\n");
        for (size_t si = 0; si < r->slot_count; si++) {
            const sp__slot_choice *c = &r->slots[si];
            const sp_material_info *mat = sp_database_material(db, c->material);
            sp__buf_puts(b, "    <slot");
            attr(b, "name", c->slot->name);
            attr(b, "material", mat->id);
            if (c->rule >= 0) {
                attr(b, "rule", sc->params[c->rule].name);
                attr_num(b, "u", c->u);
                sp__buf_printf(b, " candidate=\"%zu\"", c->position);
            } else {
                sp__buf_puts(b, " rule=\"fixed\"");
            }
            sp__buf_puts(b, ">\n");
            float bc[3];
            memcpy(bc, mat->params.base_color, sizeof bc);
            if (c->has_color)
                for (int k = 0; k < 3; k++)
                    bc[k] = (float)c->color[k];
            if (mat->graph)
                graph_sets(b, mat->graph, c->has_color ? bc : NULL, scene, o->name, c->slot->name,
                           o->slot);
            else
                material_params(b, &mat->params, bc);
            for (size_t k = 0; k < c->effect_count; k++)
                effect(b, scene, oi, c->effects[k]);
            sp__buf_puts(b, "    </slot>\n");
        }
        sp__buf_puts(b, "  </object>\n");
    }

    placement_record(b, scene);

    /* the image processing effects that apply, in the stage's order */
    for (int kind = 0; kind < SP__POST_KIND_COUNT; kind++)
        for (size_t i = 0; i < sc->post_count; i++) {
            const sp__post_decl *d = &sc->posts[i];
            if (d->kind != kind || !scene->post_on[i])
                continue;
            const sp__post_type *t = sp__post_type_of((sp__post_kind)kind);
            const double *f = scene->post_field + i * SP__POST_MAX_FIELDS;
            size_t nf = t->field_count;
            if (kind == SP__POST_DISTORTION && d->choice == 1)
                nf = 4;   /* fisheye: k1..k4 */
            sp__buf_puts(b, "  <post");
            attr(b, "type", t->name);
            if (t->attribute)
                attr(b, t->attribute, t->choices[d->choice]);
            for (size_t k = 0; k < nf; k++)
                attr_num(b, t->fields[k].name, f[k]);
            sp__buf_puts(b, "/>\n");
        }
    sp__buf_puts(b, "</scene>\n");
    return b->failed ? SP_ERROR_OUT_OF_MEMORY : SP_OK;
}
