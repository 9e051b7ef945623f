/*
 * spm.h - the header of the `.spm` mesh file (docs/format-mesh.md), shared by
 * the data side (`synthpipe check` validates every mesh of a database
 * against its file size) and the renderer's loader (render/mesh.c), so both
 * apply one implementation of the header rules.  Not installed.
 */
#ifndef SP_BASE_SPM_H
#define SP_BASE_SPM_H

#include <stdint.h>
#include <stdio.h>
#include "synthpipe/status.h"

#define SP__MESH_MAGIC "SPMESH1\0"
#define SP__MESH_VERSION 1u
#define SP__MESH_HEADER_BYTES 28u

/* Limits of the loader (larger counts give SP_ERROR_OUT_OF_RANGE before
 * anything is allocated). */
#define SP__MESH_MAX_VERTICES 2147483647u   /* 2^31 - 1 */
#define SP__MESH_MAX_TRIANGLES 2147483647u  /* 2^31 - 1 */
#define SP__MESH_MAX_SLOTS 65535u           /* slots are uint16 */

/* Header flags of the file (and meaning of normals/uvs != NULL). */
#define SP__MESH_FLAG_NORMALS 1u
#define SP__MESH_FLAG_UVS 2u
#define SP__MESH_FLAG_COLORS 4u  /* one colour attribute, RGBA per vertex */

typedef struct sp__spm_header {
    uint32_t flags, vertex_count, triangle_count, slot_count;
    uint64_t file_bytes; /* the exact size these counts give */
} sp__spm_header;

/* Bytes of a file with these counts (64-bit: cannot overflow). */
uint64_t sp__spm_file_bytes(uint32_t flags, uint64_t v, uint64_t t);

/* The limits of the counts; *why an owned message on failure (NULL when out
 * of memory). */
sp_status sp__spm_check_counts(uint32_t v, uint32_t t, uint32_t slot_count, char **why);

/* Read the header from the start of the open file f and check it against
 * the file: a regular file, magic, version, flags, counts, slots against the
 * model's (model_slot_count), and the file's size exactly the counts' -
 * all before anything is allocated, in the order of docs/format-mesh.md.
 * On failure *why is an owned message without the path (NULL when out of
 * memory).  f is left after the header. */
sp_status sp__spm_read_header(FILE *f, uint32_t model_slot_count, sp__spm_header *h,
                              char **why);

#endif
