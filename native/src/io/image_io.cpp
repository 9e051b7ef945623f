/*
 * image_io.cpp - see image_io.h.  The library's only C++ file: it wraps
 * OpenImageIO behind the C functions of image_io.h.  Nothing C++ crosses the
 * boundary: every extern "C" function catches all exceptions, and every
 * string handed out is malloc'ed (the C side frees it with free()).
 */
#include "io/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <fcntl.h>
#include <unistd.h>

namespace {

/* --- messages ------------------------------------------------------------ */

/* Store "path: what" in *error (owned by the caller, malloc'ed). */
void set_error(char **error, const char *path, const std::string &what)
{
    if (!error)
        return;
    std::string msg = std::string(path ? path : "(null)") + ": " + what;
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' '))
        msg.pop_back();
    char *s = static_cast<char *>(std::malloc(msg.size() + 1));
    if (s)
        std::memcpy(s, msg.c_str(), msg.size() + 1);
    *error = s;
}

/* OpenImageIO's message, or a fallback when it gave none; always clears
 * OIIO's pending global error too, so nothing is left for a later call. */
std::string oiio_message(const std::string &specific)
{
    std::string global = OIIO::geterror();
    std::string msg = !specific.empty() ? specific : global;
    if (msg.empty())
        msg = "no details from OpenImageIO";
    /* keep one line: OIIO sometimes joins several messages with '\n' */
    for (char &c : msg)
        if (c == '\n')
            c = ' ';
    while (!msg.empty() && msg.back() == ' ')
        msg.pop_back();
    return msg;
}

/* --- sRGB ---------------------------------------------------------------- */

double srgb_to_linear_d(double v)
{
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

double linear_to_srgb_d(double l)
{
    return l <= 0.0031308 ? l * 12.92 : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}

/* Tables from integer code to linear float: code / max, and its sRGB
 * decode.  Built once (thread-safe static initialisation). */
struct decode_table {
    std::vector<float> linear, srgb;
    explicit decode_table(unsigned max)
        : linear(max + 1), srgb(max + 1)
    {
        for (unsigned i = 0; i <= max; i++) {
            double v = static_cast<double>(i) / max;
            linear[i] = static_cast<float>(v);
            srgb[i] = static_cast<float>(srgb_to_linear_d(v));
        }
    }
};

const decode_table &table8()
{
    static const decode_table t(255);
    return t;
}

const decode_table &table16()
{
    static const decode_table t(65535);
    return t;
}

/* --- reading ------------------------------------------------------------- */

/* An uninitialised byte buffer (std::vector would zero it, committing the
 * memory a hostile header asks for before the file is even read). */
struct raw_buffer {
    std::unique_ptr<unsigned char[]> p;
    explicit raw_buffer(size_t n) : p(new (std::nothrow) unsigned char[n ? n : 1]) {}
    explicit operator bool() const { return p != nullptr; }
    unsigned char *data() { return p.get(); }
    unsigned char &operator[](size_t i) { return p[i]; }
};

/* Check that path names a readable regular file; on failure fill the
 * message and return the status. */
sp_status check_input_file(const char *path, char **error)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        set_error(error, path, std::string("cannot open: ") + std::strerror(errno));
        return SP_ERROR_IO;
    }
    if (!S_ISREG(st.st_mode)) {
        set_error(error, path, "cannot open: not a regular file");
        return SP_ERROR_IO;
    }
    if (access(path, R_OK) != 0) {
        set_error(error, path, std::string("cannot open: ") + std::strerror(errno));
        return SP_ERROR_IO;
    }
    return SP_OK;
}

/* Open path with OpenImageIO and check its header.  On success `in` is the
 * open input. */
