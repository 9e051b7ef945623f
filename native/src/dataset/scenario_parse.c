/*
 * scenario_parse.c - the walk over a scenario document: every element that
 * declares parameters (camera, objects, environment, lights, params,
 * effects, post, splits and variants and their overrides) becomes
 * sp__param entries in document order, with their distributions or
 * selections.  Coordinates are assigned afterwards (scenario_resolve.c).
 */

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/effect_types.h"
#include "dataset/scenario_parser.h"
#include "dataset/settle.h"

/* attribute helpers -------------------------------------------------------- */

static int attr_double(sp__scenario_parser *p, xmlNodePtr n, const char *name, double *out)
{
    char *v = sp__xml_attr(n, name);
    if (!v)
        return 0;
    int ok = sp__parse_double(v, out) == 0;
    if (!ok)
        ERR(p, sp__xml_line(n), "<%s %s=\"%s\">: not a finite number",
            sp__xml_name(n), name, v);
    free(v);
    return ok ? 1 : -1;
}

static int attr_u64(sp__scenario_parser *p, xmlNodePtr n, const char *name, uint64_t *out)
{
    char *v = sp__xml_attr(n, name);
    if (!v)
        return 0;
    char *end = NULL;
    errno = 0;
    unsigned long long x = strtoull(v, &end, 10);
    int ok = v[0] >= '0' && v[0] <= '9' && end && *end == '\0' && errno == 0;
    if (!ok)
        ERR(p, sp__xml_line(n), "<%s %s=\"%s\">: not an integer in 0 .. 2^64-1",
            sp__xml_name(n), name, v);
    else
        *out = (uint64_t)x;
    free(v);
    return ok ? 1 : -1;
}

static double *attr_numbers(sp__scenario_parser *p, xmlNodePtr n, const char *name,
                            size_t *count)
{
    *count = 0;
    char *v = sp__xml_attr(n, name);
    if (!v)
        return NULL;
    sp__strlist toks = {0};
    if (sp__strlist_split(&toks, v) != SP_OK) {
        p->oom = 1;
        free(v);
        return NULL;
    }
    double *out = calloc(toks.count ? toks.count : 1, sizeof *out);
    if (!out)
        p->oom = 1;
    for (size_t i = 0; out && i < toks.count; i++) {
        if (sp__parse_double(toks.items[i], &out[i]) != 0) {
            ERR(p, sp__xml_line(n), "<%s %s>: '%s' is not a finite number",
                sp__xml_name(n), name, toks.items[i]);
            free(out);
            out = NULL;
        }
    }
    if (out)
        *count = toks.count;
    sp__strlist_free(&toks);
    free(v);
    return out;
}

static void attr_tokens(sp__scenario_parser *p, xmlNodePtr n, const char *name,
                        sp__strlist *list)
{
    char *v = sp__xml_attr(n, name);
    if (!v)
        return;
    if (sp__strlist_split(list, v) != SP_OK)
        p->oom = 1;
    sp__strlist_sort_unique(list);
    free(v);
}

/* distributions ------------------------------------------------------------- */

int sp__scenario_is_distribution(xmlNodePtr n)
{
    static const char *const names[] = {"uniform", "loguniform", "normal",
                                        "choice", "tabular", "fixed"};
    for (size_t i = 0; i < sizeof names / sizeof *names; i++)
        if (sp__xml_is(n, names[i]))
            return 1;
    return 0;
}

static void parse_distribution(sp__scenario_parser *p, xmlNodePtr n, const char *pname,
                               sp__dist *d)
{
    memset(d, 0, sizeof *d);
    d->min = -INFINITY;
    d->max = INFINITY;
    int line = sp__xml_line(n);
    int errors_before = p->errors; /* check this one even after earlier problems */
    if (sp__xml_is(n, "uniform") || sp__xml_is(n, "loguniform")) {
        d->kind = sp__xml_is(n, "uniform") ? SP__DIST_UNIFORM : SP__DIST_LOGUNIFORM;
        attr_double(p, n, "min", &d->min);
        attr_double(p, n, "max", &d->max);
    } else if (sp__xml_is(n, "normal")) {
        d->kind = SP__DIST_NORMAL;
        attr_double(p, n, "mean", &d->mean);
        attr_double(p, n, "stddev", &d->stddev);
        attr_double(p, n, "min", &d->min);
        attr_double(p, n, "max", &d->max);
    } else if (sp__xml_is(n, "fixed")) {
        d->kind = SP__DIST_FIXED;
        attr_double(p, n, "value", &d->value);
    } else if (sp__xml_is(n, "choice") || sp__xml_is(n, "tabular")) {
        d->kind = sp__xml_is(n, "choice") ? SP__DIST_CHOICE : SP__DIST_TABULAR;
        d->values = attr_numbers(p, n, "values", &d->n);
        if (d->kind == SP__DIST_TABULAR) {
            size_t nw = 0;
            d->weights = attr_numbers(p, n, "weights", &nw);
            if (d->weights && d->values && nw != d->n)
                ERR(p, line, "%s: <tabular> has %zu values but %zu weights",
                    pname, d->n, nw);
        }
    }
    const char *why = NULL;
    if (p->errors == errors_before && sp__dist_prepare(d, &why) != 0)
        ERR(p, line, "%s: <%s>: %s", pname, sp__xml_name(n), why);
}

/* params --------------------------------------------------------------------- */

static long add_param(sp__scenario_parser *p, xmlNodePtr n, const char *name,
                      sp__param_kind kind)
{
    sp_scenario *s = p->s;
    long group = p->instance > 0 ? sp__scenario_find_param(s, name) : -1;
    if (group < 0 && sp__scenario_find_param(s, name) >= 0) {
        long prev = sp__scenario_find_param(s, name);
        ERR(p, sp__xml_line(n), "parameter '%s' is already defined at line %d",
            name, s->params[prev].line);
        return -1;
    }
    if (sp__grow((void **)&s->params, &s->param_capacity, s->param_count + 1,
                 sizeof *s->params) != SP_OK) {
        p->oom = 1;
        return -1;
    }
    sp__param *q = &s->params[s->param_count];
    memset(q, 0, sizeof *q);
    q->name = sp__strdup(name);
    if (!q->name) {
        p->oom = 1;
        return -1;
    }
    q->kind = kind;
    q->line = sp__xml_line(n);
    q->object = -1;
    q->material_param = -1;
    q->span = 1;
    q->group = group;
    q->instance = group >= 0 ? p->instance : 0;
    if (group >= 0)
        s->params[group].span = p->instance + 1;
    uint64_t c = 0;
    if (attr_u64(p, n, "coord", &c) == 1) {
        if (c >= SP_SOBOL_MAX_DIMENSIONS)
            ERR(p, q->line, "%s: coordinate %llu is beyond the %u supported",
                name, (unsigned long long)c, SP_SOBOL_MAX_DIMENSIONS);
        else {
            q->coord = (uint32_t)c;
            q->explicit_coord = 1;
        }
    }
    return (long)s->param_count++;
}

static long parse_numeric(sp__scenario_parser *p, xmlNodePtr n, const char *name)
{
    long i = add_param(p, n, name, SP__PARAM_NUMBER);
    if (i < 0)
        return -1;
    xmlNodePtr d = sp__xml_first_child(n);
    if (d && sp__scenario_is_distribution(d))
        parse_distribution(p, d, name, &p->s->params[i].dist);
    return i;
}

