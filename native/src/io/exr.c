/* exr.c - see exr.h.  OpenEXRCore only (no C++). */
#define _POSIX_C_SOURCE 200809L
#include "io/exr.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <openexr.h>

#include "base/internal.h"

/* --- half ---------------------------------------------------------------- */

uint16_t sp__float_to_half(float f)
{
    uint32_t x;
    memcpy(&x, &f, sizeof x);
    uint32_t sign = (x >> 16) & 0x8000u;
    uint32_t a = x & 0x7fffffffu;
    if (a >= 0x7f800000u) {                 /* inf or NaN */
        if (a == 0x7f800000u)
            return (uint16_t)(sign | 0x7c00u);
        /* NaN: keep the top payload bits, force quiet so it stays NaN */
        return (uint16_t)(sign | 0x7e00u | ((a >> 13) & 0x3ffu));
    }
    if (a >= 0x477ff000u)                   /* >= 65520: rounds to inf */
        return (uint16_t)(sign | 0x7c00u);
    if (a < 0x38800000u) {                  /* below 2^-14: subnormal half */
        if (a < 0x33000000u)                /* below 2^-25: rounds to 0 */
            return (uint16_t)sign;
        uint32_t e = a >> 23;               /* 102..112 */
        uint32_t m = (a & 0x7fffffu) | 0x800000u;
        uint32_t shift = 126u - e;          /* 14..24 */
        uint32_t h = m >> shift;
        uint32_t rem = m & ((1u << shift) - 1u);
        uint32_t halfway = 1u << (shift - 1u);
        if (rem > halfway || (rem == halfway && (h & 1u)))
            h++;                            /* may carry into the exponent: fine */
        return (uint16_t)(sign | h);
    }
    uint32_t h = (a >> 13) - (112u << 10);  /* rebias the exponent 127 -> 15 */
    uint32_t rem = a & 0x1fffu;
    if (rem > 0x1000u || (rem == 0x1000u && (h & 1u)))
        h++;
    return (uint16_t)(sign | h);
}

float sp__half_to_float(uint16_t hv)
{
    uint32_t sign = (uint32_t)(hv & 0x8000u) << 16;
    uint32_t e = (hv >> 10) & 0x1fu;
    uint32_t m = hv & 0x3ffu;
    uint32_t x;
    if (e == 0x1fu) {
        x = sign | 0x7f800000u | (m << 13);
    } else if (e != 0) {
        x = sign | ((e + 112u) << 23) | (m << 13);
    } else if (m == 0) {
        x = sign;
    } else {                                /* subnormal: m * 2^-24 */
        float v = (float)m * 0x1p-24f;
        memcpy(&x, &v, sizeof x);
        x |= sign;
    }
    float f;
    memcpy(&f, &x, sizeof f);
    return f;
}

/* --- errors -------------------------------------------------------------- */

/* The first message OpenEXRCore reported for this write. */
typedef struct exr_errors {
    char message[512];
} exr_errors;

/* The errors of the write running on this thread.  OpenEXRCore calls the
 * handler with the context locked, so the handler must not call
 * exr_get_user_data() (which locks it again: a failed write, e.g. on a full
 * disk, deadlocked). */
static _Thread_local exr_errors *current_errors;

static void error_handler(exr_const_context_t ctxt, exr_result_t code,
                          const char *msg)
{
    (void)ctxt;
    exr_errors *errs = current_errors;
    if (!errs || errs->message[0])
        return;
    snprintf(errs->message, sizeof errs->message, "%s",
             msg && msg[0] ? msg : exr_get_default_error_message(code));
}

static void set_error(char **error, const char *path, const char *fmt, ...)
    SP__PRINTF(3, 4);

static void set_error(char **error, const char *path, const char *fmt, ...)
{
    if (!error)
        return;
    va_list ap;
    va_start(ap, fmt);
    char *what = sp__vasprintf(fmt, ap);
    va_end(ap);
    *error = what ? sp__asprintf("%s: %s", path ? path : "(null)", what) : NULL;
    free(what);
}

