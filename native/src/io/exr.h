/*
 * exr.h - writing multi-channel OpenEXR files (libsynthpipe internal).
 *
 * Plain C on top of OpenEXRCore (the C API of OpenEXR 3).  The renderer
 * writes one EXR per frame holding the beauty image and the ground-truth
 * passes as named channels of a single-part scanline file.
 *
 * Channel names are the caller's; the renderer's layout (Blender's
 * multilayer convention "ViewLayer.Combined.R", "ViewLayer.Depth.Z", ...,
 * Cryptomatte layers) is in outputs.c and docs/format-outputs.md.
 *
 * The file holds the channels sorted by name (byte-wise, as EXR requires:
 * "A", "B", "G", "R", "ViewLayer.Albedo.B", ...); the caller's order does
 * not matter.
 * Readers (OpenImageIO) present R, G, B, A first.
 *
 * Source pixels: each channel is read from its own strided buffer, so
 * interleaved (RGBA float buffer: pixel_stride 16) and planar layouts both
 * work without copies by the caller.  Pixel (x, y), y = 0 the top row, is at
 * (const char *)data + y * row_stride + x * pixel_stride; no alignment is
 * required.  HALF and FLOAT channels are read from float values (HALF:
 * rounded to the nearest half, ties to even; beyond +-65504 to +-inf; NaN
 * stays NaN), UINT channels from uint32_t values, written exactly.
 *
 * Ownership: nothing is retained; the caller's buffers and names are only
 * read during the call.
 *
 * Thread safety: sp__exr_write may run in several threads at once on
 * different paths.
 */
#ifndef SP_EXR_H
#define SP_EXR_H

#include <stddef.h>
#include <stdint.h>
#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Largest image written, in pixels (width * height). */
#define SP__EXR_MAX_PIXELS ((size_t)1 << 28)
/* Most channels in one file. */
#define SP__EXR_MAX_CHANNELS 1024

typedef enum sp__exr_type {
    SP__EXR_HALF,   /* 16-bit float in the file; source data: float */
    SP__EXR_FLOAT,  /* 32-bit float in the file; source data: float */
    SP__EXR_UINT    /* 32-bit unsigned in the file; source data: uint32_t */
} sp__exr_type;

typedef struct sp__exr_channel {
    const char *name;     /* full channel name, 1..255 bytes, unique in the
                             file: "R", "ViewLayer.Depth.Z" ... */
    sp__exr_type type;    /* type stored in the file */
    const void *data;     /* pixel (0, 0): float for HALF and FLOAT, uint32_t
                             for UINT */
    size_t pixel_stride;  /* bytes between horizontally adjacent pixels, >= 4 */
    size_t row_stride;    /* bytes between rows (top row first), at least
                             (width - 1) * pixel_stride + 4 */
} sp__exr_channel;

enum {
    SP__EXR_COMPRESSION_NONE = 0,
    SP__EXR_COMPRESSION_ZIP = 1,  /* lossless, 16 scanlines per block (default) */
    SP__EXR_COMPRESSION_PIZ = 2   /* lossless wavelet; smaller for noisy images */
};

/* Header attributes beyond the required ones. */
typedef enum sp__exr_attr_type {
    SP__EXR_ATTR_STRING,          /* `string` */
    SP__EXR_ATTR_M44F,            /* `values[0..15]`: an Imath M44f, row after row
                                     (Imath's row-vector convention: a point p
                                     maps to p * M, the translation in values[12..14]) */
    SP__EXR_ATTR_CHROMATICITIES   /* `values[0..7]`: red x y, green x y, blue x y,
                                     white x y (CIE 1931) */
} sp__exr_attr_type;

typedef struct sp__exr_attribute {
    const char *name;     /* 1..255 bytes, unique, none of the required
                             attributes' names (channels, compression, ...) */
    sp__exr_attr_type type;
    const char *string;   /* SP__EXR_ATTR_STRING: the value, any length
                             below 2^31 bytes */
    float values[16];     /* SP__EXR_ATTR_M44F, SP__EXR_ATTR_CHROMATICITIES */
} sp__exr_attribute;

typedef struct sp__exr_options {
    size_t struct_size;   /* sizeof(sp__exr_options): lets fields be added; a
                             smaller (older) struct is accepted, its missing
                             fields taking their defaults */
    int compression;      /* SP__EXR_COMPRESSION_* */
    /* since the attributes were added: */
    const sp__exr_attribute *attributes; /* count entries, read during the
                                            call only; NULL when count is 0 */
    size_t attribute_count;
    /* since overscan (docs/post.md#overscan): the data window's top-left
     * pixel (data_x, data_y) and the display window (0, 0) ..
     * (display_width - 1, display_height - 1), which must lie inside the
     * data window; display_width 0: the display window is the data window
     * (and data_x, data_y must be 0). */
    int data_x, data_y;
    int display_width, display_height;
} sp__exr_options;

#define SP__EXR_OPTIONS_DEFAULT                                                               \
    { sizeof(sp__exr_options), SP__EXR_COMPRESSION_ZIP, NULL, 0, 0, 0, 0, 0 }

/*
 * sp__exr_write - write one single-part scanline EXR of width x height
 * pixels (the data window; display window = data window =
 * (0,0)-(width-1,height-1) unless the options set a display window and a
 * data window origin; pixel aspect 1, increasing line order) holding
 * `count` channels.  The channels' pixel (0, 0) is the data window's
 * top-left pixel.  options may be
 * NULL (SP__EXR_OPTIONS_DEFAULT); its attributes are added to the header
 * (long-name support is switched on when a channel or attribute name is
 * longer than 31 bytes).  The output is deterministic: the same
 * inputs give the same bytes (no time stamp or host name is written).
 *
 * Atomic: written to PATH.tmp-PID, renamed onto PATH; after a failure
 * neither PATH (when it did not exist before) nor the temporary file
 * remains.  The directory must exist.
 *
 * When `error` is not NULL, *error receives on failure an owned message
 * (free() it; NULL when out of memory) "PATH: what is wrong", and NULL on
 * success.  Statuses: SP_ERROR_INVALID_ARGUMENT (NULL pointers, bad size,
 * type, stride, compression or options, empty, too long or duplicate
 * channel names, bad attributes), SP_ERROR_OUT_OF_RANGE (more than SP__EXR_MAX_PIXELS
 * pixels or SP__EXR_MAX_CHANNELS channels), SP_ERROR_IO (cannot create,
 * write or rename), SP_ERROR_OUT_OF_MEMORY.
 */
sp_status sp__exr_write(const char *path, int width, int height,
                        const sp__exr_channel *channels, size_t count,
                        const sp__exr_options *options, char **error);

/* float -> IEEE 754 binary16 bits, round to nearest even (what HALF channels
 * store).  Exposed for tests and for callers that want to predict values. */
uint16_t sp__float_to_half(float f);
/* binary16 bits -> float (exact). */
float sp__half_to_float(uint16_t h);

#ifdef __cplusplus
}
#endif
#endif