static void parse_weights_palette(sp__scenario_parser *p, xmlNodePtr n, sp__selection *sel,
                                  const char *pname, xmlNodePtr *palette_node)
{
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
        if (sp__xml_is(c, "weight")) {
            sp__weight w = {0};
            w.line = sp__xml_line(c);
            char *v;
            if ((v = sp__xml_attr(c, "id")))
                w.key = SP__W_ID;
            else if ((v = sp__xml_attr(c, "class")))
                w.key = SP__W_CLASS;
            else if ((v = sp__xml_attr(c, "tag")))
                w.key = SP__W_TAG;
            w.name = v;
            attr_double(p, c, "value", &w.value);
            if (w.value < 0)
                ERR(p, w.line, "%s: a weight must not be negative", pname);
            sp__weight *nw = realloc(sel->weights,
                                     (sel->weight_count + 1) * sizeof *nw);
            if (!nw) {
                free(w.name);
                p->oom = 1;
                return;
            }
            sel->weights = nw;
            sel->weights[sel->weight_count++] = w;
        } else if (sp__xml_is(c, "palette")) {
            if (palette_node)
                *palette_node = c;
            char *mode = sp__xml_attr(c, "mode");
            sel->palette_filter = mode && strcmp(mode, "filter") == 0;
            free(mode);
            sel->palette_tolerance = 0.1;
            attr_double(p, c, "tolerance", &sel->palette_tolerance);
            if (sel->palette_tolerance < 0)
                ERR(p, sp__xml_line(c), "%s: palette tolerance must not be negative", pname);
            for (xmlNodePtr col = sp__xml_first_child(c); col; col = sp__xml_next(col)) {
                sp__palette_color pc = {{0, 0, 0}, 1.0, NULL};
                size_t k = 0;
                double *rgb = attr_numbers(p, col, "rgb", &k);
                if (rgb && k == 3)
                    memcpy(pc.rgb, rgb, sizeof pc.rgb);
                else if (rgb)
                    ERR(p, sp__xml_line(col), "%s: a palette color needs 3 numbers (r g b), got %zu", pname, k);
                free(rgb);
                for (int j = 0; j < 3; j++)
                    if (pc.rgb[j] < 0)
                        ERR(p, sp__xml_line(col), "%s: color components must not be negative", pname);
                attr_double(p, col, "weight", &pc.weight);
                if (pc.weight < 0)
                    ERR(p, sp__xml_line(col), "%s: a palette weight must not be negative", pname);
                pc.name = sp__xml_attr(col, "name");
                sp__palette_color *np = realloc(sel->palette,
                                                (sel->palette_count + 1) * sizeof *np);
                if (!np) {
                    free(pc.name);
                    p->oom = 1;
                    return;
                }
                sel->palette = np;
                sel->palette[sel->palette_count++] = pc;
            }
        }
    }
}

static void parse_filters(sp__scenario_parser *p, xmlNodePtr n, sp__selection *sel)
{
    attr_tokens(p, n, "classes", &sel->classes);
    attr_tokens(p, n, "tags", &sel->tags);
    attr_tokens(p, n, "ids", &sel->ids);
}

/* A palette in override mode becomes its own COLOR parameter: tabular over
 * the palette entries, with its own coordinate. */
static void add_color_param(sp__scenario_parser *p, long mat, xmlNodePtr palette,
                            int errors_before)
{
    sp_scenario *s = p->s;
    char *name = sp__asprintf("%s.color", s->params[mat].name);
    if (!name) {
        p->oom = 1;
        return;
    }
    long c = add_param(p, palette, name, SP__PARAM_COLOR);
    free(name);
    if (c < 0)
        return;
    sp__param *mp = &s->params[mat], *cp = &s->params[c];
    size_t n = mp->sel.palette_count;
    cp->material_param = (int)mat;
    cp->dist.kind = SP__DIST_TABULAR;
    cp->dist.n = n;
    cp->dist.values = calloc(n, sizeof(double));
    cp->dist.weights = calloc(n, sizeof(double));
    if (!cp->dist.values || !cp->dist.weights) {
        p->oom = 1;
        return;
    }
    for (size_t i = 0; i < n; i++) {
        cp->dist.values[i] = (double)i;
        cp->dist.weights[i] = mp->sel.palette[i].weight;
    }
    const char *why;
    if (p->errors == errors_before && sp__dist_prepare(&cp->dist, &why) != 0)
        ERR(p, cp->line, "%s: palette: %s", cp->name, why);
    mp->color_param = (size_t)c;
    mp->has_color_param = 1;
}

static long parse_selection(sp__scenario_parser *p, xmlNodePtr n, const char *name,
                            sp__param_kind kind, int object)
{
    long i = add_param(p, n, name, kind);
    if (i < 0)
        return -1;
    sp__param *q = &p->s->params[i];
    q->object = object;
    parse_filters(p, n, &q->sel);
    xmlNodePtr palette = NULL;
    int errors_before = p->errors;
    parse_weights_palette(p, n, &p->s->params[i].sel, name, &palette);
    q = &p->s->params[i];
    if (palette && !q->sel.palette_filter)
        add_color_param(p, i, palette, errors_before);
    else if (palette) {
        char *pc = sp__xml_attr(palette, "coord");
        if (pc)
            ERR(p, sp__xml_line(palette),
                "%s: a palette in filter mode draws no value, so it takes no coord", name);
        free(pc);
    }
    return i;
}

static void parse_camera(sp__scenario_parser *p, xmlNodePtr n)
{
    sp_scenario *s = p->s;
    /* aim="group|instance" (docs/format-scenario.md#aim-and-framing) */
    char *aim = sp__xml_attr(n, "aim");
    s->aim_line = sp__xml_line(n);
    if (aim && strcmp(aim, "group") == 0)
        s->cam_aim = SP__AIM_GROUP;
    else if (aim && strcmp(aim, "instance") == 0)
        s->cam_aim = SP__AIM_INSTANCE;
    free(aim);
    s->aim_object = sp__xml_attr(n, "object");
    if (s->cam_aim == SP__AIM_INSTANCE && !s->aim_object)
        ERR(p, s->aim_line, "<camera aim=\"instance\">: name the object (object=\"...\")");
    if (s->cam_aim != SP__AIM_INSTANCE && s->aim_object)
        ERR(p, s->aim_line, "<camera object>: only with aim=\"instance\"");
    if (s->cam_aim == SP__AIM_INSTANCE) {
        long i = add_param(p, n, "camera.aim", SP__PARAM_NUMBER);
        if (i >= 0) {
            sp__param *q = &s->params[i];
            q->explicit_coord = 0;
            q->dist.kind = SP__DIST_UNIFORM;
            q->dist.min = 0;
            q->dist.max = 1;
            sp__dist_prepare(&q->dist, NULL);
            s->aim_param = (int)i;
        }
    }
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
        if (sp__xml_is(c, "framing")) {
            if (s->has_framing)
                ERR(p, sp__xml_line(c), "<camera> has more than one <framing>");
            s->has_framing = 1;
            s->framing_line = sp__xml_line(c);
            s->framing_attempts = 16;
            char *in = sp__xml_attr(c, "inside");
            s->framing_inside = in && strcmp(in, "true") == 0;
            free(in);
            attr_double(p, c, "visible", &s->framing_visible);
            if (!(s->framing_visible >= 0 && s->framing_visible <= 1))
                ERR(p, s->framing_line, "<framing visible>: give a fraction in [0, 1]");
            uint64_t a;
            if (attr_u64(p, c, "attempts", &a) == 1) {
                if (a < 1 || a > 10000)
                    ERR(p, s->framing_line, "<framing attempts>: give 1 to 10000 tries");
                else
                    s->framing_attempts = (unsigned)a;
            }
            continue;
        }
        if (sp__xml_is(c, "intrinsics")) {
            if (s->has_intrinsics)
                ERR(p, sp__xml_line(c), "<camera> has more than one <intrinsics>");
            s->has_intrinsics = 1;
            attr_double(p, c, "fx", &s->fx);
            attr_double(p, c, "fy", &s->fy);
            attr_double(p, c, "cx", &s->cx);
            attr_double(p, c, "cy", &s->cy);
            attr_double(p, c, "skew", &s->skew);
            if (!(s->fx > 0) || !(s->fy > 0))
                ERR(p, sp__xml_line(c), "camera intrinsics: fx and fy must be positive");
            continue;
        }
        int f = sp__scenario_field_index(sp__cam_field_names, SP__CAM_FIELDS, sp__xml_name(c));
        if (f < 0)
            continue; /* the schema has rejected it */
        char *name = sp__asprintf("camera.%s", sp__xml_name(c));
        if (!name) {
            p->oom = 1;
            return;
        }
        long i = parse_numeric(p, c, name);
        free(name);
        if (i >= 0)
            s->camera_field[f] = (int)i;
    }
    if (s->has_intrinsics && s->camera_field[SP__CAM_FOV] >= 0)
        ERR(p, sp__xml_line(n), "<camera>: give either <fov> or <intrinsics>, not both");
}

