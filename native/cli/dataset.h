/* dataset.h - shared by `synthpipe run` and `synthpipe merge`
 * (dataset_util.c; the layout: docs/format-dataset.md).  Strings returned
 * as char * are owned by the caller (free()). */
#ifndef SP_CLI_DATASET_H
#define SP_CLI_DATASET_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "synthpipe/hash.h"

/* One split in one variant. */
typedef struct ds_group {
    char *folder, *split, *variant;   /* variant NULL: the base */
    uint64_t samples, first_id;
} ds_group;

/* One frame: its id, group and sample index. */
typedef struct ds_frame {
    uint64_t id;
    size_t group;
    uint64_t index;
} ds_frame;

/* What a dataset folder was made from, and the frames it holds. */
typedef struct ds_info {
    char scenario_sha256[SP_SHA256_HEX_SIZE], database_sha256[SP_SHA256_HEX_SIZE];
    char *scenario_name, *scenario_file, *database_name;
    uint64_t database_files;
    uint32_t spp;                       /* 0: the scenes' */
    uint64_t shard_index, shard_count;  /* count 0: not a shard */
    ds_group *groups;
    size_t group_count;
    uint64_t frames_total;
    ds_frame *frames;                   /* this folder's, in id order */
    size_t frame_count;
} ds_info;

char *ds_printf(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
int ds_mkdirs(const char *dir);          /* 0, or -1 with errno */
int ds_exists(const char *path);
/* path written whole through a temporary name: 0, or -1 with errno. */
int ds_write_atomic(const char *path, const char *data, size_t len);
char *ds_read_file(const char *path, size_t *len);   /* NUL-terminated; NULL on failure */
void ds_json_string(FILE *out, const char *s);

/* SHA-256 of the lines "PATH\tSHA256\n" of every file of the folder. */
int ds_database_hash(const char *db_dir, char hex[SP_SHA256_HEX_SIZE], uint64_t *files);

/* Every suffix a frame's files can have (for removing them). */
#define DS_FRAME_SUFFIXES 13
extern const char *ds_frame_suffixes[DS_FRAME_SUFFIXES];
char *ds_stem(const ds_info *info, const ds_frame *frame);

void ds_info_free(ds_info *info);
int ds_info_add_group(ds_info *info, const char *split, const char *variant, uint64_t samples);
/* OUT/.synthpipe/run and OUT/.synthpipe/frames. */
int ds_info_write(const ds_info *info, const char *out_dir);
/* Read them back (frames only when with_frames); -1 when missing or bad. */
int ds_info_read(const char *out_dir, ds_info *info, int with_frames);

/* Take OUT (flock of OUT/.synthpipe/lock): the descriptor, or -1 after a
 * message on stderr. */
int ds_lock(const char *cmd, const char *out_dir);

void ds_remove_frame_files(const char *group_dir, const char *stem);
int ds_remove_temporaries(const char *dir);   /* the number removed */

/* Check the frame's record STEM.sha256 against its files. */
enum { DS_RECORD_OK = 0, DS_RECORD_MISSING = 1, DS_RECORD_BAD = 2 };
int ds_verify_record(const char *group_dir, const char *stem, char **bad_file);

/* GROUP/coco_instances.json from the done frames of the group listed in
 * info; on failure *failed names the file at fault (static storage). */
int ds_write_coco(const ds_info *info, const char *out_dir, size_t group, const char **failed);
/* OUT/dataset.json; the counts of done and failed frames. */
int ds_write_manifest(const ds_info *info, const char *out_dir, uint64_t *done,
                      uint64_t *failed);

#endif
