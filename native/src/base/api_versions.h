/*
 * api_versions.h - the published layouts of the public size-tagged option
 * structs (sp_sampler_options, sp_render_options, sp_frame_settings), the
 * way OpenEXRCore keeps its older initializers: fields are only ever
 * appended to a public struct; before a field is added, the layout as it was
 * is frozen here as ..._vN, and the new sizeof joins the list of accepted
 * sizes.  sp__options_read() (internal.h) then accepts a struct_size of any
 * published version and gives the fields the caller's version lacks their
 * defaults.  Not installed.
 */
#ifndef SP_API_VERSIONS_H
#define SP_API_VERSIONS_H

#include <stddef.h>
#include <stdint.h>

#include "synthpipe/planes.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"

/* version 1 (synthpipe 0.1) */
typedef struct sp__sampler_options_v1 {
    size_t struct_size;
    const char *split;
    const char *variant;
} sp__sampler_options_v1;

/* version 2: the map reader (placement on a background's geometry) */
typedef struct sp__sampler_options_v2 {
    size_t struct_size;
    const char *split;
    const char *variant;
    sp_map_reader read_map;
    void *read_map_ctx;
} sp__sampler_options_v2;

typedef struct sp__render_options_v1 {
    size_t struct_size;
    uint32_t threads;
    uint64_t cache_bytes;
} sp__render_options_v1;

typedef struct sp__render_options_v2 {
    size_t struct_size;
    uint32_t threads;
    uint64_t cache_bytes;
    const char *composite_hook;
} sp__render_options_v2;

typedef struct sp__frame_settings_v1 {
    size_t struct_size;
    uint32_t width, height;
    uint32_t spp;
    uint32_t max_bounces;
} sp__frame_settings_v1;

/* version 2: the sampler's seed */
typedef struct sp__frame_settings_v2 {
    size_t struct_size;
    uint32_t width, height;
    uint32_t spp;
    uint32_t max_bounces;
    uint64_t seed;
} sp__frame_settings_v2;

typedef struct sp__plane_options_v1 {
    size_t struct_size;
    double depth_scale, voxel;
    uint32_t neighbours;
    double outlier_ratio, distance, normal_angle;
    uint32_t iterations, min_points, max_planes;
    double level_angle;
    uint64_t seed;
} sp__plane_options_v1;

/* The accepted struct_size values, oldest first; the last is the current
 * layout's sizeof (checked below, so a field added without a new entry
 * fails to compile). */
#define SP__SAMPLER_OPTIONS_SIZES {sizeof(sp__sampler_options_v1), sizeof(sp__sampler_options_v2)}
#define SP__RENDER_OPTIONS_SIZES {sizeof(sp__render_options_v1), sizeof(sp__render_options_v2)}
#define SP__FRAME_SETTINGS_SIZES {sizeof(sp__frame_settings_v1), sizeof(sp__frame_settings_v2)}
#define SP__PLANE_OPTIONS_SIZES {sizeof(sp__plane_options_v1)}

_Static_assert(sizeof(sp__sampler_options_v2) == sizeof(sp_sampler_options),
               "sp_sampler_options changed: freeze the old layout and add its size");
_Static_assert(sizeof(sp__render_options_v2) == sizeof(sp_render_options),
               "sp_render_options changed: freeze the old layout and add its size");
_Static_assert(sizeof(sp__frame_settings_v2) == sizeof(sp_frame_settings),
               "sp_frame_settings changed: freeze the old layout and add its size");
_Static_assert(sizeof(sp__plane_options_v1) == sizeof(sp_plane_options),
               "sp_plane_options changed: freeze the old layout and add its size");

#endif