/* <place collide settle settle_time> (docs/format-scenario.md#mesh-collisions,
 * #settling). */
static void parse_place_physics(sp__scenario_parser *p, xmlNodePtr n, sp__place_decl *d,
                                const char *oname)
{
    char *v = sp__xml_attr(n, "collide");
    d->collide_mesh = v && strcmp(v, "mesh") == 0;
    free(v);
    v = sp__xml_attr(n, "settle");
    d->settle = v && strcmp(v, "true") == 0;
    free(v);
    d->settle_time = 2.0;
    attr_double(p, n, "settle_time", &d->settle_time);
    if (!(d->settle_time > 0 && d->settle_time <= 60))
        ERR(p, d->line, "%s: <place settle_time>: give 0 to 60 seconds (more than 0)", oname);
    if (d->settle && !sp__settle_available())
        ERR(p, d->line, "%s: <place settle>: this synthpipe is built without the Open Dynamics "
            "Engine (SP_WITH_ODE=OFF), so it cannot settle objects", oname);
}

/* <place>: a region on the ground or <on object>, spacing, tries, resting
 * (docs/format-scenario.md#place). */
static sp__place_decl *parse_place(sp__scenario_parser *p, xmlNodePtr n, const char *oname)
{
    sp__place_decl *d = calloc(1, sizeof *d);
    if (!d) {
        p->oom = 1;
        return NULL;
    }
    d->line = sp__xml_line(n);
    d->attempts = 32;
    d->rest = 1;
    d->along = 1;
    attr_double(p, n, "spacing", &d->spacing);
    if (!(d->spacing >= 0))
        ERR(p, d->line, "%s: <place spacing>: must not be negative", oname);
    uint64_t a;
    if (attr_u64(p, n, "attempts", &a) == 1) {
        if (a < 1 || a > 100000)
            ERR(p, d->line, "%s: <place attempts>: give 1 to 100000 tries", oname);
        else
            d->attempts = (unsigned)a;
    }
    char *v = sp__xml_attr(n, "rest");
    if (v && strcmp(v, "false") == 0)
        d->rest = 0;
    free(v);
    v = sp__xml_attr(n, "heading");
    if (v && strcmp(v, "free") == 0)
        d->along = 0;
    free(v);
    parse_place_physics(p, n, d, oname);
    v = sp__xml_attr(n, "occupancy");
    d->occupancy = v && strcmp(v, "true") == 0;
    free(v);
    v = sp__xml_attr(n, "inside");
    d->inside = !v ? -1 : strcmp(v, "true") == 0;
    free(v);
    xmlNodePtr c = sp__xml_first_child(n);
    if (!c)
        return d; /* the schema requires one */
    int line = sp__xml_line(c);
    d->geometry_line = line;
    sp__region *r = &d->region;
    size_t npts = 0;
    if (sp__xml_is(c, "trajectory") || sp__xml_is(c, "plane")) {
        /* real geometry of the scenario's <background> (sampler_place.c) */
        if (sp__xml_is(c, "trajectory")) {
            d->geometry = SP__GEOM_TRAJECTORY;
            attr_tokens(p, c, "names", &d->trajectories);
            attr_double(p, c, "width", &d->width);
            if (!(d->width >= 0) || !isfinite(d->width))
                ERR(p, line, "%s: <trajectory width>: a width of 0 or more metres", oname);
        } else {
            d->geometry = SP__GEOM_PLANE;
            char *k = sp__xml_attr(c, "kind");
            d->plane_kind = !k || strcmp(k, "horizontal") == 0 ? SP__PLANE_KIND_HORIZONTAL
                            : strcmp(k, "vertical") == 0       ? SP__PLANE_KIND_VERTICAL
                                                               : SP__PLANE_KIND_ANY;
            free(k);
        }
        return d;
    }
    if (sp__xml_is(c, "on")) {
        d->on_support = 1;
        d->support_object = sp__xml_attr(c, "object");
        char *surf = sp__xml_attr(c, "surface");
        if (surf && sp__strlist_split(&d->support_surfaces, surf) != SP_OK)
            p->oom = 1;
        free(surf);
        if (!d->support_object)
            p->oom = 1;
        return d;
    }
    if (sp__xml_is(c, "rect")) {
        r->kind = SP__REGION_RECT;
        double *lo = attr_numbers(p, c, "min", &npts);
        if (lo && npts == 2)
            memcpy(r->min, lo, sizeof r->min);
        else
            ERR(p, line, "%s: <rect min>: give 2 numbers (x y)", oname);
        free(lo);
        double *hi = attr_numbers(p, c, "max", &npts);
        if (hi && npts == 2)
            memcpy(r->max, hi, sizeof r->max);
        else
            ERR(p, line, "%s: <rect max>: give 2 numbers (x y)", oname);
        free(hi);
    } else if (sp__xml_is(c, "disk")) {
        r->kind = SP__REGION_DISK;
        double *ce = attr_numbers(p, c, "center", &npts);
        if (ce && npts == 2)
            memcpy(r->center, ce, sizeof r->center);
        else if (ce)
            ERR(p, line, "%s: <disk center>: give 2 numbers (x y)", oname);
        free(ce);
        attr_double(p, c, "radius", &r->radius);
        attr_double(p, c, "inner", &r->inner);
    } else {
        r->kind = sp__xml_is(c, "polygon") ? SP__REGION_POLYGON : SP__REGION_POLYLINE;
        r->pts = attr_numbers(p, c, "points", &npts);
        if (r->pts && npts % 2)
            ERR(p, line, "%s: <%s points>: give pairs of numbers (x y x y ...), got %zu numbers",
                oname, sp__xml_name(c), npts);
        r->npts = npts / 2;
        if (r->kind == SP__REGION_POLYLINE)
            attr_double(p, c, "width", &r->width);
    }
    const char *why = sp__region_prepare(r);
    if (why)
        ERR(p, line, "%s: <%s>: %s", oname, sp__xml_name(c), why);
    return d;
}

