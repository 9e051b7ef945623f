/*
 * scenario.c - parse and check a scenario file (docs/format-scenario.md).
 *
 * Parsing is kept apart from binding: nothing here looks at a database.  The
 * steps: safe XML read, RelaxNG validation against the embedded schema, the
 * walk that builds sp__param entries in document order, coordinate
 * assignment (explicit ones first, then the lowest free coordinate in
 * document order), and the cross checks that need the whole file (names in
 * <order>, restart, overrides).
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include <libxml/tree.h>

#include "dataset/effect_types.h"
#include "dataset/scenario_internal.h"

const char *const sp__obj_field_names[SP__OBJ_FIELDS] = {
    "yaw", "pitch", "roll", "x", "y", "z", "scale"};
const double sp__obj_field_defaults[SP__OBJ_FIELDS] = {0, 0, 0, 0, 0, 0, 1};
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

typedef struct parser {
    sp_scenario *s;
    sp_diagnostics *diag;
    const char *path;
    int errors;
    int oom;
} parser;

#define ERR(p, line, ...)                                                     \
    do {                                                                      \
        sp__diag_addf((p)->diag, (p)->path, (line), __VA_ARGS__);             \
        (p)->errors++;                                                        \
    } while (0)

static int field_index(const char *const *names, size_t n, const char *name)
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

/* attribute helpers -------------------------------------------------------- */

static int attr_double(parser *p, xmlNodePtr n, const char *name, double *out)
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

static int attr_u64(parser *p, xmlNodePtr n, const char *name, uint64_t *out)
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

