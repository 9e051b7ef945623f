/*
 * sampler_bind.c - binding a scenario to a database (sp_sampler_new): every
 * selection becomes a candidate list in the split's pool (models,
 * environments, the materials of every dummy slot of every candidate
 * model), with its weights; effects and post as the split and variant see
 * them.  Every check that needs both files is here.
 */

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/sequence_internal.h"
#include "dataset/effect_types.h"
#include "dataset/sampler_internal.h"
#include "dataset/sampler_place.h"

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
static void check_filter_names(sp__binder *b, const sp__param *q,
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
                       : q->kind == SP__PARAM_BACKGROUND
                           ? sp_database_find_background(db, id, &k)
                           : sp_database_find_material(db, id, &k);
        if (st != SP_OK)
            BERR(b, line, "%s: unknown %s id '%s'%s", q->name,
                 q->kind == SP__PARAM_MODEL ? "model"
                 : q->kind == SP__PARAM_ENVIRONMENT ? "environment"
                 : q->kind == SP__PARAM_BACKGROUND ? "background" : "material",
                 id, q->kind == SP__PARAM_BACKGROUND && !sp_database_background_count(db)
                         ? " (the database has no backgrounds/)" : "");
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
                           : q->kind == SP__PARAM_BACKGROUND
                               ? sp_database_find_background(db, w->name, &k)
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

/* What a selection draws from: models, environment maps, or (the ground's
 * material rule, ground.material, docs/format-scenario.md#ground) the
 * slot-less tag rule over the universal parameter materials, or the
 * backgrounds (real photos, docs/format-scenario.md#background). */
typedef enum item_kind { ITEM_MODEL, ITEM_ENVIRONMENT, ITEM_GROUND, ITEM_BACKGROUND } item_kind;

/* One candidate of a selection, as the filters see it. */
typedef struct item_view {
    int eligible;                  /* 0: not a candidate of this kind at all */
    const char *id, *class_name;   /* class_name: NULL but for models */
    const char *const *tags;
    size_t tag_count;
    unsigned pools;
} item_view;

static size_t item_count(const sp_database *db, item_kind kind)
{
    return kind == ITEM_MODEL         ? sp_database_model_count(db)
           : kind == ITEM_ENVIRONMENT ? sp_database_environment_count(db)
           : kind == ITEM_BACKGROUND  ? sp_database_background_count(db)
                                      : sp_database_material_count(db);
}

static item_view view_of(const sp_database *db, item_kind kind, size_t i)
{
    if (kind == ITEM_ENVIRONMENT) {
        const sp_environment_info *e = sp_database_environment(db, i);
        return (item_view){1, e->id, NULL, e->tags, e->tag_count, e->pools};
    }
    if (kind == ITEM_BACKGROUND) {
        const sp_background_info *g = sp_database_background(db, i);
        return (item_view){1, g->id, NULL, g->tags, g->tag_count, g->pools};
    }
    if (kind == ITEM_GROUND) {
        const sp_material_info *m = sp_database_material(db, i);
        return (item_view){(m->kinds & SP_KIND_UNIVERSAL) && !m->graph, m->id, NULL, m->tags,
                           m->tag_count, m->pools};
    }
    const sp_model_info *m = sp_database_model(db, i);
    return (item_view){1, m->id, m->class_name, m->tags, m->tag_count, m->pools};
}

/* The binding error of a selection that found nothing; 0 when it found
 * candidates. */
static int report_empty(sp__binder *b, const sp__bound *bd, item_kind kind, int tag_known)
{
    const sp__selection *sel = bd->sel;
    const sp__param *q = bd->param;
    const char *pools = pool_name(b->s->split->pools);
    if (!(sel->tags.count && !tag_known) && bd->ncand > 0)
        return 0;
    char *c = joined(&sel->classes), *t = joined(&sel->tags), *d = joined(&sel->ids);
    if (kind == ITEM_BACKGROUND && sp_database_background_count(b->s->db) == 0)
        BERR(b, q->line, "%s: the database has no backgrounds (backgrounds/*.xml, "
             "docs/format-database.md#backgrounds)", q->name);
    else if (sel->tags.count && !tag_known && kind == ITEM_GROUND)
        BERR(b, q->line, "%s: no universal material of the database has any of the tags %s "
             "(ground material not found)", q->name, t ? t : "");
    else if (sel->tags.count && !tag_known)
        BERR(b, q->line, "%s: no %s of the database has any of the tags %s", q->name,
             kind == ITEM_ENVIRONMENT   ? "environment map"
             : kind == ITEM_BACKGROUND ? "background"
                                       : "model", t ? t : "");
    else if (kind == ITEM_ENVIRONMENT || kind == ITEM_BACKGROUND)
        BERR(b, q->line, "%s: no %s matches the filters in %s", q->name,
             kind == ITEM_BACKGROUND ? "background" : "environment map", pools);
    else if (kind == ITEM_GROUND)
        BERR(b, q->line, "%s: no ground material matches%s%s%s%s in %s (universal parameter "
             "materials only)", q->name, sel->tags.count ? " tags=" : "",
             sel->tags.count && t ? t : "", sel->ids.count ? " ids=" : "",
             sel->ids.count && d ? d : "", pools);
    else
        BERR(b, q->line, "%s: no model matches%s%s%s%s%s%s in %s", q->name,
             sel->classes.count ? " classes=" : "", sel->classes.count && c ? c : "",
             sel->tags.count ? " tags=" : "", sel->tags.count && t ? t : "",
             sel->ids.count ? " ids=" : "", sel->ids.count && d ? d : "", pools);
    free(c);
    free(t);
    free(d);
    return 1;
}

/* The candidates of a selection in the split's pool, their weights' cdf,
 * and the binding errors. */
static void bind_items(sp__binder *b, sp__bound *bd, item_kind kind)
{
    const sp_database *db = b->s->db;
    const sp__selection *sel = bd->sel;
    unsigned pools = b->s->split->pools;
    size_t n = item_count(db, kind);
    bd->cand = malloc((n ? n : 1) * sizeof *bd->cand);
    double *w = malloc((n ? n : 1) * sizeof *w);
    if (!bd->cand || !w) {
        free(w);
        b->oom = 1;
        return;
    }
    int tag_known = 0;
    for (size_t i = 0; i < n; i++) {
        item_view v = view_of(db, kind, i);
        if (!v.eligible || !tags_match(&sel->tags, v.tags, v.tag_count))
            continue;
        tag_known = 1;
        if (!(v.pools & pools))
            continue;
        if (kind == ITEM_MODEL && sel->classes.count && !in_strlist(&sel->classes, v.class_name))
            continue;
        if (sel->ids.count && !in_strlist(&sel->ids, v.id))
            continue;
        w[bd->ncand] = item_weight(sel, v.id, v.class_name, v.tags, v.tag_count);
        bd->cand[bd->ncand++] = i;
    }
    if (!report_empty(b, bd, kind, tag_known)) {
        int rc = build_cdf(w, bd->ncand, &bd->cdf);
        if (rc == -1)
            BERR(b, bd->param->line, "%s: the weights of all candidates are zero",
                 bd->param->name);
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

static void bind_slot(sp__binder *b, const sp__object *o, const sp_model_info *m,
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

static void bind_objects(sp__binder *b)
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

/* The overrides of a split or variant name the slot-1 parameter of an
 * <object max>: its other instance slots look them up by their group. */
static size_t override_key(const sp_scenario *sc, size_t param)
{
    return sc->params[param].group >= 0 ? (size_t)sc->params[param].group : param;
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
    const sp__override *o = find_override(s->variant, override_key(s->scenario, param));
    if (!o)
        o = find_override(s->split, override_key(s->scenario, param));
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
static void bind_posts(sp__binder *b)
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

static void bind_effects(sp__binder *b)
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

void sp__sampler_bind(sp__binder *b)
{
    sp_sampler *s = b->s;
    const sp_scenario *sc = s->scenario;
    s->bound = calloc(sc->param_count ? sc->param_count : 1, sizeof *s->bound);
    if (!s->bound) {
        b->oom = 1;
        return;
    }
    for (size_t i = 0; i < sc->param_count && !b->oom; i++) {
        sp__bound *bd = &s->bound[i];
        const sp__param *q = &sc->params[i];
        bd->param = q;
        bd->dist = &q->dist;
        bd->sel = &q->sel;
        int line = q->line;
        const sp__override *o = find_override(s->split, override_key(sc, i));
        const sp__override *v = find_override(s->variant, override_key(sc, i));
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
            q->kind == SP__PARAM_MATERIAL || q->kind == SP__PARAM_BACKGROUND)
            check_filter_names(b, q, bd->sel, line);
    }
    if (b->errors || b->oom)
        return;
    /* Palettes in override mode: the COLOR parameter draws from the palette
     * its material rule has in this split and variant. */
    for (size_t i = 0; i < sc->param_count && !b->oom; i++) {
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
            const sp__override *o = find_override(s->variant, override_key(sc, i));
            if (!o)
                o = find_override(s->split, override_key(sc, i));
            BERR(b, o ? o->line : q->line,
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
            b->oom = 1;
            break;
        }
        for (size_t k = 0; k < sel->palette_count; k++)
            w[k] = sel->palette[k].weight;
        cb->ncand = sel->palette_count;
        int rc = build_cdf(w, cb->ncand, &cb->cdf);
        free(w);
        if (rc == -1)
            BERR(b, q->line, "%s: the palette weights are all zero", q->name);
        else if (rc == -2)
            b->oom = 1;
    }
    if (b->errors || b->oom)
        return;
    for (size_t i = 0; i < sc->param_count && !b->oom; i++) {
        if (sc->params[i].kind == SP__PARAM_MODEL)
            bind_items(b, &s->bound[i], ITEM_MODEL);
        else if (sc->params[i].kind == SP__PARAM_ENVIRONMENT)
            bind_items(b, &s->bound[i], ITEM_ENVIRONMENT);
        else if (sc->params[i].kind == SP__PARAM_BACKGROUND)
            bind_items(b, &s->bound[i], ITEM_BACKGROUND);
    }
    if (sc->has_ground_material && !b->errors && !b->oom)
        bind_items(b, &s->bound[sc->ground_material_param], ITEM_GROUND);
    if (b->errors || b->oom)
        return;
    bind_objects(b);
    if (!b->errors && !b->oom)
        bind_effects(b);
    if (!b->errors && !b->oom)
        bind_posts(b);
    if (!b->errors && !b->oom) {
        /* model bounds and supports for placement and framing */
        int pe = sp__sampler_bind_place(s, b->diag, b->path);
        if (pe < 0)
            b->oom = 1;
        else
            b->errors += pe;
    }
    if (sc->has_background && sc->has_environment && !b->errors && !b->oom) {
        /* the photo's lighting wins: say where the scenario's is not used */
        const sp__bound *bb = &s->bound[sc->background_param];
        size_t lit = 0;
        const char *first = NULL;
        for (size_t c = 0; c < bb->ncand; c++) {
            const sp_background_info *g = sp_database_background(s->db, bb->cand[c]);
            if (g->environment || g->has_sun) {
                if (!lit++)
                    first = g->id;
            }
        }
        if (lit) {
            char *msg = sp__asprintf(
                "warning: <environment> is not used for %zu of the %zu candidate backgrounds "
                "(e.g. '%s'): a background's own lighting (its environment or sun) wins; the "
                "scenario's environment lights only the backgrounds that have none",
                lit, bb->ncand, first);
            if (!msg || sp_diagnostics_add(s->warnings, sc->path, sc->environment_line, msg) != SP_OK)
                b->oom = 1;
            free(msg);
        }
    }
    for (size_t k = 0; k < sc->order_count; k++) {
        const sp__param *q = &sc->params[sc->order_params[k]];
        if (q->kind == SP__PARAM_MATERIAL)
            BERR(b, sc->order_line,
                 "<order by>: '%s' is a material rule; order by models, environments, the "
                 "background or numbers",
                 q->name);
    }
    if (b->errors || b->oom)
        return;
}