sp_status open_input(const char *path, std::unique_ptr<OIIO::ImageInput> &in,
                     char **error)
{
    sp_status st = check_input_file(path, error);
    if (st != SP_OK)
        return st;
    OIIO::ImageSpec config;
    /* PNG/TIFF: give alpha as stored; OIIO would premultiply otherwise */
    config.attribute("oiio:UnassociatedAlpha", 1);
    in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        set_error(error, path,
                  "not an image file OpenImageIO can read: " + oiio_message(""));
        return SP_ERROR_INVALID_INPUT;
    }
    in->threads(1);
    /* readers tried and rejected on the way leave a global message */
    (void)OIIO::geterror();
    const OIIO::ImageSpec &spec = in->spec();
    if (spec.deep) {
        set_error(error, path, "deep images are not supported");
        return SP_ERROR_INVALID_INPUT;
    }
    if (spec.width < 1 || spec.height < 1 || spec.depth != 1 || spec.nchannels < 1) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "invalid image size %d x %d x %d with %d channels",
                      spec.width, spec.height, spec.depth, spec.nchannels);
        set_error(error, path, buf);
        return SP_ERROR_INVALID_INPUT;
    }
    if ((size_t)spec.width > SP__IMAGE_MAX_PIXELS / (size_t)spec.height) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "image of %d x %d pixels is larger than the %zu pixels supported",
                      spec.width, spec.height, (size_t)SP__IMAGE_MAX_PIXELS);
        set_error(error, path, buf);
        return SP_ERROR_OUT_OF_RANGE;
    }
    return SP_OK;
}

/* Floating-point data in the file (any channel)? */
bool is_float_file(const OIIO::ImageSpec &spec)
{
    if (spec.format.is_floating_point())
        return true;
    for (const OIIO::TypeDesc &t : spec.channelformats)
        if (t.is_floating_point())
            return true;
    return false;
}

/* Convert `src` (n channels) into `dst` (want channels) per the table of
 * image_io.h. */
void convert_channels(const float *src, int n, float *dst, int want, size_t npix)
{
    for (size_t i = 0; i < npix; i++) {
        const float *s = src + i * (size_t)n;
        float *d = dst + i * (size_t)want;
        float r, g, b, a;
        if (n <= 2) {
            r = g = b = s[0];
            a = n == 2 ? s[1] : 1.0f;
        } else {
            r = s[0];
            g = s[1];
            b = s[2];
            a = n == 4 ? s[3] : 1.0f;
        }
        switch (want) {
        case 1: d[0] = r; break;
        case 2: d[0] = r; d[1] = a; break;
        case 3: d[0] = r; d[1] = g; d[2] = b; break;
        default: d[0] = r; d[1] = g; d[2] = b; d[3] = a; break;
        }
    }
}

