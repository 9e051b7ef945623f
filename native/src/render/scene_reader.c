/*
 * scene_reader.c - read a scene description (docs/format-scene.md).
 */
#include <stddef.h>
#include <stdlib.h>
#include <math.h>
#include <string.h>

#include <libxml/tree.h>

#include "base/internal.h"
#include "render/scene_reader.h"
#include "render/shader/svm.h"

typedef struct reader {
    sp_diagnostics *diag;
    const char *path;
    int errors, oom;
} reader;

static void bad(reader *r, xmlNodePtr n, const char *what)
{
    sp__diag_addf(r->diag, r->path, sp__xml_line(n), "%s", what);
    r->errors++;
}

static char *str(reader *r, xmlNodePtr n, const char *name)
{
    char *v = sp__xml_attr(n, name);
    if (!v && xmlHasProp(n, (const xmlChar *)name))
        r->oom = 1;
    return v;
}

static double num(reader *r, xmlNodePtr n, const char *name)
{
    char *v = sp__xml_attr(n, name);
    double d = 0;
    if (!v || sp__parse_double(v, &d) != 0) {
        char *m = sp__asprintf("<%s %s>: a number is required", sp__xml_name(n), name);
        bad(r, n, m ? m : "a number is required");
        free(m);
    }
    free(v);
    return d;
}

static void nums_attr(reader *r, xmlNodePtr n, const char *name, double *out, size_t k)
{
    char *v = sp__xml_attr(n, name);
    if (!v || sp__parse_doubles(v, out, k) != 0) {
        char *m = sp__asprintf("<%s %s>: %zu numbers are required", sp__xml_name(n), name, k);
        bad(r, n, m ? m : "numbers are required");
        free(m);
    }
    free(v);
}

static void nums_text(reader *r, xmlNodePtr n, double *out, size_t k)
{
    xmlChar *t = xmlNodeGetContent(n);
    if (!t || sp__parse_doubles((const char *)t, out, k) != 0) {
        char *m = sp__asprintf("<%s>: %zu numbers are required", sp__xml_name(n), k);
        bad(r, n, m ? m : "numbers are required");
        free(m);
    }
    xmlFree(t);
}

static xmlNodePtr child(xmlNodePtr n, const char *name)
{
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c))
        if (sp__xml_is(c, name))
            return c;
    return NULL;
}

static void read_texture(reader *r, xmlNodePtr param, sp_texture_ref *t)
{
    xmlNodePtr tex = child(param, "texture");
    if (!tex)
        return;
    t->file = str(r, tex, "file");
    char *cs = sp__xml_attr(tex, "colorspace");
    t->colorspace = cs && strcmp(cs, "linear") == 0 ? SP_COLORSPACE_LINEAR : SP_COLORSPACE_SRGB;
    free(cs);
    double v[2];
    nums_attr(r, tex, "scale", v, 2);
    t->scale[0] = (float)v[0];
    t->scale[1] = (float)v[1];
    nums_attr(r, tex, "offset", v, 2);
    t->offset[0] = (float)v[0];
    t->offset[1] = (float)v[1];
    t->rotation = (float)num(r, tex, "rotation");
}

/* One <effect>: defaults of its type for missing attributes, every value
 * checked against the ranges of effects.h (the schema checks the lexical
 * form, not the ranges). */
