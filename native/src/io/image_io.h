/*
 * image_io.h - reading images and writing PNG files (libsynthpipe internal).
 *
 * Implemented in image_io.cpp on top of OpenImageIO (the one C++ file of the
 * library); this header is plain C and every function is extern "C".  The
 * renderer uses it for textures and HDR environment maps (reading) and for
 * 8/16-bit per-frame outputs (writing).  EXR outputs with named passes are
 * written by exr.h instead.
 *
 * Pixel layout (every buffer of this header): row-major, top row first,
 * channels interleaved, no padding: the value of channel c of pixel (x, y) is
 * pixels[((size_t)y * width + x) * channels + c].
 *
 * Colour: pixels in memory are always linear.  The sRGB transfer curve is the
 * exact piecewise function of IEC 61966-2-1, applied by this module itself
 * (never through an OpenImageIO/OpenColorIO configuration), so the results
 * are the same on every machine.  The alpha channel (OpenImageIO's alpha
 * channel, else the last of 2 or 4 channels) is never sRGB-coded.
 *
 * Errors: every function returns an sp_status.  When `error` is not NULL,
 * *error receives on failure an owned message (free() it; NULL when out of
 * memory) of the form "PATH: what is wrong", and NULL on success.  Bad,
 * truncated or hostile files give an error status, never a crash.  (On a
 * corrupt PNG, libpng, inside OpenImageIO, also prints "libpng error: ..."
 * on stderr; that cannot be turned off from here.)
 *
 * OpenImageIO's global state is left alone (no global attributes are set);
 * each call uses its own ImageInput/ImageOutput with threads(1).  A file
 * whose extension does not match its contents is still read: OpenImageIO
 * tries its other readers.
 *
 * Thread safety: every function may be called from several threads at once
 * (on different output paths for the writers).
 */
#ifndef SP_IMAGE_IO_H
#define SP_IMAGE_IO_H

#include <stddef.h>
#include <stdint.h>
#include "synthpipe/database.h" /* sp_colorspace */
#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Largest image accepted, in pixels (width * height): a bigger header
 * gives SP_ERROR_OUT_OF_RANGE before the pixel buffers are allocated (2^28:
 * 16384 x 16384; at 4 float channels that is 4 GiB). */
#define SP__IMAGE_MAX_PIXELS ((size_t)1 << 28)

/* An image in memory.  Zero-initialise it ({0}) before use; sp__image_free
 * on a zeroed or already freed image is a no-op. */
typedef struct sp__image {
    int width, height;   /* > 0 after a successful read */
    int channels;        /* 1..4: as stored in the file, or as requested */
    float *pixels;       /* owned, free with sp__image_free; width * height *
                            channels floats in the layout above; linear */
} sp__image;

/*
 * sp__image_read - read any image OpenImageIO reads (PNG, JPEG, TIFF, EXR,
 * HDR, ...) as linear float.
 *
 * Which pixels: subimage 0 (the first part of a multi-part EXR), MIP level 0,
 * the data window.  Channels: the file's, in OpenImageIO's order (R, G, B, A
 * first for EXR); a file with more than 4 channels gives its first 4.  Alpha
 * is returned as stored: straight (unassociated) for PNG and TIFF, whatever
 * the file holds (premultiplied, by convention) for EXR.
 *
 * colorspace:
 *   SP_COLORSPACE_SRGB    integer files (8/16-bit PNG, JPEG, TIFF...):
 *                         normalised to [0,1], then the colour channels are
 *                         decoded from sRGB to linear;
 *   SP_COLORSPACE_LINEAR  integer files: normalised to [0,1] only (data maps:
 *                         roughness, normals, masks).
 *   Floating-point files (EXR, HDR, float TIFF) are linear already and are
 *   returned as stored whatever is asked.
 *
 * On success *out holds the image (its previous contents are overwritten,
 * not freed).  On failure *out is zeroed.  Statuses: SP_ERROR_IO (cannot
 * open the file: missing, unreadable), SP_ERROR_INVALID_INPUT (not an image
 * OpenImageIO can read; corrupt or truncated; deep data),
 * SP_ERROR_OUT_OF_RANGE (more than SP__IMAGE_MAX_PIXELS pixels),
 * SP_ERROR_OUT_OF_MEMORY, SP_ERROR_INVALID_ARGUMENT (NULL path or out).
 */
sp_status sp__image_read(const char *path, sp_colorspace colorspace,
                         sp__image *out, char **error);

/*
 * sp__image_read_channels - sp__image_read, converted to `channels` (1..4;
 * 0 = as stored).  Conversions, from the file's channel count:
 *   1 (Y)    -> 2: Y,1   3: Y,Y,Y   4: Y,Y,Y,1
 *   2 (Y,A)  -> 1: Y     3: Y,Y,Y   4: Y,Y,Y,A
 *   3 (RGB)  -> 1: R     2: R,1     4: R,G,B,1
 *   4 (RGBA) -> 1: R     2: R,A     3: R,G,B
 * (one channel from colour takes R: single-value data maps store the value in
 * every channel).  Alpha is 1 where the file has none.
 */
sp_status sp__image_read_channels(const char *path, sp_colorspace colorspace,
                                  int channels, sp__image *out, char **error);

/* Free the pixels and zero the struct.  NULL is allowed. */
void sp__image_free(sp__image *img);

/*
 * sp__image_info - the header only (cheap: no pixels are decoded; for cache
 * accounting).  *channels is what sp__image_read would return (the file's
 * count, at most 4).  On failure the outputs are set to 0; statuses and
 * messages as sp__image_read.  Any output pointer may be NULL.
 */
