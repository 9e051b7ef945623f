/* spm.c - the header of the `.spm` mesh file (base/spm.h). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "base/internal.h"
#include "base/spm.h"

static sp_status why_fail(char **why, sp_status status, const char *fmt, ...)
    SP__PRINTF(3, 4);
static sp_status why_fail(char **why, sp_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    *why = sp__vasprintf(fmt, ap);
    va_end(ap);
    return status;
}

static uint32_t get_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

sp_status sp__spm_check_counts(uint32_t v, uint32_t t, uint32_t slot_count, char **why)
{
    *why = NULL;
    if (v > SP__MESH_MAX_VERTICES) {
        *why = sp__asprintf("too many vertices: %" PRIu32 " (at most %u)", v,
                            SP__MESH_MAX_VERTICES);
        return SP_ERROR_OUT_OF_RANGE;
    }
    if (t > SP__MESH_MAX_TRIANGLES) {
        *why = sp__asprintf("too many triangles: %" PRIu32 " (at most %u)", t,
                            SP__MESH_MAX_TRIANGLES);
        return SP_ERROR_OUT_OF_RANGE;
    }
    if (slot_count > SP__MESH_MAX_SLOTS) {
        *why = sp__asprintf("too many material slots: %" PRIu32 " (at most %u)", slot_count,
                            SP__MESH_MAX_SLOTS);
        return SP_ERROR_OUT_OF_RANGE;
    }
    if (t == 0) {
        *why = sp__strdup("the mesh has no triangles");
        return SP_ERROR_INVALID_INPUT;
    }
    if (v == 0) {
        *why = sp__strdup("the mesh has no vertices");
        return SP_ERROR_INVALID_INPUT;
    }
    if (slot_count == 0) {
        *why = sp__strdup("slot_count is 0 (every triangle needs a material slot)");
        return SP_ERROR_INVALID_INPUT;
    }
    return SP_OK;
}


/* Bytes of the file for these counts (64-bit: cannot overflow for 32-bit
 * counts: at most 28 + 2^32 * 48 + 2^32 * 14 + 2). */
uint64_t sp__spm_file_bytes(uint32_t flags, uint64_t v, uint64_t t)
{
    uint64_t per_vertex = 12 + ((flags & SP__MESH_FLAG_NORMALS) ? 12 : 0) +
                          ((flags & SP__MESH_FLAG_UVS) ? 8 : 0) +
                          ((flags & SP__MESH_FLAG_COLORS) ? 16 : 0);
    return SP__MESH_HEADER_BYTES + v * per_vertex + t * 14 + (t & 1) * 2;
}

sp_status sp__spm_read_header(FILE *f, uint32_t model_slot_count, sp__spm_header *h,
                              char **why)
{
    *why = NULL;
    memset(h, 0, sizeof *h);
    sp_status st = SP_OK;
    struct stat sb;
    if (fstat(fileno(f), &sb) != 0) {
        st = why_fail(why, SP_ERROR_IO, "cannot read: %s", strerror(errno));
        goto done;
    }
    if (!S_ISREG(sb.st_mode)) {
        st = why_fail(why, SP_ERROR_IO, "not a regular file");
        goto done;
    }
    uint64_t size = (uint64_t)sb.st_size;

    unsigned char b[SP__MESH_HEADER_BYTES];
    size_t got = fread(b, 1, sizeof b, f);
    if (got < sizeof b && ferror(f)) {
        st = why_fail(why, SP_ERROR_IO, "cannot read: %s", strerror(errno));
        goto done;
    }
    if (memcmp(b, SP__MESH_MAGIC, got < 8 ? got : 8) != 0) {
        st = why_fail(why, SP_ERROR_INVALID_INPUT, 
                      "not a synthpipe mesh (the file does not start with \"SPMESH1\")");
        goto done;
    }
    if (got < sizeof b) {
        st = why_fail(why, SP_ERROR_INVALID_INPUT, 
                      "truncated: expected at least %u bytes (the header), found %zu",
                  SP__MESH_HEADER_BYTES, got);
        goto done;
    }
    uint32_t version = get_u32(b + 8), flags = get_u32(b + 12);
    h->vertex_count = get_u32(b + 16);
    h->triangle_count = get_u32(b + 20);
    h->slot_count = get_u32(b + 24);
    if (version != SP__MESH_VERSION) {
        st = why_fail(why, SP_ERROR_INVALID_INPUT, 
                      "unsupported version %" PRIu32 " (this synthpipe reads version %u)", version,
                  SP__MESH_VERSION);
        goto done;
    }
    if (flags & ~(SP__MESH_FLAG_NORMALS | SP__MESH_FLAG_UVS | SP__MESH_FLAG_COLORS)) {
        st = why_fail(why, SP_ERROR_INVALID_INPUT,
                      "unknown flags 0x%" PRIx32 " (defined: 0x1 normals, 0x2 uvs, 0x4 colours)",
                      flags);
        goto done;
    }
    st = sp__spm_check_counts(h->vertex_count, h->triangle_count, h->slot_count, why);
    if (st != SP_OK)
        goto done;
    if (h->slot_count > model_slot_count) {
        st = why_fail(why, SP_ERROR_INVALID_INPUT, 
                      "the mesh has %" PRIu32 " material slots but the model declares %" PRIu32,
                  h->slot_count, model_slot_count);
        goto done;
    }
    uint64_t expected = sp__spm_file_bytes(flags, h->vertex_count, h->triangle_count);
    if (size < expected) {
        st = why_fail(why, SP_ERROR_INVALID_INPUT, 
                      "truncated: expected %" PRIu64 " bytes, found %" PRIu64, expected, size);
        goto done;
    }
    if (size > expected) {
        st = why_fail(why, SP_ERROR_INVALID_INPUT, 
                      "%" PRIu64 " trailing bytes after the mesh data: expected %" PRIu64
                  " bytes, found %" PRIu64,
                  size - expected, expected, size);
        goto done;
    }
    h->flags = flags;
    h->file_bytes = expected;
done:
    return st;
}
