/*
 * scenario_explain.c - before RelaxNG validation, the common mistakes of a
 * scenario explained in its own words (unknown parameter, a distribution
 * where a selection belongs, ...); schema messages on lines already
 * explained are then left out.
 */

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/effect_types.h"
#include "dataset/scenario_parser.h"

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
        if (sp__scenario_field_index(extra, nextra, cn) >= 0)
            continue;
        if (sp__scenario_field_index(names, n, cn) < 0) {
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

int sp__scenario_explain_and_validate(xmlDocPtr doc, const char *path, sp_diagnostics *diag)
{
    explainer e = {diag, path, NULL, 0, 0};
    xmlNodePtr root = sp__xml_root(doc);
    if (sp__xml_is(root, "scenario")) {
        static const char *const obj_extra[] = {"model", "material", "count", "place"};
        static const char *const cam_extra[] = {"intrinsics", "framing"};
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
                               SP__OBJ_FIELDS, obj_extra, 4);
            else if (sp__xml_is(c, "camera"))
                explain_fields(&e, c, "camera.", sp__cam_field_names, SP__CAM_FIELDS,
                               cam_extra, 2);
            else if (sp__xml_is(c, "ground")) {
                char *mode = sp__xml_attr(c, "mode");
                if (mode && strcmp(mode, "none") != 0 && strcmp(mode, "surface") != 0 &&
                    strcmp(mode, "catcher") != 0)
                    explain(&e, c, "<ground mode=\"%s\">: unknown mode (the modes are none, "
                            "surface, catcher)", mode);
                free(mode);
            } else if (sp__xml_is(c, "background")) {
                for (xmlNodePtr w = sp__xml_first_child(c); w; w = sp__xml_next(w))
                    if (!sp__xml_is(w, "weight"))
                        explain(&e, w, "<%s> in <background>: a background takes <weight> "
                                "elements only; its camera, image size, ground and lighting "
                                "are the photo's (docs/format-scenario.md#background)",
                                sp__xml_name(w));
            } else if (sp__xml_is(c, "environment"))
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
            else if (sp__xml_is(c, "post")) {
                char *type = sp__xml_attr(c, "type"), *pn = sp__xml_attr(c, "name");
                sp__post_kind k;
                if (type && sp__post_kind_parse(type, &k) != 0) {
                    sp__buf list = {0};
                    for (int i = 0; i < SP__POST_KIND_COUNT; i++)
                        sp__buf_printf(&list, "%s%s", i ? ", " : "",
                                       sp__post_kind_name((sp__post_kind)i));
                    explain(&e, c, "post '%s': unknown type '%s' (the types are %s)",
                            pn ? pn : "", type, list.data ? list.data : "");
                    sp__buf_free(&list);
                } else if (type) {
                    const sp__post_type *t = sp__post_type_of(k);
                    const char *fields[SP__POST_MAX_FIELDS];
                    for (size_t i = 0; i < t->field_count; i++)
                        fields[i] = t->fields[i].name;
                    char *pp = sp__asprintf("post.%s.", pn ? pn : "?");
                    explain_fields(&e, c, pp ? pp : "", fields, t->field_count, fx_extra, 1);
                    free(pp);
                }
                free(type);
                free(pn);
            }
            else if (sp__xml_is(c, "param")) {
                char *name = sp__xml_attr(c, "name");
                if (!name)
                    explain(&e, c, "<param> needs a name (user.*)");
                else if (strncmp(name, "post.", 5) == 0)
                    explain(&e, c, "'%s': image processing is declared by a <post> element, "
                                   "e.g. <post name=\"sensor\" type=\"noise\"><iso>"
                                   "<loguniform min=\"100\" max=\"3200\"/></iso></post> for "
                                   "post.sensor.iso (docs/post.md)", name);
                else if (strncmp(name, "effect.", 7) == 0)
                    explain(&e, c, "'%s': effect parameters are declared by an <effect> "
                                   "element, e.g. <effect name=\"dirt\" type=\"dirt\"><amount>"
                                   "<uniform min=\"0\" max=\"0.8\"/></amount></effect> for "
                                   "effect.dirt.amount", name);
                else if (strncmp(name, "user.", 5))
                    explain(&e, c, "unknown parameter '%s': free parameters are named "
                                   "user.NAME; built-in ones are "
                                   "elements of <camera>, <object>, <environment>, <light>, "
                                   "<effect>, <post>",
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