static void read_effect(reader *r, xmlNodePtr n, sp__effect_params *e)
{
    char *type = sp__xml_attr(n, "type");
    sp__effect_type t = SP__EFFECT_DIRT;
    if (!type) {
        bad(r, n, "<effect>: the type attribute is required (dirt, rust, scratches or icing)");
    } else if (sp__effect_type_parse(type, &t) != 0) {
        char *m = sp__asprintf("<effect type>: '%s' is not an effect (dirt, rust, scratches, icing)",
                               type);
        bad(r, n, m ? m : "<effect type>: not an effect");
        free(m);
    }
    free(type);
    sp__effect_params_default(t, e);
    static const struct { const char *name; size_t off; double lo, hi; int lo_open; } unit[] = {
        {"amount", offsetof(sp__effect_params, amount), 0, 1, 0},
        {"scale", offsetof(sp__effect_params, scale), 0, 1e6, 1},
        {"contrast", offsetof(sp__effect_params, contrast), 0, 1, 0},
        {"color-variation", offsetof(sp__effect_params, color_variation), 0, 1, 0},
        {"extent-min", offsetof(sp__effect_params, extent), 0, 1, 0},
        {"extent-max", offsetof(sp__effect_params, extent) + sizeof(float), 0, 1, 0},
        {"angle", offsetof(sp__effect_params, angle), -1e6, 1e6, 0},
    };
    for (size_t k = 0; k < sizeof unit / sizeof *unit; k++) {
        if (!xmlHasProp(n, (const xmlChar *)unit[k].name))
            continue;
        char *v = sp__xml_attr(n, unit[k].name);
        double d = 0;
        char *m = NULL;
        if (!v || sp__parse_double(v, &d) != 0)
            m = sp__asprintf("<effect %s>: '%s' is not a number", unit[k].name, v ? v : "");
        else if (unit[k].lo_open ? !(d > unit[k].lo && d <= unit[k].hi)
                                 : !(d >= unit[k].lo && d <= unit[k].hi))
            m = sp__asprintf(k == 1 ? "<effect %s>: %s must be in (0, 1e6] (metres)"
                             : k == 6 ? "<effect %s>: %s is out of range (|angle| <= 1e6 degrees)"
                                      : "<effect %s>: %s is outside [0, 1]",
                             unit[k].name, v);
        else
            *(float *)((char *)e + unit[k].off) = (float)d;
        if (m || !v) {
            bad(r, n, m ? m : "<effect>: a bad value");
            free(m);
        }
        free(v);
    }
    if (e->extent[0] > e->extent[1]) {
        char *m = sp__asprintf("<effect>: extent-min %g is above extent-max %g",
                               (double)e->extent[0], (double)e->extent[1]);
        bad(r, n, m ? m : "<effect>: extent-min is above extent-max");
        free(m);
    }
    if (xmlHasProp(n, (const xmlChar *)"seed")) {
        char *v = sp__xml_attr(n, "seed");
        int64_t s = -1;
        if (!v || sp__parse_int64(v, &s) != 0 || s < 0 || s > 4294967295LL) {
            char *m = sp__asprintf("<effect seed>: '%s' is not an integer in [0, 4294967295]",
                                   v ? v : "");
            bad(r, n, m ? m : "<effect seed>: not a 32-bit unsigned integer");
            free(m);
        } else {
            e->seed = (uint32_t)s;
        }
        free(v);
    }
    if (xmlHasProp(n, (const xmlChar *)"space")) {
        char *v = sp__xml_attr(n, "space");
        if (v && strcmp(v, "object") == 0) {
            e->space = SP__EFFECT_SPACE_OBJECT;
        } else if (v && strcmp(v, "world") == 0) {
            e->space = SP__EFFECT_SPACE_WORLD;
        } else {
            char *m = sp__asprintf("<effect space>: '%s' is neither object nor world", v ? v : "");
            bad(r, n, m ? m : "<effect space>: neither object nor world");
            free(m);
        }
        free(v);
    }
    if (xmlHasProp(n, (const xmlChar *)"color")) {
        char *v = sp__xml_attr(n, "color");
        double c[3];
        if (!v || sp__parse_doubles(v, c, 3) != 0 || !(c[0] >= 0 && c[1] >= 0 && c[2] >= 0) ||
            c[0] > 1e6 || c[1] > 1e6 || c[2] > 1e6) {
            char *m = sp__asprintf("<effect color>: '%s' is not 3 numbers in [0, 1e6] (linear RGB)",
                                   v ? v : "");
            bad(r, n, m ? m : "<effect color>: 3 numbers >= 0 are required");
            free(m);
        } else {
            for (int k = 0; k < 3; k++)
                e->color[k] = (float)c[k];
        }
        free(v);
    }
}

