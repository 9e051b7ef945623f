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
#include <time.h>
#include <unistd.h>

#include <libxml/tree.h>

#include "cli.h"
#include "base/internal.h"
#include "synthpipe/database.h"
#include "synthpipe/render.h"

const char sp__usage_render[] =
    "usage: synthpipe render SCENES... --db DIR --out DIR [options]\n"
    "\n"
    "Renders scene descriptions (files, or folders written by `synthpipe sample`,\n"
    "rendered in their manifest's order) into OUT: per scene an EXR of every pass,\n"
    "an sRGB PNG, 16-bit instance and class PNGs and a JSON of metadata and boxes,\n"
    "and for the batch OUT/coco_instances.json.\n"
    "\n"
    "options:\n"
    "  --spp N         samples per pixel (default: the scene's)\n"
    "  --threads N     worker threads (default: one per core)\n"
    "  --cache-mb N    resource cache budget in MiB (default 2048)\n"
    "  --quiet         no progress or summary\n";

static int parse_u32(const char *s, uint32_t *out)
{
    int64_t v;
    if (sp__parse_int64(s, &v) != 0 || v < 0 || v > UINT32_MAX ||
        strspn(s, "0123456789") != strlen(s))
        return -1;
    *out = (uint32_t)v;
    return 0;
}

/* The scene files of a folder: its manifest(s) in order, else every
 * scene_*.xml by name. */
static sp_status folder_scenes(const char *dir, sp__strlist *out, sp_diagnostics *diag)
{
    sp__strlist manifests = {0};
    sp_status st = sp__list_dir(dir, ".xml", &manifests);
    if (st != SP_OK)
        return st;
    int found = 0;
    for (size_t i = 0; i < manifests.count && st == SP_OK; i++) {
        const char *name = manifests.items[i];
        if (strncmp(name, "manifest", 8) != 0)
            continue;
        found = 1;
        char *path = sp__path_join(dir, name);
        struct _xmlDoc *doc = path ? sp__xml_read(path, diag) : NULL;
        if (!doc || sp__xml_validate(doc, "manifest", path, diag) != 0) {
            st = SP_ERROR_INVALID_INPUT;
        } else {
            for (struct _xmlNode *c = sp__xml_first_child(sp__xml_root(doc)); c && st == SP_OK;
                 c = sp__xml_next(c)) {
                char *file = sp__xml_attr(c, "file");
                const char *why;
                char *full = NULL;
                if (!file || sp__path_inside(dir, file, &full, &why) != 0) {
                    sp__diag_addf(diag, path, sp__xml_line(c), "scene file '%s': %s",
                                  file ? file : "", file ? why : "missing");
                    st = SP_ERROR_INVALID_INPUT;
                } else {
                    st = sp__strlist_push(out, full);
                }
                free(full);
                free(file);
            }
        }
        sp__xml_free(doc);
        free(path);
    }
    if (!found)
        for (size_t i = 0; i < manifests.count && st == SP_OK; i++)
            if (strncmp(manifests.items[i], "scene_", 6) == 0) {
                char *full = sp__path_join(dir, manifests.items[i]);
                st = full ? sp__strlist_push(out, full) : SP_ERROR_OUT_OF_MEMORY;
                free(full);
            }
    sp__strlist_free(&manifests);
    return st;
}

/* Take the output folder for this run: an exclusive flock(2) on
 * OUT/.synthpipe.lock, held until the process ends (the kernel releases it
 * when the process exits or is killed, so a stale lock file never blocks).
 * Two renders into one folder would each write coco_instances.json with
 * only their own images.  Returns the descriptor, or -1 with a message. */
