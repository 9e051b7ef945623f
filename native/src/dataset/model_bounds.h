/*
 * model_bounds.h - the axis-aligned bounds of a database model in its own
 * space, for placement and framing (the dataset library reads no meshes
 * otherwise): a primitive's +-size/2 (a plane has z = 0), a mesh's
 * vertex positions read from its .spm file (docs/format-mesh.md#layout).
 */
#ifndef SP_MODEL_BOUNDS_H
#define SP_MODEL_BOUNDS_H

#include "synthpipe/database.h"

/* lo, hi: the bounds.  On failure a static reason in *why ("cannot open the
 * mesh file", "not a .spm file", "the mesh has no vertices", ...) and
 * SP_ERROR_IO or SP_ERROR_INVALID_INPUT. */
sp_status sp__model_bounds(const sp_database *db, const sp_model_info *m, double lo[3],
                           double hi[3], const char **why);

#endif
