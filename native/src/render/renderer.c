/*
 * renderer.c - the renderer: a database, options and the resource cache
 * shared by the frames it loads.
 */
#define _POSIX_C_SOURCE 200809L

#include <stdlib.h>
#include <unistd.h>

#include "base/api_versions.h"
#include "render/render_internal.h"

/* --- renderer --------------------------------------------------------------- */

sp_status sp_renderer_new(const sp_database *db, const sp_render_options *options,
                          sp_renderer **out)
{
    if (!db || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    static const sp_render_options def = SP_RENDER_OPTIONS_DEFAULT;
    static const size_t versions[] = SP__RENDER_OPTIONS_SIZES;
    sp_render_options opt;
    sp_status vst = sp__options_read(&opt, sizeof opt, &def, options, versions,
                                     sizeof versions / sizeof *versions);
    if (vst != SP_OK)
        return vst;
    options = &opt;
    sp_renderer *r = calloc(1, sizeof *r);
    if (!r)
        return SP_ERROR_OUT_OF_MEMORY;
    r->db = db;
    if (options->composite_hook && !(r->composite_hook = sp__strdup(options->composite_hook))) {
        free(r);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    size_t nm = sp_database_material_count(db);
    r->programs = calloc(nm ? nm : 1, sizeof *r->programs);
    r->program_failed = calloc(nm ? nm : 1, 1);
    if (!r->programs || !r->program_failed) {
        free(r->programs);
        free(r->program_failed);
        free(r->composite_hook);
        free(r);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    r->threads = options->threads ? options->threads : (uint32_t)(cores > 0 ? cores : 1);
    if (r->threads > 256)
        r->threads = 256;
    uint64_t budget = options->cache_bytes ? options->cache_bytes : (uint64_t)2 << 30;
    char *err = NULL;
    r->cache_budget = budget;
    sp_status st = sp__cache_new(budget, &r->cache);
    if (st == SP_OK)
        st = sp__accel_device_new(&r->device, &err);
    free(err);
    if (st != SP_OK) {
        sp_renderer_free(r);
        return st;
    }
    *out = r;
    return SP_OK;
}

void sp_renderer_free(sp_renderer *r)
{
    if (!r)
        return;
    sp__cache_free(r->cache); /* before the device: BLASes belong to it */
    sp__accel_device_free(r->device);
    for (size_t i = 0; r->programs && i < sp_database_material_count(r->db); i++)
        sp__program_free(r->programs[i]);
    free(r->programs);
    free(r->program_failed);
    free(r->composite_hook);
    free(r);
}

void sp_renderer_cache_stats(const sp_renderer *r, sp_cache_stats *out)
{
    sp__cache_stats(r ? r->cache : NULL, out);
}
