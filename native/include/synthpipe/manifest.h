/*
 * synthpipe/manifest.h - the output folders of scene sampling: scene
 * description files and the manifest listing them in render order
 * (docs/format-scene.md "Files" and "Manifests", schema
 * docs/schemas/manifest.rng).
 *
 * Writing, what `synthpipe sample` does for one split:
 *
 *   sp_manifest *m;
 *   sp_manifest_create(out_dir, sp_scenario_name(sc), split, variant,
 *                      sp_sampler_count(s), sp_sampler_dimensions(s), diag, &m);
 *   for each index in render order:
 *       sp_scene *scene;  sp_sampler_resolve(s, index, &scene);
 *       sp_manifest_add_scene(m, scene, diag);     // out_dir/scene_NNNNNNNN.xml
 *       sp_scene_free(scene);
 *   sp_manifest_write(m, "manifest.xml", diag);
 *   sp_manifest_free(m);
 *
 * Reading, what `synthpipe render` does with such a folder: sp_manifest_read()
 * of one manifest file, or sp_manifest_read_folder() of the folder.
 *
 * Every file is written atomically (a temporary name, then renamed), so a
 * reader never sees a half-written scene or manifest; failures are reported
 * in diag as "path: cannot write: reason" and give SP_ERROR_IO.  A manifest
 * read back is validated against its schema, and every scene file it lists
 * must stay inside the manifest's folder.
 *
 * Ownership: a manifest is created by sp_manifest_create(), sp_manifest_read()
 * or sp_manifest_read_folder() and released by sp_manifest_free(); the
 * strings it returns belong to it and stay valid until then.  One thread at
 * a time may add to a manifest; a manifest that is only read may be shared.
 */
#ifndef SYNTHPIPE_MANIFEST_H
#define SYNTHPIPE_MANIFEST_H

#include <stddef.h>
#include <stdint.h>

#include "synthpipe/sampler.h"
#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sp_manifest sp_manifest;

/* A new, empty manifest for the folder dir, created with its parents when
 * missing (a failure is an SP_ERROR_IO with "dir: cannot create the folder:
 * reason" in diag).  scenario is the scenario's name; split and variant may
 * be NULL; samples is the split's full count (before any range or shard),
 * dimensions its sample vector's. */
sp_status sp_manifest_create(const char *dir, const char *scenario, const char *split,
                             const char *variant, uint64_t samples, uint32_t dimensions,
                             sp_diagnostics *diag, sp_manifest **out);
/* Record the range A:B and the shard I/N the listed scenes were selected by
 * (written as the manifest's range and shard attributes). */
sp_status sp_manifest_set_range(sp_manifest *manifest, uint64_t first, uint64_t end);
sp_status sp_manifest_set_shard(sp_manifest *manifest, uint64_t index, uint64_t count);
/* Write the scene's description to dir/scene_NNNNNNNN.xml (its index, at
 * least 8 digits) and append it to the list. */
sp_status sp_manifest_add_scene(sp_manifest *manifest, sp_scene *scene, sp_diagnostics *diag);
/* Write the manifest as dir/file_name (a plain file name: "manifest.xml",
 * "manifest-shard-0-of-4.xml"). */
sp_status sp_manifest_write(const sp_manifest *manifest, const char *file_name,
                            sp_diagnostics *diag);

/* Read and check the manifest file at path.  Problems (schema, a scene file
 * leading out of the folder) go to diag as file:line: message and give
 * SP_ERROR_INVALID_INPUT. */
sp_status sp_manifest_read(const char *path, sp_diagnostics *diag, sp_manifest **out);
/* The scenes of a folder written by sampling: the entries of its manifest
 * files (manifest*.xml, in byte-wise name order, so the shard manifests in
 * shard order up to 10 shards), or, when it has none, every scene_*.xml in
 * name order.  The header accessors give the first manifest's values (or
 * none, for a folder without a manifest). */
sp_status sp_manifest_read_folder(const char *dir, sp_diagnostics *diag, sp_manifest **out);
void sp_manifest_free(sp_manifest *manifest);   /* NULL is allowed */

const char *sp_manifest_dir(const sp_manifest *manifest);
const char *sp_manifest_scenario(const sp_manifest *manifest);   /* NULL: unknown */
const char *sp_manifest_split(const sp_manifest *manifest);      /* NULL: none */
const char *sp_manifest_variant(const sp_manifest *manifest);    /* NULL: none */
uint64_t sp_manifest_samples(const sp_manifest *manifest);
uint32_t sp_manifest_dimensions(const sp_manifest *manifest);
/* 1 and the values when the manifest has a range (shard) attribute, else 0. */
int sp_manifest_range(const sp_manifest *manifest, uint64_t *first, uint64_t *end);
int sp_manifest_shard(const sp_manifest *manifest, uint64_t *index, uint64_t *count);

/* The listed scenes in render order: the sample index, the file name as
 * listed (relative to the folder) and its path (folder joined). */
size_t sp_manifest_scene_count(const sp_manifest *manifest);
uint64_t sp_manifest_scene_index(const sp_manifest *manifest, size_t i);
const char *sp_manifest_scene_file(const sp_manifest *manifest, size_t i);
const char *sp_manifest_scene_path(const sp_manifest *manifest, size_t i);

#ifdef __cplusplus
}
#endif
#endif
