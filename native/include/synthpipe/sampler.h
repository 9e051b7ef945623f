/*
 * synthpipe/sampler.h - from scenario + database + sample index to a fully
 * resolved scene description.
 *
 * A sampler binds a scenario to a database for one split and one variant.
 * Binding checks everything that needs both (classes and tags that exist,
 * non-empty candidate lists in the split's pool, a material rule for every
 * dummy slot of every candidate model); after a successful sp_sampler_new(),
 * resolving any index cannot fail on the inputs.
 *
 * Indices: sample index i in [0, sp_sampler_count()).  Without restart, sample
 * i uses point (offset + i) of the sequence.  With restart per model (or per
 * background), sample i is model (photo) candidate i / samples at point
 * offset + i % samples, so every model gets the same camera and lighting
 * samples (every photo the same number of frames).  The render order
 * (sp_sampler_order) groups samples by the scenario's <order by=...>
 * parameters; it permutes indices and never changes a scene's content.
 *
 * Scene descriptions are written as XML (docs/format-scene.md, schema
 * docs/schemas/scene.rng); they are byte-identical for the same inputs on
 * every run, machine, thread count and shard.
 *
 * Ownership: the sampler keeps pointers to the scenario and the database,
 * which must outlive it.  An sp_scene is owned by the caller and freed with
 * sp_scene_free().  A sampler is immutable after creation: several threads
 * may resolve indices with one sampler at once.
 */
#ifndef SYNTHPIPE_SAMPLER_H
#define SYNTHPIPE_SAMPLER_H

#include <stddef.h>
#include <stdint.h>
#include "synthpipe/database.h"
#include "synthpipe/scenario.h"
#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * A reader of a background's depth or occupancy map (the dataset library
 * reads no images: the caller lends one, e.g. sp_image_read_map of
 * synthpipe/images.h): the first channel of the image at path as
 * width x height floats, row-major, top row first, in *pixels (malloc'ed,
 * the sampler frees it); on failure a status and a reason in *error
 * (malloc'ed, may stay NULL).
 */
typedef sp_status (*sp_map_reader)(void *ctx, const char *path, float **pixels,
                                   uint32_t *width, uint32_t *height, char **error);

/* Size-tagged and versioned like the option structs of render.h: an older,
 * smaller struct_size is accepted (missing fields take their defaults), an
 * unknown one is refused with SP_ERROR_INVALID_ARGUMENT.  Version 2. */
typedef struct sp_sampler_options {
    size_t struct_size;   /* sizeof(sp_sampler_options) */
    const char *split;    /* NULL: the scenario's only (implicit) split */
    const char *variant;  /* NULL: the base scenario */
    /* version 2: reads the depth and occupancy maps that placement on a
     * background's planes or free floor needs (binding reads each map of a
     * candidate background once); NULL: such scenarios are refused by
     * sp_sampler_new with a message saying so */
    sp_map_reader read_map;
    void *read_map_ctx;
} sp_sampler_options;

#define SP_SAMPLER_OPTIONS_DEFAULT { sizeof(sp_sampler_options), NULL, NULL, NULL, NULL }

typedef struct sp_sampler sp_sampler;
typedef struct sp_scene sp_scene;

/* Bind.  Problems (an unknown split or variant, a class or tag of the
 * scenario absent from the database, empty candidate lists, ...) go to diag
 * with the scenario's file and line, and give SP_ERROR_INVALID_INPUT. */
sp_status sp_sampler_new(const sp_scenario *scenario, const sp_database *db,
                         const sp_sampler_options *options,
                         sp_diagnostics *diag, sp_sampler **out);
void sp_sampler_free(sp_sampler *sampler);

/* Problems of the binding that do not stop it (an <effect> that can apply
 * to no slot of any candidate), as file:line: message entries; owned by the
 * sampler, never NULL for a sampler, possibly empty. */
const sp_diagnostics *sp_sampler_warnings(const sp_sampler *sampler);

uint64_t sp_sampler_count(const sp_sampler *sampler);
uint32_t sp_sampler_dimensions(const sp_sampler *sampler);

/* The raw vector of sample `index`: dimensions() doubles in [0,1). */
sp_status sp_sampler_vector(const sp_sampler *sampler, uint64_t index,
                            double *out);

/* The render order: writes count() sample indices to order (caller-owned
 * array of count() elements). */
sp_status sp_sampler_order(const sp_sampler *sampler, uint64_t *order);

/* The render order of the indices first <= i < first + n only (n elements
 * into order): the full order restricted to that range, computed with work
 * and memory proportional to n (not to count()).  SP_ERROR_INVALID_ARGUMENT
 * when the range is not inside [0, count()). */
sp_status sp_sampler_order_range(const sp_sampler *sampler, uint64_t first,
                                 uint64_t n, uint64_t *order);

/* The memory in bytes that ordering n samples needs (the order array and,
 * with <order by>, the sort's keys): for refusing up front a count whose
 * memory cannot be had.  UINT64_MAX when it does not fit in 64 bits. */
uint64_t sp_sampler_order_bytes(const sp_sampler *sampler, uint64_t n);

/* Resolve sample `index` to a scene. */
sp_status sp_sampler_resolve(const sp_sampler *sampler, uint64_t index,
                             sp_scene **out);
void sp_scene_free(sp_scene *scene);
uint64_t sp_scene_index(const sp_scene *scene);

/* The scene description as an XML document (NUL-terminated UTF-8, owned by
 * the scene, valid until sp_scene_free). */
sp_status sp_scene_xml(sp_scene *scene, const char **xml, size_t *len);

/* A resolved parameter's value by canonical name: numeric parameters give
 * their value; selections (model, environment, background, material) give the chosen
 * candidate's position in the candidate list, and *id its id (may be NULL).
 * SP_ERROR_NOT_FOUND for a name the scenario does not declare. */
sp_status sp_scene_param(const sp_scene *scene, const char *name,
                         double *value, const char **id);

/* The value the parameter `name` takes at coordinate u under this sampler's
 * split and variant (its effective distribution or selection, on its own):
 * numbers give their value (u clamped as in the sampler); models,
 * environments and backgrounds give the candidate's position in the candidate list and *id
 * its id (owned by the database; may be NULL).  Evaluated over evenly spaced
 * u it gives the distribution the scenario asks for (the dataset report).
 * With <restart> the restart parameter's value comes from the sample index,
 * not from u; this gives the u mapping all the same.  SP_ERROR_NOT_FOUND for
 * a name the scenario does not declare; SP_ERROR_INVALID_ARGUMENT for
 * material rules and palette colours (their candidates depend on the chosen
 * model). */
sp_status sp_sampler_param_map(const sp_sampler *sampler, const char *name,
                               double u, double *value, const char **id);

#ifdef __cplusplus
}
#endif
#endif