static void parse_object_slot(sp__scenario_parser *p, xmlNodePtr n, char *oname,
                              uint32_t islot, size_t first, uint32_t max, uint32_t fixed_count,
                              int annotated);

static void parse_object(sp__scenario_parser *p, xmlNodePtr n)
{
    sp_scenario *s = p->s;
    char *oname = sp__xml_attr(n, "name");
    if (!oname) {
        p->oom = 1;
        return;
    }
    for (size_t i = 0; i < s->object_count; i++)
        if (strcmp(s->objects[i].name, oname) == 0) {
            /* once, against the first definition */
            ERR(p, sp__xml_line(n), "object '%s' is already defined at line %d",
                oname, s->objects[i].line);
            break;
        }
    if (strchr(oname, '.'))
        ERR(p, sp__xml_line(n), "object name '%s': '.' is not allowed in object names "
            "(it separates the parts of parameter names)", oname);
    if (strcmp(oname, "camera") == 0 || strcmp(oname, "environment") == 0 ||
        strcmp(oname, "light") == 0 || strcmp(oname, "effect") == 0 ||
        strcmp(oname, "post") == 0 || strcmp(oname, "user") == 0)
        ERR(p, sp__xml_line(n), "object name '%s' is reserved", oname);
    /* instances: max, count, annotated */
    uint64_t max = 1, count = 0;
    int has_max = attr_u64(p, n, "max", &max) == 1;
    int has_count = attr_u64(p, n, "count", &count) == 1;
    int has_count_elem = 0;
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c))
        has_count_elem |= sp__xml_is(c, "count");
    if (!has_max)
        max = has_count ? count : 1;
    if (has_count && has_count_elem)
        ERR(p, sp__xml_line(n), "object '%s': give either count=\"N\" or <count>, not both", oname);
    if (has_count_elem && !has_max)
        ERR(p, sp__xml_line(n), "object '%s': a <count> distribution needs the declared "
            "maximum max=\"M\" (it reserves the coordinates of M instances)", oname);
    if (max < 1 || max > 4096) {
        ERR(p, sp__xml_line(n), "object '%s': max=\"%llu\": give 1 to 4096 instances", oname,
            (unsigned long long)max);
        max = 1;
    }
    if (has_count && count > max)
        ERR(p, sp__xml_line(n), "object '%s': count=\"%llu\" exceeds max=\"%llu\"", oname,
            (unsigned long long)count, (unsigned long long)max);
    char *an = sp__xml_attr(n, "annotated");
    int annotated = !(an && strcmp(an, "false") == 0);
    free(an);
    size_t first = s->object_count;
    /* instance slots 2..M repeat the walk quietly: their problems are the
     * first slot's */
    sp_diagnostics *loud = p->diag, *quiet = NULL;
    for (uint32_t k = 0; k < (uint32_t)max && !p->oom; k++) {
        char *nm = k == 0 ? oname : sp__strdup(oname);
        if (!nm) {
            p->oom = 1;
            break;
        }
        if (k == 1) {
            if (sp_diagnostics_new(&quiet) != SP_OK) {
                free(nm);
                p->oom = 1;
                break;
            }
            p->diag = quiet;
        }
        p->instance = k;
        parse_object_slot(p, n, nm, k, first, (uint32_t)max,
                          has_count ? (uint32_t)count : (uint32_t)max, annotated);
    }
    p->instance = 0;
    p->diag = loud;
    sp_diagnostics_free(quiet);
}

static void parse_object_slot(sp__scenario_parser *p, xmlNodePtr n, char *oname,
                              uint32_t islot, size_t first, uint32_t max, uint32_t fixed_count,
                              int annotated)
{
    sp_scenario *s = p->s;
    sp__object *no = realloc(s->objects, (s->object_count + 1) * sizeof *no);
    if (!no) {
        free(oname);
        p->oom = 1;
        return;
    }
    s->objects = no;
    size_t oi = s->object_count++;
    sp__object *o = &s->objects[oi];
    memset(o, 0, sizeof *o);
    o->name = oname;
    o->line = sp__xml_line(n);
    for (int f = 0; f < SP__OBJ_FIELDS; f++)
        o->field[f] = -1;
    o->max = max;
    o->slot = islot;
    o->first = first;
    o->count_param = -1;
    o->fixed_count = fixed_count;
    o->annotated = annotated;
    o->place_param[0] = o->place_param[1] = o->place_param[2] = -1;
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
        char *name = NULL;
        if (sp__xml_is(c, "model")) {
            name = sp__asprintf("%s.model", oname);
            long i = name ? parse_selection(p, c, name, SP__PARAM_MODEL, (int)oi) : -1;
            if (i >= 0)
                s->objects[oi].model_param = (size_t)i;
        } else if (sp__xml_is(c, "material")) {
            char *slot = sp__xml_attr(c, "slot");
            name = slot ? sp__asprintf("%s.material.%s", oname, slot) : NULL;
            long i = name ? parse_selection(p, c, name, SP__PARAM_MATERIAL, (int)oi) : -1;
            /* <input name="N">: an exposed input of graph materials,
             * OBJECT.material.SLOT.input.N (docs/format-graph.md) */
            for (xmlNodePtr in = sp__xml_first_child(c); in && name; in = sp__xml_next(in)) {
                if (!sp__xml_is(in, "input"))
                    continue;
                char *iname = sp__xml_attr(in, "name");
                char *pname = iname ? sp__asprintf("%s.input.%s", name, iname) : NULL;
                if (!pname)
                    p->oom = 1;
                else
                    parse_numeric(p, in, pname);
                free(pname);
                free(iname);
            }
            if (i >= 0) {
                s->params[i].slot = slot;
                slot = NULL;
                size_t *nm = realloc(s->objects[oi].material_params,
                                     (s->objects[oi].material_count + 1) * sizeof *nm);
                if (!nm)
                    p->oom = 1;
                else {
                    s->objects[oi].material_params = nm;
                    nm[s->objects[oi].material_count++] = (size_t)i;
                }
            }
            free(slot);
        } else if (sp__xml_is(c, "count")) {
            if (islot == 0) {
                name = sp__asprintf("%s.count", oname);
                long i = name ? parse_numeric(p, c, name) : -1;
                if (i >= 0) {
                    s->objects[oi].count_param = (int)i;
                    s->params[i].object = (int)oi;
                }
            } else {
                name = sp__strdup("");
            }
        } else if (sp__xml_is(c, "place")) {
            if (s->objects[oi].place) {
                ERR(p, sp__xml_line(c), "object '%s': only one <place> is allowed", oname);
                continue;
            }
            if (islot == 0)
                s->objects[oi].place = parse_place(p, c, oname);
            else
                s->objects[oi].place = s->objects[first].place;
            static const char *const st[3] = {"s", "t", "plane"};
            int nplace = s->objects[oi].place &&
                                 s->objects[oi].place->geometry == SP__GEOM_PLANE ? 3 : 2;
            for (int k = 0; k < nplace && !p->oom; k++) {
                char *pn = sp__asprintf("%s.place.%s", oname, st[k]);
                long i = pn ? add_param(p, c, pn, SP__PARAM_NUMBER) : -1;
                if (!pn)
                    p->oom = 1;
                free(pn);
                if (i < 0)
                    continue;
                sp__param *q = &s->params[i];
                q->dist.kind = SP__DIST_UNIFORM;
                q->dist.min = 0;
                q->dist.max = 1;
                sp__dist_prepare(&q->dist, NULL);
                s->objects[oi].place_param[k] = (int)i;
            }
            name = sp__strdup("");
        } else {
            int f = sp__scenario_field_index(sp__obj_field_names, SP__OBJ_FIELDS, sp__xml_name(c));
            if (f < 0)
                continue;
            name = sp__asprintf("%s.%s", oname, sp__xml_name(c));
            long i = name ? parse_numeric(p, c, name) : -1;
            if (i >= 0)
                s->objects[oi].field[f] = (int)i;
        }
        if (!name)
            p->oom = 1;
        free(name);
    }
    o = &s->objects[oi];
    if (o->place && !o->place->on_support &&
        (o->field[SP__OBJ_X] >= 0 || o->field[SP__OBJ_Y] >= 0))
        ERR(p, o->line, "object '%s': <x> and <y> are given by <place>; remove them", oname);
    if (o->place && o->place->on_support && o->field[SP__OBJ_X] >= 0)
        ERR(p, o->line, "object '%s': <x> and <y> are given by <place>; remove them", oname);
}

