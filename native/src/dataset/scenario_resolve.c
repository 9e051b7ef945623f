/*
 * scenario_resolve.c - the checks that need the whole scenario, after the
 * walk: coordinate assignment, the names used by <sampling restart>,
 * <order>, overrides and effects, and the value ranges of the built-in
 * numeric parameters.
 */

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/scenario_parser.h"

void sp__scenario_assign_coordinates(sp__scenario_parser *p)
{
    /* A parameter of an object with max="M" binds M consecutive coordinates
     * (its span): instance slot k uses coord + k (the slot-1 parameter's
     * coord).  Everything else binds one (span 1). */
    sp_scenario *s = p->s;
    uint64_t maxc = 0, total = 0;
    for (size_t i = 0; i < s->param_count; i++) {
        const sp__param *q = &s->params[i];
        if (q->group >= 0)
            continue;
        total += q->span;
        if (q->explicit_coord && (uint64_t)q->coord + q->span > maxc)
            maxc = (uint64_t)q->coord + q->span;
    }
    size_t cap = (size_t)(maxc + total + 1);
    long *owner = malloc(cap * sizeof *owner);
    if (!owner) {
        p->oom = 1;
        return;
    }
    for (size_t i = 0; i < cap; i++)
        owner[i] = -1;
    for (size_t i = 0; i < s->param_count; i++) {
        sp__param *q = &s->params[i];
        if (!q->explicit_coord || q->group >= 0)
            continue;
        for (uint32_t k = 0; k < q->span; k++) {
            uint32_t c = q->coord + k;
            if (owner[c] >= 0) {
                ERR(p, q->line, "coordinate %u is bound twice: to '%s' (line %d) and to '%s'",
                    c, s->params[owner[c]].name, s->params[owner[c]].line, q->name);
                break;
            }
            owner[c] = (long)i;
        }
    }
    uint32_t next = 0;
    for (size_t i = 0; i < s->param_count; i++) {
        sp__param *q = &s->params[i];
        if (q->explicit_coord || q->group >= 0)
            continue;
        while (owner[next] >= 0)
            next++;
        /* the lowest free run of span coordinates */
        uint32_t c = next;
        for (;;) {
            uint32_t k = 0;
            while (k < q->span && owner[c + k] < 0)
                k++;
            if (k == q->span)
                break;
            c += k + 1;
        }
        q->coord = c;
        for (uint32_t k = 0; k < q->span; k++)
            owner[c + k] = (long)i;
    }
    for (size_t i = 0; i < s->param_count; i++) {
        sp__param *q = &s->params[i];
        if (q->group >= 0)
            q->coord = s->params[q->group].coord + q->instance;
    }
    uint64_t dims = 0;
    for (size_t i = 0; i < s->param_count; i++)
        if ((uint64_t)s->params[i].coord + 1 > dims)
            dims = (uint64_t)s->params[i].coord + 1;
    s->dims = dims ? (uint32_t)(dims > UINT32_MAX ? UINT32_MAX : dims) : 1;
    if (s->dims > SP_SOBOL_MAX_DIMENSIONS)
        ERR(p, 0, "the scenario needs %u coordinates; at most %u are supported",
            s->dims, SP_SOBOL_MAX_DIMENSIONS);
    free(owner);
}

/* Value ranges of the built-in numeric parameters (free parameters,
 * user.*, are checked by the tools that read them; post.NAME.FIELD by the
 * post's type, post_range).  The first
 * entry that matches a name applies. */
typedef struct value_range {
    const char *prefix, *suffix;
    double lo, hi;
    int open_lo, open_hi;
    const char *what;
} value_range;