/* A graph slot's <graph><set input value/>...</graph>. */
static void read_graph_sets(reader *r, xmlNodePtr g, sp__desc_slot *s)
{
    s->is_graph = 1;
    size_t k = 0;
    for (xmlNodePtr c = sp__xml_first_child(g); c; c = sp__xml_next(c))
        k += sp__xml_is(c, "set");
    if (!k)
        return;
    s->sets = calloc(k, sizeof *s->sets);
    if (!s->sets) {
        r->oom = 1;
        return;
    }
    for (xmlNodePtr c = sp__xml_first_child(g); c; c = sp__xml_next(c)) {
        if (!sp__xml_is(c, "set"))
            continue;
        sp__desc_set *q = &s->sets[s->set_count++];
        q->input = str(r, c, "input");
        q->line = sp__xml_line(c);
        char *v = sp__xml_attr(c, "value");
        double d[4];
        int ok = 0;
        for (int cnt = 4; cnt >= 1 && v && !ok; cnt--)
            if ((cnt == 1 || cnt == 3 || cnt == 4) && sp__parse_doubles(v, d, (size_t)cnt) == 0) {
                q->count = cnt;
                for (int i = 0; i < cnt; i++)
                    q->value[i] = (float)d[i];
                ok = 1;
            }
        if (!ok)
            bad(r, c, "<set value>: 1, 3 or 4 numbers are required");
        free(v);
    }
}

static void read_slot(reader *r, xmlNodePtr n, sp__desc_slot *s)
{
    s->name = str(r, n, "name");
    s->material = str(r, n, "material");
    sp_material_params_default(&s->params);
    sp_material_params *p = &s->params;
    static const struct { const char *el; sp_material_param idx; } scalars[] = {
        {"metallic", SP_PARAM_METALLIC},     {"roughness", SP_PARAM_ROUGHNESS},
        {"specular", SP_PARAM_SPECULAR},     {"ior", SP_PARAM_IOR},
        {"transmission", SP_PARAM_TRANSMISSION}, {"alpha", SP_PARAM_ALPHA},
    };
    float *dst[] = {&p->metallic, &p->roughness, &p->specular, &p->ior, &p->transmission,
                    &p->alpha};
    size_t neffects = 0;
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c))
        neffects += sp__xml_is(c, "effect");
    if (neffects) {
        s->effects = calloc(neffects, sizeof *s->effects);
        if (!s->effects) {
            r->oom = 1;
            return;
        }
    }
    s->line = sp__xml_line(n);
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
        double v[3];
        if (sp__xml_is(c, "effect")) {
            read_effect(r, c, &s->effects[s->effect_count++]);
        } else if (sp__xml_is(c, "graph")) {
            read_graph_sets(r, c, s);
        } else if (sp__xml_is(c, "base_color")) {
            nums_attr(r, c, "value", v, 3);
            for (int k = 0; k < 3; k++)
                p->base_color[k] = (float)v[k];
            read_texture(r, c, &p->texture[SP_PARAM_BASE_COLOR]);
        } else if (sp__xml_is(c, "emission")) {
            nums_attr(r, c, "color", v, 3);
            for (int k = 0; k < 3; k++)
                p->emission_color[k] = (float)v[k];
            p->emission_strength = (float)num(r, c, "strength");
            read_texture(r, c, &p->texture[SP_PARAM_EMISSION]);
        } else if (sp__xml_is(c, "normal")) {
            p->normal_strength = (float)num(r, c, "strength");
            read_texture(r, c, &p->texture[SP_PARAM_NORMAL]);
        } else {
            for (size_t k = 0; k < sizeof scalars / sizeof *scalars; k++)
                if (sp__xml_is(c, scalars[k].el)) {
                    *dst[k] = (float)num(r, c, "value");
                    read_texture(r, c, &p->texture[scalars[k].idx]);
                }
        }
    }
}

static const char *const prim_names[SP_PRIMITIVE_COUNT] = {"plane", "cube", "sphere", "cylinder"};

