/*
 * synthpipe/images.h - image files as the renderer reads them (OpenImageIO:
 * PNG, JPEG, OpenEXR, TIFF, HDR, ...): their size, and the check of a
 * database's background images against what the backgrounds declare.
 *
 * Part of the render library (synthpipe_render).  Ownership: plain values;
 * messages are added to the caller's diagnostics.
 */
#ifndef SYNTHPIPE_IMAGES_H
#define SYNTHPIPE_IMAGES_H

#include <stdint.h>

#include "synthpipe/database.h"
#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * sp_image_size - the width and height of the image file at path (its
 * header only; no pixels are decoded).  SP_ERROR_IO when the file cannot be
 * opened, SP_ERROR_INVALID_INPUT when it is not an image OpenImageIO reads;
 * the reason is added to diag (may be NULL) as "path: why".
 */
sp_status sp_image_size(const char *path, uint32_t *width, uint32_t *height,
                        sp_diagnostics *diag);

/*
 * sp_database_check_backgrounds - for every background of db
 * (backgrounds/ *.xml), its photo, depth map and occupancy map are read
 * (headers) and must be the declared width x height, and its COCO labels
 * (<labels coco image>) are read as a render reads them (the image entry,
 * every annotation of it, their categories, boxes and masks against the
 * declared size; each COCO file parsed once).  Every problem is added to
 * diag as the background file's "file:line: ..." (a label file's own
 * problems first, as that file's "file:line: ..."); the status is
 * SP_ERROR_INVALID_INPUT when there was one, SP_ERROR_OUT_OF_MEMORY, else
 * SP_OK.  KITTI label files are read and checked by sp_database_open.
 */
sp_status sp_database_check_backgrounds(const sp_database *db, sp_diagnostics *diag);

/*
 * sp_image_read_map - the first channel of the image at path as width x
 * height floats (row-major, top row first; 8- and 16-bit files normalised to
 * [0, 1] as OpenImageIO does, float files as stored), *pixels malloc'ed.
 * An sp_map_reader (synthpipe/sampler.h; ctx unused): the CLI lends it to
 * the sampler for a background's depth and occupancy maps.  On failure
 * *error (malloc'ed) says why.
 */
sp_status sp_image_read_map(void *ctx, const char *path, float **pixels, uint32_t *width,
                            uint32_t *height, char **error);

#ifdef __cplusplus
}
#endif

#endif