static int lock_out_dir(const char *out_dir)
{
    if (sp__mkdirs(out_dir) != SP_OK) {
        fprintf(stderr, "synthpipe render: %s: cannot create the folder: %s\n", out_dir,
                strerror(errno));
        return -1;
    }
    char *path = sp__path_join(out_dir, ".synthpipe.lock");
    int fd = path ? open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0666) : -1;
    if (fd < 0) {
        fprintf(stderr, "synthpipe render: %s: cannot create the lock file: %s\n",
                path ? path : out_dir, path ? strerror(errno) : "out of memory");
        free(path);
        return -1;
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        int e = errno;
        char pid[32] = "";
        ssize_t n = e == EWOULDBLOCK ? pread(fd, pid, sizeof pid - 1, 0) : -1;
        pid[n > 0 ? n : 0] = '\0';
        pid[strcspn(pid, "\n")] = '\0';
        if (e == EWOULDBLOCK)
            fprintf(stderr, "synthpipe render: %s is in use by another synthpipe render%s%s%s; "
                            "wait for it to finish or choose another --out\n",
                    out_dir, pid[0] ? " (pid " : "", pid, pid[0] ? ")" : "");
        else
            fprintf(stderr, "synthpipe render: %s: cannot lock: %s\n", path, strerror(e));
        close(fd);
        free(path);
        return -1;
    }
    /* the holder's pid, for the message of a refused run (informative only) */
    char pid[32];
    int len = snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
    if (ftruncate(fd, 0) != 0 || pwrite(fd, pid, (size_t)len, 0) != len) {
        /* the lock holds without it */
    }
    free(path);
    return fd;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int sp__cmd_render(int argc, char **argv)
{
    const char *db_dir = NULL, *out_dir = NULL;
    uint32_t spp = 0, threads = 0, cache_mb = 0;
    int quiet = 0;
    sp__strlist inputs = {0}, scenes = {0};
    int rc = 0, lock_fd = -1;
    for (int i = 0; i < argc; i++) {
        const char *o = argv[i];
        int has = i + 1 < argc;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            fputs(sp__usage_render, stdout);
            sp__strlist_free(&inputs);
            return 0;
        } else if (!strcmp(o, "--db") && has) {
            db_dir = argv[++i];
        } else if (!strcmp(o, "--out") && has) {
            out_dir = argv[++i];
        } else if ((!strcmp(o, "--spp") || !strcmp(o, "--threads") || !strcmp(o, "--cache-mb")) &&
                   has) {
            uint32_t *dst = !strcmp(o, "--spp") ? &spp : !strcmp(o, "--threads") ? &threads
                                                                                 : &cache_mb;
            if (parse_u32(argv[++i], dst) != 0 || *dst == 0) {
                sp__strlist_free(&inputs);
                return sp__fail_usage("render", "needs a positive integer:", o);
            }
        } else if (!strcmp(o, "--quiet")) {
            quiet = 1;
        } else if (o[0] == '-' && o[1]) {
            sp__strlist_free(&inputs);
            int known = !strcmp(o, "--db") || !strcmp(o, "--out") || !strcmp(o, "--spp") ||
                        !strcmp(o, "--threads") || !strcmp(o, "--cache-mb");
            return sp__fail_usage("render", known ? "missing value for" : "unknown option", o);
        } else if (sp__strlist_push(&inputs, o) != SP_OK) {
            sp__strlist_free(&inputs);
            return 1;
        }
    }
    if (!inputs.count) {
        sp__strlist_free(&inputs);
        return sp__fail_usage("render", "at least one scene file or folder is required", NULL);
    }
    if (!db_dir || !out_dir) {
        sp__strlist_free(&inputs);
        return sp__fail_usage("render", !db_dir ? "--db DIR is required" : "--out DIR is required",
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
    for (size_t i = 0; i < inputs.count; i++) {
        st = sp__dir_exists(inputs.items[i]) ? folder_scenes(inputs.items[i], &scenes, diag)
             : sp__path_exists(inputs.items[i]) ? sp__strlist_push(&scenes, inputs.items[i])
                                                : SP_ERROR_INVALID_INPUT;
        if (st == SP_ERROR_INVALID_INPUT && !sp__dir_exists(inputs.items[i]) &&
            !sp__path_exists(inputs.items[i]))
            sp__diag_addf(diag, inputs.items[i], 0, "no such scene file or folder");
        if (st != SP_OK) {
            sp_diagnostics_print(diag, stderr);
            rc = st == SP_ERROR_INVALID_INPUT ? 2 : 1;
            goto done;
        }
    }
    if ((lock_fd = lock_out_dir(out_dir)) < 0) {
        rc = 1;
        goto done;
    }
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    opt.threads = threads;
    opt.cache_bytes = (uint64_t)cache_mb << 20;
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
        if (st == SP_OK && spp) {
            sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
            fs.spp = spp;
            st = sp_frame_configure(f, &fs);
        }
        if (st == SP_OK)
            st = sp_frame_render(f, 0, NULL, NULL);
        if (st == SP_OK)
            st = sp_frame_write(f, out_dir, diag);
        if (st == SP_OK) {
            /* the beauty PNG's name */
            const char *slash = strrchr(scenes.items[i], '/');
            const char *base = slash ? slash + 1 : scenes.items[i];
            char png[300];
            size_t n = strlen(base);
            if (n > 4 && strcmp(base + n - 4, ".xml") == 0)
                n -= 4;
            snprintf(png, sizeof png, "%.*s.png", (int)n, base);
            st = sp_coco_add(coco, f, png);
        }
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
    char *coco_path = sp__path_join(out_dir, "coco_instances.json");
    st = coco_path ? sp_coco_write(coco, coco_path) : SP_ERROR_OUT_OF_MEMORY;
    if (st != SP_OK) {
        fprintf(stderr, "%s: cannot write: %s\n", coco_path ? coco_path : out_dir,
                st == SP_ERROR_IO ? strerror(errno) : sp_status_string(st));
        rc = 1;
    }
    free(coco_path);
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
    sp__strlist_free(&inputs);
    sp__strlist_free(&scenes);
    return rc;
}