/* "what OpenEXR said" for a failed call: the handler's message, else the
 * code's default text. */
static const char *exr_message(const exr_errors *errs, exr_result_t rv)
{
    return errs->message[0] ? errs->message : exr_get_default_error_message(rv);
}

/* --- arguments ----------------------------------------------------------- */

static size_t type_size(sp__exr_type t)
{
    return t == SP__EXR_HALF ? 2 : 4;
}

static exr_pixel_type_t type_exr(sp__exr_type t)
{
    switch (t) {
    case SP__EXR_HALF: return EXR_PIXEL_HALF;
    case SP__EXR_FLOAT: return EXR_PIXEL_FLOAT;
    default: return EXR_PIXEL_UINT;
    }
}

/* Sort helper: channel pointers by name. */
static int cmp_channel(const void *a, const void *b)
{
    const sp__exr_channel *const *ca = a;
    const sp__exr_channel *const *cb = b;
    return strcmp((*ca)->name, (*cb)->name);
}

/* The attributes of options (a struct from before they were added has
 * none). */
static const sp__exr_attribute *options_attributes(const sp__exr_options *o, size_t *count)
{
    *count = 0;
    if (!o || o->struct_size < offsetof(sp__exr_options, attribute_count) +
                                   sizeof o->attribute_count)
        return NULL;
    *count = o->attribute_count;
    return o->attributes;
}

/* The data window's origin and the display window's size of the options. */
static void options_windows(const sp__exr_options *o, int width, int height, int *dx, int *dy,
                            int *dw, int *dh)
{
    *dx = *dy = 0;
    *dw = width;
    *dh = height;
    if (!o || o->struct_size < offsetof(sp__exr_options, display_height) +
                                   sizeof o->display_height || o->display_width == 0)
        return;
    *dx = o->data_x;
    *dy = o->data_y;
    *dw = o->display_width;
    *dh = o->display_height;
}

/* Names OpenEXRCore writes itself (exr_initialize_required_attr_simple,
 * exr_add_channel): a caller's attribute may not take them. */
static int reserved_name(const char *name)
{
    static const char *const names[] = {
        "channels", "compression", "dataWindow", "displayWindow", "lineOrder",
        "pixelAspectRatio", "screenWindowCenter", "screenWindowWidth", "type",
        "name", "version", "chunkCount", "tiles"};
    for (size_t i = 0; i < sizeof names / sizeof *names; i++)
        if (strcmp(name, names[i]) == 0)
            return 1;
    return 0;
}

static sp_status check_attributes(const char *path, const sp__exr_options *options,
                                  char **error)
{
    size_t n;
    const sp__exr_attribute *a = options_attributes(options, &n);
    if (n && !a) {
        set_error(error, path, "invalid arguments: %zu attributes but NULL attributes", n);
        return SP_ERROR_INVALID_ARGUMENT;
    }
    for (size_t i = 0; i < n; i++) {
        if (!a[i].name || !a[i].name[0] || strlen(a[i].name) > 255) {
            set_error(error, path,
                      "invalid arguments: attribute %zu: the name must be 1 to 255 bytes", i);
            return SP_ERROR_INVALID_ARGUMENT;
        }
        if (reserved_name(a[i].name)) {
            set_error(error, path,
                      "invalid arguments: attribute \"%s\" is written by the writer itself",
                      a[i].name);
            return SP_ERROR_INVALID_ARGUMENT;
        }
        if (a[i].type != SP__EXR_ATTR_STRING && a[i].type != SP__EXR_ATTR_M44F &&
            a[i].type != SP__EXR_ATTR_CHROMATICITIES) {
            set_error(error, path, "invalid arguments: attribute \"%s\": unknown type %d",
                      a[i].name, (int)a[i].type);
            return SP_ERROR_INVALID_ARGUMENT;
        }
        if (a[i].type == SP__EXR_ATTR_STRING &&
            (!a[i].string || strlen(a[i].string) > (size_t)INT32_MAX - 1)) {
            set_error(error, path,
                      "invalid arguments: attribute \"%s\": NULL or too long string",
                      a[i].name);
            return SP_ERROR_INVALID_ARGUMENT;
        }
        for (size_t k = 0; k < i; k++)
            if (strcmp(a[k].name, a[i].name) == 0) {
                set_error(error, path, "invalid arguments: duplicate attribute \"%s\"",
                          a[i].name);
                return SP_ERROR_INVALID_ARGUMENT;
            }
    }
    return SP_OK;
}