/* <background ids tags colour_match>[<weight>]: the photo, by one
 * coordinate like the environment (docs/format-scenario.md#background). */
static void parse_background(sp__scenario_parser *p, xmlNodePtr n)
{
    sp_scenario *s = p->s;
    if (s->has_background) {
        ERR(p, sp__xml_line(n), "only one <background> is allowed (first at line %d)",
            s->background_line);
        return;
    }
    long i = parse_selection(p, n, "background", SP__PARAM_BACKGROUND, -1);
    if (i < 0)
        return;
    s->has_background = 1;
    s->background_param = (size_t)i;
    s->background_line = sp__xml_line(n);
    char *cm = sp__xml_attr(n, "colour_match");
    s->colour_match = cm && strcmp(cm, "statistics") == 0;
    free(cm);
}

static void parse_environment(sp__scenario_parser *p, xmlNodePtr n)
{
    sp_scenario *s = p->s;
    if (s->has_environment) {
        ERR(p, sp__xml_line(n), "only one <environment> is allowed");
        return;
    }
    s->environment_line = sp__xml_line(n);
    long e = parse_selection(p, n, "environment", SP__PARAM_ENVIRONMENT, -1);
    if (e < 0)
        return;
    s->has_environment = 1;
    s->environment_param = (size_t)e;
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
        int f = sp__scenario_field_index(sp__env_field_names, SP__ENV_FIELDS, sp__xml_name(c));
        if (f < 0)
            continue;
        char *name = sp__asprintf("environment.%s", sp__xml_name(c));
        long i = name ? parse_numeric(p, c, name) : -1;
        if (!name)
            p->oom = 1;
        free(name);
        if (i >= 0)
            s->env_field[f] = (int)i;
    }
}

/* <ground mode size dome dome_height>[<size>][<material/>]
 * (docs/format-scenario.md#ground): the material rule ground.material draws
 * by the tag rule (binding, sampler.c); <size> makes the edge the numeric
 * parameter ground.size. */
static int ground_attr_positive(sp__scenario_parser *p, xmlNodePtr n, const char *name,
                                const char *what, double *out)
{
    char *v = sp__xml_attr(n, name);
    if (!v)
        return 0;
    if (sp__parse_double(v, out) != 0 || !(*out > 0) || !isfinite(*out))
        ERR(p, sp__xml_line(n), "<ground %s=\"%s\">: the %s must be a positive number of "
            "metres", name, v, what);
    free(v);
    return 1;
}

static void parse_ground(sp__scenario_parser *p, xmlNodePtr n)
{
    sp_scenario *s = p->s;
    if (s->ground_line) {
        ERR(p, sp__xml_line(n), "only one <ground> is allowed (first at line %d)",
            s->ground_line);
        return;
    }
    s->ground_line = sp__xml_line(n);
    char *mode = sp__xml_attr(n, "mode");
    s->ground_mode = !mode ? 0 : strcmp(mode, "surface") == 0 ? 1
                               : strcmp(mode, "catcher") == 0 ? 2 : 0;
    s->ground_size = 100;
    int size_attr = ground_attr_positive(p, n, "size", "size", &s->ground_size);
    int dome = ground_attr_positive(p, n, "dome", "dome radius", &s->ground_dome);
    s->ground_dome_height = 1.7;
    int dome_height = ground_attr_positive(p, n, "dome_height", "dome height",
                                           &s->ground_dome_height);
    if (dome && s->ground_mode != 2)
        ERR(p, s->ground_line, "<ground dome>: the environment is projected onto a shadow "
            "catcher: give mode=\"catcher\"");
    if (dome_height && !dome)
        ERR(p, s->ground_line, "<ground dome_height>: give the dome radius too (dome=\"R\")");
    if (!dome)
        s->ground_dome = s->ground_dome_height = 0;
    xmlNodePtr m = NULL;
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
        if (sp__xml_is(c, "material")) {
            m = c;
        } else if (sp__xml_is(c, "size")) {
            if (size_attr)
                ERR(p, sp__xml_line(c), "<ground>: give the size as the attribute or as "
                    "<size>, not both");
            long i = parse_numeric(p, c, "ground.size");
            if (i >= 0)
                s->ground_size_param = (int)i;
        }
    }
    if (m && strcmp(mode ? mode : "", "none") == 0)
        ERR(p, sp__xml_line(m), "<ground mode=\"none\"> has no material");
    else if (!m && s->ground_mode == 1)
        ERR(p, s->ground_line, "<ground mode=\"surface\"> needs a <material> (e.g. "
            "<material tags=\"asphalt\"/>): the tags its material may have");
    else if (m) {
        long i = parse_selection(p, m, "ground.material", SP__PARAM_MATERIAL, -1);
        if (i >= 0) {
            sp__param *q = &s->params[i];
            if (q->sel.classes.count)
                ERR(p, sp__xml_line(m), "ground.material: classes apply to models only");
            if (!q->sel.tags.count && !q->sel.ids.count)
                ERR(p, sp__xml_line(m), "ground.material: give the tags (or ids) of the "
                    "materials the ground may have, e.g. tags=\"asphalt\"");
            q->slot = sp__strdup("ground");
            if (!q->slot)
                p->oom = 1;
            s->has_ground_material = 1;
            s->ground_material_param = (size_t)i;
        }
    }
    if (s->ground_size_param >= 0 && strcmp(mode ? mode : "", "none") == 0)
        ERR(p, s->ground_line, "<ground mode=\"none\"> has no size");
    free(mode);
}

/* Which fields each light type takes. */
static int light_field_allowed(sp__light_type t, int f)
{
    switch (f) {
    case SP__LIGHT_TEMPERATURE:
        return 1;
    case SP__LIGHT_AZIMUTH:
    case SP__LIGHT_ELEVATION:
    case SP__LIGHT_STRENGTH:
    case SP__LIGHT_ANGLE:
        return t == SP__LIGHT_SUN;
    case SP__LIGHT_X:
    case SP__LIGHT_Y:
    case SP__LIGHT_Z:
    case SP__LIGHT_POWER:
        return t != SP__LIGHT_SUN;
    case SP__LIGHT_RADIUS:
        return t == SP__LIGHT_POINT;
    case SP__LIGHT_SIZE:
        return t == SP__LIGHT_AREA;
    }
    return 0;
}