static void read_object(reader *r, xmlNodePtr n, sp__desc_object *o)
{
    o->name = str(r, n, "name");
    o->instance = (uint32_t)num(r, n, "instance");
    o->model = str(r, n, "model");
    o->class_name = str(r, n, "class");
    o->class_id = (uint32_t)num(r, n, "class_id");
    char *ann = sp__xml_attr(n, "annotated");   /* the schema allows only "false" */
    o->annotated = !(ann && strcmp(ann, "false") == 0);
    free(ann);
    /* Object Info Random: written by the sampler (docs/format-scene.md);
     * scenes from before it take Cycles' value for the object's name */
    if (xmlHasProp(n, (const xmlChar *)"random")) {
        o->random_written = 1;
        o->random = num(r, n, "random");
        if (!(o->random >= 0.0 && o->random < 1.0)) {
            char *m = sp__asprintf("<object random>: %.17g is not in [0, 1)", o->random);
            bad(r, n, m ? m : "<object random>: not in [0, 1)");
            free(m);
        }
    } else {
        o->random = sp__svm_object_random(o->name);
    }
    size_t nslots = 0;
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c))
        nslots += sp__xml_is(c, "slot");
    o->slots = calloc(nslots ? nslots : 1, sizeof *o->slots);
    if (!o->slots) {
        r->oom = 1;
        return;
    }
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
        if (sp__xml_is(c, "mesh")) {
            o->is_mesh = 1;
            o->mesh_file = str(r, c, "file");
        } else if (sp__xml_is(c, "primitive")) {
            char *shape = sp__xml_attr(c, "shape");
            o->primitive = SP_PRIMITIVE_CUBE;
            for (int k = 0; k < SP_PRIMITIVE_COUNT; k++)
                if (shape && strcmp(shape, prim_names[k]) == 0)
                    o->primitive = (sp_primitive)k;
            free(shape);
            o->primitive_size = (float)num(r, c, "size");
        } else if (sp__xml_is(c, "transform")) {
            nums_text(r, c, o->transform, 16);
        } else if (sp__xml_is(c, "slot")) {
            read_slot(r, c, &o->slots[o->slot_count++]);
        }
    }
}

static void read_light(reader *r, xmlNodePtr n, sp__desc_light *l)
{
    l->name = str(r, n, "name");
    char *type = sp__xml_attr(n, "type");
    l->type = type && strcmp(type, "sun") == 0     ? SP__DESC_SUN
              : type && strcmp(type, "point") == 0 ? SP__DESC_POINT
                                                   : SP__DESC_AREA;
    free(type);
    nums_attr(r, n, "color", l->color, 3);
    if (xmlHasProp(n, (const xmlChar *)"temperature")) {
        l->has_temperature = 1;
        l->temperature = num(r, n, "temperature");
    }
    if (l->type == SP__DESC_SUN) {
        nums_attr(r, n, "direction", l->direction, 3);
        l->strength = num(r, n, "strength");
        l->angle = num(r, n, "angle");
    } else {
        nums_attr(r, n, "position", l->position, 3);
        l->power = num(r, n, "power");
        if (l->type == SP__DESC_POINT) {
            l->radius = num(r, n, "radius");
        } else {
            nums_attr(r, n, "direction", l->direction, 3);
            l->size = num(r, n, "size");
        }
    }
}

/* One <post>: the fields of its type (every one required: the writer writes
 * them all), each checked against the type's range (dataset/post_types.c);
 * a type given twice is an error (the stage runs each type once). */
