/*
 * render_cmd.c - `synthpipe render` (docs/cli.md).
 */
#define _DEFAULT_SOURCE /* flock */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "args.h"
#include "cli.h"
#include "synthpipe/database.h"
#include "synthpipe/manifest.h"
#include "synthpipe/render.h"

const char cli_usage_render[] =
    "usage: synthpipe render SCENES... --db DIR --out DIR [options]\n"
    "\n"
    "Renders scene descriptions (files, or folders written by `synthpipe sample`,\n"
    "rendered in their manifest's order) into OUT: per scene an EXR of every pass,\n"
    "an sRGB PNG, 16-bit instance and class PNGs and a JSON of metadata and boxes,\n"
    "and for the batch OUT/coco_instances.json.\n"
    "\n"
    "options:\n"
    "  --spp N         samples per pixel (default: the scene's)\n"
    "  --seed N        the sampler's seed: 0 (default) the usual numbers, another\n"
    "                  value an independent render of the same scenes\n"
    "  --threads N     worker threads (default: one per core)\n"
    "  --cache-mb N    resource cache budget in MiB (default 2048)\n"
    "  --quiet         no progress or summary\n"
    "  --composite-hook CMD  run CMD IMAGE MASK OUT on the composite of every scene\n"
    "                  with a <background> (docs/compositing.md)\n";

int list_push(path_list *l, const char *s)
{
    if (l->count == l->capacity) {
        size_t cap = l->capacity ? 2 * l->capacity : 16;
        char **items = realloc(l->items, cap * sizeof *items);
        if (!items)
            return -1;
        l->items = items;
        l->capacity = cap;
    }
    if (!(l->items[l->count] = strdup(s)))
        return -1;
    l->count++;
    return 0;
}

void list_free(path_list *l)
{
    for (size_t i = 0; i < l->count; i++)
        free(l->items[i]);
    free(l->items);
    l->items = NULL;
    l->count = l->capacity = 0;
}

int cli_parse_into(const cli_command *cmd, int argc, char **argv, path_list *operands)
{
    const char **ops;
    size_t n;
    int rc = cli_parse(cmd, argc, argv, &ops, &n);
    for (size_t i = 0; rc == CLI_GO && i < n; i++)
        if (list_push(operands, ops[i]) != 0) {
            list_free(operands);
            rc = 1;
        }
    free(ops);
    return rc;
}

static int is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

static int is_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* The scene files of a folder: its manifest(s) in order, else every
 * scene_*.xml by name (sp_manifest_read_folder). */
static sp_status folder_scenes(const char *dir, path_list *out, sp_diagnostics *diag)
{
    sp_manifest *m = NULL;
    sp_status st = sp_manifest_read_folder(dir, diag, &m);
    for (size_t i = 0; st == SP_OK && i < sp_manifest_scene_count(m); i++)
        if (list_push(out, sp_manifest_scene_path(m, i)) != 0)
            st = SP_ERROR_OUT_OF_MEMORY;
    sp_manifest_free(m);
    return st;
}

sp_status cli_collect_scenes(const path_list *inputs, path_list *scenes, sp_diagnostics *diag)
{
    sp_status st = SP_OK;
    for (size_t i = 0; i < inputs->count && st == SP_OK; i++) {
        const char *in = inputs->items[i];
        if (is_dir(in))
            st = folder_scenes(in, scenes, diag);
        else if (is_file(in))
            st = list_push(scenes, in) == 0 ? SP_OK : SP_ERROR_OUT_OF_MEMORY;
        else
            st = sp_diagnostics_add(diag, in, 0, "no such scene file or folder") == SP_OK
                     ? SP_ERROR_INVALID_INPUT
                     : SP_ERROR_OUT_OF_MEMORY;
    }
    return st;
}