static void parse_light(sp__scenario_parser *p, xmlNodePtr n)
{
    sp_scenario *s = p->s;
    char *lname = sp__xml_attr(n, "name");
    char *type = sp__xml_attr(n, "type");
    if (!lname || !type) {
        free(lname);
        free(type);
        p->oom = 1;
        return;
    }
    if (strchr(lname, '.'))
        ERR(p, sp__xml_line(n), "light name '%s': '.' is not allowed in light names "
            "(it separates the parts of parameter names)", lname);
    for (size_t i = 0; i < s->light_count; i++)
        if (strcmp(s->lights[i].name, lname) == 0) {
            ERR(p, sp__xml_line(n), "light '%s' is already defined at line %d",
                lname, s->lights[i].line);
            break;
        }
    sp__light *nl = realloc(s->lights, (s->light_count + 1) * sizeof *nl);
    if (!nl) {
        free(lname);
        free(type);
        p->oom = 1;
        return;
    }
    s->lights = nl;
    size_t li = s->light_count++;
    sp__light *l = &s->lights[li];
    memset(l, 0, sizeof *l);
    l->name = lname;
    l->line = sp__xml_line(n);
    l->type = strcmp(type, "sun") == 0     ? SP__LIGHT_SUN
              : strcmp(type, "point") == 0 ? SP__LIGHT_POINT
                                           : SP__LIGHT_AREA;
    free(type);
    l->color[0] = l->color[1] = l->color[2] = 1.0;
    size_t k = 0;
    double *col = attr_numbers(p, n, "color", &k);
    if (col && k == 3) {
        memcpy(l->color, col, sizeof l->color);
        if (col[0] < 0 || col[1] < 0 || col[2] < 0)
            ERR(p, l->line, "light '%s': color components must not be negative", lname);
    } else if (col)
        ERR(p, l->line, "light '%s': color needs 3 numbers (r g b)", lname);
    free(col);
    for (int f = 0; f < SP__LIGHT_FIELDS; f++)
        l->field[f] = -1;
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
        int f = sp__scenario_field_index(sp__light_field_names, SP__LIGHT_FIELDS, sp__xml_name(c));
        if (f < 0)
            continue;
        if (!light_field_allowed(s->lights[li].type, f)) {
            ERR(p, sp__xml_line(c), "light '%s': a %s light has no <%s>",
                s->lights[li].name,
                s->lights[li].type == SP__LIGHT_SUN ? "sun"
                : s->lights[li].type == SP__LIGHT_POINT ? "point" : "area",
                sp__xml_name(c));
            continue;
        }
        char *name = sp__asprintf("light.%s.%s", s->lights[li].name, sp__xml_name(c));
        long i = name ? parse_numeric(p, c, name) : -1;
        if (!name)
            p->oom = 1;
        free(name);
        if (i >= 0)
            s->lights[li].field[f] = (int)i;
    }
}

/* <probability value="p"/> of an <effect> or <post>: the parameter NAME
 * (NAME.on) as a tabular 1 (on, weight p) / 0 (off, weight 1 - p) over its
 * own coordinate.  Returns its index, -1 on error. */
static long parse_probability(sp__scenario_parser *p, xmlNodePtr c, const char *name)
{
    long i = add_param(p, c, name, SP__PARAM_NUMBER);
    if (i < 0)
        return i;
    double pr = 1;
    int errors_before = p->errors;
    attr_double(p, c, "value", &pr);
    if (p->errors == errors_before && !(pr >= 0 && pr <= 1))
        ERR(p, sp__xml_line(c), "%s: <probability value=\"%g\">: a "
            "probability must be between 0 and 1", name, pr);
    sp__dist *d = &p->s->params[i].dist;
    d->kind = SP__DIST_TABULAR;
    d->n = 2;
    d->values = calloc(2, sizeof(double));
    d->weights = calloc(2, sizeof(double));
    if (!d->values || !d->weights) {
        p->oom = 1;
        return i;
    }
    /* on (1) for u < p, off (0) from p on */
    d->values[0] = 1;
    d->values[1] = 0;
    d->weights[0] = pr >= 0 && pr <= 1 ? pr : 1;
    d->weights[1] = 1 - d->weights[0];
    const char *why;
    if (sp__dist_prepare(d, &why) != 0)
        ERR(p, sp__xml_line(c), "%s: %s", name, why);
    return i;
}

static void parse_effect(sp__scenario_parser *p, xmlNodePtr n)
{
    sp_scenario *s = p->s;
    char *ename = sp__xml_attr(n, "name");
    char *type = sp__xml_attr(n, "type");
    if (!ename || !type) {
        free(ename);
        free(type);
        p->oom = 1;
        return;
    }
    int line = sp__xml_line(n);
    if (strchr(ename, '.'))
        ERR(p, line, "effect name '%s': '.' is not allowed in effect names "
            "(it separates the parts of parameter names)", ename);
    for (size_t i = 0; i < s->effect_count; i++)
        if (strcmp(s->effects[i].name, ename) == 0) {
            ERR(p, line, "effect '%s' is already defined at line %d", ename,
                s->effects[i].line);
            break;
        }
    sp__effect *ne = realloc(s->effects, (s->effect_count + 1) * sizeof *ne);
    if (!ne) {
        free(ename);
        free(type);
        p->oom = 1;
        return;
    }
    s->effects = ne;
    size_t ei = s->effect_count++;
    sp__effect *e = &s->effects[ei];
    memset(e, 0, sizeof *e);
    e->name = ename;
    e->line = line;
    sp__effect_type t = SP__EFFECT_DIRT;
    sp__effect_type_parse(type, &t); /* the schema has checked the name */
    free(type);
    e->type = (int)t;
    char *space = sp__xml_attr(n, "space");
    e->space = space && strcmp(space, "world") == 0 ? SP__EFFECT_SPACE_WORLD
                                                    : SP__EFFECT_SPACE_OBJECT;
    free(space);
    size_t k = 0;
    double *col = attr_numbers(p, n, "color", &k);
    if (col && k == 3) {
        memcpy(e->color, col, sizeof e->color);
        e->has_color = 1;
        if (col[0] < 0 || col[1] < 0 || col[2] < 0)
            ERR(p, line, "effect '%s': color components must not be negative", ename);
    } else if (col)
        ERR(p, line, "effect '%s': color needs 3 numbers (r g b), got %zu", ename, k);
    free(col);
    attr_tokens(p, n, "classes", &e->classes);
    attr_tokens(p, n, "objects", &e->objects);
    attr_tokens(p, n, "materials", &e->materials);
    attr_tokens(p, n, "tags", &e->tags);
    for (int f = 0; f < SP__FX_FIELDS; f++)
        e->field[f] = -1;
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
        int probability = sp__xml_is(c, "probability");
        int f = probability ? SP__FX_ON
                            : sp__scenario_field_index(sp__fx_field_names, SP__FX_FIELDS, sp__xml_name(c));
        if (f < 0 || (f == SP__FX_ON && !probability))
            continue; /* the schema has rejected it */
        char *name = sp__asprintf("effect.%s.%s", ename, sp__fx_field_names[f]);
        if (!name) {
            p->oom = 1;
            return;
        }
        long i = probability ? parse_probability(p, c, name) : parse_numeric(p, c, name);
        free(name);
        if (i >= 0)
            s->effects[ei].field[f] = (int)i;
    }
}