static void read_post(reader *r, xmlNodePtr n, sp__scene_desc *d)
{
    sp__post_params *pp = &d->post;
    char *type = sp__xml_attr(n, "type");
    sp__post_kind kind;
    if (!type || sp__post_kind_parse(type, &kind) != 0) {
        char *m = sp__asprintf("<post type>: '%s' is not an image processing effect",
                               type ? type : "");
        bad(r, n, m ? m : "<post type>: not an effect");
        free(m);
        free(type);
        return;
    }
    free(type);
    const sp__post_type *t = sp__post_type_of(kind);
    if (pp->enabled & (1u << kind)) {
        char *m = sp__asprintf("<post type=\"%s\">: given twice", t->name);
        bad(r, n, m ? m : "<post>: a type given twice");
        free(m);
        return;
    }
    int choice = 0;
    if (t->attribute) {
        char *v = sp__xml_attr(n, t->attribute);
        choice = v ? sp__post_choice_index(kind, v) : 0;
        if (choice < 0) {
            char *m = sp__asprintf("<post %s>: '%s' is not a choice of %s", t->attribute, v,
                                   t->name);
            bad(r, n, m ? m : "<post>: a bad choice");
            free(m);
            choice = 0;
        }
        free(v);
    }
    double f[SP__POST_MAX_FIELDS] = {0};
    size_t nf = kind == SP__POST_DISTORTION && choice == 1 ? 4 : t->field_count;
    for (size_t k = 0; k < nf; k++) {
        const sp__post_field *pf = &t->fields[k];
        f[k] = num(r, n, pf->name);
        int out = (pf->open_lo ? !(f[k] > pf->lo) : !(f[k] >= pf->lo)) ||
                  (pf->open_hi ? !(f[k] < pf->hi) : !(f[k] <= pf->hi));
        if (out) {
            char *m = sp__asprintf("<post type=\"%s\" %s>: %g is not %s", t->name, pf->name,
                                   f[k], pf->what);
            bad(r, n, m ? m : "<post>: a value out of range");
            free(m);
        }
    }
    if (kind == SP__POST_JPEG)
        f[0] = floor(f[0] + 0.5);   /* a quality is a whole number */
    sp__post_params_set(pp, kind, choice, f);
    memcpy(d->post_field[kind], f, sizeof f);
    d->post_field_count[kind] = nf;
    d->post_choice[kind] = choice;
}

/* --- the render key --------------------------------------------------------- */

static void key_bytes(uint64_t *h, const void *data, size_t n)
{
    const unsigned char *c = data;
    for (size_t i = 0; i < n; i++) { /* FNV-1a 64 */
        *h ^= c[i];
        *h *= 0x100000001b3ull;
    }
}

/* A string with its whitespace runs as one space, none at the ends, and a
 * terminator (so that "a" "bc" and "ab" "c" differ). */
static void key_text(uint64_t *h, const xmlChar *t)
{
    int space = 0, any = 0;
    for (; t && *t; t++) {
        if (*t == ' ' || *t == '\t' || *t == '\n' || *t == '\r') {
            space = any;
            continue;
        }
        if (space)
            key_bytes(h, " ", 1);
        key_bytes(h, t, 1);
        space = 0;
        any = 1;
    }
    key_bytes(h, "", 1);
}

static void key_node(uint64_t *h, xmlNodePtr n)
{
    key_text(h, n->name);
    for (xmlAttrPtr a = n->properties; a; a = a->next) {
        xmlChar *v = xmlNodeListGetString(n->doc, a->children, 1);
        key_text(h, a->name);
        key_text(h, v);
        xmlFree(v);
    }
    int elements = 0;
    for (xmlNodePtr c = n->children; c; c = c->next)
        if (c->type == XML_ELEMENT_NODE) {
            key_node(h, c);
            elements = 1;
        }
    if (!elements) {
        xmlChar *t = xmlNodeGetContent(n);
        key_text(h, t);
        xmlFree(t);
    }
    key_bytes(h, "/", 1);
}

/* sp__scene_desc.render_key: what the renderer reads, without the image
 * processing and the records of the sampling. */
static uint64_t render_key(xmlNodePtr root)
{
    uint64_t h = 0xcbf29ce484222325ull;
    static const char *const root_attrs[] = {"format", "database", "index"};
    for (size_t i = 0; i < sizeof root_attrs / sizeof *root_attrs; i++) {
        xmlChar *v = xmlGetProp(root, (const xmlChar *)root_attrs[i]);
        key_text(&h, (const xmlChar *)root_attrs[i]);
        key_text(&h, v);
        xmlFree(v);
    }
    for (xmlNodePtr c = sp__xml_first_child(root); c; c = sp__xml_next(c))
        if (!sp__xml_is(c, "post") && !sp__xml_is(c, "parameters") && !sp__xml_is(c, "sample"))
            key_node(&h, c);
    return h;
}

/* <background> (docs/format-scene.md#background): the photo's size must be
 * the scene's image size (read before: <image> comes first). */
