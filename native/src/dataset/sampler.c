/*
 * sampler.c - a scenario bound to a database for one split and variant:
 * creating and freeing it, the sequence point of a sample and the mapping of
 * its coordinates to parameter values.
 *
 * Binding (sp_sampler_new, sampler_bind.c) does every check that needs both
 * files and precomputes every candidate list, so that resolving a sample
 * (sampler_resolve.c) is pure arithmetic: map each coordinate through its
 * distribution or candidate list, then build the camera, object and light
 * transforms.  The render order is sampler_order.c.
 */

#include <stdlib.h>
#include <string.h>

#include "base/api_versions.h"
#include "dataset/sampler_internal.h"
#include "dataset/sampler_place.h"

size_t sp__sampler_choose(double u, const double *cdf, size_t n)
{
    return cdf ? sp__choose_weighted(u, cdf, n) : sp__choose_index(u, n);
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
    sp__place_bind_free(s->place_bind);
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
    s->read_map = options->read_map;
    s->read_map_ctx = options->read_map_ctx;
    sp__binder b = {s, diag, sc->path, 0, 0};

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

    sp__sampler_bind(&b);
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
uint64_t sp__sampler_point_of(const sp_sampler *s, uint64_t index, long *restart_pos)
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
    return sp_sequence_point(s->sequence, sp__sampler_point_of(s, index, &rp), out);
}

/* Map the coordinates u to the values of every parameter except materials
 * (which depend on the chosen model). */
void sp__sampler_map_values(const sp_sampler *s, const double *u, long restart_pos,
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
            v[i].value = (double)sp__sampler_choose(v[i].u, bd->cdf, bd->ncand);
            break;
        case SP__PARAM_MODEL:
        case SP__PARAM_ENVIRONMENT:
        case SP__PARAM_BACKGROUND: {
            size_t pos = (sc->restart && i == sc->restart_param && restart_pos >= 0)
                             ? (size_t)restart_pos
                             : sp__sampler_choose(v[i].u, bd->cdf, bd->ncand);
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