static const value_range ranges[] = {
    {"effect.", ".on", 0, 1, 0, 0, "0 (off) or 1 (on), on from 0.5"},
    {"post.", ".on", 0, 1, 0, 0, "0 (off) or 1 (on), on from 0.5"},
    {"effect.", ".amount", 0, 1, 0, 0, "an amount in [0, 1]"},
    {"effect.", ".scale", 0, INFINITY, 1, 0, "a feature size > 0 (metres)"},
    {"effect.", ".contrast", 0, 1, 0, 0, "a contrast in [0, 1]"},
    {"effect.", ".seed", 0, 4294967295.0, 0, 0, "a seed in [0, 4294967295]"},
    {"effect.", ".color-variation", 0, 1, 0, 0, "a color variation in [0, 1]"},
    {"effect.", ".extent-min", 0, 1, 0, 0, "a height fraction in [0, 1]"},
    {"effect.", ".extent-max", 0, 1, 0, 0, "a height fraction in [0, 1]"},
    {"effect.", ".angle", -INFINITY, INFINITY, 0, 0, "an angle (degrees)"},
    {"camera.", ".distance", 0, INFINITY, 1, 0, "a distance > 0 (metres)"},
    {"camera.", ".fov", 0, 180, 1, 1, "an angle in (0, 180) degrees"},
    {"", ".scale", 0, INFINITY, 1, 0, "a scale > 0"},
    {"ground.", ".size", 0, INFINITY, 1, 0, "a size > 0 (metres, the ground's edge)"},
    {"environment.", ".intensity", 0, INFINITY, 0, 0, "an intensity >= 0"},
    {"light.", ".strength", 0, INFINITY, 0, 0, "a strength >= 0"},
    {"light.", ".power", 0, INFINITY, 0, 0, "a power >= 0 (watts)"},
    {"light.", ".radius", 0, INFINITY, 0, 0, "a radius >= 0 (metres)"},
    {"light.", ".size", 0, INFINITY, 0, 0, "a size >= 0 (metres)"},
    {"light.", ".angle", 0, 180, 0, 0, "an angle in [0, 180] degrees"},
    {"light.", ".temperature", 0, INFINITY, 1, 0, "a temperature > 0 (kelvin)"},
};

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

static int is_free_param(const char *name)
{
    /* free: user.* and graph inputs OBJECT.material.SLOT.input.NAME (their
     * ranges are the graph's own) */
    return strncmp(name, "user.", 5) == 0 ||
           (strstr(name, ".material.") && strstr(name, ".input."));
}

/* The range of a post.NAME.FIELD parameter, from the post's type; 0 when
 * the name is no post field (post.NAME.on has the effect range). */
static int post_range(const sp_scenario *s, const char *name, value_range *out)
{
    if (strncmp(name, "post.", 5) != 0)
        return 0;
    const char *pn = name + 5, *dot = strchr(pn, '.');
    if (!dot)
        return 0;
    for (size_t i = 0; i < s->post_count; i++) {
        const sp__post_decl *d = &s->posts[i];
        if (strlen(d->name) != (size_t)(dot - pn) || strncmp(d->name, pn, (size_t)(dot - pn)))
            continue;
        int f = sp__post_field_index((sp__post_kind)d->kind, dot + 1);
        if (f < 0)
            return 0;
        const sp__post_field *pf = &sp__post_type_of((sp__post_kind)d->kind)->fields[f];
        *out = (value_range){"post.", "", pf->lo, pf->hi, pf->open_lo, pf->open_hi, pf->what};
        return 1;
    }
    return 0;
}