/* <post name="N" type="T" [model|curve]> with its fields and <probability>
 * (docs/format-scenario.md#post).  One <post> per type: the stage runs the
 * types in a fixed order. */
static void parse_post(sp__scenario_parser *p, xmlNodePtr n)
{
    sp_scenario *s = p->s;
    char *pname = sp__xml_attr(n, "name");
    char *type = sp__xml_attr(n, "type");
    if (!pname || !type) {
        free(pname);
        free(type);
        p->oom = 1;
        return;
    }
    int line = sp__xml_line(n);
    sp__post_kind kind = SP__POST_BLUR;
    sp__post_kind_parse(type, &kind); /* the schema has checked the name */
    free(type);
    const sp__post_type *t = sp__post_type_of(kind);
    if (strchr(pname, '.'))
        ERR(p, line, "post name '%s': '.' is not allowed in post names "
            "(it separates the parts of parameter names)", pname);
    /* each duplicate is reported once, against the first definition */
    for (size_t i = 0; i < s->post_count; i++)
        if (strcmp(s->posts[i].name, pname) == 0) {
            ERR(p, line, "post '%s' is already defined at line %d", pname, s->posts[i].line);
            break;
        }
    for (size_t i = 0; i < s->post_count; i++)
        if (s->posts[i].kind == (int)kind) {
            ERR(p, line, "post '%s': a <post type=\"%s\"> is already defined at line %d "
                "('%s'); the stage applies each type once, in a fixed order",
                pname, t->name, s->posts[i].line, s->posts[i].name);
            break;
        }
    sp__post_decl *np = realloc(s->posts, (s->post_count + 1) * sizeof *np);
    if (!np) {
        free(pname);
        p->oom = 1;
        return;
    }
    s->posts = np;
    size_t pi = s->post_count++;
    sp__post_decl *d = &s->posts[pi];
    memset(d, 0, sizeof *d);
    d->name = pname;
    d->line = line;
    d->kind = (int)kind;
    d->on = -1;
    for (int f = 0; f < SP__POST_MAX_FIELDS; f++)
        d->field[f] = -1;
    if (t->attribute) {
        char *v = sp__xml_attr(n, t->attribute);
        if (v) {
            int ch = sp__post_choice_index(kind, v);
            if (ch < 0)
                ERR(p, line, "post '%s': %s=\"%s\" is not one of %s%s%s", pname,
                    t->attribute, v, t->choices[0], t->choices[1] ? ", " : "",
                    t->choices[1] ? t->choices[1] : "");
            d->choice = ch < 0 ? 0 : ch;
        }
        free(v);
    }
    static const char *const other_attrs[] = {"model", "curve"};
    for (size_t a = 0; a < 2; a++)
        if ((!t->attribute || strcmp(t->attribute, other_attrs[a])) &&
            xmlHasProp(n, (const xmlChar *)other_attrs[a]))
            ERR(p, line, "post '%s': a %s has no %s attribute", pname, t->name, other_attrs[a]);
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
        int probability = sp__xml_is(c, "probability");
        int f = probability ? -1 : sp__post_field_index(kind, sp__xml_name(c));
        if (!probability && f < 0)
            continue; /* explained before the schema (explain_and_validate) */
        if (f >= 0 && kind == SP__POST_DISTORTION && d->choice == 1 && f >= 4)
            ERR(p, sp__xml_line(c), "post '%s': the fisheye model has the coefficients "
                "k1 k2 k3 k4 only, not %s", pname, t->fields[f].name);
        char *name = sp__asprintf("post.%s.%s", pname, probability ? "on" : t->fields[f].name);
        if (!name) {
            p->oom = 1;
            return;
        }
        long i = probability ? parse_probability(p, c, name) : parse_numeric(p, c, name);
        free(name);
        if (i >= 0 && probability)
            s->posts[pi].on = (int)i;
        else if (i >= 0)
            s->posts[pi].field[f] = (int)i;
    }
}

static void parse_overrides(sp__scenario_parser *p, xmlNodePtr n, sp__split *sp)
{
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
        if (sp__xml_is(c, "disable")) {
            sp__disable *nd = realloc(sp->disables, (sp->disable_count + 1) * sizeof *nd);
            if (!nd) {
                p->oom = 1;
                return;
            }
            sp->disables = nd;
            sp__disable *d = &sp->disables[sp->disable_count];
            memset(d, 0, sizeof *d);
            d->line = sp__xml_line(c);
            d->effect_name = sp__xml_attr(c, "effect");
            d->post_name = sp__xml_attr(c, "post");
            if (!d->effect_name && !d->post_name) {
                p->oom = 1;   /* the schema requires one of them */
                return;
            }
            sp->disable_count++;
            const char *what = d->effect_name ? "effect" : "post";
            const char *dn = d->effect_name ? d->effect_name : d->post_name;
            for (size_t j = 0; j + 1 < sp->disable_count; j++) {
                const char *other = d->effect_name ? sp->disables[j].effect_name
                                                   : sp->disables[j].post_name;
                if (other && strcmp(other, dn) == 0) {
                    ERR(p, d->line, "%s '%s' is already disabled at line %d", what, dn,
                        sp->disables[j].line);
                    break;
                }
            }
            continue;
        }
        int is_set = sp__xml_is(c, "set");
        if (!is_set && !sp__xml_is(c, "override"))
            continue;
        sp__override *no = realloc(sp->overrides, (sp->override_count + 1) * sizeof *no);
        if (!no) {
            p->oom = 1;
            return;
        }
        sp->overrides = no;
        sp__override *o = &sp->overrides[sp->override_count++];
        memset(o, 0, sizeof *o);
        o->line = sp__xml_line(c);
        o->param_name = sp__xml_attr(c, "param");
        if (!o->param_name) {
            p->oom = 1;
            return;
        }
        for (size_t j = 0; j + 1 < sp->override_count; j++)
            if (strcmp(sp->overrides[j].param_name, o->param_name) == 0) {
                ERR(p, o->line, "'%s' is already overridden at line %d",
                    o->param_name, sp->overrides[j].line);
                break;
            }
        if (is_set) {
            o->is_dist = 1;
            o->dist.kind = SP__DIST_FIXED;
            int errors_before = p->errors;
            attr_double(p, c, "value", &o->dist.value);
            const char *why;
            if (p->errors == errors_before && sp__dist_prepare(&o->dist, &why) != 0)
                ERR(p, o->line, "%s: %s", o->param_name, why);
            continue;
        }
        xmlNodePtr d = sp__xml_first_child(c);
        if (d && sp__scenario_is_distribution(d)) {
            o->is_dist = 1;
            parse_distribution(p, d, o->param_name, &o->dist);
        } else {
            xmlNodePtr palette = NULL;
            parse_filters(p, c, &o->sel);
            parse_weights_palette(p, c, &o->sel, o->param_name, &palette);
            char *pc = palette ? sp__xml_attr(palette, "coord") : NULL;
            if (pc)
                ERR(p, sp__xml_line(palette),
                    "%s: a palette in an override keeps the coordinate of the one it "
                    "replaces; remove coord", o->param_name);
            free(pc);
            o->has_palette_node = palette != NULL;
        }
    }
}

