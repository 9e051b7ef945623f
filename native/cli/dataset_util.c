/*
 * dataset_util.c - the pieces `synthpipe run` and `synthpipe merge` share:
 * files, hashes, the bookkeeping of OUT/.synthpipe/ and the writers of
 * dataset.json and the group COCO files (docs/format-dataset.md).
 */
#define _DEFAULT_SOURCE /* flock, dirent d_type */
#define _POSIX_C_SOURCE 200809L
#include "dataset.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "synthpipe/hash.h"
#include "synthpipe/render.h"
#include "synthpipe/version.h"

/* --- small things ------------------------------------------------------- */

char *ds_printf(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n < 0)
        return NULL;
    char *s = malloc((size_t)n + 1);
    if (!s)
        return NULL;
    va_start(ap, fmt);
    vsnprintf(s, (size_t)n + 1, fmt, ap);
    va_end(ap);
    return s;
}

int ds_mkdirs(const char *dir)
{
    char *p = strdup(dir);
    if (!p) {
        errno = ENOMEM;
        return -1;
    }
    for (char *c = p + 1;; c++) {
        if (*c == '/' || *c == '\0') {
            char keep = *c;
            *c = '\0';
            struct stat st;
            if (mkdir(p, 0777) != 0 && !(errno == EEXIST && stat(p, &st) == 0 &&
                                         S_ISDIR(st.st_mode))) {
                free(p);
                return -1;
            }
            *c = keep;
            if (!keep)
                break;
        }
    }
    free(p);
    return 0;
}

int ds_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

int ds_write_atomic(const char *path, const char *data, size_t len)
{
    char *tmp = ds_printf("%s.tmp-%ld", path, (long)getpid());
    if (!tmp) {
        errno = ENOMEM;
        return -1;
    }
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    int ok = fd >= 0, e = ok ? 0 : errno;
    size_t done = 0;
    while (ok && done < len) {
        ssize_t w = write(fd, data + done, len - done);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            e = w == 0 ? ENOSPC : errno;
            ok = 0;
        } else {
            done += (size_t)w;
        }
    }
    /* on disk before the rename: a record or the bookkeeping survives a
     * power loss whole or not at all (the library's outputs are not synced;
     * their hashes in the record catch what a power loss did to them) */
    if (ok && fsync(fd) != 0) {
        e = errno;
        ok = 0;
    }
    if (fd >= 0 && close(fd) != 0 && ok) {
        e = errno;
        ok = 0;
    }
    if (ok && rename(tmp, path) != 0) {
        e = errno;
        ok = 0;
    }
    if (!ok && fd >= 0)
        unlink(tmp);
    free(tmp);
    errno = e;
    return ok ? 0 : -1;
}

char *ds_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    while (buf) {
        if (n + 1 >= cap) {
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
        size_t r = fread(buf + n, 1, cap - n - 1, f);
        n += r;
        if (r == 0)
            break;
    }
    int bad = ferror(f);
    fclose(f);
    if (!buf || bad) {
        free(buf);
        return NULL;
    }
    buf[n] = '\0';
    if (len)
        *len = n;
    return buf;
}

void ds_json_string(FILE *out, const char *s)
{
    fputc('"', out);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\')
            fprintf(out, "\\%c", *p);
        else if (*p == '\n')
            fputs("\\n", out);
        else if (*p == '\t')
            fputs("\\t", out);
        else if (*p < 0x20)
            fprintf(out, "\\u%04x", *p);
        else
            fputc(*p, out);
    }
    fputc('"', out);
}

/* --- the database's hash ------------------------------------------------ */

typedef struct name_list {
    char **items;
    size_t count, cap;
} name_list;

static int names_push(name_list *l, char *s)
{
    if (!s)
        return -1;
    if (l->count == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 64;
        char **items = realloc(l->items, cap * sizeof *items);
        if (!items) {
            free(s);
            return -1;
        }
        l->items = items;
        l->cap = cap;
    }
    l->items[l->count++] = s;
    return 0;
}

