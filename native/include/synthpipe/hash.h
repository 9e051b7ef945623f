/*
 * synthpipe/hash.h - SHA-256 (FIPS 180-4) of memory and of files, as
 * lower-case hex: the content hashes of the dataset manifest
 * (docs/format-dataset.md), the same digests `sha256sum` prints.
 *
 * Ownership: the caller provides the output buffer of SP_SHA256_HEX_SIZE
 * bytes (64 hex digits and a NUL).  Reentrant; no state is kept.
 */
#ifndef SYNTHPIPE_HASH_H
#define SYNTHPIPE_HASH_H

#include <stddef.h>
#include <stdint.h>

#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SP_SHA256_HEX_SIZE 65

/* The digest of len bytes at data (data may be NULL when len is 0). */
void sp_sha256(const void *data, size_t len, char hex[SP_SHA256_HEX_SIZE]);

/* The digest of the file at path, read in pieces (constant memory).
 * SP_ERROR_IO when it cannot be opened or read (errno says why);
 * *bytes (may be NULL) receives its size. */
sp_status sp_sha256_file(const char *path, char hex[SP_SHA256_HEX_SIZE], uint64_t *bytes);

#ifdef __cplusplus
}
#endif
#endif