/* mkdir -p: 0, or -1 with errno set. */
static int make_dirs(const char *dir)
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
            if (mkdir(p, 0777) != 0 && !(errno == EEXIST && is_dir(p))) {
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

int cli_write_coco(const sp_coco *coco, const char *out_dir)
{
    char *coco_path = cli_join_path(out_dir, "coco_instances.json");
    sp_status st = coco_path ? sp_coco_write(coco, coco_path) : SP_ERROR_OUT_OF_MEMORY;
    if (st != SP_OK)
        fprintf(stderr, "%s: cannot write: %s\n", coco_path ? coco_path : out_dir,
                st == SP_ERROR_IO ? strerror(errno) : sp_status_string(st));
    free(coco_path);
    return st == SP_OK ? 0 : -1;
}

/* Take the output folder for this run: an exclusive flock(2) on
 * OUT/.synthpipe.lock, held until the process ends (the kernel releases it
 * when the process exits or is killed, so a stale lock file never blocks).
 * Two renders into one folder would each write coco_instances.json with
 * only their own images.  Returns the descriptor, or -1 with a message. */
int cli_lock_out_dir(const char *cmd, const char *out_dir)
{
    if (make_dirs(out_dir) != 0) {
        fprintf(stderr, "synthpipe %s: %s: cannot create the folder: %s\n", cmd, out_dir,
                strerror(errno));
        return -1;
    }
    char *path = cli_join_path(out_dir, ".synthpipe.lock");
    int fd = cli_lock_file(cmd, out_dir, path, "render or post");
    free(path);
    return fd;
}

int cli_lock_file(const char *cmd, const char *out_dir, const char *path, const char *holders)
{
    int fd = path ? open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0666) : -1;
    if (fd < 0) {
        fprintf(stderr, "synthpipe %s: %s: cannot create the lock file: %s\n", cmd,
                path ? path : out_dir, path ? strerror(errno) : "out of memory");
        return -1;
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        int e = errno;
        char pid[32] = "";
        ssize_t n = e == EWOULDBLOCK ? pread(fd, pid, sizeof pid - 1, 0) : -1;
        pid[n > 0 ? n : 0] = '\0';
        pid[strcspn(pid, "\n")] = '\0';
        if (e == EWOULDBLOCK)
            fprintf(stderr, "synthpipe %s: %s is in use by another synthpipe %s%s%s%s; "
                            "wait for it to finish or choose another --out\n",
                    cmd, out_dir, holders, pid[0] ? " (pid " : "", pid, pid[0] ? ")" : "");
        else
            fprintf(stderr, "synthpipe %s: %s: cannot lock: %s\n", cmd, path, strerror(e));
        close(fd);
        return -1;
    }
    /* the holder's pid, for the message of a refused run (informative only) */
    char pid[32];
    int len = snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
    if (ftruncate(fd, 0) != 0 || pwrite(fd, pid, (size_t)len, 0) != len) {
        /* the lock holds without it */
    }
    return fd;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int cli_cmd_render(int argc, char **argv)
{
    const char *db_dir = NULL, *out_dir = NULL, *hook = NULL;
    uint32_t spp = 0, threads = 0, cache_mb = 0;
    uint64_t seed = 0;
    int quiet = 0;
    path_list inputs = {0}, scenes = {0};
    int rc = 0, lock_fd = -1;
    const cli_opt opts[] = {{"--db", CLI_STRING, .dest = &db_dir},
                            {"--out", CLI_STRING, .dest = &out_dir},
                            {"--spp", CLI_POSITIVE_U32, .dest = &spp},
                            {"--seed", CLI_U64, .dest = &seed},
                            {"--threads", CLI_POSITIVE_U32, .dest = &threads},
                            {"--cache-mb", CLI_POSITIVE_U32, .dest = &cache_mb},
                            {"--quiet", CLI_FLAG, .dest = &quiet},
                            {"--composite-hook", CLI_STRING, .dest = &hook}};
    const cli_command cmd = {"render", cli_usage_render, opts, sizeof opts / sizeof *opts,
                             CLI_ANY};
    if ((rc = cli_parse_into(&cmd, argc, argv, &inputs)) != CLI_GO)
        return rc;
    rc = 0;
    if (!inputs.count) {
        list_free(&inputs);
        return cli_fail_usage("render", "at least one scene file or folder is required", NULL);
    }
    if (!db_dir || !out_dir) {
        list_free(&inputs);
        return cli_fail_usage("render", !db_dir ? "--db DIR is required" : "--out DIR is required",
                              NULL);
    }
    sp_diagnostics *diag = NULL;
    sp_database *db = NULL;
    sp_renderer *r = NULL;
    sp_coco *coco = NULL;
    if (sp_diagnostics_new(&diag) != SP_OK) {
        rc = 1;
        goto done;
    }
    sp_status st = sp_database_open(db_dir, diag, &db);
    if (st != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        rc = st == SP_ERROR_INVALID_INPUT ? 2 : 1;
        goto done;
    }
    if ((st = cli_collect_scenes(&inputs, &scenes, diag)) != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        rc = st == SP_ERROR_INVALID_INPUT ? 2 : 1;
        goto done;
    }
    if ((lock_fd = cli_lock_out_dir("render", out_dir)) < 0) {
        rc = 1;
        goto done;
    }
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    opt.threads = threads;
    opt.cache_bytes = (uint64_t)cache_mb << 20;
    opt.composite_hook = hook;
    if ((st = sp_renderer_new(db, &opt, &r)) != SP_OK || (st = sp_coco_new(db, &coco)) != SP_OK) {
        fprintf(stderr, "synthpipe render: %s\n", sp_status_string(st));
        rc = 1;
        goto done;
    }
    double t0 = now();
    for (size_t i = 0; i < scenes.count; i++) {
        sp_frame *f = NULL;
        sp_diagnostics_clear(diag);
        st = sp_frame_load(r, scenes.items[i], diag, &f);
        if (st == SP_OK && (spp || seed)) {
            sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
            fs.spp = spp;
            fs.seed = seed;
            st = sp_frame_configure(f, &fs);
        }
        if (st == SP_OK)
            st = sp_frame_render(f, 0, NULL, NULL);
        if (st == SP_OK)
            st = sp_frame_write(f, out_dir, diag);
        if (st == SP_OK)
            st = sp_coco_add(coco, f, NULL);   /* the picture sp_frame_write wrote */
        sp_frame_free(f);
        if (st != SP_OK) {
            sp_diagnostics_print(diag, stderr);
            if (sp_diagnostics_count(diag) == 0)
                fprintf(stderr, "%s: %s\n", scenes.items[i], sp_status_string(st));
            rc = st == SP_ERROR_INVALID_INPUT ? 2 : 1;
            goto done;
        }
        if (!quiet)
            fprintf(stderr, "synthpipe render: %zu/%zu %s\n", i + 1, scenes.count,
                    scenes.items[i]);
    }
    if (cli_write_coco(coco, out_dir) != 0)
        rc = 1;
    if (rc == 0 && !quiet) {
        sp_cache_stats cs;
        sp_renderer_cache_stats(r, &cs);
        double t = now() - t0;
        printf("rendered %zu scenes into %s in %.2f s (%.3f s/scene)\n", scenes.count, out_dir, t,
               scenes.count ? t / (double)scenes.count : 0.0);
        printf("cache: %llu loads, %llu hits, %llu evictions, %.1f MiB read, %.1f MiB held\n",
               (unsigned long long)cs.loads, (unsigned long long)cs.hits,
               (unsigned long long)cs.evictions, (double)cs.bytes_read / 1048576.0,
               (double)cs.bytes_held / 1048576.0);
    }
done:
    if (lock_fd >= 0)
        close(lock_fd); /* releases the folder */
    sp_coco_free(coco);
    sp_renderer_free(r);
    sp_database_free(db);
    sp_diagnostics_free(diag);
    list_free(&inputs);
    list_free(&scenes);
    return rc;
}