static void read_background(reader *r, xmlNodePtr c, sp__scene_desc *d)
{
    sp__desc_background *b = &d->background;
    d->has_background = 1;
    b->line = sp__xml_line(c);
    b->id = str(r, c, "id");
    b->image = str(r, c, "image");
    double w = num(r, c, "width"), h = num(r, c, "height");
    if (w != d->width || h != d->height) {
        char *m = sp__asprintf("<background width height>: the photo is %gx%g pixels but the "
                               "<image> is %ux%u: the scene's image must have the photo's size",
                               w, h, d->width, d->height);
        bad(r, c, m ? m : "<background>: the photo's size is not the image's");
        free(m);
    }
    b->width = d->width;
    b->height = d->height;
    b->depth = str(r, c, "depth");
    b->depth_scale = 1;
    if (xmlHasProp(c, (const xmlChar *)"depth_scale")) {
        b->depth_scale = num(r, c, "depth_scale");
        if (!(b->depth_scale > 0) || !isfinite(b->depth_scale))
            bad(r, c, "<background depth_scale>: metres per unit must be a positive number");
    }
    b->occupancy = str(r, c, "occupancy");
    if (xmlHasProp(c, (const xmlChar *)"distortion")) {
        b->has_distortion = 1;
        nums_attr(r, c, "distortion", b->distortion, 5);
        for (int k = 0; k < 5; k++)
            if (!isfinite(b->distortion[k]))
                bad(r, c, "<background distortion>: the coefficients must be finite");
    }
    char *labels = sp__xml_attr(c, "labels");
    b->labels = !labels ? SP__LABELS_NONE
              : strcmp(labels, "coco") == 0 ? SP__LABELS_COCO : SP__LABELS_KITTI;
    free(labels);
    b->labels_file = str(r, c, "labels_file");
    b->labels_image = str(r, c, "labels_image");
    if (b->labels != SP__LABELS_NONE && !b->labels_file)
        bad(r, c, "<background labels>: labels_file names the labels file");
    if (b->labels == SP__LABELS_COCO && !b->labels_image)
        bad(r, c, "<background labels=\"coco\">: labels_image names the photo in the COCO file");
    char *cm = sp__xml_attr(c, "colour_match");
    b->colour_match = cm && strcmp(cm, "statistics") == 0;
    free(cm);
}

/* <placement requested placed>[<failed object instance reason attempts/>...] */
static void read_placement(reader *r, xmlNodePtr n, sp__scene_desc *d)
{
    sp_scene_placement_info *p = &d->placement;
    d->has_placement = 1;
    p->requested = (uint32_t)num(r, n, "requested");
    p->placed = (uint32_t)num(r, n, "placed");
    size_t nf = 0;
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c))
        nf += sp__xml_is(c, "failed");
    sp_scene_placement_failure *f = calloc(nf ? nf : 1, sizeof *f);
    if (!f) {
        r->oom = 1;
        return;
    }
    p->failures = f;
    for (xmlNodePtr c = sp__xml_first_child(n); c; c = sp__xml_next(c)) {
        if (!sp__xml_is(c, "failed"))
            continue;
        sp_scene_placement_failure *e = &f[p->failure_count++];
        e->object = str(r, c, "object");
        e->instance = (uint32_t)num(r, c, "instance");
        e->reason = str(r, c, "reason");
        e->attempts = (uint32_t)num(r, c, "attempts");
    }
}