static sp_status check_args(const char *path, int width, int height,
                            const sp__exr_channel *channels, size_t count,
                            const sp__exr_options *options, int *compression,
                            char **error)
{
    sp_status st;
    if (!path || !channels) {
        set_error(error, path, "invalid arguments: NULL path or channels");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    if (width < 1 || height < 1) {
        set_error(error, path, "invalid image size %d x %d", width, height);
        return SP_ERROR_INVALID_ARGUMENT;
    }
    if ((size_t)width > SP__EXR_MAX_PIXELS / (size_t)height) {
        set_error(error, path,
                  "image of %d x %d pixels is larger than the %zu pixels supported",
                  width, height, (size_t)SP__EXR_MAX_PIXELS);
        return SP_ERROR_OUT_OF_RANGE;
    }
    if (count == 0) {
        set_error(error, path, "invalid arguments: no channels");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    if (count > SP__EXR_MAX_CHANNELS) {
        set_error(error, path, "%zu channels, more than the %d supported", count,
                  SP__EXR_MAX_CHANNELS);
        return SP_ERROR_OUT_OF_RANGE;
    }
    *compression = SP__EXR_COMPRESSION_ZIP;
    if (options) {
        if (options->struct_size < offsetof(sp__exr_options, compression) +
                                       sizeof options->compression) {
            set_error(error, path,
                      "invalid arguments: options.struct_size %zu is too small "
                      "(initialise the options with SP__EXR_OPTIONS_DEFAULT)",
                      options->struct_size);
            return SP_ERROR_INVALID_ARGUMENT;
        }
        if (options->compression < SP__EXR_COMPRESSION_NONE ||
            options->compression > SP__EXR_COMPRESSION_PIZ) {
            set_error(error, path,
                      "invalid arguments: unknown compression %d (0 none, 1 zip, 2 piz)",
                      options->compression);
            return SP_ERROR_INVALID_ARGUMENT;
        }
        *compression = options->compression;
        int dx, dy, dw, dh;
        options_windows(options, width, height, &dx, &dy, &dw, &dh);
        if (dx > 0 || dy > 0 || dw < 1 || dh < 1 || (int64_t)dx + width < dw ||
            (int64_t)dy + height < dh) {
            set_error(error, path,
                      "invalid arguments: the display window 0,0 %dx%d is not inside the data "
                      "window %d,%d %dx%d", dw, dh, dx, dy, width, height);
            return SP_ERROR_INVALID_ARGUMENT;
        }
        st = check_attributes(path, options, error);
        if (st != SP_OK)
            return st;
    }
    for (size_t i = 0; i < count; i++) {
        const sp__exr_channel *c = &channels[i];
        if (!c->name || !c->name[0] || strlen(c->name) > 255) {
            set_error(error, path,
                      "invalid arguments: channel %zu: the name must be 1 to 255 bytes",
                      i);
            return SP_ERROR_INVALID_ARGUMENT;
        }
        if (c->type != SP__EXR_HALF && c->type != SP__EXR_FLOAT &&
            c->type != SP__EXR_UINT) {
            set_error(error, path, "invalid arguments: channel \"%s\": unknown type %d",
                      c->name, (int)c->type);
            return SP_ERROR_INVALID_ARGUMENT;
        }
        if (!c->data) {
            set_error(error, path, "invalid arguments: channel \"%s\": NULL data",
                      c->name);
            return SP_ERROR_INVALID_ARGUMENT;
        }
        if (c->pixel_stride < 4 ||
            c->pixel_stride > (SIZE_MAX - 4) / (size_t)width ||
            c->row_stride < (size_t)(width - 1) * c->pixel_stride + 4 ||
            c->row_stride > SIZE_MAX / (size_t)height) {
            set_error(error, path,
                      "invalid arguments: channel \"%s\": pixel stride %zu, row stride "
                      "%zu for %d pixels per row (need pixel stride >= 4 and row "
                      "stride >= (width - 1) * pixel stride + 4)",
                      c->name, c->pixel_stride, c->row_stride, width);
            return SP_ERROR_INVALID_ARGUMENT;
        }
    }
    return SP_OK;
}

/* --- writing ------------------------------------------------------------- */

/* Convert lines [y0, y0 + lines) of channel c into dst (file type, rows of
 * width values, contiguous). */
static void pack_channel(const sp__exr_channel *c, int width, int y0, int lines,
                         unsigned char *dst)
{
    const unsigned char *base = c->data;
    for (int l = 0; l < lines; l++) {
        const unsigned char *row = base + (size_t)(y0 + l) * c->row_stride;
        for (int x = 0; x < width; x++) {
            const unsigned char *src = row + (size_t)x * c->pixel_stride;
            if (c->type == SP__EXR_HALF) {
                float f;
                memcpy(&f, src, sizeof f);
                uint16_t h = sp__float_to_half(f);
                memcpy(dst, &h, sizeof h);
                dst += 2;
            } else {
                memcpy(dst, src, 4);
                dst += 4;
            }
        }
    }
}

/* Write the file at tmp.  Returns the status; on failure the message is in
 * *error. */
/* Add the caller's attributes to the part. */
static exr_result_t add_attributes(exr_context_t ctx, int part,
                                   const sp__exr_attribute *a, size_t n)
{
    exr_result_t rv = EXR_ERR_SUCCESS;
    for (size_t i = 0; i < n && rv == EXR_ERR_SUCCESS; i++) {
        switch (a[i].type) {
        case SP__EXR_ATTR_STRING:
            rv = exr_attr_set_string(ctx, part, a[i].name, a[i].string);
            break;
        case SP__EXR_ATTR_M44F: {
            exr_attr_m44f_t m;
            memcpy(m.m, a[i].values, sizeof m.m);
            rv = exr_attr_set_m44f(ctx, part, a[i].name, &m);
            break;
        }
        default: {
            exr_attr_chromaticities_t c;
            c.red_x = a[i].values[0];
            c.red_y = a[i].values[1];
            c.green_x = a[i].values[2];
            c.green_y = a[i].values[3];
            c.blue_x = a[i].values[4];
            c.blue_y = a[i].values[5];
            c.white_x = a[i].values[6];
            c.white_y = a[i].values[7];
            rv = exr_attr_set_chromaticities(ctx, part, a[i].name, &c);
            break;
        }
        }
    }
    return rv;
}

static sp_status write_exr_with(exr_errors *errs, const char *path, const char *tmp,
                                int width, int height, const int win[4],
                                const sp__exr_channel **sorted, size_t count, int compression,
                                const sp__exr_attribute *attrs, size_t attr_count,
                                char **error)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = error_handler;

    exr_context_t ctx = NULL;
    exr_result_t rv = exr_start_write(&ctx, tmp, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv != EXR_ERR_SUCCESS) {
        /* the temporary file could not be created: say why with errno */
        int e = errno;
        if (rv == EXR_ERR_FILE_ACCESS && e != 0)
            set_error(error, path, "cannot write: %s", strerror(e));
        else
            set_error(error, path, "cannot write: %s", exr_message(errs, rv));
        if (ctx)
            exr_finish(&ctx);
        return rv == EXR_ERR_OUT_OF_MEMORY ? SP_ERROR_OUT_OF_MEMORY : SP_ERROR_IO;
    }

    static const exr_compression_t comp[] = {
        EXR_COMPRESSION_NONE, EXR_COMPRESSION_ZIP, EXR_COMPRESSION_PIZ};
    sp_status st = SP_ERROR_IO;
    const char *stage = "cannot write the header";
    unsigned char *buf = NULL;
    exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
    int enc_init = 0;
    int part = 0;
    int longnames = 0;
    for (size_t i = 0; i < count; i++)
        if (strlen(sorted[i]->name) > 31)
            longnames = 1;
    for (size_t i = 0; i < attr_count; i++)
        if (strlen(attrs[i].name) > 31)
            longnames = 1;

    rv = exr_add_part(ctx, NULL, EXR_STORAGE_SCANLINE, &part);
    if (rv == EXR_ERR_SUCCESS && longnames)
        rv = exr_set_longname_support(ctx, 1);
    if (rv == EXR_ERR_SUCCESS && win[0] == 0 && win[1] == 0 && win[2] == width &&
        win[3] == height) {
        rv = exr_initialize_required_attr_simple(ctx, part, width, height,
                                                 comp[compression]);
    } else if (rv == EXR_ERR_SUCCESS) {
        /* overscan: the data window reaches beyond the display window */
        exr_attr_box2i_t display, data;
        exr_attr_v2f_t centre;
        memset(&display, 0, sizeof display);
        memset(&data, 0, sizeof data);
        memset(&centre, 0, sizeof centre);
        display.max.x = win[2] - 1;
        display.max.y = win[3] - 1;
        data.min.x = win[0];
        data.min.y = win[1];
        data.max.x = win[0] + width - 1;
        data.max.y = win[1] + height - 1;
        rv = exr_initialize_required_attr(ctx, part, &display, &data, 1.0f, &centre, 1.0f,
                                          EXR_LINEORDER_INCREASING_Y, comp[compression]);
    }
    for (size_t i = 0; i < count && rv == EXR_ERR_SUCCESS; i++)
        rv = exr_add_channel(ctx, part, sorted[i]->name, type_exr(sorted[i]->type),
                             EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
    if (rv == EXR_ERR_SUCCESS)
        rv = add_attributes(ctx, part, attrs, attr_count);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_write_header(ctx);

    int lines_per_chunk = 0;
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_scanlines_per_chunk(ctx, part, &lines_per_chunk);
    if (rv == EXR_ERR_SUCCESS && lines_per_chunk < 1)
        rv = EXR_ERR_INVALID_ARGUMENT;

    /* one block of `lines_per_chunk` rows, channel after channel */
    size_t bytes_per_row = 0;
    for (size_t i = 0; i < count; i++)
        bytes_per_row += type_size(sorted[i]->type) * (size_t)width;
    if (rv == EXR_ERR_SUCCESS) {
        stage = "cannot write the pixels";
        buf = malloc(bytes_per_row * (size_t)lines_per_chunk);
        if (!buf) {
            rv = EXR_ERR_OUT_OF_MEMORY;
            st = SP_ERROR_OUT_OF_MEMORY;
        }
    }

    for (int y = 0; y < height && rv == EXR_ERR_SUCCESS; y += lines_per_chunk) {
        exr_chunk_info_t cinfo;
        rv = exr_write_scanline_chunk_info(ctx, part, win[1] + y, &cinfo);
        if (rv != EXR_ERR_SUCCESS)
            break;
        if (!enc_init) {
            rv = exr_encoding_initialize(ctx, part, &cinfo, &enc);
            if (rv == EXR_ERR_SUCCESS)
                enc_init = 1;
        } else {
            rv = exr_encoding_update(ctx, part, &cinfo, &enc);
        }
        if (rv != EXR_ERR_SUCCESS)
            break;
        if (enc.channel_count != (int)count) {
            rv = EXR_ERR_INVALID_ARGUMENT;
            break;
        }
        int lines = cinfo.height;
        if (lines < 1 || lines > lines_per_chunk || cinfo.start_y != win[1] + y) {
            rv = EXR_ERR_INVALID_ARGUMENT;
            break;
        }
        unsigned char *dst = buf;
        for (int ci = 0; ci < enc.channel_count; ci++) {
            exr_coding_channel_info_t *cc = &enc.channels[ci];
            /* the encoder lists the channels in file order: ours, sorted */
            const sp__exr_channel *c = sorted[ci];
            if (!cc->channel_name || strcmp(cc->channel_name, c->name) != 0) {
                rv = EXR_ERR_INVALID_ARGUMENT;
                break;
            }
            size_t es = type_size(c->type);
            pack_channel(c, width, y, lines, dst);
            cc->encode_from_ptr = dst;
            cc->user_pixel_stride = (int32_t)es;
            cc->user_line_stride = (int32_t)(es * (size_t)width);
            cc->user_bytes_per_element = (int16_t)es;
            cc->user_data_type = (uint16_t)type_exr(c->type);
            dst += es * (size_t)width * (size_t)lines;
        }
        if (rv != EXR_ERR_SUCCESS)
            break;
        if (y == 0)
            rv = exr_encoding_choose_default_routines(ctx, part, &enc);
        if (rv == EXR_ERR_SUCCESS)
            rv = exr_encoding_run(ctx, part, &enc);
    }
    if (enc_init) {
        exr_result_t drv = exr_encoding_destroy(ctx, &enc);
        if (rv == EXR_ERR_SUCCESS)
            rv = drv;
    }
    free(buf);

    if (rv == EXR_ERR_SUCCESS) {
        stage = "cannot finish the file";
        rv = exr_finish(&ctx);
        if (rv == EXR_ERR_SUCCESS)
            return SP_OK;
    } else {
        exr_finish(&ctx);
    }
    if (rv == EXR_ERR_OUT_OF_MEMORY)
        st = SP_ERROR_OUT_OF_MEMORY;
    set_error(error, path, "%s: %s", stage, exr_message(errs, rv));
    return st;
}

static sp_status write_exr(const char *path, const char *tmp, int width,
                           int height, const int win[4], const sp__exr_channel **sorted,
                           size_t count, int compression,
                           const sp__exr_attribute *attrs, size_t attr_count,
                           char **error)
{
    exr_errors errs;
    errs.message[0] = '\0';
    current_errors = &errs;
    sp_status st = write_exr_with(&errs, path, tmp, width, height, win, sorted, count,
                                  compression, attrs, attr_count, error);
    current_errors = NULL;
    return st;
}

sp_status sp__exr_write(const char *path, int width, int height,
                        const sp__exr_channel *channels, size_t count,
                        const sp__exr_options *options, char **error)
{
    if (error)
        *error = NULL;
    int compression = SP__EXR_COMPRESSION_ZIP;
    sp_status st = check_args(path, width, height, channels, count, options,
                              &compression, error);
    if (st != SP_OK)
        return st;

    const sp__exr_channel **sorted = malloc(count * sizeof *sorted);
    char *tmp = sp__asprintf("%s.tmp-%ld", path, (long)getpid());
    if (!sorted || !tmp) {
        free(sorted);
        free(tmp);
        set_error(error, path, "out of memory");
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < count; i++)
        sorted[i] = &channels[i];
    qsort(sorted, count, sizeof *sorted, cmp_channel);
    for (size_t i = 1; i < count; i++) {
        if (strcmp(sorted[i - 1]->name, sorted[i]->name) == 0) {
            set_error(error, path, "invalid arguments: duplicate channel \"%s\"",
                      sorted[i]->name);
            free(sorted);
            free(tmp);
            return SP_ERROR_INVALID_ARGUMENT;
        }
    }

    size_t attr_count;
    const sp__exr_attribute *attrs = options_attributes(options, &attr_count);
    errno = 0;
    int win[4];
    options_windows(options, width, height, &win[0], &win[1], &win[2], &win[3]);
    st = write_exr(path, tmp, width, height, win, sorted, count, compression, attrs,
                   attr_count, error);
    if (st == SP_OK && rename(tmp, path) != 0) {
        set_error(error, path, "cannot rename the temporary file onto it: %s",
                  strerror(errno));
        st = SP_ERROR_IO;
    }
    if (st != SP_OK)
        remove(tmp);
    free(sorted);
    free(tmp);
    return st;
}