static void names_free(name_list *l)
{
    for (size_t i = 0; i < l->count; i++)
        free(l->items[i]);
    free(l->items);
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Every regular file below root/rel (rel "" for root), paths relative to
 * root; hidden entries and temporary files left out. */
static int walk(const char *root, const char *rel, name_list *out)
{
    char *dir = rel[0] ? ds_printf("%s/%s", root, rel) : strdup(root);
    DIR *d = dir ? opendir(dir) : NULL;
    if (!d) {
        free(dir);
        return -1;
    }
    int rc = 0;
    for (struct dirent *e; rc == 0 && (e = readdir(d));) {
        if (e->d_name[0] == '.' || strstr(e->d_name, ".tmp-"))
            continue;
        char *r = rel[0] ? ds_printf("%s/%s", rel, e->d_name) : strdup(e->d_name);
        char *full = r ? ds_printf("%s/%s", root, r) : NULL;
        struct stat st;
        if (!full || stat(full, &st) != 0)
            rc = -1;
        else if (S_ISDIR(st.st_mode))
            rc = walk(root, r, out);
        else if (S_ISREG(st.st_mode)) {
            rc = names_push(out, r);
            r = NULL;
        }
        free(full);
        free(r);
    }
    closedir(d);
    free(dir);
    return rc;
}

int ds_database_hash(const char *db_dir, char hex[SP_SHA256_HEX_SIZE], uint64_t *files)
{
    name_list l = {0};
    if (walk(db_dir, "", &l) != 0) {
        names_free(&l);
        return -1;
    }
    qsort(l.items, l.count, sizeof *l.items, cmp_str);
    size_t cap = 1, len = 0;
    for (size_t i = 0; i < l.count; i++)
        cap += strlen(l.items[i]) + SP_SHA256_HEX_SIZE + 2;
    char *buf = malloc(cap);
    int rc = buf ? 0 : -1;
    for (size_t i = 0; rc == 0 && i < l.count; i++) {
        char *full = ds_printf("%s/%s", db_dir, l.items[i]);
        char h[SP_SHA256_HEX_SIZE];
        if (!full || sp_sha256_file(full, h, NULL) != SP_OK)
            rc = -1;
        else
            len += (size_t)snprintf(buf + len, cap - len, "%s\t%s\n", l.items[i], h);
        free(full);
    }
    if (rc == 0) {
        sp_sha256(buf, len, hex);
        *files = l.count;
    }
    free(buf);
    names_free(&l);
    return rc;
}

/* --- the run's bookkeeping ---------------------------------------------- */

const char *ds_frame_suffixes[DS_FRAME_SUFFIXES] = {
    ".xml",  ".exr",   "_post.exr", ".png",   ".jpg",   "_instance.png",
    "_class.png", ".json", "_coco.json", ".sha256", ".error",
    "_composite.exr", "_kitti.txt"};   /* a composite's (docs/format-outputs.md) */

char *ds_stem(const ds_info *info, const ds_frame *f)
{
    return ds_printf("%s+%08llu", info->groups[f->group].folder, (unsigned long long)f->index);
}

void ds_info_free(ds_info *info)
{
    for (size_t i = 0; i < info->group_count; i++) {
        free(info->groups[i].folder);
        free(info->groups[i].split);
        free(info->groups[i].variant);
    }
    free(info->groups);
    free(info->frames);
    free(info->scenario_name);
    free(info->scenario_file);
    free(info->database_name);
    memset(info, 0, sizeof *info);
}

int ds_info_add_group(ds_info *info, const char *split, const char *variant, uint64_t samples)
{
    ds_group *g = realloc(info->groups, (info->group_count + 1) * sizeof *g);
    if (!g)
        return -1;
    info->groups = g;
    g += info->group_count;
    memset(g, 0, sizeof *g);
    g->split = strdup(split);
    g->variant = variant ? strdup(variant) : NULL;
    g->folder = variant ? ds_printf("%s+%s", split, variant) : strdup(split);
    g->samples = samples;
    g->first_id = info->frames_total + 1;
    info->group_count++;
    info->frames_total += samples;
    return g->split && g->folder && (!variant || g->variant) ? 0 : -1;
}

int ds_info_write(const ds_info *info, const char *out_dir)
{
    char *path = ds_printf("%s/.synthpipe/run", out_dir);
    char *frames_path = ds_printf("%s/.synthpipe/frames", out_dir);
    FILE *m = NULL;
    char *buf = NULL;
    size_t len = 0;
    int rc = -1;
    if (!path || !frames_path || !(m = open_memstream(&buf, &len)))
        goto done;
    fprintf(m, "format 1\nscenario-sha256 %s\ndatabase-sha256 %s\nspp %u\nframes %llu\n",
            info->scenario_sha256, info->database_sha256, info->spp,
            (unsigned long long)info->frames_total);
    if (info->shard_count)
        fprintf(m, "shard %llu %llu\n", (unsigned long long)info->shard_index,
                (unsigned long long)info->shard_count);
    else
        fputs("shard none\n", m);
    fprintf(m, "database-files %llu\n", (unsigned long long)info->database_files);
    fprintf(m, "scenario-name %s\nscenario-file %s\ndatabase-name %s\n", info->scenario_name,
            info->scenario_file, info->database_name);
    for (size_t i = 0; i < info->group_count; i++) {
        const ds_group *g = &info->groups[i];
        fprintf(m, "group %s %s %s %llu %llu\n", g->folder, g->split,
                g->variant ? g->variant : "-", (unsigned long long)g->samples,
                (unsigned long long)g->first_id);
    }
    if (fclose(m) != 0) {
        m = NULL;
        goto done;
    }
    m = NULL;
    if (ds_write_atomic(path, buf, len) != 0)
        goto done;
    free(buf);
    buf = NULL;
    if (!(m = open_memstream(&buf, &len)))
        goto done;
    for (size_t i = 0; i < info->frame_count; i++) {
        const ds_frame *f = &info->frames[i];
        fprintf(m, "%llu %zu %llu\n", (unsigned long long)f->id, f->group,
                (unsigned long long)f->index);
    }
    if (fclose(m) != 0) {
        m = NULL;
        goto done;
    }
    m = NULL;
    rc = ds_write_atomic(frames_path, buf, len);
done:
    if (m)
        fclose(m);
    free(buf);
    free(path);
    free(frames_path);
    return rc;
}

/* The value of "key value..." in text (the rest of its line), owned; NULL
 * when absent. */
static char *value_of(const char *text, const char *key)
{
    size_t kl = strlen(key);
    for (const char *p = text; p && *p; p = strchr(p, '\n'), p = p ? p + 1 : NULL) {
        if (!strncmp(p, key, kl) && p[kl] == ' ') {
            const char *v = p + kl + 1, *e = strchr(v, '\n');
            size_t n = e ? (size_t)(e - v) : strlen(v);
            char *r = malloc(n + 1);
            if (r) {
                memcpy(r, v, n);
                r[n] = '\0';
            }
            return r;
        }
    }
    return NULL;
}

int ds_info_read(const char *out_dir, ds_info *info, int with_frames)
{
    memset(info, 0, sizeof *info);
    char *path = ds_printf("%s/.synthpipe/run", out_dir);
    char *text = path ? ds_read_file(path, NULL) : NULL;
    free(path);
    if (!text)
        return -1;
    int rc = -1;
    char *fmt = value_of(text, "format"), *ssha = value_of(text, "scenario-sha256"),
         *dsha = value_of(text, "database-sha256"), *spp = value_of(text, "spp"),
         *frames = value_of(text, "frames"), *shard = value_of(text, "shard"),
         *dfiles = value_of(text, "database-files");
    info->scenario_name = value_of(text, "scenario-name");
    info->scenario_file = value_of(text, "scenario-file");
    info->database_name = value_of(text, "database-name");
    if (!fmt || strcmp(fmt, "1") || !ssha || strlen(ssha) != 64 || !dsha || strlen(dsha) != 64 ||
        !spp || !frames || !shard || !dfiles || !info->scenario_name || !info->scenario_file ||
        !info->database_name)
        goto done;
    memcpy(info->scenario_sha256, ssha, 65);
    memcpy(info->database_sha256, dsha, 65);
    info->spp = (uint32_t)strtoul(spp, NULL, 10);
    info->database_files = strtoull(dfiles, NULL, 10);
    uint64_t total = strtoull(frames, NULL, 10);
    unsigned long long si = 0, sn = 0;
    if (strcmp(shard, "none") && (sscanf(shard, "%llu %llu", &si, &sn) != 2 || sn == 0))
        goto done;
    info->shard_index = si;
    info->shard_count = sn;
    for (const char *p = text; p && *p; p = strchr(p, '\n'), p = p ? p + 1 : NULL) {
        if (strncmp(p, "group ", 6))
            continue;
        char folder[256], split[256], variant[256];
        unsigned long long samples, first;
        if (sscanf(p + 6, "%255s %255s %255s %llu %llu", folder, split, variant, &samples,
                   &first) != 5)
            goto done;
        if (ds_info_add_group(info, split, strcmp(variant, "-") ? variant : NULL, samples) != 0 ||
            info->groups[info->group_count - 1].first_id != first ||
            strcmp(info->groups[info->group_count - 1].folder, folder))
            goto done;
    }
    if (info->frames_total != total)
        goto done;
    rc = 0;
    if (with_frames) {
        char *fp = ds_printf("%s/.synthpipe/frames", out_dir);
        size_t len = 0;
        char *ft = fp ? ds_read_file(fp, &len) : NULL;
        free(fp);
        rc = -1;
        if (ft) {
            size_t lines = 0;
            for (size_t i = 0; i < len; i++)
                lines += ft[i] == '\n';
            info->frames = calloc(lines ? lines : 1, sizeof *info->frames);
            rc = info->frames ? 0 : -1;
            char *p = ft;
            for (size_t i = 0; rc == 0 && i < lines; i++) {
                unsigned long long id, index;
                size_t group;
                if (sscanf(p, "%llu %zu %llu", &id, &group, &index) != 3 ||
                    group >= info->group_count)
                    rc = -1;
                else
                    info->frames[info->frame_count++] = (ds_frame){id, group, index};
                p = strchr(p, '\n') + 1;
            }
            free(ft);
        }
    }
done:
    free(fmt);
    free(ssha);
    free(dsha);
    free(spp);
    free(frames);
    free(shard);
    free(dfiles);
    free(text);
    return rc;
}

/* --- locks -------------------------------------------------------------- */

int ds_lock(const char *cmd, const char *out_dir)
{
    char *dir = ds_printf("%s/.synthpipe", out_dir);
    if (!dir || ds_mkdirs(dir) != 0) {
        fprintf(stderr, "synthpipe %s: %s: cannot create the folder: %s\n", cmd, out_dir,
                strerror(errno));
        free(dir);
        return -1;
    }
    char *path = ds_printf("%s/lock", dir);
    free(dir);
    int fd = cli_lock_file(cmd, out_dir, path, "run");
    free(path);
    return fd;
}

/* --- frames on disk ----------------------------------------------------- */

void ds_remove_frame_files(const char *group_dir, const char *stem)
{
    for (int k = 0; k < DS_FRAME_SUFFIXES; k++) {
        char *p = ds_printf("%s/%s%s", group_dir, stem, ds_frame_suffixes[k]);
        if (p)
            unlink(p);
        free(p);
    }
}

int ds_remove_temporaries(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int n = 0;
    for (struct dirent *e; (e = readdir(d));) {
        if (!strstr(e->d_name, ".tmp-"))
            continue;
        char *p = ds_printf("%s/%s", dir, e->d_name);
        if (p && unlink(p) == 0)
            n++;
        free(p);
    }
    closedir(d);
    return n;
}

int ds_verify_record(const char *group_dir, const char *stem, char **bad_file)
{
    *bad_file = NULL;
    char *rec = ds_printf("%s/%s.sha256", group_dir, stem);
    size_t len = 0;
    char *text = rec ? ds_read_file(rec, &len) : NULL;
    if (!text) {
        *bad_file = rec;
        return DS_RECORD_MISSING;
    }
    int rc = DS_RECORD_OK, lines = 0;
    size_t sl = strlen(stem);
    for (char *p = text; rc == DS_RECORD_OK && *p;) {
        char *nl = strchr(p, '\n');
        if (!nl) {
            rc = DS_RECORD_BAD;
            break;
        }
        *nl = '\0';
        /* HASH, two spaces, NAME = STEM + a known suffix */
        char *name = p + 66;
        if (strlen(p) < 67 || p[64] != ' ' || p[65] != ' ' || strncmp(name, stem, sl) ||
            strchr(name, '/')) {
            rc = DS_RECORD_BAD;
            break;
        }
        char *path = ds_printf("%s/%s", group_dir, name);
        char h[SP_SHA256_HEX_SIZE];
        if (!path || sp_sha256_file(path, h, NULL) != SP_OK || memcmp(h, p, 64)) {
            rc = DS_RECORD_BAD;
            *bad_file = path;
            path = NULL;
        }
        free(path);
        lines++;
        p = nl + 1;
    }
    if (rc == DS_RECORD_OK && lines < 3)
        rc = DS_RECORD_BAD;
    if (rc == DS_RECORD_BAD && !*bad_file) {
        *bad_file = rec;
        rec = NULL;
    }
    free(rec);
    free(text);
    return rc;
}

/* The role of a file of the frame stem by its suffix. */
static const char *role_of(const char *suffix)
{
    static const char *const map[][2] = {
        {".xml", "scene"},       {".exr", "exr"},          {"_post.exr", "labels_exr"},
        {".png", "image"},       {".jpg", "image"},        {"_instance.png", "instance"},
        {"_class.png", "class"}, {".json", "meta"},        {"_coco.json", "coco"},
        {"_composite.exr", "composite_exr"},               {"_kitti.txt", "kitti"}};
    for (size_t i = 0; i < sizeof map / sizeof *map; i++)
        if (!strcmp(suffix, map[i][0]))
            return map[i][1];
    return NULL;
}

/* --- dataset.json and the COCO files ------------------------------------ */

int ds_write_coco(const ds_info *info, const char *out_dir, size_t group, const char **failed)
{
    const ds_group *g = &info->groups[group];
    char **paths = calloc(info->frame_count ? info->frame_count : 1, sizeof *paths);
    size_t n = 0;
    int rc = paths ? 0 : -1;
    for (size_t i = 0; rc == 0 && i < info->frame_count; i++) {
        const ds_frame *f = &info->frames[i];
        if (f->group != group)
            continue;
        char *stem = ds_stem(info, f);
        char *rec = stem ? ds_printf("%s/%s/%s.sha256", out_dir, g->folder, stem) : NULL;
        if (!rec)
            rc = -1;
        else if (ds_exists(rec) && !(paths[n++] = ds_printf("%s/%s/%s_coco.json", out_dir,
                                                            g->folder, stem)))
            rc = -1;
        free(rec);
        free(stem);
    }
    char *path = ds_printf("%s/%s/coco_instances.json", out_dir, g->folder);
    char *dir = ds_printf("%s/%s", out_dir, g->folder);
    if (rc == 0 && (!path || !dir || ds_mkdirs(dir) != 0))
        rc = -1;
    static char failed_copy[4096];
    const char *bad = NULL;
    if (rc == 0 && sp_coco_join((const char *const *)paths, n, path, &bad) != SP_OK) {
        rc = -1;
        snprintf(failed_copy, sizeof failed_copy, "%s", bad ? bad : path);
        *failed = failed_copy;
    }
    for (size_t i = 0; paths && i < n; i++)
        free(paths[i]);
    free(paths);
    free(path);
    free(dir);
    return rc;
}

int ds_write_manifest(const ds_info *info, const char *out_dir, uint64_t *done_out,
                      uint64_t *failed_out)
{
    /* counts first: one pass over the records */
    uint64_t done = 0, failed = 0;
    uint64_t *gdone = calloc(info->group_count + 1, sizeof *gdone);
    uint64_t *gfailed = calloc(info->group_count + 1, sizeof *gfailed);
    char *path = ds_printf("%s/dataset.json", out_dir);
    char *tmp = ds_printf("%s/dataset.json.tmp-%ld", out_dir, (long)getpid());
    FILE *out = NULL;
    int rc = -1;
    if (!gdone || !gfailed || !path || !tmp)
        goto done;
    for (size_t i = 0; i < info->frame_count; i++) {
        const ds_frame *f = &info->frames[i];
        char *stem = ds_stem(info, f);
        char *rec = stem ? ds_printf("%s/%s/%s.sha256", out_dir, info->groups[f->group].folder,
                                     stem) : NULL;
        if (!rec) {
            free(stem);
            goto done;
        }
        if (ds_exists(rec)) {
            done++;
            gdone[f->group]++;
        } else {
            failed++;
            gfailed[f->group]++;
        }
        free(rec);
        free(stem);
    }
    if (!(out = fopen(tmp, "wb")))
        goto done;
    fprintf(out, "{\n  \"format\": 1,\n  \"generator\": ");
    char gen[64];
    snprintf(gen, sizeof gen, "synthpipe %s", sp_version_string());
    ds_json_string(out, gen);
    fputs(",\n  \"scenario\": {\"name\": ", out);
    ds_json_string(out, info->scenario_name);
    fputs(", \"file\": ", out);
    ds_json_string(out, info->scenario_file);
    fprintf(out, ", \"sha256\": \"%s\"},\n  \"database\": {\"name\": ", info->scenario_sha256);
    ds_json_string(out, info->database_name);
    fprintf(out, ", \"files\": %llu, \"sha256\": \"%s\"},\n",
            (unsigned long long)info->database_files, info->database_sha256);
    if (info->spp)
        fprintf(out, "  \"spp\": %u,\n", info->spp);
    else
        fputs("  \"spp\": null,\n", out);
    if (info->shard_count)
        fprintf(out, "  \"shard\": {\"index\": %llu, \"count\": %llu, \"first_id\": %llu, "
                     "\"last_id\": %llu},\n",
                (unsigned long long)info->shard_index, (unsigned long long)info->shard_count,
                (unsigned long long)(info->frame_count ? info->frames[0].id : 0),
                (unsigned long long)(info->frame_count ? info->frames[info->frame_count - 1].id
                                                       : 0));
    fprintf(out, "  \"frames_total\": %llu,\n  \"frames_done\": %llu,\n  \"frames_failed\": %llu,\n"
                 "  \"groups\": [",
            (unsigned long long)info->frames_total, (unsigned long long)done,
            (unsigned long long)failed);
    for (size_t i = 0; i < info->group_count; i++) {
        const ds_group *g = &info->groups[i];
        fputs(i ? ",\n    {\"split\": " : "\n    {\"split\": ", out);
        ds_json_string(out, g->split);
        fputs(", \"variant\": ", out);
        if (g->variant)
            ds_json_string(out, g->variant);
        else
            fputs("null", out);
        fputs(", \"folder\": ", out);
        ds_json_string(out, g->folder);
        fprintf(out, ", \"samples\": %llu, \"first_id\": %llu, \"frames_done\": %llu, "
                     "\"frames_failed\": %llu, \"coco\": ",
                (unsigned long long)g->samples, (unsigned long long)g->first_id,
                (unsigned long long)gdone[i], (unsigned long long)gfailed[i]);
        char *coco = ds_printf("%s/coco_instances.json", g->folder);
        if (!coco)
            goto done;
        ds_json_string(out, coco);
        free(coco);
        fputs("}", out);
    }
    fputs("\n  ],\n  \"frames\": [", out);
    for (size_t i = 0; i < info->frame_count; i++) {
        const ds_frame *f = &info->frames[i];
        const ds_group *g = &info->groups[f->group];
        char *stem = ds_stem(info, f);
        if (!stem)
            goto done;
        fprintf(out, "%s{\"id\": %llu, \"split\": ", i ? ",\n    " : "\n    ",
                (unsigned long long)f->id);
        ds_json_string(out, g->split);
        fputs(", \"variant\": ", out);
        if (g->variant)
            ds_json_string(out, g->variant);
        else
            fputs("null", out);
        fprintf(out, ", \"index\": %llu, \"stem\": ", (unsigned long long)f->index);
        ds_json_string(out, stem);
        char *rec = ds_printf("%s/%s/%s.sha256", out_dir, g->folder, stem);
        char *err = ds_printf("%s/%s/%s.error", out_dir, g->folder, stem);
        char *text = rec ? ds_read_file(rec, NULL) : NULL;
        if (text) {
            fputs(", \"status\": \"done\",\n     \"files\": {", out);
            int first = 1;
            for (char *p = text; *p;) {
                char *nl = strchr(p, '\n');
                if (!nl)
                    break;
                *nl = '\0';
                const char *name = p + 66;
                const char *role = strlen(p) > 66 ? role_of(name + strlen(stem)) : NULL;
                if (role) {
                    fprintf(out, "%s\n       \"%s\": {\"path\": ", first ? "" : ",", role);
                    first = 0;
                    char *rel = ds_printf("%s/%s", g->folder, name);
                    if (rel)
                        ds_json_string(out, rel);
                    free(rel);
                    fprintf(out, ", \"sha256\": \"%.64s\"}", p);
                }
                p = nl + 1;
            }
            fputs("\n     }}", out);
        } else {
            char *msg = err ? ds_read_file(err, NULL) : NULL;
            if (msg) {
                size_t ml = strlen(msg);
                while (ml && msg[ml - 1] == '\n')
                    msg[--ml] = '\0';
            }
            fputs(", \"status\": \"failed\",\n     \"error\": ", out);
            ds_json_string(out, msg ? msg : "the frame has no result");
            fputs("}", out);
            free(msg);
        }
        free(text);
        free(rec);
        free(err);
        free(stem);
    }
    fputs("\n  ]\n}\n", out);
    rc = 0;
done:
    if (out) {
        int bad = ferror(out);
        if (fclose(out) != 0 || bad)
            rc = -1;
        if (rc == 0 && rename(tmp, path) != 0)
            rc = -1;
        if (rc != 0) {
            int e = errno;
            unlink(tmp);
            errno = e;
        }
    }
    if (done_out)
        *done_out = done;
    if (failed_out)
        *failed_out = failed;
    free(gdone);
    free(gfailed);
    free(path);
    free(tmp);
    return rc;
}