sp_status read_image(const char *path, sp_colorspace colorspace, int want,
                     sp__image *out, char **error)
{
    std::unique_ptr<OIIO::ImageInput> in;
    sp_status st = open_input(path, in, error);
    if (st != SP_OK)
        return st;
    const OIIO::ImageSpec spec = in->spec();
    const int n = spec.nchannels < 4 ? spec.nchannels : 4;
    const size_t npix = (size_t)spec.width * (size_t)spec.height;
    const size_t nval = npix * (size_t)n;
    const bool decode_srgb = colorspace == SP_COLORSPACE_SRGB && !is_float_file(spec);
    int alpha = spec.alpha_channel;
    if (alpha < 0 || alpha >= n)
        alpha = (n == 2 || n == 4) ? n - 1 : -1;

    float *pixels = static_cast<float *>(std::malloc(nval * sizeof(float)));
    if (!pixels) {
        set_error(error, path, "out of memory");
        return SP_ERROR_OUT_OF_MEMORY;
    }

    /* 8/16-bit files are read as integers and decoded through tables (exact,
     * deterministic); everything else as float, converted by OIIO (integer
     * formats normalised to [0,1]) and, for sRGB, decoded value by value. */
    OIIO::TypeDesc fmt = OIIO::TypeDesc::FLOAT;
    if (spec.channelformats.empty() &&
        (spec.format == OIIO::TypeDesc::UINT8 || spec.format == OIIO::TypeDesc::UINT16))
        fmt = spec.format;
    bool ok;
    if (fmt == OIIO::TypeDesc::FLOAT) {
        ok = in->read_image(0, 0, 0, n, OIIO::TypeDesc::FLOAT, pixels);
        if (ok && decode_srgb)
            for (size_t i = 0; i < nval; i++)
                if ((int)(i % (size_t)n) != alpha)
                    pixels[i] = static_cast<float>(srgb_to_linear_d(pixels[i]));
    } else {
        raw_buffer raw(nval * fmt.size());
        if (!raw) {
            std::free(pixels);
            set_error(error, path, "out of memory");
            return SP_ERROR_OUT_OF_MEMORY;
        }
        ok = in->read_image(0, 0, 0, n, fmt, raw.data());
        if (ok) {
            const decode_table &t = fmt == OIIO::TypeDesc::UINT8 ? table8() : table16();
            for (size_t i = 0; i < nval; i++) {
                unsigned code;
                if (fmt == OIIO::TypeDesc::UINT8) {
                    code = raw[i];
                } else {
                    uint16_t v;
                    std::memcpy(&v, &raw[i * 2], 2);
                    code = v;
                }
                bool is_alpha = (int)(i % (size_t)n) == alpha;
                pixels[i] = decode_srgb && !is_alpha ? t.srgb[code] : t.linear[code];
            }
        }
    }
    if (!ok) {
        std::string msg = oiio_message(in->geterror());
        std::free(pixels);
        set_error(error, path, "corrupt or truncated image: " + msg);
        return SP_ERROR_INVALID_INPUT;
    }
    if (!in->close()) {
        std::string msg = oiio_message(in->geterror());
        std::free(pixels);
        set_error(error, path, "corrupt or truncated image: " + msg);
        return SP_ERROR_INVALID_INPUT;
    }
    in.reset();

    if (want != 0 && want != n) {
        float *conv = static_cast<float *>(std::malloc(npix * (size_t)want * sizeof(float)));
        if (!conv) {
            std::free(pixels);
            set_error(error, path, "out of memory");
            return SP_ERROR_OUT_OF_MEMORY;
        }
        convert_channels(pixels, n, conv, want, npix);
        std::free(pixels);
        pixels = conv;
    }
    out->width = spec.width;
    out->height = spec.height;
    out->channels = want != 0 ? want : n;
    out->pixels = pixels;
    return SP_OK;
}

sp_status read_ids(const char *path, const char *channel, uint32_t **ids,
                   int *width, int *height, char **error)
{
    std::unique_ptr<OIIO::ImageInput> in;
    sp_status st = open_input(path, in, error);
    if (st != SP_OK)
        return st;
    const OIIO::ImageSpec spec = in->spec();
    int ch = 0;
    if (channel) {
        ch = -1;
        std::string list;
        for (int c = 0; c < spec.nchannels; c++) {
            const std::string name(spec.channel_name(c));
            if (name == channel && ch < 0)
                ch = c;
            list += (c ? ", " : "") + name;
        }
        if (ch < 0) {
            set_error(error, path, std::string("no channel \"") + channel +
                                       "\" (the channels are: " + list + ")");
            return SP_ERROR_NOT_FOUND;
        }
    }
    const OIIO::TypeDesc t = spec.channelformat(ch);
    OIIO::TypeDesc fmt;
    if (t == OIIO::TypeDesc::UINT8 || t == OIIO::TypeDesc::UINT16 ||
        t == OIIO::TypeDesc::UINT32) {
        fmt = t; /* read natively: OIIO rescales between integer types */
    } else {
        set_error(error, path, "channel \"" + std::string(spec.channel_name(ch)) + "\" holds " +
                                   t.c_str() + " values, not unsigned integer ids");
        return SP_ERROR_INVALID_INPUT;
    }
    const size_t npix = (size_t)spec.width * (size_t)spec.height;
    raw_buffer raw(npix * fmt.size());
    if (!raw) {
        set_error(error, path, "out of memory");
        return SP_ERROR_OUT_OF_MEMORY;
    }
    if (!in->read_image(0, 0, ch, ch + 1, fmt, raw.data()) || !in->close()) {
        set_error(error, path, "corrupt or truncated image: " +
                                   oiio_message(in->geterror()));
        return SP_ERROR_INVALID_INPUT;
    }
    uint32_t *out = static_cast<uint32_t *>(std::malloc(npix * sizeof(uint32_t)));
    if (!out) {
        set_error(error, path, "out of memory");
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < npix; i++) {
        if (fmt == OIIO::TypeDesc::UINT8) {
            out[i] = raw[i];
        } else if (fmt == OIIO::TypeDesc::UINT16) {
            uint16_t v;
            std::memcpy(&v, &raw[i * 2], 2);
            out[i] = v;
        } else {
            std::memcpy(&out[i], &raw[i * 4], 4);
        }
    }
    *ids = out;
    *width = spec.width;
    *height = spec.height;
    return SP_OK;
}