static void check_range(sp__scenario_parser *p, const sp__param *q, const sp__dist *d, int line)
{
    if (q->kind != SP__PARAM_NUMBER || is_free_param(q->name))
        return;
    /* a distribution that is invalid in itself has been reported already */
    if (sp__dist_prepare((sp__dist *)d, NULL) != 0)
        return;
    long qi = q - p->s->params;
    if (q->object >= 0 && p->s->objects[q->object].count_param == qi) {
        /* OBJECT.count: rounded to the nearest integer, in [0, max] */
        double lo, hi;
        sp__dist_support(d, &lo, &hi);
        uint32_t max = p->s->objects[q->object].max;
        if (!(floor(lo + 0.5) >= 0) || !(floor(hi + 0.5) <= (double)max)) {
            char a[32], b[32];
            sp__snprintf(a, sizeof a, "%g", lo);
            sp__snprintf(b, sizeof b, "%g", hi);
            ERR(p, line, "%s must be a number of instances in [0, max=%u], but its "
                "distribution reaches [%s, %s]", q->name, max, a, b);
        }
        return;
    }
    value_range pr;
    int is_post = post_range(p->s, q->name, &pr);
    for (size_t r = 0; r < sizeof ranges / sizeof *ranges + 1; r++) {
        const value_range *vr = r == 0 ? (is_post ? &pr : NULL) : &ranges[r - 1];
        if (!vr || !ends_with(q->name, vr->suffix) ||
            strncmp(q->name, vr->prefix, strlen(vr->prefix)) != 0)
            continue;
        double lo, hi;
        sp__dist_support(d, &lo, &hi);
        int bad = (vr->open_lo ? !(lo > vr->lo) : !(lo >= vr->lo)) ||
                  (vr->open_hi ? !(hi < vr->hi) : !(hi <= vr->hi));
        if (bad) {
            char a[32], b[32];
            sp__snprintf(a, sizeof a, "%g", lo);
            sp__snprintf(b, sizeof b, "%g", hi);
            ERR(p, line, "%s must be %s, but its distribution reaches [%s, %s]%s", q->name,
                vr->what, a, b,
                d->kind == SP__DIST_NORMAL ? " (give the normal min and max bounds)" : "");
        }
        return;
    }
}

static int override_fits(const sp__param *q, const sp__override *o)
{
    if (o->has_palette_node && q->kind != SP__PARAM_MATERIAL)
        return 0;
    if (q->kind == SP__PARAM_NUMBER)
        return o->is_dist;
    if (q->kind == SP__PARAM_COLOR)
        return 0;
    return !o->is_dist;
}

/* With a <background> the camera, the image size and the ground are the
 * photo's (docs/format-scenario.md#background): what the scenario says of
 * them is refused where it is said; placement on real geometry needs one. */
static void check_background(sp__scenario_parser *p)
{
    sp_scenario *s = p->s;
    if (!s->has_background) {
        for (size_t oi = 0; oi < s->object_count; oi++) {
            const sp__place_decl *d = s->objects[oi].place;
            if (s->objects[oi].slot != 0 || !d)
                continue;
            if (d->geometry)
                ERR(p, d->geometry_line, "object '%s': <%s> places on the photo's geometry: "
                    "the scenario needs a <background>", s->objects[oi].name,
                    d->geometry == SP__GEOM_TRAJECTORY ? "trajectory" : "plane");
            if (d->occupancy)
                ERR(p, d->line, "object '%s': <place occupancy=\"true\">: the occupancy map "
                    "is a background's; the scenario needs a <background>", s->objects[oi].name);
            if (d->inside == 1)
                ERR(p, d->line, "object '%s': <place inside=\"true\">: the view is a "
                    "background's photo; the scenario needs a <background> (without one, "
                    "use <camera><framing>)", s->objects[oi].name);
        }
        return;
    }
    for (int f = 0; f < SP__CAM_FIELDS; f++) {
        int q = s->camera_field[f];
        if (q >= 0)
            ERR(p, s->params[q].line, "%s: the camera is the background's (its K and pose, "
                "line %d): the camera's orbit does not apply; remove it", s->params[q].name,
                s->background_line);
    }
    if (s->has_intrinsics)
        ERR(p, s->camera_line, "<camera><intrinsics>: the camera is the background's (its K, "
            "line %d); remove them", s->background_line);
    if (s->cam_aim != SP__AIM_NONE || s->has_framing)
        ERR(p, s->has_framing ? s->framing_line : s->aim_line,
            "<camera %s>: the camera is the background's (line %d) and does not move; use "
            "<place inside=\"true\"> to keep objects in the photo's view",
            s->has_framing ? "<framing>" : "aim", s->background_line);
    if (s->image_size_line)
        ERR(p, s->image_size_line, "<image width height>: the image has the background's "
            "size (line %d); give only spp and max_bounces", s->background_line);
    if (s->ground_mode == 1)
        ERR(p, s->ground_line, "<ground mode=\"surface\">: with a <background> (line %d) the "
            "ground is the photo's: mode=\"catcher\" (the default) or \"none\"",
            s->background_line);
    if (!s->ground_line) {
        s->ground_mode = 2;   /* the default with a background: a shadow catcher */
        s->ground_size = 1000;   /* a street photo shows the road far away */
    }
}

