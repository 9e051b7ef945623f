/*
 * sampler.c - bind a scenario to a database, and resolve sample indices.
 *
 * Binding (sp_sampler_new) does every check that needs both files and
 * precomputes every candidate list, so that resolving a sample is pure
 * arithmetic: map each coordinate through its distribution or candidate
 * list, then build the camera, object and light transforms.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/api_versions.h"
#include "dataset/sequence_internal.h"
#include "dataset/effect_types.h"
#include "dataset/sampler_internal.h"


typedef struct binder {
    sp_sampler *s;
    sp_diagnostics *diag;
    const char *path;
    int errors;
    int oom;
} binder;

#define BERR(b, line, ...)                                                    \
    do {                                                                      \
        sp__diag_addf((b)->diag, (b)->path, (line), __VA_ARGS__);             \
        (b)->errors++;                                                        \
    } while (0)

static int list_has(const char *const *list, size_t n, const char *s)
{
    for (size_t i = 0; i < n; i++)
        if (strcmp(list[i], s) == 0)
            return 1;
    return 0;
}

static int in_strlist(const sp__strlist *l, const char *s)
{
    return sp__strlist_contains(l, s);
}

/* The weight of an item: the most specific <weight> that matches it (id,
 * then class, then tag: the first in the file among equals), else 1. */
static double item_weight(const sp__selection *sel, const char *id,
                          const char *cls, const char *const *tags,
                          size_t ntags)
{
    const sp__weight *best = NULL;
    int rank = 0;
    for (size_t i = 0; i < sel->weight_count; i++) {
        const sp__weight *w = &sel->weights[i];
        int r = 0;
        if (w->key == SP__W_ID && strcmp(w->name, id) == 0)
            r = 3;
        else if (w->key == SP__W_CLASS && cls && strcmp(w->name, cls) == 0)
            r = 2;
        else if (w->key == SP__W_TAG && list_has(tags, ntags, w->name))
            r = 1;
        if (r > rank) {
            rank = r;
            best = w;
        }
    }
    return best ? best->value : 1.0;
}

/* cdf from weights; NULL (uniform) when every weight is equal.  Returns -1
 * when the weights sum to zero. */
static int build_cdf(const double *w, size_t n, double **cdf)
{
    *cdf = NULL;
    int uniform = 1;
    double sum = 0;
    for (size_t i = 0; i < n; i++) {
        sum += w[i];
        if (w[i] != w[0])
            uniform = 0;
    }
    if (!(sum > 0))
        return -1;
    if (uniform)
        return 0;
    double *c = malloc(n * sizeof *c);
    if (!c)
        return -2;
    double acc = 0;
    for (size_t i = 0; i < n; i++) {
        acc += w[i];
        c[i] = acc / sum;
    }
    /* From the last positive weight on the cdf is exactly 1, so that a
     * trailing zero weight is never chosen (as sp__dist_prepare does). */
    size_t last = n - 1;
    while (last > 0 && w[last] == 0)
        last--;
    for (size_t i = last; i < n; i++)
        c[i] = 1.0;
    *cdf = c;
    return 0;
}

static size_t choose(double u, const double *cdf, size_t n)
{
    return cdf ? sp__choose_weighted(u, cdf, n) : sp__choose_index(u, n);
}

/* Join a string list for messages ("a, b, c"); owned. */
static char *joined(const sp__strlist *l)
{
    sp__buf b = {0};
    for (size_t i = 0; i < l->count; i++) {
        if (i)
            sp__buf_puts(&b, " ");
        sp__buf_puts(&b, l->items[i]);
    }
    if (!b.data)
        return sp__strdup("");
    return b.data;
}

static const char *pool_name(unsigned pools)
{
    switch (pools) {
    case SP_POOL_TRAIN: return "pool train";
    case SP_POOL_VAL: return "pool val";
    case SP_POOL_TEST: return "pool test";
    case SP_POOL_ALL: return "the database";
    default: return "the split's pools";
    }
}