sp_status sp__image_info(const char *path, int *width, int *height,
                         int *channels, char **error);

/*
 * sp__image_windows - the data window (x, y, width, height) and the display
 * window (x, y, width, height) of an image's header (an EXR with overscan:
 * the data window reaches beyond the display window; other images: both
 * the same).  Statuses and messages as sp__image_info; 0s on failure.
 */
sp_status sp__image_windows(const char *path, int data[4], int display[4], char **error);

/*
 * sp__image_read_ids - one integer channel, values as stored (no scaling):
 * the UINT id passes of an EXR written by sp__exr_write (the renderer's
 * "ViewLayer.IndexOB.X", "ViewLayer.IndexClass.X", "ViewLayer.IndexMA.X")
 * or the single channel of a PNG written by
 * sp__png_write_u16.  channel: the channel's full name as OpenImageIO lists
 * it, or NULL for the first channel.
 *
 * On success *ids (owned, free() it) holds width * height values, row-major,
 * top row first, and *width, *height are set.  On failure *ids is NULL and
 * the sizes 0.  Statuses as sp__image_read, and SP_ERROR_NOT_FOUND (no such
 * channel; the message lists the file's channels), SP_ERROR_INVALID_INPUT
 * also for a floating-point or signed channel.
 */
sp_status sp__image_read_ids(const char *path, const char *channel,
                             uint32_t **ids, int *width, int *height,
                             char **error);

/*
 * sp__image_read_named - named channels of a multi-channel file (the EXR
 * passes of sp__exr_write: "ViewLayer.Combined.R", "ViewLayer.IndexOB.X",
 * ...) as stored: half and float channels as their float values, uint
 * channels as (float)value (not normalised; exact below 2^24).  The file's
 * data window (wherever its origin: overscan) must be width x height
 * pixels.  Value of
 * pixel i of channel k: channels[k].data[i * channels[k].stride] (caller's
 * buffers, width * height pixels).
 *
 * attributes: the names of attribute_count string attributes of the header,
 * whose values are returned in values[] (each owned, free(); NULL when the
 * file has no such attribute; all NULL after a failure).
 *
 * Statuses as sp__image_read, and SP_ERROR_NOT_FOUND (no such channel),
 * SP_ERROR_INVALID_INPUT also for another size or a channel of another type.
 * After a failure the buffers may hold part of the values.
 */
typedef struct sp__named_channel {
    const char *name;
    float *data;
    size_t stride;   /* floats between pixels, >= 1 */
} sp__named_channel;

sp_status sp__image_read_named(const char *path, const sp__named_channel *channels,
                               size_t count, int width, int height,
                               const char *const *attributes, size_t attribute_count,
                               char **values, char **error);

/*
 * sp__png_write - write a PNG from linear float pixels (`channels` 1..4:
 * gray, gray+alpha, RGB, RGBA, interleaved, top row first).
 *
 *   bits 8 or 16: each value is clamped to [0,1] (NaN gives 0); when srgb is
 *   not 0 the colour channels (not alpha) are sRGB-encoded; then v is
 *   quantised to round(v * 255) or round(v * 65535).  An sRGB file is tagged
 *   with the PNG sRGB chunk.  Alpha is written straight (unassociated), the
 *   colour values as given (they are not divided by alpha).
 *   For integer maps (instance/class ids) use sp__png_write_u16 instead.
 *
 * Atomic: written to PATH.tmp-PID and renamed onto PATH; after a failure
 * neither PATH (if it did not exist) nor the temporary file remains.  The
 * output is deterministic (no time stamp).  The directory must exist.
 * Statuses: SP_ERROR_INVALID_ARGUMENT (NULL pointers, width/height < 1,
 * channels not 1..4, bits not 8/16), SP_ERROR_OUT_OF_RANGE (more than
 * SP__IMAGE_MAX_PIXELS pixels), SP_ERROR_IO, SP_ERROR_OUT_OF_MEMORY.
 */
sp_status sp__png_write(const char *path, const float *pixels, int width,
                        int height, int channels, int bits, int srgb,
                        char **error);

/*
 * sp__jpeg_write - an 8-bit RGB JPEG (baseline, 4:2:0 as OpenImageIO's
 * libjpeg writes it) at `quality` 1..100, from 3 floats per pixel, each
 * clamped to [0,1], sRGB-encoded when srgb is not 0, then quantised to
 * round(v * 255).  Atomic; statuses as sp__png_write (quality outside
 * 1..100: SP_ERROR_INVALID_ARGUMENT).
 */
sp_status sp__jpeg_write(const char *path, const float *pixels, int width, int height,
                         int srgb, int quality, char **error);

/*
 * sp__png_write_u16 - a 16-bit single-channel PNG of integer ids (instance
 * or class maps): ids[y * width + x] is written as is (no scaling, no colour
 * tag), so sp__image_read_ids gives the ids back exactly (sp__image_read
 * with SP_COLORSPACE_LINEAR gives id / 65535; SRGB would decode them as
 * colour).  Atomic, statuses as sp__png_write.
 */
sp_status sp__png_write_u16(const char *path, const uint16_t *ids, int width,
                            int height, char **error);

/* The sRGB transfer functions of IEC 61966-2-1 (computed in double):
 *   to linear:  v <= 0.04045   ? v / 12.92 : ((v + 0.055) / 1.055)^2.4
 *   to sRGB:    l <= 0.0031308 ? l * 12.92 : 1.055 * l^(1/2.4) - 0.055
 * Defined on all floats; the caller clamps when it needs [0,1]. */
float sp__srgb_to_linear(float v);
float sp__linear_to_srgb(float l);

#ifdef __cplusplus
}
#endif
#endif
