/*
 * sampler_param.c - the value a parameter takes at a coordinate
 * (sp_sampler_param_map, synthpipe/sampler.h): the split's and variant's
 * effective distribution or selection evaluated on its own, for tools that
 * compare a dataset's values with what the scenario asks for (the dataset
 * report, docs/report.md).  The mappings are those of map_values() in
 * sampler.c: sp__dist_map for numbers, the weighted or uniform choice over
 * the bound candidates for models and environments.
 */
#include <stddef.h>

#include "dataset/distribution.h"
#include "dataset/sampler_internal.h"

sp_status sp_sampler_param_map(const sp_sampler *s, const char *name, double u,
                               double *value, const char **id)
{
    if (!s || !name)
        return SP_ERROR_INVALID_ARGUMENT;
    long i = sp__scenario_find_param(s->scenario, name);
    if (i < 0)
        return SP_ERROR_NOT_FOUND;
    const sp__bound *bd = &s->bound[i];
    double v = 0;
    const char *rid = NULL;
    switch (bd->param->kind) {
    case SP__PARAM_NUMBER:
        v = sp__dist_map(bd->dist, u);
        break;
    case SP__PARAM_MODEL:
    case SP__PARAM_ENVIRONMENT:
    case SP__PARAM_BACKGROUND: {
        if (bd->ncand == 0)
            return SP_ERROR_INVALID_ARGUMENT;
        size_t pos = bd->cdf ? sp__choose_weighted(u, bd->cdf, bd->ncand)
                             : sp__choose_index(u, bd->ncand);
        v = (double)pos;
        rid = bd->param->kind == SP__PARAM_MODEL ? sp_database_model(s->db, bd->cand[pos])->id
              : bd->param->kind == SP__PARAM_BACKGROUND
                  ? sp_database_background(s->db, bd->cand[pos])->id
                  : sp_database_environment(s->db, bd->cand[pos])->id;
        break;
    }
    case SP__PARAM_MATERIAL: /* candidates depend on the model and slot */
    case SP__PARAM_COLOR:    /* the palette of a material rule */
    default:
        return SP_ERROR_INVALID_ARGUMENT;
    }
    if (value)
        *value = v;
    if (id)
        *id = rid;
    return SP_OK;
}