static double *attr_numbers(parser *p, xmlNodePtr n, const char *name,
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

static void attr_tokens(parser *p, xmlNodePtr n, const char *name,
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

static int is_distribution(xmlNodePtr n)
{
    static const char *const names[] = {"uniform", "loguniform", "normal",
                                        "choice", "tabular", "fixed"};
    for (size_t i = 0; i < sizeof names / sizeof *names; i++)
        if (sp__xml_is(n, names[i]))
            return 1;
    return 0;
}

static void parse_distribution(parser *p, xmlNodePtr n, const char *pname,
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

static long add_param(parser *p, xmlNodePtr n, const char *name,
                      sp__param_kind kind)
{
    sp_scenario *s = p->s;
    if (sp__scenario_find_param(s, name) >= 0) {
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

static long parse_numeric(parser *p, xmlNodePtr n, const char *name)
{
    long i = add_param(p, n, name, SP__PARAM_NUMBER);
    if (i < 0)
        return -1;
    xmlNodePtr d = sp__xml_first_child(n);
    if (d && is_distribution(d))
        parse_distribution(p, d, name, &p->s->params[i].dist);
    return i;
}

static void parse_weights_palette(parser *p, xmlNodePtr n, sp__selection *sel,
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

static void parse_filters(parser *p, xmlNodePtr n, sp__selection *sel)
{
    attr_tokens(p, n, "classes", &sel->classes);
    attr_tokens(p, n, "tags", &sel->tags);
    attr_tokens(p, n, "ids", &sel->ids);
}

/* A palette in override mode becomes its own COLOR parameter: tabular over
 * the palette entries, with its own coordinate. */
static void add_color_param(parser *p, long mat, xmlNodePtr palette,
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

static long parse_selection(parser *p, xmlNodePtr n, const char *name,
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

static void parse_camera(parser *p, xmlNodePtr n)
{
    sp_scenario *s = p->s;
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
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
        int f = field_index(sp__cam_field_names, SP__CAM_FIELDS, sp__xml_name(c));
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

static void parse_object(parser *p, xmlNodePtr n)
{
    sp_scenario *s = p->s;
    char *oname = sp__xml_attr(n, "name");
    if (!oname) {
        p->oom = 1;
        return;
    }
    for (size_t i = 0; i < s->object_count; i++)
        if (strcmp(s->objects[i].name, oname) == 0)
            ERR(p, sp__xml_line(n), "object '%s' is already defined at line %d",
                oname, s->objects[i].line);
    if (strchr(oname, '.'))
        ERR(p, sp__xml_line(n), "object name '%s': '.' is not allowed in object names "
            "(it separates the parts of parameter names)", oname);
    if (strcmp(oname, "camera") == 0 || strcmp(oname, "environment") == 0 ||
        strcmp(oname, "light") == 0 || strcmp(oname, "effect") == 0 ||
        strcmp(oname, "post") == 0 || strcmp(oname, "user") == 0)
        ERR(p, sp__xml_line(n), "object name '%s' is reserved", oname);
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
        } else {
            int f = field_index(sp__obj_field_names, SP__OBJ_FIELDS, sp__xml_name(c));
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
}

static void parse_environment(parser *p, xmlNodePtr n)
{
    sp_scenario *s = p->s;
    if (s->has_environment) {
        ERR(p, sp__xml_line(n), "only one <environment> is allowed");
        return;
    }
    long e = parse_selection(p, n, "environment", SP__PARAM_ENVIRONMENT, -1);
    if (e < 0)
        return;
    s->has_environment = 1;
    s->environment_param = (size_t)e;
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
        int f = field_index(sp__env_field_names, SP__ENV_FIELDS, sp__xml_name(c));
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

static void parse_light(parser *p, xmlNodePtr n)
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
        if (strcmp(s->lights[i].name, lname) == 0)
            ERR(p, sp__xml_line(n), "light '%s' is already defined at line %d",
                lname, s->lights[i].line);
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
        int f = field_index(sp__light_field_names, SP__LIGHT_FIELDS, sp__xml_name(c));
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

static void parse_effect(parser *p, xmlNodePtr n)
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
        if (strcmp(s->effects[i].name, ename) == 0)
            ERR(p, line, "effect '%s' is already defined at line %d", ename,
                s->effects[i].line);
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
                            : field_index(sp__fx_field_names, SP__FX_FIELDS, sp__xml_name(c));
        if (f < 0 || (f == SP__FX_ON && !probability))
            continue; /* the schema has rejected it */
        char *name = sp__asprintf("effect.%s.%s", ename, sp__fx_field_names[f]);
        if (!name) {
            p->oom = 1;
            return;
        }
        long i;
        if (probability) {
            i = add_param(p, c, name, SP__PARAM_NUMBER);
            if (i >= 0) {
                double pr = 1;
                int errors_before = p->errors;
                attr_double(p, c, "value", &pr);
                if (p->errors == errors_before && !(pr >= 0 && pr <= 1))
                    ERR(p, sp__xml_line(c), "%s: <probability value=\"%g\">: a "
                        "probability must be between 0 and 1", name, pr);
                sp__dist *d = &s->params[i].dist;
                d->kind = SP__DIST_TABULAR;
                d->n = 2;
                d->values = calloc(2, sizeof(double));
                d->weights = calloc(2, sizeof(double));
                if (!d->values || !d->weights) {
                    p->oom = 1;
                } else {
                    /* on (1) for u < p, off (0) from p on */
                    d->values[0] = 1;
                    d->values[1] = 0;
                    d->weights[0] = pr >= 0 && pr <= 1 ? pr : 1;
                    d->weights[1] = 1 - d->weights[0];
                    const char *why;
                    if (sp__dist_prepare(d, &why) != 0)
                        ERR(p, sp__xml_line(c), "%s: %s", name, why);
                }
            }
        } else {
            i = parse_numeric(p, c, name);
        }
        free(name);
        if (i >= 0)
            s->effects[ei].field[f] = (int)i;
    }
}

static void parse_overrides(parser *p, xmlNodePtr n, sp__split *sp)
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
            if (!d->effect_name) {
                p->oom = 1;
                return;
            }
            sp->disable_count++;
            for (size_t j = 0; j + 1 < sp->disable_count; j++)
                if (strcmp(sp->disables[j].effect_name, d->effect_name) == 0)
                    ERR(p, d->line, "effect '%s' is already disabled at line %d",
                        d->effect_name, sp->disables[j].line);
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
            if (strcmp(sp->overrides[j].param_name, o->param_name) == 0)
                ERR(p, o->line, "'%s' is already overridden at line %d",
                    o->param_name, sp->overrides[j].line);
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
        if (d && is_distribution(d)) {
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

static void parse_split(parser *p, xmlNodePtr n, int variant)
{
    sp_scenario *s = p->s;
    sp__split **arr = variant ? &s->variants : &s->splits;
    size_t *cnt = variant ? &s->variant_count : &s->split_count;
    char *name = sp__xml_attr(n, "name");
    if (!name) {
        p->oom = 1;
        return;
    }
    for (size_t i = 0; i < *cnt; i++)
        if (strcmp((*arr)[i].name, name) == 0)
            ERR(p, sp__xml_line(n), "%s '%s' is already defined at line %d",
                variant ? "variant" : "split", name, (*arr)[i].line);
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
}

/* after the walk ---------------------------------------------------------- */

static void assign_coordinates(parser *p)
{
    sp_scenario *s = p->s;
    uint32_t maxc = 0;
    for (size_t i = 0; i < s->param_count; i++)
        if (s->params[i].explicit_coord && s->params[i].coord + 1 > maxc)
            maxc = s->params[i].coord + 1;
    size_t cap = maxc + s->param_count + 1;
    long *owner = malloc(cap * sizeof *owner);
    if (!owner) {
        p->oom = 1;
        return;
    }
    for (size_t i = 0; i < cap; i++)
        owner[i] = -1;
    for (size_t i = 0; i < s->param_count; i++) {
        sp__param *q = &s->params[i];
        if (!q->explicit_coord)
            continue;
        if (owner[q->coord] >= 0)
            ERR(p, q->line, "coordinate %u is bound twice: to '%s' (line %d) and to '%s'",
                q->coord, s->params[owner[q->coord]].name,
                s->params[owner[q->coord]].line, q->name);
        else
            owner[q->coord] = (long)i;
    }
    uint32_t next = 0;
    for (size_t i = 0; i < s->param_count; i++) {
        sp__param *q = &s->params[i];
        if (q->explicit_coord)
            continue;
        while (owner[next] >= 0)
            next++;
        q->coord = next;
        owner[next] = (long)i;
    }
    uint32_t dims = 0;
    for (size_t i = 0; i < s->param_count; i++)
        if (s->params[i].coord + 1 > dims)
            dims = s->params[i].coord + 1;
    s->dims = dims ? dims : 1;
    if (s->dims > SP_SOBOL_MAX_DIMENSIONS)
        ERR(p, 0, "the scenario needs %u coordinates; at most %u are supported",
            s->dims, SP_SOBOL_MAX_DIMENSIONS);
    free(owner);
}

/* The smallest interval holding every value a prepared distribution can
 * give. */
void sp__dist_support(const sp__dist *d, double *lo, double *hi)
{
    switch (d->kind) {
    case SP__DIST_UNIFORM:
    case SP__DIST_LOGUNIFORM:
    case SP__DIST_NORMAL:
        *lo = d->min;
        *hi = d->max;
        return;
    case SP__DIST_FIXED:
        *lo = *hi = d->value;
        return;
    case SP__DIST_CHOICE:
    case SP__DIST_TABULAR:
        *lo = INFINITY;
        *hi = -INFINITY;
        for (size_t i = 0; i < d->n; i++) {
            if (d->kind == SP__DIST_TABULAR && d->weights && !(d->weights[i] > 0))
                continue;
            if (d->values[i] < *lo)
                *lo = d->values[i];
            if (d->values[i] > *hi)
                *hi = d->values[i];
        }
        return;
    }
    *lo = -INFINITY;
    *hi = INFINITY;
}

/* Value ranges of the built-in numeric parameters (free parameters,
 * post.* user.*, are checked by the stages that read them).  The first
 * entry that matches a name applies. */
typedef struct value_range {
    const char *prefix, *suffix;
    double lo, hi;
    int open_lo, open_hi;
    const char *what;
} value_range;

static const value_range ranges[] = {
    {"effect.", ".on", 0, 1, 0, 0, "0 (off) or 1 (on), on from 0.5"},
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
    /* free: post.*, user.* and graph inputs OBJECT.material.SLOT.input.NAME */
    return strncmp(name, "post.", 5) == 0 || strncmp(name, "user.", 5) == 0 ||
           (strstr(name, ".material.") && strstr(name, ".input."));
}

static void check_range(parser *p, const sp__param *q, const sp__dist *d, int line)
{
    if (q->kind != SP__PARAM_NUMBER || is_free_param(q->name))
        return;
    /* a distribution that is invalid in itself has been reported already */
    if (sp__dist_prepare((sp__dist *)d, NULL) != 0)
        return;
    for (size_t r = 0; r < sizeof ranges / sizeof *ranges; r++) {
        const value_range *vr = &ranges[r];
        if (!ends_with(q->name, vr->suffix) ||
            strncmp(q->name, vr->prefix, strlen(vr->prefix)) != 0)
            continue;
        double lo, hi;
        sp__dist_support(d, &lo, &hi);
        int bad = (vr->open_lo ? !(lo > vr->lo) : !(lo >= vr->lo)) ||
                  (vr->open_hi ? !(hi < vr->hi) : !(hi <= vr->hi));
        if (bad) {
            char a[32], b[32];
            snprintf(a, sizeof a, "%g", lo);
            snprintf(b, sizeof b, "%g", hi);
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

static void resolve_names(parser *p, xmlNodePtr root)
{
    sp_scenario *s = p->s;
    for (xmlNodePtr c = sp__xml_first_child(root); c; c = sp__xml_next(c)) {
        if (sp__xml_is(c, "sampling")) {
            char *r = sp__xml_attr(c, "restart");
            if (r) {
                long i = sp__scenario_find_param(s, r);
                if (i < 0 || s->params[i].kind != SP__PARAM_MODEL)
                    ERR(p, sp__xml_line(c),
                        "restart=\"%s\": not a model parameter of this scenario "
                        "(give OBJECT.model, e.g. \"%s.model\")",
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
                while (e < s->effect_count && strcmp(s->effects[e].name, d->effect_name) != 0)
                    e++;
                if (e == s->effect_count)
                    ERR(p, d->line, "<disable effect=\"%s\">: the scenario has no <effect "
                        "name=\"%s\">", d->effect_name, d->effect_name);
                else
                    d->effect = e;
            }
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
    for (size_t j = 0; j < sp->disable_count; j++)
        free(sp->disables[j].effect_name);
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
    }
    free(s->objects);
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

/* Schema messages from libxml2 are exact but terse ("Element param failed
 * to validate attributes").  Before validating, explain the common mistakes
 * in the scenario's own words; schema messages on lines already explained
 * are then left out. */
typedef struct explainer {
    sp_diagnostics *diag;
    const char *path;
    int *lines;
    size_t count, capacity;
} explainer;

static void explain(explainer *e, xmlNodePtr n, const char *fmt, ...) SP__PRINTF(3, 4);
static void explain(explainer *e, xmlNodePtr n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    char *msg = sp__vasprintf(fmt, ap);
    va_end(ap);
    int line = sp__xml_line(n);
    if (msg)
        sp_diagnostics_add(e->diag, e->path, line, msg);
    free(msg);
    if (sp__grow((void **)&e->lines, &e->capacity, e->count + 1, sizeof *e->lines) == SP_OK)
        e->lines[e->count++] = line;
}

static char *names_list(const char *const *names, size_t n)
{
    sp__buf b = {0};
    for (size_t i = 0; i < n; i++) {
        sp__buf_puts(&b, i ? ", " : "");
        sp__buf_puts(&b, names[i]);
    }
    return b.data;
}

static void explain_distribution(explainer *e, xmlNodePtr owner, const char *what)
{
    xmlNodePtr d = sp__xml_first_child(owner);
    if (!d) {
        explain(e, owner, "%s needs a distribution: <uniform>, <loguniform>, <normal>, "
                          "<choice>, <tabular> or <fixed>", what);
        return;
    }
    static const struct { const char *name; const char *attrs[3]; } need[] = {
        {"uniform", {"min", "max", NULL}},     {"loguniform", {"min", "max", NULL}},
        {"normal", {"mean", "stddev", NULL}},  {"choice", {"values", NULL, NULL}},
        {"tabular", {"values", "weights", NULL}}, {"fixed", {"value", NULL, NULL}},
    };
    for (size_t k = 0; k < sizeof need / sizeof *need; k++) {
        if (!sp__xml_is(d, need[k].name))
            continue;
        for (size_t a = 0; a < 3 && need[k].attrs[a]; a++) {
            char *v = sp__xml_attr(d, need[k].attrs[a]);
            if (!v)
                explain(e, d, "%s: <%s> needs the attribute %s", what, need[k].name,
                        need[k].attrs[a]);
            free(v);
        }
        return;
    }
    explain(e, d, "%s: <%s> is not a distribution (uniform, loguniform, normal, choice, "
                  "tabular or fixed)", what, sp__xml_name(d));
}

static void explain_fields(explainer *e, xmlNodePtr parent, const char *prefix,
                           const char *const *names, size_t n, const char *const *extra,
                           size_t nextra)
{
    for (xmlNodePtr c = sp__xml_first_child(parent); c; c = sp__xml_next(c)) {
        const char *cn = sp__xml_name(c);
        if (field_index(extra, nextra, cn) >= 0)
            continue;
        if (field_index(names, n, cn) < 0) {
            char *list = names_list(names, n);
            char *more = nextra ? names_list(extra, nextra) : NULL;
            explain(e, c, "unknown parameter <%s> in <%s>; expected one of: %s%s%s", cn,
                    sp__xml_name(parent), list ? list : "", more ? ", " : "",
                    more ? more : "");
            free(list);
            free(more);
            continue;
        }
        char *what = sp__asprintf("%s%s", prefix, cn);
        explain_distribution(e, c, what ? what : cn);
        free(what);
    }
}

static int explain_and_validate(xmlDocPtr doc, const char *path, sp_diagnostics *diag)
{
    explainer e = {diag, path, NULL, 0, 0};
    xmlNodePtr root = sp__xml_root(doc);
    if (sp__xml_is(root, "scenario")) {
        static const char *const obj_extra[] = {"model", "material"};
        static const char *const cam_extra[] = {"intrinsics"};
        static const char *const env_extra[] = {"weight"};
        static const char *const fx_extra[] = {"probability"};
        for (xmlNodePtr c = sp__xml_first_child(root); c; c = sp__xml_next(c)) {
            char *nm = sp__xml_attr(c, "name");
            char *prefix = sp__asprintf("%s%s%s", sp__xml_is(c, "light")    ? "light."
                                                  : sp__xml_is(c, "effect") ? "effect."
                                                                            : "",
                                        nm ? nm : "?", ".");
            free(nm);
            if (sp__xml_is(c, "object"))
                explain_fields(&e, c, prefix ? prefix : "", sp__obj_field_names,
                               SP__OBJ_FIELDS, obj_extra, 2);
            else if (sp__xml_is(c, "camera"))
                explain_fields(&e, c, "camera.", sp__cam_field_names, SP__CAM_FIELDS,
                               cam_extra, 1);
            else if (sp__xml_is(c, "environment"))
                explain_fields(&e, c, "environment.", sp__env_field_names, SP__ENV_FIELDS,
                               env_extra, 1);
            else if (sp__xml_is(c, "light"))
                explain_fields(&e, c, prefix ? prefix : "", sp__light_field_names,
                               SP__LIGHT_FIELDS, NULL, 0);
            else if (sp__xml_is(c, "effect")) {
                char *type = sp__xml_attr(c, "type"), *en = sp__xml_attr(c, "name");
                sp__effect_type t;
                if (type && sp__effect_type_parse(type, &t) != 0)
                    explain(&e, c, "effect '%s': unknown type '%s' (the types are dirt, rust, "
                                   "scratches and icing)", en ? en : "", type);
                free(type);
                free(en);
                explain_fields(&e, c, prefix ? prefix : "", sp__fx_field_names + 1,
                               SP__FX_FIELDS - 1, fx_extra, 1);
            }
            else if (sp__xml_is(c, "param")) {
                char *name = sp__xml_attr(c, "name");
                if (!name)
                    explain(&e, c, "<param> needs a name (post.* or user.*)");
                else if (strncmp(name, "effect.", 7) == 0)
                    explain(&e, c, "'%s': effect parameters are declared by an <effect> "
                                   "element, e.g. <effect name=\"dirt\" type=\"dirt\"><amount>"
                                   "<uniform min=\"0\" max=\"0.8\"/></amount></effect> for "
                                   "effect.dirt.amount", name);
                else if (strncmp(name, "post.", 5) && strncmp(name, "user.", 5))
                    explain(&e, c, "unknown parameter '%s': free parameters are named "
                                   "post.NAME or user.NAME; built-in ones are "
                                   "elements of <camera>, <object>, <environment>, <light>, "
                                   "<effect>",
                            name);
                else
                    explain_distribution(&e, c, name);
                free(name);
            }
            free(prefix);
        }
    }
    sp_diagnostics *schema = NULL;
    int rc = -1;
    if (sp_diagnostics_new(&schema) == SP_OK) {
        rc = sp__xml_validate(doc, "scenario", path, schema);
        for (size_t i = 0; i < sp_diagnostics_count(schema); i++) {
            int line = sp_diagnostics_line(schema, i), seen = 0;
            for (size_t k = 0; k < e.count && !seen; k++)
                seen = e.lines[k] == line;
            if (!seen)
                sp_diagnostics_add(diag, sp_diagnostics_file(schema, i), line,
                                   sp_diagnostics_message(schema, i));
        }
        sp_diagnostics_free(schema);
    }
    if (e.count)
        rc = -1;
    free(e.lines);
    return rc;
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
    if (explain_and_validate(doc, path, diag) != 0) {
        sp__xml_free(doc);
        return SP_ERROR_INVALID_INPUT;
    }
    sp_scenario *s = calloc(1, sizeof *s);
    if (!s) {
        sp__xml_free(doc);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    parser p = {s, diag, path, 0, 0};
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
    for (int f = 0; f < SP__ENV_FIELDS; f++)
        s->env_field[f] = -1;
    if (!s->path || !s->name)
        p.oom = 1;

    int seen_image = 0, seen_camera = 0;
    for (xmlNodePtr c = sp__xml_first_child(root); c && !p.oom; c = sp__xml_next(c)) {
        if (sp__xml_is(c, "sampling")) {
            attr_u64(&p, c, "samples", &s->samples);
            attr_u64(&p, c, "seed", &s->seed);
            char *seq = sp__xml_attr(c, "sequence");
            if (seq && strcmp(seq, "sobol-owen") == 0)
                s->sequence = SP_SEQUENCE_SOBOL_OWEN;
            else if (seq && strcmp(seq, "random") == 0)
                s->sequence = SP_SEQUENCE_RANDOM;
            free(seq);
            if (s->samples > UINT32_MAX)
                ERR(&p, sp__xml_line(c), "samples=%llu: at most %u samples are supported",
                    (unsigned long long)s->samples, UINT32_MAX);
        } else if (sp__xml_is(c, "image")) {
            if (seen_image)
                ERR(&p, sp__xml_line(c), "only one <image> is allowed (first at line %d)",
                    seen_image);
            seen_image = sp__xml_line(c);
            static const struct { const char *name; uint64_t max; } lim[] = {
                {"width", 65536}, {"height", 65536}, {"spp", 1u << 20}, {"max_bounces", 1024}};
            uint32_t *dst[] = {&s->width, &s->height, &s->spp, &s->max_bounces};
            for (size_t k = 0; k < 4; k++) {
                uint64_t v;
                if (attr_u64(&p, c, lim[k].name, &v) != 1)
                    continue;
                if (v > lim[k].max)
                    ERR(&p, sp__xml_line(c), "<image %s=\"%llu\">: at most %llu", lim[k].name,
                        (unsigned long long)v, (unsigned long long)lim[k].max);
                else
                    *dst[k] = (uint32_t)v;
            }
        } else if (sp__xml_is(c, "camera")) {
            if (seen_camera)
                ERR(&p, sp__xml_line(c), "only one <camera> is allowed (first at line %d)",
                    seen_camera);
            else
                parse_camera(&p, c);
            seen_camera = sp__xml_line(c);
        } else if (sp__xml_is(c, "object")) {
            parse_object(&p, c);
        } else if (sp__xml_is(c, "environment")) {
            parse_environment(&p, c);
        } else if (sp__xml_is(c, "light")) {
            parse_light(&p, c);
        } else if (sp__xml_is(c, "param")) {
            char *name = sp__xml_attr(c, "name");
            if (name)
                parse_numeric(&p, c, name);
            free(name);
        } else if (sp__xml_is(c, "effect")) {
            parse_effect(&p, c);
        } else if (sp__xml_is(c, "split")) {
            parse_split(&p, c, 0);
        } else if (sp__xml_is(c, "variant")) {
            parse_split(&p, c, 1);
        }
    }
    if (!p.oom) {
        /* Samples per split; default offsets continue after the previous
         * splits so that splits draw disjoint points. */
        uint64_t offset = 0;
        for (size_t i = 0; i < s->split_count; i++) {
            if (s->splits[i].offset == UINT64_MAX)
                s->splits[i].offset = offset;
            offset = s->splits[i].offset + s->splits[i].samples;
            if (s->splits[i].samples > UINT32_MAX || offset > UINT32_MAX)
                ERR(&p, s->splits[i].line, "split '%s': samples and offset must stay below 2^32",
                    s->splits[i].name);
        }
        if (s->split_count == 0) {
            s->splits = calloc(1, sizeof *s->splits);
            if (!s->splits || !(s->splits[0].name = sp__strdup(""))) {
                p.oom = 1;
            } else {
                s->split_count = 1;
                s->implicit_split = 1;
                s->splits[0].samples = s->samples;
                s->splits[0].seed = s->seed;
                s->splits[0].pools = SP_POOL_ALL;
            }
        }
    }
    if (!p.oom) {
        assign_coordinates(&p);
        resolve_names(&p, root);
    }
    if (!p.oom) {
        for (size_t i = 0; i < s->param_count; i++)
            check_range(&p, &s->params[i], &s->params[i].dist, s->params[i].line);
        sp__split *lists[2] = {s->splits, s->variants};
        size_t counts[2] = {s->split_count, s->variant_count};
        for (int l = 0; l < 2; l++)
            for (size_t k = 0; k < counts[l]; k++)
                for (size_t j = 0; j < lists[l][k].override_count; j++) {
                    const sp__override *o = &lists[l][k].overrides[j];
                    if (o->is_dist && sp__scenario_find_param(s, o->param_name) >= 0)
                        check_range(&p, &s->params[o->param], &o->dist, o->line);
                }
    }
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