static void read_scene(reader *r, xmlNodePtr root, sp__scene_desc *d)
{
    d->render_key = render_key(root);
    sp__post_params_default(&d->post);
    d->scenario = str(r, root, "scenario");
    d->database = str(r, root, "database");
    d->split = str(r, root, "split");
    d->variant = str(r, root, "variant");
    d->index = (uint64_t)num(r, root, "index");
    size_t nl = 0, no = 0, np = 0;
    for (xmlNodePtr c = sp__xml_first_child(root); c; c = sp__xml_next(c)) {
        nl += sp__xml_is(c, "light");
        no += sp__xml_is(c, "object");
        if (sp__xml_is(c, "parameters"))
            for (xmlNodePtr p = sp__xml_first_child(c); p; p = sp__xml_next(p))
                np++;
    }
    d->lights = calloc(nl ? nl : 1, sizeof *d->lights);
    d->objects = calloc(no ? no : 1, sizeof *d->objects);
    d->params = calloc(np ? np : 1, sizeof *d->params);
    if (!d->lights || !d->objects || !d->params) {
        r->oom = 1;
        return;
    }
    for (xmlNodePtr c = sp__xml_first_child(root); c && !r->oom; c = sp__xml_next(c)) {
        if (sp__xml_is(c, "sample")) {
            d->sequence = str(r, c, "sequence");
            d->seed = (uint64_t)num(r, c, "seed");
            d->point = (uint64_t)num(r, c, "point");
            d->dimensions = (uint32_t)num(r, c, "dimensions");
            if (d->dimensions > 0 && d->dimensions <= 1u << 20) {
                d->vector = calloc(d->dimensions, sizeof *d->vector);
                if (!d->vector)
                    r->oom = 1;
                else
                    nums_text(r, c, d->vector, d->dimensions);
            }
        } else if (sp__xml_is(c, "parameters")) {
            for (xmlNodePtr p = sp__xml_first_child(c); p; p = sp__xml_next(p)) {
                sp__desc_param *q = &d->params[d->param_count++];
                q->name = str(r, p, "name");
                q->value = sp__xml_attr(p, "value");
                q->coord = (uint32_t)num(r, p, "coord");
                q->u = num(r, p, "u");
            }
        } else if (sp__xml_is(c, "image")) {
            d->width = (uint32_t)num(r, c, "width");
            d->height = (uint32_t)num(r, c, "height");
            d->spp = (uint32_t)num(r, c, "spp");
            d->max_bounces = (uint32_t)num(r, c, "max_bounces");
        } else if (sp__xml_is(c, "camera")) {
            char *proj = sp__xml_attr(c, "projection");
            d->intrinsics = proj && strcmp(proj, "intrinsics") == 0;
            free(proj);
            if (d->intrinsics) {
                d->fx = num(r, c, "fx");
                d->fy = num(r, c, "fy");
                d->cx = num(r, c, "cx");
                d->cy = num(r, c, "cy");
                d->skew = num(r, c, "skew");
            } else {
                d->fov = num(r, c, "fov");
            }
            xmlNodePtr e;
            if ((e = child(c, "position"))) nums_text(r, e, d->cam_position, 3);
            if ((e = child(c, "target"))) nums_text(r, e, d->cam_target, 3);
            if ((e = child(c, "up"))) nums_text(r, e, d->cam_up, 3);
            if ((e = child(c, "matrix"))) nums_text(r, e, d->cam_matrix, 16);
        } else if (sp__xml_is(c, "environment")) {
            d->has_environment = 1;
            d->env_id = str(r, c, "id");
            d->env_file = str(r, c, "file");
            d->env_rotation = num(r, c, "rotation");
            d->env_intensity = num(r, c, "intensity");
        } else if (sp__xml_is(c, "ground")) {
            char *mode = sp__xml_attr(c, "mode");
            d->ground_mode = mode && strcmp(mode, "catcher") == 0 ? SP__GROUND_CATCHER
                                                                  : SP__GROUND_SURFACE;
            free(mode);
            d->ground_line = sp__xml_line(c);
            d->ground_size = num(r, c, "size");
            if (!(d->ground_size > 0) || !isfinite(d->ground_size))
                bad(r, c, "<ground size>: the size must be a positive number of metres");
            if (xmlHasProp(c, (const xmlChar *)"dome")) { /* with dome_height (schema) */
                d->ground_dome = num(r, c, "dome");
                d->ground_dome_height = num(r, c, "dome_height");
                if (d->ground_mode != SP__GROUND_CATCHER || !(d->ground_dome > 0) ||
                    !isfinite(d->ground_dome) || !(d->ground_dome_height > 0) ||
                    !isfinite(d->ground_dome_height))
                    bad(r, c, "<ground dome dome_height>: a catcher's dome radius and height "
                              "must be positive numbers of metres");
            }
            xmlNodePtr s = child(c, "slot");
            if (s) {
                d->has_ground_slot = 1;
                read_slot(r, s, &d->ground_slot);
            } else if (d->ground_mode == SP__GROUND_SURFACE) {
                bad(r, c, "<ground mode=\"surface\">: a visible ground needs a <slot> "
                          "with its material");
            }
        } else if (sp__xml_is(c, "background")) {
            read_background(r, c, d);
        } else if (sp__xml_is(c, "placement")) {
            read_placement(r, c, d);
        } else if (sp__xml_is(c, "light")) {
            read_light(r, c, &d->lights[d->light_count++]);
        } else if (sp__xml_is(c, "object")) {
            read_object(r, c, &d->objects[d->object_count++]);
        } else if (sp__xml_is(c, "post")) {
            read_post(r, c, d);
        }
    }
}

