/*
 * texture.h - image textures for the renderer: loading and filtered lookup,
 * matching Cycles' Image Texture node (Blender 3.4) with "Linear"
 * interpolation and "Repeat" extension.  Internal (sp__ prefix).
 *
 * Conventions (docs/format-scene.md, "Environment maps and textures:
 * conventions"):
 *
 *   - Texels are stored as sp__image gives them: row-major, TOP row first,
 *     channels interleaved (1..4: gray, gray+alpha, RGB, RGBA).
 *   - Lookup coordinates are Blender's: u to the right, v UP, (0,0) the
 *     bottom-left corner of the image, texel centres at ((i + 0.5) / w,
 *     (j + 0.5) / h) with j counted from the BOTTOM row.  So the texel at
 *     top-first row r has Blender row j = h - 1 - r.
 *   - Bilinear filtering exactly as Cycles' interp_linear: x = u * w - 0.5,
 *     ix = floor(x), tx = x - ix (same for y), the four texels (ix, iy),
 *     (ix + 1, iy), ... wrapped periodically in both axes ("Repeat").
 *   - Output is always 4 channels: gray -> (g, g, g, 1), gray+alpha ->
 *     (g, g, g, a), RGB -> (r, g, b, 1), RGBA as is.  Alpha is interpolated
 *     as stored (straight for PNG), colour is not premultiplied.
 *   - 8/16-bit sRGB images are kept sRGB-encoded (srgb_encoded = 1) and the
 *     colour channels are decoded AFTER interpolation, as Cycles does for
 *     such images ("compress_as_srgb": it filters the encoded bytes, then
 *     converts).  At texel centres the result is the decoded texel; between
 *     texels it is decode(lerp(encoded)), which is what Blender shows.
 *     The decoding interpolates a table of 4097 exact values in [0, 1]
 *     (within 2.5e-8 of the formula); other values use the formula.
 *     Textures built from an sp__image (already linear) have srgb_encoded = 0.
 *   - Non-finite texels are replaced at creation: when any channel of a
 *     texel is NaN or infinite, all its channels become 0 (Cycles' loader
 *     does the same for float images).
 *
 * A texture is read-only after creation: lookups are thread-safe.
 */
#ifndef SP_TEXTURE_H
#define SP_TEXTURE_H

#include <stddef.h>
#include "io/image_io.h"
#include "synthpipe/database.h"
#include "synthpipe/status.h"

typedef struct sp__texture {
    int width, height, channels; /* channels 1..4 */
    float *texels;               /* owned; width * height * channels, top row first */
    size_t bytes;                /* heap bytes held (texels), for cache accounting */
    int srgb_encoded;            /* 1: colour channels hold sRGB-encoded values in
                                    [0,1], decoded after filtering; 0: linear */
} sp__texture;

/*
 * Load an image file as a texture (through sp__image_read).  cs is the
 * reference's colorspace: SP_COLORSPACE_SRGB decodes 8/16-bit colour
 * channels (after filtering, see above); float files (EXR, HDR, float TIFF)
 * are linear whatever cs says.  (image_io.h does not say which files are
 * 8/16-bit: OpenEXR, Radiance and PFM files are recognised by their magic
 * number, and otherwise an image whose every value is a multiple of 1/65535
 * in [0,1] is taken as 8/16-bit and kept encoded; anything else is read
 * again with cs and decoded by the reader, as sp__image_read does.)  On
 * failure *out is zeroed and *error (when
 * error is not NULL) receives an owned message "PATH: what is wrong";
 * statuses as sp__image_read.
 */
sp_status sp__texture_load(const char *path, sp_colorspace cs, sp__texture *out, char **error);

/*
 * A texture from an image in memory (linear values).  On success the
 * texture takes ownership of img->pixels and *img is zeroed; on failure
 * *img is left untouched and *out zeroed.  Statuses:
 * SP_ERROR_INVALID_ARGUMENT (NULL pointers or pixels, width or height < 1,
 * channels not 1..4), SP_ERROR_OUT_OF_RANGE (more than SP__IMAGE_MAX_PIXELS
 * pixels).
 */
sp_status sp__texture_from_image(sp__image *img, sp__texture *out);

/* Free the texels and zero the struct.  NULL and zeroed are allowed. */
void sp__texture_free(sp__texture *t);

/*
 * Bilinear lookup with repeat wrapping (see above).  ref may be NULL (the
 * identity transform); otherwise uv is first transformed as the database's
 * texture reference says, Blender's Mapping node (type Point) with
 * Location = offset, Rotation Z = rotation, Scale = scale:
 *     uv' = R(rotation) * (uv * scale) + offset,
 *     R(a) = [cos a  -sin a; sin a  cos a]  (counter-clockwise, degrees).
 * A NaN coordinate counts as 0.  out receives RGBA, linear.  A NULL or empty
 * texture gives Cycles' "missing image" magenta (1, 0, 1, 1).
 */
void sp__texture_lookup(const sp__texture *t, const sp_texture_ref *ref, const float uv[2],
                        float out[4]);

/*
 * The Image Texture node's lookup at (u, v) (Blender coordinates, as
 * above; no reference transform) with Cycles 3.4's CPU interpolation and
 * extension (kernel/device/cpu/image.h):
 *   SP__TEX_LINEAR   bilinear (as sp__texture_lookup, bit for bit with REPEAT);
 *   SP__TEX_CLOSEST  the texel floor(u w), floor(v h);
 *   SP__TEX_CUBIC    the uniform cubic B-spline over 4 x 4 texels (Cycles'
 *                    "Cubic" and, on the CPU, "Smart"; it smooths: at a
 *                    texel centre it is (t[-1] + 4 t[0] + t[1]) / 6 per axis);
 * and for texels outside the image
 *   SP__TEX_REPEAT   periodic;  SP__TEX_EXTEND  the nearest edge texel;
 *   SP__TEX_CLIP     transparent black (0, 0, 0, 0): texels outside count
 *                    as zero, and Closest gives zero outside [0, 1]^2;
 *   SP__TEX_MIRROR   mirrored every other period (Blender 3.5's Mirror:
 *                    texel i < 0 is texel -1 - i).
 * sRGB-encoded textures are decoded after the filtering, as above.
 */
enum { SP__TEX_LINEAR = 0, SP__TEX_CLOSEST = 1, SP__TEX_CUBIC = 2 };
enum { SP__TEX_REPEAT = 0, SP__TEX_EXTEND = 1, SP__TEX_CLIP = 2, SP__TEX_MIRROR = 3 };
void sp__texture_sample(const sp__texture *t, float u, float v, int interpolation, int extension,
                        float out[4]);

/* The linear RGBA value of texel (x, y), y counted from the TOP row
 * (x, y wrapped periodically), expanded as the lookup does. */
void sp__texture_texel(const sp__texture *t, int x, int y, float out[4]);

#endif