/* --- writing ------------------------------------------------------------- */

/* The atomic file write of base/util.c (C linkage; base/internal.h is C). */
extern "C" sp_status sp__write_file_atomic_stage(const char *path, const char *data,
                                                 size_t len, const char **stage);

/* An 8/16-bit image file through OpenImageIO, atomically: format "png", or
 * "jpeg" with quality 1..100 (8 bits, 1 or 3 channels).  The file is encoded
 * in memory and written by sp__write_file_atomic, which checks every write
 * and the close: OpenImageIO's writers do not report a failed write (a full
 * disk left zero-byte PNGs under their final names). */
sp_status write_encoded(const char *path, const char *format, int quality, const void *data,
                        OIIO::TypeDesc fmt, int width, int height, int channels, bool srgb,
                        char **error)
{
    const std::string kind = quality ? "JPEG" : "PNG";
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(format);
    if (!out) {
        set_error(error, path, "cannot write: OpenImageIO has no " + kind + " writer: " +
                                   oiio_message(""));
        return SP_ERROR_IO;
    }
    out->threads(1);
    OIIO::ImageSpec spec(width, height, channels, fmt);
    spec.channelnames.clear();
    static const char *const names[4][4] = {
        {"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
    for (int c = 0; c < channels; c++)
        spec.channelnames.emplace_back(names[channels - 1][c]);
    spec.alpha_channel = (channels == 2 || channels == 4) ? channels - 1 : -1;
    /* write the values as given: OIIO would un-premultiply otherwise */
    spec.attribute("oiio:UnassociatedAlpha", 1);
    if (srgb)
        spec.attribute("oiio:ColorSpace", "sRGB");
    if (quality)
        spec.attribute("Compression", "jpeg:" + std::to_string(quality));

    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    if (!out->supports("ioproxy") || !out->set_ioproxy(&proxy)) {
        set_error(error, path, "cannot write " + kind + ": OpenImageIO's " + kind +
                                   " writer cannot write to memory");
        return SP_ERROR_IO;
    }
    bool ok = out->open(path, spec) && out->write_image(fmt, data);
    std::string msg;
    if (!ok)
        msg = oiio_message(out->geterror());
    if (!out->close() && ok) {
        ok = false;
        msg = oiio_message(out->geterror());
    }
    out.reset();
    if (!ok || bytes.empty()) {
        set_error(error, path, "cannot write " + kind + ": " +
                                   (msg.empty() ? std::string("no data") : msg));
        return SP_ERROR_IO;
    }
    const char *stage = "cannot write";
    sp_status st = sp__write_file_atomic_stage(
        path, reinterpret_cast<const char *>(bytes.data()), bytes.size(), &stage);
    if (st != SP_OK) {
        set_error(error, path, st == SP_ERROR_OUT_OF_MEMORY
                                   ? std::string("out of memory")
                                   : std::string(stage) + ": " + std::strerror(errno));
        return st;
    }
    return SP_OK;
}

sp_status write_png(const char *path, const void *data, OIIO::TypeDesc fmt,
                    int width, int height, int channels, bool srgb, char **error)
{
    return write_encoded(path, "png", 0, data, fmt, width, height, channels, srgb, error);
}

sp_status check_write_args(const char *path, const void *pixels, int width,
                           int height, char **error)
{
    if (!path || !pixels) {
        set_error(error, path, "invalid arguments: NULL path or pixels");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    if (width < 1 || height < 1) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "invalid image size %d x %d", width, height);
        set_error(error, path, buf);
        return SP_ERROR_INVALID_ARGUMENT;
    }
    if ((size_t)width > SP__IMAGE_MAX_PIXELS / (size_t)height) {
        char buf[128];
        std::snprintf(buf, sizeof buf,
                      "image of %d x %d pixels is larger than the %zu pixels supported",
                      width, height, (size_t)SP__IMAGE_MAX_PIXELS);
        set_error(error, path, buf);
        return SP_ERROR_OUT_OF_RANGE;
    }
    return SP_OK;
}

/* Quantise v (clamped to [0,1], NaN to 0) to 0..max with rounding. */
unsigned quantise(float v, unsigned max)
{
    if (!(v > 0.0f))
        return 0;
    if (v >= 1.0f)
        return max;
    return (unsigned)((double)v * max + 0.5);
}

/* The named channels of a file (sp__image_read_named), each into its own
 * strided float destination. */
sp_status read_named(const char *path, const sp__named_channel *channels, size_t count,
                     int width, int height, const char *const *attributes,
                     size_t attribute_count, char **values, char **error)
{
    std::unique_ptr<OIIO::ImageInput> in;
    sp_status st = open_input(path, in, error);
    if (st != SP_OK)
        return st;
    const OIIO::ImageSpec spec = in->spec();
    if (spec.width != width || spec.height != height) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "the image is %d x %d pixels (at %d, %d), not %d x %d",
                      spec.width, spec.height, spec.x, spec.y, width, height);
        set_error(error, path, buf);
        return SP_ERROR_INVALID_INPUT;
    }
    const size_t npix = (size_t)width * (size_t)height;
    raw_buffer raw(npix * 4);
    if (!raw) {
        set_error(error, path, "out of memory");
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t k = 0; k < count; k++) {
        int ch = -1;
        for (int c = 0; c < spec.nchannels && ch < 0; c++)
            if (spec.channel_name(c) == channels[k].name)
                ch = c;
        if (ch < 0) {
            set_error(error, path, std::string("no channel \"") + channels[k].name + "\"");
            return SP_ERROR_NOT_FOUND;
        }
        const OIIO::TypeDesc t = spec.channelformat(ch);
        const bool is_uint = t == OIIO::TypeDesc::UINT32;
        if (!is_uint && t != OIIO::TypeDesc::HALF && t != OIIO::TypeDesc::FLOAT) {
            set_error(error, path, "channel \"" + std::string(channels[k].name) + "\" holds " +
                                       t.c_str() + " values, not half, float or uint");
            return SP_ERROR_INVALID_INPUT;
        }
        /* natively for ids (OIIO would normalise integers to [0,1]) */
        const OIIO::TypeDesc fmt = is_uint ? OIIO::TypeDesc::UINT32 : OIIO::TypeDesc::FLOAT;
        if (!in->read_image(0, 0, ch, ch + 1, fmt, raw.data())) {
            set_error(error, path, "corrupt or truncated image: " + oiio_message(in->geterror()));
            return SP_ERROR_INVALID_INPUT;
        }
        for (size_t i = 0; i < npix; i++) {
            float v;
            if (is_uint) {
                uint32_t u;
                std::memcpy(&u, &raw[i * 4], 4);
                v = (float)u;
            } else {
                std::memcpy(&v, &raw[i * 4], 4);
            }
            channels[k].data[i * channels[k].stride] = v;
        }
    }
    for (size_t a = 0; a < attribute_count; a++) {
        const OIIO::ParamValue *pv = spec.find_attribute(attributes[a], OIIO::TypeDesc::STRING);
        if (pv) {
            std::string v = pv->get_string();
            char *s = static_cast<char *>(std::malloc(v.size() + 1));
            if (!s) {
                set_error(error, path, "out of memory");
                return SP_ERROR_OUT_OF_MEMORY;
            }
            std::memcpy(s, v.c_str(), v.size() + 1);
            values[a] = s;
        }
    }
    in->close();
    (void)in->geterror();
    return SP_OK;
}

} // namespace