/* Filters of a selection must name things that exist. */
static void check_filter_names(binder *b, const sp__param *q,
                               const sp__selection *sel, int line)
{
    const sp_database *db = b->s->db;
    for (size_t i = 0; i < sel->classes.count; i++) {
        size_t k;
        if (q->kind != SP__PARAM_MODEL)
            BERR(b, line, "%s: classes apply to models only", q->name);
        else if (sp_database_find_class(db, sel->classes.items[i], &k) != SP_OK)
            BERR(b, line, "%s: unknown class '%s' (not declared in the database)",
                 q->name, sel->classes.items[i]);
    }
    for (size_t i = 0; i < sel->ids.count; i++) {
        size_t k;
        const char *id = sel->ids.items[i];
        sp_status st = q->kind == SP__PARAM_MODEL ? sp_database_find_model(db, id, &k)
                       : q->kind == SP__PARAM_ENVIRONMENT
                           ? sp_database_find_environment(db, id, &k)
                           : sp_database_find_material(db, id, &k);
        if (st != SP_OK)
            BERR(b, line, "%s: unknown %s id '%s'", q->name,
                 q->kind == SP__PARAM_MODEL ? "model"
                 : q->kind == SP__PARAM_ENVIRONMENT ? "environment" : "material",
                 id);
    }
    for (size_t i = 0; i < sel->weight_count; i++) {
        const sp__weight *w = &sel->weights[i];
        size_t k;
        if (w->key == SP__W_CLASS &&
            (q->kind != SP__PARAM_MODEL ||
             sp_database_find_class(db, w->name, &k) != SP_OK))
            BERR(b, w->line, "%s: <weight class=\"%s\">: %s", q->name, w->name,
                 q->kind != SP__PARAM_MODEL ? "classes apply to models only"
                                            : "unknown class");
        if (w->key == SP__W_ID) {
            sp_status st = q->kind == SP__PARAM_MODEL ? sp_database_find_model(db, w->name, &k)
                           : q->kind == SP__PARAM_ENVIRONMENT
                               ? sp_database_find_environment(db, w->name, &k)
                               : sp_database_find_material(db, w->name, &k);
            if (st != SP_OK)
                BERR(b, w->line, "%s: <weight id=\"%s\">: unknown id", q->name, w->name);
        }
    }
}

static int tags_match(const sp__strlist *want, const char *const *tags, size_t n)
{
    if (!want->count)
        return 1;
    return sp__sorted_intersect((const char *const *)want->items, want->count,
                                tags, n);
}

/* One candidate of a model or environment selection, as the filters see it. */
typedef struct item_view {
    const char *id, *class_name;   /* class_name: NULL for environments */
    const char *const *tags;
    size_t tag_count;
    unsigned pools;
} item_view;

static item_view view_of(const sp_database *db, int env, size_t i)
{
    if (env) {
        const sp_environment_info *e = sp_database_environment(db, i);
        return (item_view){e->id, NULL, e->tags, e->tag_count, e->pools};
    }
    const sp_model_info *m = sp_database_model(db, i);
    return (item_view){m->id, m->class_name, m->tags, m->tag_count, m->pools};
}

/* The candidates of a model (env = 0) or environment (env = 1) selection
 * in the split's pool, their weights' cdf, and the binding errors. */
static void bind_items(binder *b, sp__bound *bd, int env)
{
    const sp_database *db = b->s->db;
    const sp__selection *sel = bd->sel;
    unsigned pools = b->s->split->pools;
    size_t n = env ? sp_database_environment_count(db) : sp_database_model_count(db);
    bd->cand = malloc((n ? n : 1) * sizeof *bd->cand);
    double *w = malloc((n ? n : 1) * sizeof *w);
    if (!bd->cand || !w) {
        free(w);
        b->oom = 1;
        return;
    }
    int tag_known = 0;
    for (size_t i = 0; i < n; i++) {
        item_view v = view_of(db, env, i);
        if (tags_match(&sel->tags, v.tags, v.tag_count))
            tag_known = 1;
        if (!(v.pools & pools))
            continue;
        if (!env && sel->classes.count && !in_strlist(&sel->classes, v.class_name))
            continue;
        if (sel->ids.count && !in_strlist(&sel->ids, v.id))
            continue;
        if (!tags_match(&sel->tags, v.tags, v.tag_count))
            continue;
        w[bd->ncand] = item_weight(sel, v.id, v.class_name, v.tags, v.tag_count);
        bd->cand[bd->ncand++] = i;
    }
    const sp__param *q = bd->param;
    const char *what = env ? "environment map" : "model";
    if (sel->tags.count && !tag_known) {
        char *t = joined(&sel->tags);
        BERR(b, q->line, "%s: no %s of the database has any of the tags %s", q->name, what,
             t ? t : "");
        free(t);
    } else if (bd->ncand == 0 && env) {
        BERR(b, q->line, "%s: no environment map matches the filters in %s", q->name,
             pool_name(pools));
    } else if (bd->ncand == 0) {
        char *c = joined(&sel->classes), *t = joined(&sel->tags), *d = joined(&sel->ids);
        BERR(b, q->line, "%s: no model matches%s%s%s%s%s%s in %s", q->name,
             sel->classes.count ? " classes=" : "", sel->classes.count && c ? c : "",
             sel->tags.count ? " tags=" : "", sel->tags.count && t ? t : "",
             sel->ids.count ? " ids=" : "", sel->ids.count && d ? d : "",
             pool_name(pools));
        free(c);
        free(t);
        free(d);
    } else {
        int rc = build_cdf(w, bd->ncand, &bd->cdf);
        if (rc == -1)
            BERR(b, q->line, "%s: the weights of all candidates are zero", q->name);
        else if (rc == -2)
            b->oom = 1;
    }
    free(w);
}