static void slot_free(sp__desc_slot *s)
{
    free(s->name);
    free(s->material);
    free(s->effects);
    for (size_t q = 0; q < s->set_count; q++)
        free(s->sets[q].input);
    free(s->sets);
    for (int t = 0; t < SP_PARAM_COUNT; t++)
        free((char *)s->params.texture[t].file);
}

void sp__scene_desc_free(sp__scene_desc *d)
{
    if (!d)
        return;
    for (size_t i = 0; i < d->object_count; i++) {
        sp__desc_object *o = &d->objects[i];
        for (size_t k = 0; k < o->slot_count; k++)
            slot_free(&o->slots[k]);
        free(o->slots);
        free(o->name);
        free(o->model);
        free(o->class_name);
        free(o->mesh_file);
    }
    free(d->objects);
    for (size_t i = 0; i < d->light_count; i++)
        free(d->lights[i].name);
    free(d->lights);
    for (size_t i = 0; i < d->param_count; i++) {
        free(d->params[i].name);
        free(d->params[i].value);
    }
    free(d->params);
    free(d->vector);
    free(d->path);
    free(d->scenario);
    free(d->database);
    free(d->split);
    free(d->variant);
    free(d->sequence);
    free(d->env_id);
    free(d->env_file);
    if (d->has_ground_slot)
        slot_free(&d->ground_slot);
    free(d->background.id);
    free(d->background.image);
    free(d->background.depth);
    free(d->background.occupancy);
    free(d->background.labels_file);
    free(d->background.labels_image);
    for (size_t i = 0; i < d->placement.failure_count; i++) {
        free((char *)d->placement.failures[i].object);
        free((char *)d->placement.failures[i].reason);
    }
    free((void *)d->placement.failures);
    memset(d, 0, sizeof *d);
}

static sp_status finish(struct _xmlDoc *doc, const char *name, sp_diagnostics *diag,
                        sp__scene_desc *out)
{
    memset(out, 0, sizeof *out);
    if (!doc)
        return SP_ERROR_INVALID_INPUT;
    if (sp__xml_validate(doc, "scene", name, diag) != 0) {
        sp__xml_free(doc);
        return SP_ERROR_INVALID_INPUT;
    }
    reader r = {diag, name, 0, 0};
    out->path = sp__strdup(name);
    if (!out->path)
        r.oom = 1;
    else
        read_scene(&r, sp__xml_root(doc), out);
    sp__xml_free(doc);
    if (r.oom || r.errors) {
        sp__scene_desc_free(out);
        return r.oom ? SP_ERROR_OUT_OF_MEMORY : SP_ERROR_INVALID_INPUT;
    }
    return SP_OK;
}

sp_status sp__scene_desc_read(const char *path, sp_diagnostics *diag, sp__scene_desc *out)
{
    if (!path || !diag || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    return finish(sp__xml_read(path, diag), path, diag, out);
}

sp_status sp__scene_desc_read_memory(const char *data, size_t len, const char *name,
                                     sp_diagnostics *diag, sp__scene_desc *out)
{
    if (!data || !name || !diag || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    return finish(sp__xml_read_memory(data, len, name, diag), name, diag, out);
}