static void parse_split(sp__scenario_parser *p, xmlNodePtr n, int variant)
{
    sp_scenario *s = p->s;
    sp__split **arr = variant ? &s->variants : &s->splits;
    size_t *cnt = variant ? &s->variant_count : &s->split_count;
    char *name = sp__xml_attr(n, "name");
    if (!name) {
        p->oom = 1;
        return;
    }
    /* Split names become folders (OUT/<split>/); variant names are kept to
     * the same rule: '.' and '..' would name OUT itself or its parent. */
    if (strcmp(name, ".") == 0 || strcmp(name, "..") == 0)
        ERR(p, sp__xml_line(n), "%s name '%s': '.' and '..' are not allowed (the name "
            "becomes a folder of the output)", variant ? "variant" : "split", name);
    for (size_t i = 0; i < *cnt; i++)
        if (strcmp((*arr)[i].name, name) == 0) {
            ERR(p, sp__xml_line(n), "%s '%s' is already defined at line %d",
                variant ? "variant" : "split", name, (*arr)[i].line);
            break;
        }
    sp__split *na = realloc(*arr, (*cnt + 1) * sizeof *na);
    if (!na) {
        free(name);
        p->oom = 1;
        return;
    }
    *arr = na;
    sp__split *sp = &na[(*cnt)++];
    memset(sp, 0, sizeof *sp);
    sp->name = name;
    sp->line = sp__xml_line(n);
    sp->samples = s->samples;
    sp->seed = s->seed;
    sp->pools = SP_POOL_ALL;
    sp->offset = UINT64_MAX; /* default: after the previous splits */
    if (!variant) {
        attr_u64(p, n, "samples", &sp->samples);
        attr_u64(p, n, "seed", &sp->seed);
        attr_u64(p, n, "offset", &sp->offset);
        sp__strlist pools = {0};
        attr_tokens(p, n, "pool", &pools);
        if (pools.count) {
            sp->pools = 0;
            for (size_t i = 0; i < pools.count; i++)
                sp->pools |= strcmp(pools.items[i], "train") == 0 ? SP_POOL_TRAIN
                             : strcmp(pools.items[i], "val") == 0 ? SP_POOL_VAL
                                                                  : SP_POOL_TEST;
        }
        sp__strlist_free(&pools);
    }
    parse_overrides(p, n, sp);
    sp->ground_mode = -1;
    for (xmlNodePtr c = sp__xml_first_child(n); c && variant; c = sp__xml_next(c)) {
        if (!sp__xml_is(c, "ground"))
            continue;
        if (sp->ground_line)
            ERR(p, sp__xml_line(c), "variant '%s': only one <ground> is allowed", sp->name);
        char *mode = sp__xml_attr(c, "mode"); /* the schema's none, surface, catcher */
        sp->ground_mode = !mode ? 0 : strcmp(mode, "surface") == 0 ? 1
                                    : strcmp(mode, "catcher") == 0 ? 2 : 0;
        sp->ground_line = sp__xml_line(c);
        free(mode);
    }
}

/* the document ---------------------------------------------------------- */

void sp__scenario_parse_document(sp__scenario_parser *p, xmlNodePtr root)
{
    sp_scenario *s = p->s;
    int seen_image = 0, seen_camera = 0;
    for (xmlNodePtr c = sp__xml_first_child(root); c && !p->oom; c = sp__xml_next(c)) {
        if (sp__xml_is(c, "sampling")) {
            attr_u64(p, c, "samples", &s->samples);
            attr_u64(p, c, "seed", &s->seed);
            char *seq = sp__xml_attr(c, "sequence");
            if (seq && strcmp(seq, "sobol-owen") == 0)
                s->sequence = SP_SEQUENCE_SOBOL_OWEN;
            else if (seq && strcmp(seq, "random") == 0)
                s->sequence = SP_SEQUENCE_RANDOM;
            free(seq);
            if (s->samples > UINT32_MAX)
                ERR(p, sp__xml_line(c), "samples=%llu: at most %u samples are supported",
                    (unsigned long long)s->samples, UINT32_MAX);
        } else if (sp__xml_is(c, "image")) {
            if (seen_image)
                ERR(p, sp__xml_line(c), "only one <image> is allowed (first at line %d)",
                    seen_image);
            seen_image = sp__xml_line(c);
            if (xmlHasProp(c, (const xmlChar *)"width") || xmlHasProp(c, (const xmlChar *)"height"))
                s->image_size_line = seen_image;
            static const struct { const char *name; uint64_t max; } lim[] = {
                {"width", 65536}, {"height", 65536}, {"spp", 1u << 20}, {"max_bounces", 1024}};
            uint32_t *dst[] = {&s->width, &s->height, &s->spp, &s->max_bounces};
            for (size_t k = 0; k < 4; k++) {
                uint64_t v;
                if (attr_u64(p, c, lim[k].name, &v) != 1)
                    continue;
                if (v > lim[k].max)
                    ERR(p, sp__xml_line(c), "<image %s=\"%llu\">: at most %llu", lim[k].name,
                        (unsigned long long)v, (unsigned long long)lim[k].max);
                else
                    *dst[k] = (uint32_t)v;
            }
        } else if (sp__xml_is(c, "camera")) {
            if (seen_camera)
                ERR(p, sp__xml_line(c), "only one <camera> is allowed (first at line %d)",
                    seen_camera);
            else
                parse_camera(p, c);
            seen_camera = sp__xml_line(c);
            s->camera_line = seen_camera;
        } else if (sp__xml_is(c, "object")) {
            parse_object(p, c);
        } else if (sp__xml_is(c, "environment")) {
            parse_environment(p, c);
        } else if (sp__xml_is(c, "background")) {
            parse_background(p, c);
        } else if (sp__xml_is(c, "ground")) {
            parse_ground(p, c);
        } else if (sp__xml_is(c, "light")) {
            parse_light(p, c);
        } else if (sp__xml_is(c, "param")) {
            char *name = sp__xml_attr(c, "name");
            if (name)
                parse_numeric(p, c, name);
            free(name);
        } else if (sp__xml_is(c, "effect")) {
            parse_effect(p, c);
        } else if (sp__xml_is(c, "post")) {
            parse_post(p, c);
        } else if (sp__xml_is(c, "split")) {
            parse_split(p, c, 0);
        } else if (sp__xml_is(c, "variant")) {
            parse_split(p, c, 1);
        }
    }
    if (!p->oom) {
        /* Samples per split; default offsets continue after the previous
         * splits so that splits draw disjoint points. */
        uint64_t offset = 0;
        for (size_t i = 0; i < s->split_count; i++) {
            if (s->splits[i].offset == UINT64_MAX)
                s->splits[i].offset = offset;
            offset = s->splits[i].offset + s->splits[i].samples;
            if (s->splits[i].samples > UINT32_MAX || offset > UINT32_MAX)
                ERR(p, s->splits[i].line, "split '%s': samples and offset must stay below 2^32",
                    s->splits[i].name);
        }
        if (s->split_count == 0) {
            s->splits = calloc(1, sizeof *s->splits);
            if (!s->splits || !(s->splits[0].name = sp__strdup(""))) {
                p->oom = 1;
            } else {
                s->split_count = 1;
                s->implicit_split = 1;
                s->splits[0].samples = s->samples;
                s->splits[0].seed = s->seed;
                s->splits[0].pools = SP_POOL_ALL;
            }
        }
    }
}