/* --- the C API ----------------------------------------------------------- */

extern "C" {

float sp__srgb_to_linear(float v)
{
    return static_cast<float>(srgb_to_linear_d(v));
}

float sp__linear_to_srgb(float l)
{
    return static_cast<float>(linear_to_srgb_d(l));
}

void sp__image_free(sp__image *img)
{
    if (!img)
        return;
    std::free(img->pixels);
    img->pixels = nullptr;
    img->width = img->height = img->channels = 0;
}

sp_status sp__image_read_channels(const char *path, sp_colorspace colorspace,
                                  int channels, sp__image *out, char **error)
{
    if (error)
        *error = nullptr;
    if (out) {
        out->width = out->height = out->channels = 0;
        out->pixels = nullptr;
    }
    if (!path || !out) {
        set_error(error, path, "invalid arguments: NULL path or image");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    if (channels < 0 || channels > 4) {
        set_error(error, path, "invalid arguments: channels must be 0..4, not " +
                                   std::to_string(channels));
        return SP_ERROR_INVALID_ARGUMENT;
    }
    if (colorspace != SP_COLORSPACE_SRGB && colorspace != SP_COLORSPACE_LINEAR) {
        set_error(error, path, "invalid arguments: unknown colour space");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    try {
        return read_image(path, colorspace, channels, out, error);
    } catch (const std::bad_alloc &) {
        OIIO::geterror();
        set_error(error, path, "out of memory");
        return SP_ERROR_OUT_OF_MEMORY;
    } catch (const std::exception &e) {
        OIIO::geterror();
        set_error(error, path, std::string("cannot read: ") + e.what());
        return SP_ERROR_INVALID_INPUT;
    } catch (...) {
        set_error(error, path, "cannot read: unknown error in OpenImageIO");
        return SP_ERROR_INVALID_INPUT;
    }
}

sp_status sp__image_read(const char *path, sp_colorspace colorspace,
                         sp__image *out, char **error)
{
    return sp__image_read_channels(path, colorspace, 0, out, error);
}

sp_status sp__image_read_ids(const char *path, const char *channel,
                             uint32_t **ids, int *width, int *height,
                             char **error)
{
    if (error)
        *error = nullptr;
    if (ids)
        *ids = nullptr;
    if (width)
        *width = 0;
    if (height)
        *height = 0;
    if (!path || !ids || !width || !height) {
        set_error(error, path, "invalid arguments: NULL path or output");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    try {
        return read_ids(path, channel, ids, width, height, error);
    } catch (const std::bad_alloc &) {
        OIIO::geterror();
        set_error(error, path, "out of memory");
        return SP_ERROR_OUT_OF_MEMORY;
    } catch (const std::exception &e) {
        OIIO::geterror();
        set_error(error, path, std::string("cannot read: ") + e.what());
        return SP_ERROR_INVALID_INPUT;
    } catch (...) {
        set_error(error, path, "cannot read: unknown error in OpenImageIO");
        return SP_ERROR_INVALID_INPUT;
    }
}

sp_status sp__image_read_named(const char *path, const sp__named_channel *channels,
                               size_t count, int width, int height,
                               const char *const *attributes, size_t attribute_count,
                               char **values, char **error)
{
    if (error)
        *error = nullptr;
    for (size_t a = 0; values && a < attribute_count; a++)
        values[a] = nullptr;
    if (!path || (count && !channels) || width < 1 || height < 1 ||
        (attribute_count && (!attributes || !values))) {
        set_error(error, path, "invalid arguments");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    for (size_t k = 0; k < count; k++)
        if (!channels[k].name || !channels[k].data || channels[k].stride < 1) {
            set_error(error, path, "invalid arguments: a channel without name or buffer");
            return SP_ERROR_INVALID_ARGUMENT;
        }
    sp_status st;
    try {
        st = read_named(path, channels, count, width, height, attributes, attribute_count,
                        values, error);
    } catch (const std::bad_alloc &) {
        OIIO::geterror();
        set_error(error, path, "out of memory");
        st = SP_ERROR_OUT_OF_MEMORY;
    } catch (const std::exception &e) {
        OIIO::geterror();
        set_error(error, path, std::string("cannot read: ") + e.what());
        st = SP_ERROR_INVALID_INPUT;
    } catch (...) {
        set_error(error, path, "cannot read: unknown error in OpenImageIO");
        st = SP_ERROR_INVALID_INPUT;
    }
    for (size_t a = 0; st != SP_OK && a < attribute_count; a++) {
        std::free(values[a]);
        values[a] = nullptr;
    }
    return st;
}

sp_status sp__image_windows(const char *path, int data[4], int display[4], char **error)
{
    if (error)
        *error = nullptr;
    for (int k = 0; k < 4; k++)
        data[k] = display[k] = 0;
    try {
        std::unique_ptr<OIIO::ImageInput> in;
        sp_status st = open_input(path, in, error);
        if (st != SP_OK)
            return st;
        const OIIO::ImageSpec &spec = in->spec();
        data[0] = spec.x;
        data[1] = spec.y;
        data[2] = spec.width;
        data[3] = spec.height;
        display[0] = spec.full_x;
        display[1] = spec.full_y;
        display[2] = spec.full_width;
        display[3] = spec.full_height;
        in->close();
        (void)in->geterror();
        return SP_OK;
    } catch (const std::bad_alloc &) {
        set_error(error, path, "out of memory");
        return SP_ERROR_OUT_OF_MEMORY;
    } catch (...) {
        set_error(error, path, "cannot read its header");
        return SP_ERROR_INVALID_INPUT;
    }
}

sp_status sp__image_info(const char *path, int *width, int *height,
                         int *channels, char **error)
{
    if (error)
        *error = nullptr;
    if (width)
        *width = 0;
    if (height)
        *height = 0;
    if (channels)
        *channels = 0;
    if (!path) {
        set_error(error, path, "invalid arguments: NULL path");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    try {
        std::unique_ptr<OIIO::ImageInput> in;
        sp_status st = open_input(path, in, error);
        if (st != SP_OK)
            return st;
        const OIIO::ImageSpec &spec = in->spec();
        if (width)
            *width = spec.width;
        if (height)
            *height = spec.height;
        if (channels)
            *channels = spec.nchannels < 4 ? spec.nchannels : 4;
        in->close();
        (void)in->geterror();
        return SP_OK;
    } catch (const std::bad_alloc &) {
        set_error(error, path, "out of memory");
        return SP_ERROR_OUT_OF_MEMORY;
    } catch (const std::exception &e) {
        set_error(error, path, std::string("cannot read: ") + e.what());
        return SP_ERROR_INVALID_INPUT;
    } catch (...) {
        set_error(error, path, "cannot read: unknown error in OpenImageIO");
        return SP_ERROR_INVALID_INPUT;
    }
}

/* Quantise linear floats (sRGB-encoded when srgb, alpha left linear) to 8 or
 * 16 bits and write them as `format` ("png", or "jpeg" at quality). */
static sp_status quantise_and_write(const char *path, const float *pixels, int width,
                                    int height, int channels, int bits, int srgb,
                                    const char *format, int quality, char **error)
{
    const std::string kind = quality ? "JPEG" : "PNG";
    try {
        const size_t nval = (size_t)width * (size_t)height * (size_t)channels;
        const int alpha = (channels == 2 || channels == 4) ? channels - 1 : -1;
        const unsigned max = bits == 8 ? 255u : 65535u;
        std::vector<uint8_t> b8;
        std::vector<uint16_t> b16;
        if (bits == 8)
            b8.resize(nval);
        else
            b16.resize(nval);
        for (size_t i = 0; i < nval; i++) {
            float v = pixels[i];
            if (srgb && (int)(i % (size_t)channels) != alpha && v > 0.0f && v < 1.0f)
                v = static_cast<float>(linear_to_srgb_d(v));
            unsigned q = quantise(v, max);
            if (bits == 8)
                b8[i] = (uint8_t)q;
            else
                b16[i] = (uint16_t)q;
        }
        if (bits == 8)
            return write_encoded(path, format, quality, b8.data(), OIIO::TypeDesc::UINT8, width,
                                 height, channels, srgb != 0, error);
        return write_encoded(path, format, quality, b16.data(), OIIO::TypeDesc::UINT16, width,
                             height, channels, srgb != 0, error);
    } catch (const std::bad_alloc &) {
        set_error(error, path, "out of memory");
        return SP_ERROR_OUT_OF_MEMORY;
    } catch (const std::exception &e) {
        set_error(error, path, "cannot write " + kind + ": " + e.what());
        return SP_ERROR_IO;
    } catch (...) {
        set_error(error, path, "cannot write " + kind + ": unknown error in OpenImageIO");
        return SP_ERROR_IO;
    }
}

sp_status sp__png_write(const char *path, const float *pixels, int width,
                        int height, int channels, int bits, int srgb,
                        char **error)
{
    if (error)
        *error = nullptr;
    sp_status st = check_write_args(path, pixels, width, height, error);
    if (st != SP_OK)
        return st;
    if (channels < 1 || channels > 4 || (bits != 8 && bits != 16)) {
        set_error(error, path, "invalid arguments: " + std::to_string(channels) +
                                   " channels, " + std::to_string(bits) +
                                   " bits (1..4 channels of 8 or 16 bits)");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    return quantise_and_write(path, pixels, width, height, channels, bits, srgb, "png", 0,
                              error);
}

sp_status sp__jpeg_write(const char *path, const float *pixels, int width, int height,
                         int srgb, int quality, char **error)
{
    if (error)
        *error = nullptr;
    sp_status st = check_write_args(path, pixels, width, height, error);
    if (st != SP_OK)
        return st;
    if (quality < 1 || quality > 100) {
        set_error(error, path, "invalid arguments: JPEG quality " + std::to_string(quality) +
                                   " (1..100)");
        return SP_ERROR_INVALID_ARGUMENT;
    }
    return quantise_and_write(path, pixels, width, height, 3, 8, srgb, "jpeg", quality, error);
}

sp_status sp__png_write_u16(const char *path, const uint16_t *ids, int width,
                            int height, char **error)
{
    if (error)
        *error = nullptr;
    sp_status st = check_write_args(path, ids, width, height, error);
    if (st != SP_OK)
        return st;
    try {
        return write_png(path, ids, OIIO::TypeDesc::UINT16, width, height, 1, false,
                         error);
    } catch (const std::bad_alloc &) {
        set_error(error, path, "out of memory");
        return SP_ERROR_OUT_OF_MEMORY;
    } catch (const std::exception &e) {
        set_error(error, path, std::string("cannot write PNG: ") + e.what());
        return SP_ERROR_IO;
    } catch (...) {
        set_error(error, path, "cannot write PNG: unknown error in OpenImageIO");
        return SP_ERROR_IO;
    }
}

} // extern "C"