void sp__scenario_resolve_names(sp__scenario_parser *p, xmlNodePtr root)
{
    sp_scenario *s = p->s;
    for (xmlNodePtr c = sp__xml_first_child(root); c; c = sp__xml_next(c)) {
        if (sp__xml_is(c, "sampling")) {
            char *r = sp__xml_attr(c, "restart");
            if (r) {
                long i = sp__scenario_find_param(s, r);
                if (i < 0 || (s->params[i].kind != SP__PARAM_MODEL &&
                              s->params[i].kind != SP__PARAM_BACKGROUND))
                    ERR(p, sp__xml_line(c),
                        "restart=\"%s\": not a model parameter or the background of this "
                        "scenario (give OBJECT.model, e.g. \"%s.model\", or \"background\")",
                        r, s->object_count ? s->objects[0].name : "car");
                else {
                    s->restart = 1;
                    s->restart_param = (size_t)i;
                    s->restart_line = sp__xml_line(c);
                }
                free(r);
            }
        } else if (sp__xml_is(c, "order")) {
            if (s->order_line) {
                ERR(p, sp__xml_line(c), "only one <order> is allowed (first at line %d)",
                    s->order_line);
                continue;
            }
            s->order_line = sp__xml_line(c);
            sp__strlist by = {0};
            char *v = sp__xml_attr(c, "by");
            if (v && sp__strlist_split(&by, v) != SP_OK)
                p->oom = 1;
            free(v);
            s->order_params = calloc(by.count ? by.count : 1, sizeof *s->order_params);
            if (!s->order_params)
                p->oom = 1;
            for (size_t k = 0; s->order_params && k < by.count; k++) {
                long i = sp__scenario_find_param(s, by.items[k]);
                if (i < 0)
                    ERR(p, s->order_line, "<order by>: unknown parameter '%s'", by.items[k]);
                else
                    s->order_params[s->order_count++] = (size_t)i;
            }
            sp__strlist_free(&by);
        }
    }
    sp__split *lists[2] = {s->splits, s->variants};
    size_t counts[2] = {s->split_count, s->variant_count};
    for (int l = 0; l < 2; l++)
        for (size_t k = 0; k < counts[l]; k++)
            for (size_t j = 0; j < lists[l][k].override_count; j++) {
                sp__override *o = &lists[l][k].overrides[j];
                long i = sp__scenario_find_param(s, o->param_name);
                if (i < 0) {
                    ERR(p, o->line, "unknown parameter '%s' (it must be declared in the scenario to be overridden)",
                        o->param_name);
                    continue;
                }
                o->param = (size_t)i;
                if (s->params[i].kind == SP__PARAM_COLOR)
                    ERR(p, o->line,
                        "'%s' is drawn from a palette: override the material rule '%s' "
                        "with a new <palette> instead",
                        o->param_name, s->params[s->params[i].material_param].name);
                else if (o->has_palette_node && s->params[i].kind != SP__PARAM_MATERIAL)
                    ERR(p, o->line, "'%s': palettes apply to material rules only",
                        o->param_name);
                else if (!override_fits(&s->params[i], o))
                    ERR(p, o->line, "'%s' is a %s parameter: override it with %s",
                        o->param_name,
                        s->params[i].kind == SP__PARAM_NUMBER ? "numeric" : "selection",
                        s->params[i].kind == SP__PARAM_NUMBER
                            ? "a distribution or <set>"
                            : "filters and weights (classes, tags, ids, <weight>)");
            }
    for (int l = 0; l < 2; l++)
        for (size_t k = 0; k < counts[l]; k++)
            for (size_t j = 0; j < lists[l][k].disable_count; j++) {
                sp__disable *d = &lists[l][k].disables[j];
                size_t e = 0;
                if (d->effect_name) {
                    while (e < s->effect_count && strcmp(s->effects[e].name, d->effect_name))
                        e++;
                    if (e == s->effect_count)
                        ERR(p, d->line, "<disable effect=\"%s\">: the scenario has no <effect "
                            "name=\"%s\">", d->effect_name, d->effect_name);
                    else
                        d->effect = e;
                } else {
                    while (e < s->post_count && strcmp(s->posts[e].name, d->post_name))
                        e++;
                    if (e == s->post_count)
                        ERR(p, d->line, "<disable post=\"%s\">: the scenario has no <post "
                            "name=\"%s\">", d->post_name, d->post_name);
                    else
                        d->effect = e;
                }
            }
    /* <place><on object>: an object declared earlier (its instances are
     * placed first); <camera aim="instance" object> */
    for (size_t oi = 0; oi < s->object_count; oi++) {
        sp__object *o = &s->objects[oi];
        if (o->slot != 0 || !o->place || !o->place->on_support)
            continue;
        size_t k = 0;
        while (k < s->object_count && strcmp(s->objects[k].name, o->place->support_object))
            k++;
        if (k == s->object_count)
            ERR(p, o->place->line, "object '%s': <on object=\"%s\">: unknown support: the "
                "scenario has no object '%s'", o->name, o->place->support_object,
                o->place->support_object);
        else if (k >= oi)
            ERR(p, o->place->line, "object '%s': <on object=\"%s\">: the support must be "
                "declared before the objects standing on it", o->name, o->place->support_object);
        else
            o->place->support_first = s->objects[k].first;
    }
    if (s->cam_aim == SP__AIM_INSTANCE && s->aim_object) {
        size_t k = 0;
        while (k < s->object_count && strcmp(s->objects[k].name, s->aim_object))
            k++;
        if (k == s->object_count)
            ERR(p, s->aim_line, "<camera aim=\"instance\" object=\"%s\">: the scenario has "
                "no object '%s'", s->aim_object, s->aim_object);
        else
            s->aim_first = k;
    }
    check_background(p);
    for (size_t e = 0; e < s->effect_count; e++) {
        const sp__effect *fx = &s->effects[e];
        for (size_t k = 0; k < fx->objects.count; k++) {
            int found = 0;
            for (size_t o = 0; o < s->object_count && !found; o++)
                found = strcmp(s->objects[o].name, fx->objects.items[k]) == 0;
            if (!found)
                ERR(p, fx->line, "effect '%s': objects: the scenario has no object '%s'",
                    fx->name, fx->objects.items[k]);
        }
    }
    /* a variant's <ground mode>: the scenario's ground in another mode */
    for (size_t v = 0; v < s->variant_count; v++) {
        const sp__split *sv = &s->variants[v];
        if (sv->ground_mode < 0)
            continue;
        if (!s->ground_line)
            ERR(p, sv->ground_line, "variant '%s': <ground mode>: the scenario has no <ground> "
                "to change (declare one, mode=\"none\" for none by default)", sv->name);
        else if (sv->ground_mode == 1 && !s->has_ground_material)
            ERR(p, sv->ground_line, "variant '%s': <ground mode=\"surface\"> needs the "
                "scenario's <ground> to have a <material>", sv->name);
    }
}

void sp__scenario_check_ranges(sp__scenario_parser *p)
{
    sp_scenario *s = p->s;
    for (size_t i = 0; i < s->param_count; i++)
        check_range(p, &s->params[i], &s->params[i].dist, s->params[i].line);
    sp__split *lists[2] = {s->splits, s->variants};
    size_t counts[2] = {s->split_count, s->variant_count};
    for (int l = 0; l < 2; l++)
        for (size_t k = 0; k < counts[l]; k++)
            for (size_t j = 0; j < lists[l][k].override_count; j++) {
                const sp__override *o = &lists[l][k].overrides[j];
                if (o->is_dist && sp__scenario_find_param(s, o->param_name) >= 0)
                    check_range(p, &s->params[o->param], &o->dist, o->line);
            }
}