static double rgb_distance(const float a[3], const double b[3])
{
    double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

/* The Cranley-Patterson shift of a slot="*" rule: a hash of the slot name,
 * so that the slots of one model draw different materials from one
 * coordinate, identically on every machine. */
static uint32_t slot_rotation(const char *name)
{
    uint64_t h = 14695981039346656037ull; /* FNV-1a-64, then a finalizer */
    for (const unsigned char *c = (const unsigned char *)name; *c; c++) {
        h ^= *c;
        h *= 1099511628211ull;
    }
    return (uint32_t)(sp__hash64(h) >> 32);
}

static void bind_slot(binder *b, const sp__object *o, const sp_model_info *m,
                      size_t si, sp__slot_bind *sb, unsigned char *rule_used)
{
    const sp_scenario *sc = b->s->scenario;
    const sp_database *db = b->s->db;
    const sp_slot_info *slot = &m->slots[si];
    long rule = -1, star = -1;
    for (size_t k = 0; k < o->material_count; k++) {
        const sp__param *q = &sc->params[o->material_params[k]];
        if (strcmp(q->slot, slot->name) == 0)
            rule = (long)o->material_params[k];
        else if (strcmp(q->slot, "*") == 0)
            star = (long)o->material_params[k];
    }
    if (rule < 0)
        rule = star;
    sb->slot = si;
    if (rule < 0) {
        BERR(b, o->line,
             "object '%s': model '%s' has the dummy slot '%s' but the object has no "
             "<material slot=\"%s\"> (or slot=\"*\") rule",
             o->name, m->id, slot->name, slot->name);
        return;
    }
    rule_used[rule] = 1;
    sb->rule = (size_t)rule;
    sb->catch_all = rule == star;
    sb->rotation = sb->catch_all ? slot_rotation(slot->name) : 0;
    const sp__bound *bd = &b->s->bound[rule];
    const sp__selection *sel = bd->sel;
    size_t total = 0;
    unsigned pools = b->s->split->pools;
    if (sp_database_slot_candidates(db, slot, pools, NULL, 0, &total) != SP_OK) {
        b->oom = 1;
        return;
    }
    size_t *all = malloc((total ? total : 1) * sizeof *all);
    sb->cand = malloc((total ? total : 1) * sizeof *sb->cand);
    double *w = malloc((total ? total : 1) * sizeof *w);
    if (!all || !sb->cand || !w ||
        sp_database_slot_candidates(db, slot, pools, all, total, &total) != SP_OK) {
        free(all);
        free(w);
        b->oom = 1;
        return;
    }
    for (size_t i = 0; i < total; i++) {
        const sp_material_info *mat = sp_database_material(db, all[i]);
        if (sel->ids.count && !in_strlist(&sel->ids, mat->id))
            continue;
        if (sel->tags.count &&
            !sp__sorted_intersect((const char *const *)sel->tags.items,
                                  sel->tags.count, mat->tags, mat->tag_count))
            continue;
        if (sel->palette_filter) {
            int near = 0;
            for (size_t c = 0; c < sel->palette_count; c++)
                if (rgb_distance(mat->params.base_color, sel->palette[c].rgb) <=
                    sel->palette_tolerance)
                    near = 1;
            if (!near)
                continue;
        }
        w[sb->ncand] = item_weight(sel, mat->id, NULL, mat->tags, mat->tag_count);
        sb->cand[sb->ncand++] = all[i];
    }
    free(all);
    const sp__param *q = &sc->params[rule];
    if (sb->ncand == 0) {
        sp__buf what = {0};
        if (slot->kind == SP_SLOT_TARGET) {
            sp__buf_puts(&what, "target ");
            sp__buf_puts(&what, slot->target);
        } else {
            sp__buf_puts(&what, "tags");
            for (size_t t = 0; t < slot->tag_count; t++) {
                sp__buf_puts(&what, " ");
                sp__buf_puts(&what, slot->tags[t]);
            }
        }
        BERR(b, q->line,
             "%s: no material can fill slot '%s' of model '%s' in %s (slot %s%s)",
             q->name, slot->name, m->id, pool_name(pools), what.data ? what.data : "",
             sel->ids.count || sel->tags.count || sel->palette_filter
                 ? ", after the rule's filters" : "");
        sp__buf_free(&what);
    } else {
        int rc = build_cdf(w, sb->ncand, &sb->cdf);
        if (rc == -1)
            BERR(b, q->line, "%s: the weights of all candidates are zero", q->name);
        else if (rc == -2)
            b->oom = 1;
    }
    free(w);
}

static void bind_objects(binder *b)
{
    sp_sampler *s = b->s;
    const sp_scenario *sc = s->scenario;
    s->objects = calloc(sc->object_count ? sc->object_count : 1, sizeof *s->objects);
    unsigned char *rule_used = calloc(sc->param_count ? sc->param_count : 1, 1);
    if (!s->objects || !rule_used) {
        free(rule_used);
        b->oom = 1;
        return;
    }
    for (size_t oi = 0; oi < sc->object_count && !b->oom; oi++) {
        const sp__object *o = &sc->objects[oi];
        const sp__bound *mb = &s->bound[o->model_param];
        sp__object_bind *ob = &s->objects[oi];
        ob->models = calloc(mb->ncand ? mb->ncand : 1, sizeof *ob->models);
        if (!ob->models) {
            b->oom = 1;
            break;
        }
        ob->count = mb->ncand;
        for (size_t k = 0; k < mb->ncand && !b->oom; k++) {
            const sp_model_info *m = sp_database_model(s->db, mb->cand[k]);
            size_t dummies = 0;
            for (size_t si = 0; si < m->slot_count; si++)
                dummies += m->slots[si].kind != SP_SLOT_FIXED;
            ob->models[k].slots = calloc(dummies ? dummies : 1, sizeof(sp__slot_bind));
            if (!ob->models[k].slots) {
                b->oom = 1;
                break;
            }
            for (size_t si = 0; si < m->slot_count && !b->oom; si++) {
                if (m->slots[si].kind == SP_SLOT_FIXED)
                    continue;
                bind_slot(b, o, m, si, &ob->models[k].slots[ob->models[k].count++],
                          rule_used);
            }
        }
        for (size_t k = 0; k < o->material_count; k++) {
            const sp__param *q = &sc->params[o->material_params[k]];
            if (rule_used[o->material_params[k]] || !mb->ncand)
                continue;
            if (strcmp(q->slot, "*") == 0)
                BERR(b, q->line,
                     "%s: the rule is never used: every dummy slot of the candidate models "
                     "of object '%s' has its own rule", q->name, o->name);
            else
                BERR(b, q->line,
                     "%s: no candidate model of object '%s' has a dummy slot named '%s'",
                     q->name, o->name, q->slot);
        }
    }
    free(rule_used);
}

static const sp__override *find_override(const sp__split *sp, size_t param)
{
    if (!sp)
        return NULL;
    for (size_t i = 0; i < sp->override_count; i++)
        if (sp->overrides[i].param == param)
            return &sp->overrides[i];
    return NULL;
}


/* effects -------------------------------------------------------------------- */

/* Is effect (post = 0) or <post> (post = 1) number `index` disabled in sp? */
static int disabled_in(const sp__split *sp, size_t index, int post)
{
    for (size_t i = 0; sp && i < sp->disable_count; i++)
        if (sp->disables[i].effect == index && !sp->disables[i].post_name == !post)
            return 1;
    return 0;
}

/* The line to report a parameter's effective distribution at. */
static int param_line(const sp_sampler *s, size_t param)
{
    const sp__override *o = find_override(s->variant, param);
    if (!o)
        o = find_override(s->split, param);
    return o ? o->line : s->scenario->params[param].line;
}

/* Does effect e apply to some slot of some candidate model of some object? */
static int effect_applies_somewhere(const sp_sampler *s, size_t e)
{
    const sp_scenario *sc = s->scenario;
    const sp__effect_bind *eb = &s->effects[e];
    unsigned bit = 1u << sc->effects[e].type;
    for (size_t oi = 0; oi < sc->object_count; oi++) {
        if (!eb->object_ok[oi])
            continue;
        const sp__bound *mb = &s->bound[sc->objects[oi].model_param];
        for (size_t k = 0; k < mb->ncand; k++) {
            const sp_model_info *m = sp_database_model(s->db, mb->cand[k]);
            const sp_class_info *cls = sp_database_class(s->db, m->class_index);
            if (!eb->class_ok[m->class_index])
                continue;
            const sp__model_bind *bind = &s->objects[oi].models[k];
            size_t d = 0;
            for (size_t si = 0; si < m->slot_count; si++) {
                const size_t *cand = &m->slots[si].material;
                size_t n = 1;
                if (m->slots[si].kind != SP_SLOT_FIXED) {
                    cand = bind->slots[d].cand;
                    n = bind->slots[d].ncand;
                    d++;
                }
                for (size_t c = 0; c < n; c++)
                    if (eb->material_ok[cand[c]] &&
                        (sp_database_effects_accepted(sp_database_material(s->db, cand[c]),
                                                      cls) & bit))
                        return 1;
            }
        }
    }
    return 0;
}

/* <disable post> of the split and the variant. */
static void bind_posts(binder *b)
{
    sp_sampler *s = b->s;
    size_t n = s->scenario->post_count;
    s->post_disabled = calloc(n ? n : 1, 1);
    if (!s->post_disabled) {
        b->oom = 1;
        return;
    }
    for (size_t i = 0; i < n; i++)
        s->post_disabled[i] = (unsigned char)(disabled_in(s->split, i, 1) ||
                                              disabled_in(s->variant, i, 1));
}

static void bind_effects(binder *b)
{
    sp_sampler *s = b->s;
    const sp_scenario *sc = s->scenario;
    const sp_database *db = s->db;
    size_t nclass = sp_database_class_count(db), nmat = sp_database_material_count(db);
    s->effects = calloc(sc->effect_count ? sc->effect_count : 1, sizeof *s->effects);
    if (!s->effects) {
        b->oom = 1;
        return;
    }
    for (size_t e = 0; e < sc->effect_count && !b->oom; e++) {
        const sp__effect *fx = &sc->effects[e];
        sp__effect_bind *eb = &s->effects[e];
        eb->disabled = disabled_in(s->split, e, 0) || disabled_in(s->variant, e, 0);
        eb->object_ok = calloc(sc->object_count ? sc->object_count : 1, 1);
        eb->class_ok = calloc(nclass ? nclass : 1, 1);
        eb->material_ok = calloc(nmat ? nmat : 1, 1);
        if (!eb->object_ok || !eb->class_ok || !eb->material_ok) {
            b->oom = 1;
            return;
        }
        for (size_t oi = 0; oi < sc->object_count; oi++)
            eb->object_ok[oi] = !fx->objects.count ||
                                in_strlist(&fx->objects, sc->objects[oi].name);
        for (size_t k = 0; k < fx->classes.count; k++) {
            size_t idx;
            if (sp_database_find_class(db, fx->classes.items[k], &idx) != SP_OK)
                BERR(b, fx->line, "effect '%s': unknown class '%s' (not declared in the "
                     "database)", fx->name, fx->classes.items[k]);
        }
        for (size_t c = 0; c < nclass; c++)
            eb->class_ok[c] = !fx->classes.count ||
                              in_strlist(&fx->classes, sp_database_class(db, c)->name);
        for (size_t k = 0; k < fx->materials.count; k++) {
            size_t idx;
            if (sp_database_find_material(db, fx->materials.items[k], &idx) != SP_OK)
                BERR(b, fx->line, "effect '%s': unknown material id '%s'", fx->name,
                     fx->materials.items[k]);
        }
        int tag_known = 0;
        for (size_t i = 0; i < nmat; i++) {
            const sp_material_info *mat = sp_database_material(db, i);
            int tags_ok = tags_match(&fx->tags, mat->tags, mat->tag_count);
            tag_known |= tags_ok;
            eb->material_ok[i] =
                tags_ok && (!fx->materials.count || in_strlist(&fx->materials, mat->id));
        }
        if (fx->tags.count && !tag_known) {
            char *t = joined(&fx->tags);
            BERR(b, fx->line, "effect '%s': no material of the database has any of the "
                 "tags %s", fx->name, t ? t : "");
            free(t);
        }
        /* extent-min <= extent-max in every scene */
        sp__effect_params def;
        sp__effect_params_default((sp__effect_type)fx->type, &def);
        double lo_min = sp__float_decimal(def.extent[0]), hi_min = lo_min;
        double lo_max = sp__float_decimal(def.extent[1]), hi_max = lo_max;
        if (fx->field[SP__FX_EXTENT_MIN] >= 0)
            sp__dist_support(s->bound[fx->field[SP__FX_EXTENT_MIN]].dist, &lo_min, &hi_min);
        if (fx->field[SP__FX_EXTENT_MAX] >= 0)
            sp__dist_support(s->bound[fx->field[SP__FX_EXTENT_MAX]].dist, &lo_max, &hi_max);
        if (hi_min > lo_max) {
            /* at the override that makes them overlap, else at the
             * declarations */
            int fmin = fx->field[SP__FX_EXTENT_MIN], fmax = fx->field[SP__FX_EXTENT_MAX];
            int line = fx->line;
            if (fmax >= 0)
                line = sc->params[fmax].line;
            else if (fmin >= 0)
                line = sc->params[fmin].line;
            if (fmax >= 0 && param_line(s, (size_t)fmax) != sc->params[fmax].line)
                line = param_line(s, (size_t)fmax);
            if (fmin >= 0 && param_line(s, (size_t)fmin) != sc->params[fmin].line)
                line = param_line(s, (size_t)fmin);
            char a[32], c[32];
            sp__snprintf(a, sizeof a, "%g", hi_min);
            sp__snprintf(c, sizeof c, "%g", lo_max);
            BERR(b, line, "effect '%s': extent-min can exceed extent-max (extent-min reaches "
                 "%s, extent-max goes down to %s); every scene needs extent-min <= extent-max",
                 fx->name, a, c);
        }
    }
    if (b->errors || b->oom)
        return;
    for (size_t e = 0; e < sc->effect_count; e++) {
        const sp__effect *fx = &sc->effects[e];
        if (s->effects[e].disabled || effect_applies_somewhere(s, e))
            continue;
        char *msg = sp__asprintf(
            "warning: effect '%s' (%s) can apply to no slot: no candidate material of the "
            "selected objects%s accepts %s (material <effects accept>, else the class's "
            "effects in database.xml)",
            fx->name, sp__effect_type_name((sp__effect_type)fx->type),
            fx->classes.count || fx->materials.count || fx->tags.count
                ? " that passes the effect's filters" : "",
            sp__effect_type_name((sp__effect_type)fx->type));
        if (!msg || sp_diagnostics_add(s->warnings, sc->path, fx->line, msg) != SP_OK)
            b->oom = 1;
        free(msg);
    }
}

void sp_sampler_free(sp_sampler *s)
{
    if (!s)
        return;
    const sp_scenario *sc = s->scenario;
    if (s->objects) {
        for (size_t oi = 0; oi < sc->object_count; oi++) {
            sp__object_bind *ob = &s->objects[oi];
            for (size_t k = 0; k < ob->count && ob->models; k++) {
                for (size_t j = 0; j < ob->models[k].count; j++) {
                    free(ob->models[k].slots[j].cand);
                    free(ob->models[k].slots[j].cdf);
                }
                free(ob->models[k].slots);
            }
            free(ob->models);
        }
        free(s->objects);
    }
    if (s->bound) {
        for (size_t i = 0; i < sc->param_count; i++) {
            free(s->bound[i].cand);
            free(s->bound[i].cdf);
        }
        free(s->bound);
    }
    if (s->effects) {
        for (size_t e = 0; e < sc->effect_count; e++) {
            free(s->effects[e].object_ok);
            free(s->effects[e].class_ok);
            free(s->effects[e].material_ok);
        }
        free(s->effects);
    }
    free(s->post_disabled);
    sp_diagnostics_free(s->warnings);
    sp_sequence_free(s->sequence);
    free(s);
}

sp_status sp_sampler_new(const sp_scenario *sc, const sp_database *db,
                         const sp_sampler_options *options,
                         sp_diagnostics *diag, sp_sampler **out)
{
    if (!sc || !db || !diag || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    static const sp_sampler_options def = SP_SAMPLER_OPTIONS_DEFAULT;
    static const size_t versions[] = SP__SAMPLER_OPTIONS_SIZES;
    sp_sampler_options opt;
    sp_status vst = sp__options_read(&opt, sizeof opt, &def, options, versions,
                                     sizeof versions / sizeof *versions);
    if (vst != SP_OK)
        return vst;
    options = &opt;
    sp_sampler *s = calloc(1, sizeof *s);
    if (!s)
        return SP_ERROR_OUT_OF_MEMORY;
    s->scenario = sc;
    s->db = db;
    if (sp_diagnostics_new(&s->warnings) != SP_OK) {
        free(s);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    binder b = {s, diag, sc->path, 0, 0};

    /* split */
    if (options->split) {
        for (size_t i = 0; i < sc->split_count; i++)
            if (!sc->implicit_split && strcmp(sc->splits[i].name, options->split) == 0)
                s->split = &sc->splits[i];
        if (!s->split)
            BERR(&b, 0, "the scenario has no split '%s'", options->split);
    } else if (sc->implicit_split) {
        s->split = &sc->splits[0];
    } else {
        BERR(&b, sc->splits[0].line,
             "the scenario declares splits: choose one (e.g. '%s')", sc->splits[0].name);
    }
    if (options->variant) {
        for (size_t i = 0; i < sc->variant_count; i++)
            if (strcmp(sc->variants[i].name, options->variant) == 0)
                s->variant = &sc->variants[i];
        if (!s->variant)
            BERR(&b, 0, "the scenario has no variant '%s'", options->variant);
    }
    if (b.errors)
        goto done;

    s->bound = calloc(sc->param_count ? sc->param_count : 1, sizeof *s->bound);
    if (!s->bound) {
        b.oom = 1;
        goto done;
    }
    for (size_t i = 0; i < sc->param_count && !b.oom; i++) {
        sp__bound *bd = &s->bound[i];
        const sp__param *q = &sc->params[i];
        bd->param = q;
        bd->dist = &q->dist;
        bd->sel = &q->sel;
        int line = q->line;
        const sp__override *o = find_override(s->split, i);
        const sp__override *v = find_override(s->variant, i);
        if (v)
            o = v;
        if (o) {
            line = o->line;
            if (o->is_dist)
                bd->dist = &o->dist;
            else
                bd->sel = &o->sel;
        }
        if (q->kind == SP__PARAM_MODEL || q->kind == SP__PARAM_ENVIRONMENT ||
            q->kind == SP__PARAM_MATERIAL)
            check_filter_names(&b, q, bd->sel, line);
    }
    if (b.errors || b.oom)
        goto done;
    /* Palettes in override mode: the COLOR parameter draws from the palette
     * its material rule has in this split and variant. */
    for (size_t i = 0; i < sc->param_count && !b.oom; i++) {
        const sp__param *q = &sc->params[i];
        if (q->kind != SP__PARAM_MATERIAL)
            continue;
        const sp__selection *sel = s->bound[i].sel;
        /* A palette in override mode owns a coordinate: an override may
         * change its colors but neither drop it nor switch its mode; a
         * filter palette may be added, changed or dropped freely. */
        int base_override = q->sel.palette_count && !q->sel.palette_filter;
        int eff_override = sel->palette_count && !sel->palette_filter;
        if (base_override != eff_override) {
            const sp__override *o = find_override(s->variant, i);
            if (!o)
                o = find_override(s->split, i);
            BERR(&b, o ? o->line : q->line,
                 base_override
                     ? "%s: the rule draws a color from an override-mode palette (a "
                       "coordinate of its own); an override must give an override-mode "
                       "<palette> too"
                     : "%s: an override cannot add an override-mode palette to a rule that "
                       "has none (it would need a coordinate); use mode=\"filter\" or add "
                       "the palette to the rule",
                 q->name);
            continue;
        }
        if (!q->has_color_param)
            continue;
        sp__bound *cb = &s->bound[q->color_param];
        double *w = malloc(sel->palette_count * sizeof *w);
        if (!w) {
            b.oom = 1;
            break;
        }
        for (size_t k = 0; k < sel->palette_count; k++)
            w[k] = sel->palette[k].weight;
        cb->ncand = sel->palette_count;
        int rc = build_cdf(w, cb->ncand, &cb->cdf);
        free(w);
        if (rc == -1)
            BERR(&b, q->line, "%s: the palette weights are all zero", q->name);
        else if (rc == -2)
            b.oom = 1;
    }
    if (b.errors || b.oom)
        goto done;
    for (size_t i = 0; i < sc->param_count && !b.oom; i++) {
        if (sc->params[i].kind == SP__PARAM_MODEL)
            bind_items(&b, &s->bound[i], 0);
        else if (sc->params[i].kind == SP__PARAM_ENVIRONMENT)
            bind_items(&b, &s->bound[i], 1);
    }
    if (b.errors || b.oom)
        goto done;
    bind_objects(&b);
    if (!b.errors && !b.oom)
        bind_effects(&b);
    if (!b.errors && !b.oom)
        bind_posts(&b);
    for (size_t k = 0; k < sc->order_count; k++) {
        const sp__param *q = &sc->params[sc->order_params[k]];
        if (q->kind == SP__PARAM_MATERIAL)
            BERR(&b, sc->order_line,
                 "<order by>: '%s' is a material rule; order by models, environments or numbers",
                 q->name);
    }
    if (b.errors || b.oom)
        goto done;

    s->dims = sc->dims;
    uint64_t per = s->split->samples;
    s->count = sc->restart ? per * s->bound[sc->restart_param].ncand : per;
    if (s->count > UINT32_MAX || s->split->offset + per > UINT32_MAX) {
        BERR(&b, sc->restart ? sc->restart_line : s->split->line,
             "%llu samples: at most 2^32 - 1 are supported",
             (unsigned long long)s->count);
        goto done;
    }
    sp_status st = sp_sequence_new(sc->sequence, s->dims, s->split->seed, &s->sequence);
    if (st != SP_OK) {
        sp_sampler_free(s);
        return st;
    }
done:
    if (b.oom) {
        sp_sampler_free(s);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    if (b.errors) {
        sp_sampler_free(s);
        return SP_ERROR_INVALID_INPUT;
    }
    *out = s;
    return SP_OK;
}

uint64_t sp_sampler_count(const sp_sampler *s) { return s ? s->count : 0; }
const sp_diagnostics *sp_sampler_warnings(const sp_sampler *s) { return s ? s->warnings : NULL; }
uint32_t sp_sampler_dimensions(const sp_sampler *s) { return s ? s->dims : 0; }

/* The sequence point of sample `index`, and the restart model position. */
static uint64_t point_of(const sp_sampler *s, uint64_t index, long *restart_pos)
{
    uint64_t per = s->split->samples;
    if (s->scenario->restart) {
        *restart_pos = (long)(index / per);
        return s->split->offset + index % per;
    }
    *restart_pos = -1;
    return s->split->offset + index;
}

sp_status sp_sampler_vector(const sp_sampler *s, uint64_t index, double *out)
{
    if (!s || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    if (index >= s->count)
        return SP_ERROR_OUT_OF_RANGE;
    long rp;
    return sp_sequence_point(s->sequence, point_of(s, index, &rp), out);
}

/* Map the coordinates u to the values of every parameter except materials
 * (which depend on the chosen model). */
static void map_values(const sp_sampler *s, const double *u, long restart_pos,
                       sp__value *v)
{
    const sp_scenario *sc = s->scenario;
    for (size_t i = 0; i < sc->param_count; i++) {
        const sp__bound *bd = &s->bound[i];
        const sp__param *q = bd->param;
        v[i].u = u[q->coord];
        v[i].item = 0;
        switch (q->kind) {
        case SP__PARAM_NUMBER:
            v[i].value = sp__dist_map(bd->dist, v[i].u);
            break;
        case SP__PARAM_COLOR: /* over the effective palette of its rule */
            v[i].value = (double)choose(v[i].u, bd->cdf, bd->ncand);
            break;
        case SP__PARAM_MODEL:
        case SP__PARAM_ENVIRONMENT: {
            size_t pos = (sc->restart && i == sc->restart_param && restart_pos >= 0)
                             ? (size_t)restart_pos
                             : choose(v[i].u, bd->cdf, bd->ncand);
            v[i].value = (double)pos;
            v[i].item = bd->cand[pos];
            break;
        }
        case SP__PARAM_MATERIAL:
            v[i].value = 0;
            break;
        }
    }
}

typedef struct order_key {
    uint64_t index;
    double *keys;
} order_key;

/* Merge sort with an explicit key count: stable and reentrant. */
static void sort_keys(order_key *a, order_key *tmp, size_t n, size_t nkeys)
{
    if (n < 2)
        return;
    size_t h = n / 2;
    sort_keys(a, tmp, h, nkeys);
    sort_keys(a + h, tmp, n - h, nkeys);
    size_t i = 0, j = h, k = 0;
    while (i < h && j < n) {
        int c = 0;
        for (size_t q = 0; q < nkeys && !c; q++)
            c = a[i].keys[q] < a[j].keys[q] ? -1 : a[i].keys[q] > a[j].keys[q];
        if (c <= 0)
            tmp[k++] = a[i++];
        else
            tmp[k++] = a[j++];
    }
    while (i < h)
        tmp[k++] = a[i++];
    while (j < n)
        tmp[k++] = a[j++];
    memcpy(a, tmp, n * sizeof *a);
}

sp_status sp_sampler_order_range(const sp_sampler *s, uint64_t first, uint64_t n,
                                 uint64_t *order)
{
    if (!s || (!order && n) || first > s->count || n > s->count - first)
        return SP_ERROR_INVALID_ARGUMENT;
    const sp_scenario *sc = s->scenario;
    size_t nk = sc->order_count;
    if (nk == 0) {
        for (uint64_t i = 0; i < n; i++)
            order[i] = first + i;
        return SP_OK;
    }
    /* The sort is stable over the indices in increasing order, so the
     * order of a range is the full order restricted to it: only the range
     * is evaluated. */
    if (n > SIZE_MAX / sizeof(order_key) || n > SIZE_MAX / sizeof(double) / nk)
        return SP_ERROR_OUT_OF_MEMORY;
    order_key *keys = malloc((n ? n : 1) * sizeof *keys);
    order_key *tmp = malloc((n ? n : 1) * sizeof *tmp);
    double *kv = malloc((n ? n : 1) * nk * sizeof *kv);
    double *u = malloc(s->dims * sizeof *u);
    sp__value *v = malloc((sc->param_count ? sc->param_count : 1) * sizeof *v);
    sp_status st = SP_OK;
    if (!keys || !tmp || !kv || !u || !v) {
        st = SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    for (uint64_t i = 0; i < n; i++) {
        long rp;
        if ((st = sp_sequence_point(s->sequence, point_of(s, first + i, &rp), u)) != SP_OK)
            goto done;
        map_values(s, u, rp, v);
        keys[i].index = first + i;
        keys[i].keys = kv + i * nk;
        for (size_t k = 0; k < nk; k++)
            keys[i].keys[k] = v[sc->order_params[k]].value;
    }
    sort_keys(keys, tmp, n, nk);
    for (uint64_t i = 0; i < n; i++)
        order[i] = keys[i].index;
done:
    free(keys);
    free(tmp);
    free(kv);
    free(u);
    free(v);
    return st;
}

sp_status sp_sampler_order(const sp_sampler *s, uint64_t *order)
{
    if (!s || !order)
        return SP_ERROR_INVALID_ARGUMENT;
    return sp_sampler_order_range(s, 0, s->count, order);
}

uint64_t sp_sampler_order_bytes(const sp_sampler *s, uint64_t n)
{
    if (!s)
        return 0;
    uint64_t per = sizeof(uint64_t); /* the caller's array */
    if (s->scenario->order_count)
        per += 2 * sizeof(order_key) + s->scenario->order_count * sizeof(double);
    return n > UINT64_MAX / per ? UINT64_MAX : n * per;
}

/* geometry ------------------------------------------------------------------ */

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
static void build_camera(sp_scene *sc)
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
    scene->point = point_of(s, index, &rp);
    sp_status st = sp_sequence_point(s->sequence, scene->point, scene->u);
    if (st != SP_OK) {
        sp_scene_free(scene);
        return st;
    }
    map_values(s, scene->u, rp, scene->values);

    for (int f = 0; f < SP__CAM_FIELDS; f++)
        scene->cam[f] = field_value(scene, sc->camera_field[f], sp__cam_field_defaults[f]);
    build_camera(scene);

    if (sc->has_environment) {
        scene->has_env = 1;
        scene->env = scene->values[sc->environment_param].item;
        for (int f = 0; f < SP__ENV_FIELDS; f++)
            scene->env_field[f] = field_value(scene, sc->env_field[f], sp__env_field_defaults[f]);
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
            c->position = choose(u, sb->cdf, sb->ncand);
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
    if (resolve_effects(s, scene) != SP_OK || resolve_posts(s, scene) != SP_OK) {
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
    else if (q->kind == SP__PARAM_MATERIAL) {
        /* the first slot this rule filled */
        rid = NULL;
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
