/*
 * run_cmd.c - `synthpipe run` and `synthpipe merge` (docs/cli.md,
 * docs/format-dataset.md).
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "args.h"
#include "cli.h"
#include "dataset.h"
#include "synthpipe/database.h"
#include "synthpipe/hash.h"
#include "synthpipe/images.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"

enum { EXIT_OK = 0, EXIT_INTERNAL = 1, EXIT_BAD_INPUT = 2, EXIT_FAILED_FRAMES = 3 };

const char cli_usage_run[] =
    "usage: synthpipe run SCENARIO --db DIR --out DIR [options]\n"
    "\n"
    "Samples, renders and post-processes every split and variant of the scenario\n"
    "into the dataset folder OUT (docs/format-dataset.md).  Running it again\n"
    "resumes: finished frames are checked and kept, the rest rendered.\n"
    "\n"
    "options:\n"
    "  --shard I/N     only the I-th of N contiguous slices of the frames (see merge)\n"
    "  --spp N         samples per pixel (default: the scene's)\n"
    "  --threads N     render threads (default: one per core)\n"
    "  --cache-mb N    resource cache budget in MiB (default 2048)\n"
    "  --force         resume although the scenario, database or --spp changed\n"
    "  --quiet         no progress and no summary\n"
    "  --composite-hook CMD  run CMD IMAGE MASK OUT on the composite of every frame\n"
    "                  with a <background> (docs/compositing.md)\n"
    "\n"
    "Exit status 0 done, 3 finished with failed frames, 2 bad input, 1 I/O error.\n";

const char cli_usage_merge[] =
    "usage: synthpipe merge --out DIR SHARD_DIR... [--quiet]\n"
    "\n"
    "Joins the folders of `synthpipe run --shard I/N` (all N) into one dataset,\n"
    "identical to the folder of one unsharded run.\n";

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void format_duration(char *buf, size_t n, double s)
{
    if (s < 0 || s != s)
        s = 0;
    unsigned long t = (unsigned long)(s + 0.5);
    if (t >= 3600)
        snprintf(buf, n, "%luh%02lum%02lus", t / 3600, t / 60 % 60, t % 60);
    else if (t >= 60)
        snprintf(buf, n, "%lum%02lus", t / 60, t % 60);
    else
        snprintf(buf, n, "%.1fs", s);
}

/* --- progress ------------------------------------------------------------ */

typedef struct progress {
    int quiet, tty;
    uint64_t total, done, rendered;   /* rendered: by this process */
    double t0, last;
} progress;

static void progress_show(progress *p, int final)
{
    if (p->quiet)
        return;
    double t = now(), el = t - p->t0;
    if (!p->tty && !final && t - p->last < 10.0 && p->rendered != 1)
        return;
    p->last = t;
    double rate = el > 0 ? (double)p->rendered / el : 0;
    char eta[32] = "?";
    if (rate > 0)
        format_duration(eta, sizeof eta, (double)(p->total - p->done) / rate);
    if (p->tty) {
        char bar[31];
        int fill = p->total ? (int)(30 * p->done / p->total) : 30;
        for (int i = 0; i < 30; i++)
            bar[i] = i < fill ? '#' : '.';
        bar[30] = '\0';
        fprintf(stderr, "\r[%s] %llu/%llu frames  %.2f frames/s  ETA %s\033[K%s", bar,
                (unsigned long long)p->done, (unsigned long long)p->total, rate, eta,
                final ? "\n" : "");
    } else {
        fprintf(stderr, "synthpipe run: %llu/%llu frames, %.2f frames/s, ETA %s\n",
                (unsigned long long)p->done, (unsigned long long)p->total, rate, eta);
    }
    fflush(stderr);
}

/* --- run ----------------------------------------------------------------- */

typedef struct run_args {
    const char *scenario, *db, *out, *hook;
    int has_shard, force, quiet;
    uint64_t shard_i, shard_n;
    uint32_t spp, threads, cache_mb;
} run_args;

/* The problems of diag as the text of a .error file (owned). */
static char *diag_text(const sp_diagnostics *diag, const char *name, sp_status st)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&buf, &len);
    if (!m)
        return NULL;
    for (size_t i = 0; i < sp_diagnostics_count(diag); i++) {
        const char *f = sp_diagnostics_file(diag, i);
        int line = sp_diagnostics_line(diag, i);
        if (f && line > 0)
            fprintf(m, "%s:%d: %s\n", f, line, sp_diagnostics_message(diag, i));
        else if (f && *f)
            fprintf(m, "%s: %s\n", f, sp_diagnostics_message(diag, i));
        else
            fprintf(m, "%s\n", sp_diagnostics_message(diag, i));
    }
    if (!sp_diagnostics_count(diag))
        fprintf(m, "%s: %s\n", name, sp_status_string(st));
    if (fclose(m) != 0) {
        free(buf);
        return NULL;
    }
    return buf;
}

/* Hash the frame's files and write STEM.sha256 (last: it marks the frame
 * done).  names: the suffixes, in order. */
static int write_record(const char *dir, const char *stem, const char *const *suffixes,
                        size_t n, const char **bad)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&buf, &len);
    int rc = m ? 0 : -1;
    static char badname[4096];
    for (size_t i = 0; rc == 0 && i < n; i++) {
        char *p = ds_printf("%s/%s%s", dir, stem, suffixes[i]);
        char h[SP_SHA256_HEX_SIZE];
        if (!p || sp_sha256_file(p, h, NULL) != SP_OK) {
            rc = -1;
            snprintf(badname, sizeof badname, "%s", p ? p : dir);
            *bad = badname;
        } else {
            fprintf(m, "%s  %s%s\n", h, stem, suffixes[i]);
        }
        free(p);
    }
    if (m && fclose(m) != 0 && rc == 0)
        rc = -1;
    char *rec = rc == 0 ? ds_printf("%s/%s.sha256", dir, stem) : NULL;
    if (rc == 0 && (!rec || ds_write_atomic(rec, buf, len) != 0)) {
        rc = -1;
        snprintf(badname, sizeof badname, "%s", rec ? rec : dir);
        *bad = badname;
    }
    free(rec);
    free(buf);
    return rc;
}

/* A group: its sampler and render order (only of groups the run touches). */
typedef struct run_group {
    sp_sampler *sampler;
    uint64_t *order;
} run_group;

/* The frame at 0-based position pos of the frame order. */
static ds_frame frame_at(const ds_info *info, const run_group *rg, uint64_t pos)
{
    size_t g = 0;
    while (g + 1 < info->group_count && info->groups[g + 1].first_id <= pos + 1)
        g++;
    uint64_t k = pos + 1 - info->groups[g].first_id;
    return (ds_frame){pos + 1, g, rg[g].order[k]};
}

typedef enum frame_result { FRAME_DONE, FRAME_FAILED, FRAME_FATAL } frame_result;

/* Resolve, render and write one frame. */
static frame_result render_frame(const run_args *a, const ds_info *info, const run_group *rg,
                                 const ds_frame *fr, sp_renderer *r, sp_diagnostics *diag)
{
    const ds_group *g = &info->groups[fr->group];
    char *stem = ds_stem(info, fr);
    char *dir = ds_printf("%s/%s", a->out, g->folder);
    char *xml_path = stem && dir ? ds_printf("%s/%s.xml", dir, stem) : NULL;
    char *name = stem ? ds_printf("%s/%s.xml", g->folder, stem) : NULL;
    sp_scene *scene = NULL;
    sp_frame *f = NULL;
    frame_result res = FRAME_FATAL;
    const char *xml;
    size_t len;
    sp_diagnostics_clear(diag);
    if (!stem || !dir || !xml_path || !name) {
        fprintf(stderr, "synthpipe run: out of memory\n");
        goto done;
    }
    if (ds_mkdirs(dir) != 0) {
        fprintf(stderr, "%s: cannot create the folder: %s\n", dir, strerror(errno));
        goto done;
    }
    ds_remove_frame_files(dir, stem);
    sp_status st = sp_sampler_resolve(rg[fr->group].sampler, fr->index, &scene);
    if (st == SP_OK)
        st = sp_scene_xml(scene, &xml, &len);
    if (st != SP_OK) {
        fprintf(stderr, "synthpipe run: %s: %s\n", stem, sp_status_string(st));
        goto done;
    }
    if (ds_write_atomic(xml_path, xml, len) != 0) {
        fprintf(stderr, "%s: cannot write: %s\n", xml_path, strerror(errno));
        goto done;
    }
    /* loading and rendering: a failure is this frame's */
    st = sp_frame_load_memory(r, xml, len, name, diag, &f);
    if (st == SP_OK && a->spp) {
        sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
        fs.spp = a->spp;
        st = sp_frame_configure(f, &fs);
    }
    if (st == SP_OK)
        st = sp_frame_render(f, 0, NULL, NULL);
    if (st != SP_OK) {
        if (st == SP_ERROR_OUT_OF_MEMORY) {
            fprintf(stderr, "synthpipe run: %s: out of memory\n", stem);
            goto done;
        }
        char *text = diag_text(diag, name, st);
        char *err = ds_printf("%s/%s.error", dir, stem);
        ds_remove_frame_files(dir, stem);
        if (!text || !err || ds_write_atomic(err, text, strlen(text)) != 0) {
            fprintf(stderr, "%s: cannot write: %s\n", err ? err : dir, strerror(errno));
        } else {
            /* on a terminal, over the progress bar (redrawn after) */
            fprintf(stderr, "%ssynthpipe run: frame %llu (%s) failed:\n%s",
                    isatty(STDERR_FILENO) ? "\r\033[K" : "", (unsigned long long)fr->id, stem,
                    text);
            res = FRAME_FAILED;
        }
        free(text);
        free(err);
        goto done;
    }
    /* writing: a failure stops the run (a full disk fails every frame) */
    const char *const *suffixes;
    size_t ns = sp_frame_output_suffixes(f, &suffixes);
    const char *all[16];
    size_t n = 0;
    all[n++] = ".xml";
    const char *image_ext = ".png";
    for (size_t i = 0; i < ns && n < 15; i++) {
        all[n++] = suffixes[i];
        if (!strcmp(suffixes[i], ".jpg"))
            image_ext = ".jpg";
    }
    all[n++] = "_coco.json";
    st = sp_frame_write_as(f, dir, stem, diag);
    if (st != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        if (!sp_diagnostics_count(diag))
            fprintf(stderr, "%s/%s: cannot write: %s\n", dir, stem, sp_status_string(st));
        ds_remove_frame_files(dir, stem);
        goto done;
    }
    char *image = ds_printf("%s%s", stem, image_ext);
    char *coco = ds_printf("%s/%s_coco.json", dir, stem);
    st = image && coco ? sp_coco_write_image(f, image, fr->id, coco) : SP_ERROR_OUT_OF_MEMORY;
    if (st != SP_OK)
        fprintf(stderr, "%s: cannot write: %s\n", coco ? coco : dir,
                st == SP_ERROR_IO ? strerror(errno) : sp_status_string(st));
    free(image);
    free(coco);
    const char *bad = NULL;
    if (st == SP_OK && write_record(dir, stem, all, n, &bad) != 0) {
        fprintf(stderr, "%s: cannot write: %s\n", bad, strerror(errno));
        st = SP_ERROR_IO;
    }
    if (st != SP_OK) {
        ds_remove_frame_files(dir, stem);
        goto done;
    }
    res = FRAME_DONE;
done:
    sp_frame_free(f);
    sp_scene_free(scene);
    free(stem);
    free(dir);
    free(xml_path);
    free(name);
    return res;
}

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* Compare the folder's recorded inputs with ours; 0 when the run may go
 * on (same inputs, a new folder, or --force). */
static int check_identity(const run_args *a, const ds_info *now_info)
{
    ds_info old;
    char *path = ds_printf("%s/.synthpipe/run", a->out);
    int exists = path && ds_exists(path);
    free(path);
    if (!exists)
        return 0;
    if (ds_info_read(a->out, &old, 0) != 0) {
        ds_info_free(&old);
        if (a->force)
            return 0;
        fprintf(stderr, "synthpipe run: %s/.synthpipe/run: not a file synthpipe run wrote; use "
                        "another --out, or --force to start over in this folder\n",
                a->out);
        return -1;
    }
    const char *what = NULL;
    char then[128] = "", now_s[128] = "";
    if (strcmp(old.scenario_sha256, now_info->scenario_sha256)) {
        what = "scenario";
        snprintf(then, sizeof then, "sha256 %.12s...", old.scenario_sha256);
        snprintf(now_s, sizeof now_s, "%.12s...", now_info->scenario_sha256);
    } else if (strcmp(old.database_sha256, now_info->database_sha256)) {
        what = "database";
        snprintf(then, sizeof then, "sha256 %.12s...", old.database_sha256);
        snprintf(now_s, sizeof now_s, "%.12s...", now_info->database_sha256);
    } else if (old.spp != now_info->spp) {
        what = "--spp";
        snprintf(then, sizeof then, "%u", old.spp);
        snprintf(now_s, sizeof now_s, "%u", now_info->spp);
    } else if (old.shard_count != now_info->shard_count ||
               old.shard_index != now_info->shard_index) {
        what = "shard";
        if (old.shard_count)
            snprintf(then, sizeof then, "%llu/%llu", (unsigned long long)old.shard_index,
                     (unsigned long long)old.shard_count);
        else
            snprintf(then, sizeof then, "none");
        if (now_info->shard_count)
            snprintf(now_s, sizeof now_s, "%llu/%llu", (unsigned long long)now_info->shard_index,
                     (unsigned long long)now_info->shard_count);
        else
            snprintf(now_s, sizeof now_s, "none");
    }
    ds_info_free(&old);
    if (!what || a->force)
        return 0;
    fprintf(stderr, "synthpipe run: %s was started from a different %s (%s then, %s now); use "
                    "another --out, or --force to continue with the new one\n",
            a->out, what, then, now_s);
    return -1;
}

static int parse_run(int argc, char **argv, run_args *a, int *rc)
{
    const cli_opt opts[] = {
        {"--db", CLI_STRING, .dest = &a->db},
        {"--out", CLI_STRING, .dest = &a->out},
        {"--shard", CLI_SHARD, .dest = &a->shard_i, .dest2 = &a->shard_n, .given = &a->has_shard},
        {"--spp", CLI_POSITIVE_U32, .dest = &a->spp},
        {"--threads", CLI_POSITIVE_U32, .dest = &a->threads},
        {"--cache-mb", CLI_POSITIVE_U32, .dest = &a->cache_mb},
        {"--force", CLI_FLAG, .dest = &a->force},
        {"--quiet", CLI_FLAG, .dest = &a->quiet},
        {"--composite-hook", CLI_STRING, .dest = &a->hook}};
    const cli_command cmd = {"run", cli_usage_run, opts, sizeof opts / sizeof *opts, 1};
    const char **operands;
    size_t noperands;
    if ((*rc = cli_parse(&cmd, argc, argv, &operands, &noperands)) != CLI_GO)
        return -1;
    *rc = EXIT_OK;
    a->scenario = operands[0];
    free(operands);
    if (!a->scenario) {
        *rc = cli_fail_usage("run", "a scenario file is required", NULL);
        return -1;
    }
    if (!a->db || !a->out) {
        *rc = cli_fail_usage("run", !a->db ? "--db DIR is required" : "--out DIR is required",
                             NULL);
        return -1;
    }
    return 0;
}

int cli_cmd_run(int argc, char **argv)
{
    run_args a = {0};
    int rc = EXIT_OK;
    if (parse_run(argc, argv, &a, &rc) != 0)
        return rc;
    sp_diagnostics *diag = NULL;
    sp_database *db = NULL;
    sp_scenario *sc = NULL;
    sp_renderer *r = NULL;
    run_group *rg = NULL;
    ds_info info = {0};
    int lock_fd = -1;
    size_t nrg = 0;
    double t0 = now();
    if (sp_diagnostics_new(&diag) != SP_OK)
        return EXIT_INTERNAL;
    sp_status st = sp_database_open(a.db, diag, &db);
    sp_status st2 = sp_scenario_load(a.scenario, diag, &sc);
    if (st != SP_OK || st2 != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        sp_status w = st != SP_OK ? st : st2;
        if (!sp_diagnostics_count(diag))
            fprintf(stderr, "synthpipe run: %s: %s\n", st != SP_OK ? a.db : a.scenario,
                    sp_status_string(w));
        rc = w == SP_ERROR_INVALID_INPUT || w == SP_ERROR_NOT_FOUND ? EXIT_BAD_INPUT
                                                                     : EXIT_INTERNAL;
        goto done;
    }
    /* the groups: every split, base then variants; bind them all first */
    size_t nsplit = sp_scenario_split_count(sc), nvar = sp_scenario_variant_count(sc);
    size_t ngroups = (nsplit ? nsplit : 1) * (nvar + 1);
    rg = calloc(ngroups, sizeof *rg);
    nrg = rg ? ngroups : 0;
    info.scenario_name = strdup(sp_scenario_name(sc) ? sp_scenario_name(sc) : "");
    info.scenario_file = strdup(base_name(a.scenario));
    info.database_name = strdup(sp_database_name(db) ? sp_database_name(db) : "");
    if (!rg || !info.scenario_name || !info.scenario_file || !info.database_name) {
        rc = EXIT_INTERNAL;
        goto done;
    }
    for (size_t s = 0, k = 0; s < (nsplit ? nsplit : 1); s++) {
        for (size_t v = 0; v <= nvar; v++, k++) {
            sp_sampler_options opt = SP_SAMPLER_OPTIONS_DEFAULT;
            opt.read_map = sp_image_read_map; /* a background's depth and occupancy maps */
            opt.split = nsplit ? sp_scenario_split_name(sc, s) : NULL;
            opt.variant = v ? sp_scenario_variant_name(sc, v - 1) : NULL;
            st = sp_sampler_new(sc, db, &opt, diag, &rg[k].sampler);
            if (st != SP_OK) {
                sp_diagnostics_print(diag, stderr);
                rc = st == SP_ERROR_INVALID_INPUT ? EXIT_BAD_INPUT : EXIT_INTERNAL;
                goto done;
            }
            if (ds_info_add_group(&info, opt.split ? opt.split : "all", opt.variant,
                                  sp_sampler_count(rg[k].sampler)) != 0) {
                rc = EXIT_INTERNAL;
                goto done;
            }
        }
    }
    /* the inputs' identity */
    uint64_t sbytes = 0;
    if (sp_sha256_file(a.scenario, info.scenario_sha256, &sbytes) != SP_OK ||
        ds_database_hash(a.db, info.database_sha256, &info.database_files) != 0) {
        fprintf(stderr, "synthpipe run: cannot hash the inputs: %s\n", strerror(errno));
        rc = EXIT_INTERNAL;
        goto done;
    }
    info.spp = a.spp;
    if (a.has_shard) {
        info.shard_index = a.shard_i;
        info.shard_count = a.shard_n;
    }
    /* the slice */
    uint64_t T = info.frames_total;
    uint64_t first = a.has_shard ? T * a.shard_i / a.shard_n : 0;
    uint64_t last = a.has_shard ? T * (a.shard_i + 1) / a.shard_n : T;
    for (size_t g = 0; g < info.group_count; g++) {
        const ds_group *gr = &info.groups[g];
        if (gr->first_id - 1 >= last || gr->first_id - 1 + gr->samples <= first)
            continue;   /* outside the slice: no order needed */
        uint64_t n = gr->samples;
        rg[g].order = malloc((n ? n : 1) * sizeof *rg[g].order);
        if (!rg[g].order || sp_sampler_order(rg[g].sampler, rg[g].order) != SP_OK) {
            fprintf(stderr, "synthpipe run: out of memory ordering %llu samples\n",
                    (unsigned long long)n);
            rc = EXIT_INTERNAL;
            goto done;
        }
    }
    info.frame_count = (size_t)(last - first);
    info.frames = calloc(info.frame_count ? info.frame_count : 1, sizeof *info.frames);
    if (!info.frames) {
        rc = EXIT_INTERNAL;
        goto done;
    }
    for (uint64_t p = first; p < last; p++)
        info.frames[p - first] = frame_at(&info, rg, p);
    if ((lock_fd = ds_lock("run", a.out)) < 0) {
        rc = EXIT_INTERNAL;
        goto done;
    }
    if (check_identity(&a, &info) != 0) {
        rc = EXIT_BAD_INPUT;
        goto done;
    }
    char *manifest = ds_printf("%s/dataset.json", a.out);
    if (manifest)
        unlink(manifest);   /* it describes a finished dataset only */
    free(manifest);
    if (ds_info_write(&info, a.out) != 0) {
        fprintf(stderr, "%s/.synthpipe: cannot write: %s\n", a.out, strerror(errno));
        rc = EXIT_INTERNAL;
        goto done;
    }
    /* scan: keep what is done and whole, clear the rest */
    ds_remove_temporaries(a.out);
    {
        char *bk = ds_printf("%s/.synthpipe", a.out);
        if (bk)
            ds_remove_temporaries(bk);
        free(bk);
    }
    for (size_t g = 0; g < info.group_count; g++) {
        char *dir = ds_printf("%s/%s", a.out, info.groups[g].folder);
        if (dir)
            ds_remove_temporaries(dir);
        free(dir);
    }
    uint8_t *todo = calloc(info.frame_count ? info.frame_count : 1, 1);
    if (!todo) {
        rc = EXIT_INTERNAL;
        goto done;
    }
    progress pr = {a.quiet, isatty(STDERR_FILENO), info.frame_count, 0, 0, now(), 0};
    uint64_t kept = 0, failed = 0, rendered = 0;
    for (size_t i = 0; i < info.frame_count; i++) {
        const ds_frame *fr = &info.frames[i];
        char *stem = ds_stem(&info, fr);
        char *dir = ds_printf("%s/%s", a.out, info.groups[fr->group].folder);
        char *bad = NULL;
        if (!stem || !dir) {
            free(stem);
            free(dir);
            free(todo);
            rc = EXIT_INTERNAL;
            goto done;
        }
        int v = ds_verify_record(dir, stem, &bad);
        if (v == DS_RECORD_OK && a.force) {
            /* the inputs changed: keep the frame only when its scene did not */
            sp_scene *scene = NULL;
            const char *xml;
            size_t len;
            char *xp = ds_printf("%s/%s.xml", dir, stem);
            size_t olen = 0;
            char *old = xp ? ds_read_file(xp, &olen) : NULL;
            if (sp_sampler_resolve(rg[fr->group].sampler, fr->index, &scene) != SP_OK ||
                sp_scene_xml(scene, &xml, &len) != SP_OK || !old || olen != len ||
                memcmp(old, xml, len))
                v = DS_RECORD_MISSING;
            sp_scene_free(scene);
            free(old);
            free(xp);
        }
        if (v == DS_RECORD_OK) {
            kept++;
            pr.done++;
        } else {
            if (v == DS_RECORD_BAD)
                fprintf(stderr, "%s: does not match its hash; rendering the frame again\n", bad);
            ds_remove_frame_files(dir, stem);
            todo[i] = 1;
        }
        free(bad);
        free(stem);
        free(dir);
    }
    sp_diagnostics_clear(diag);
    sp_render_options ro = SP_RENDER_OPTIONS_DEFAULT;
    ro.threads = a.threads;
    ro.cache_bytes = (uint64_t)a.cache_mb << 20;
    ro.composite_hook = a.hook;
    if (pr.done < info.frame_count && (st = sp_renderer_new(db, &ro, &r)) != SP_OK) {
        fprintf(stderr, "synthpipe run: %s\n", sp_status_string(st));
        free(todo);
        rc = EXIT_INTERNAL;
        goto done;
    }
    for (size_t i = 0; i < info.frame_count; i++) {
        if (!todo[i])
            continue;
        frame_result res = render_frame(&a, &info, rg, &info.frames[i], r, diag);
        if (res == FRAME_FATAL) {
            free(todo);
            if (!a.quiet)
                fprintf(stderr, "synthpipe run: stopped; %llu of %llu frames are done, run the "
                                "same command again to continue\n",
                        (unsigned long long)pr.done, (unsigned long long)pr.total);
            rc = EXIT_INTERNAL;
            goto done;
        }
        failed += res == FRAME_FAILED;
        rendered += res == FRAME_DONE;
        pr.done++;
        pr.rendered++;
        progress_show(&pr, 0);
    }
    free(todo);
    if (pr.rendered || !a.quiet)
        progress_show(&pr, 1);
    /* the group COCO files and the manifest */
    for (size_t g = 0; g < info.group_count; g++) {
        const ds_group *gr = &info.groups[g];
        if (gr->first_id - 1 >= last || gr->first_id - 1 + gr->samples <= first)
            continue;
        const char *bad = NULL;
        if (ds_write_coco(&info, a.out, g, &bad) != 0) {
            fprintf(stderr, "%s: cannot write or read: %s\n", bad ? bad : gr->folder,
                    strerror(errno));
            rc = EXIT_INTERNAL;
            goto done;
        }
    }
    uint64_t done_n = 0, failed_n = 0;
    if (ds_write_manifest(&info, a.out, &done_n, &failed_n) != 0) {
        fprintf(stderr, "%s/dataset.json: cannot write: %s\n", a.out, strerror(errno));
        rc = EXIT_INTERNAL;
        goto done;
    }
    if (!a.quiet) {
        char t[32];
        format_duration(t, sizeof t, now() - t0);
        printf("synthpipe run: %llu frames into %s in %s (%llu done, %llu failed, %llu kept "
               "from before)\n",
               (unsigned long long)info.frame_count, a.out, t, (unsigned long long)done_n,
               (unsigned long long)failed_n, (unsigned long long)kept);
        sp_cache_stats cs = {0};
        if (r)
            sp_renderer_cache_stats(r, &cs);
        printf("cache: %llu loads, %llu hits, %llu evictions, %.1f MiB read, %.1f MiB held\n",
               (unsigned long long)cs.loads, (unsigned long long)cs.hits,
               (unsigned long long)cs.evictions, (double)cs.bytes_read / 1048576.0,
               (double)cs.bytes_held / 1048576.0);
        fflush(stdout);
    }
    (void)rendered;
    (void)failed;
    if (failed_n) {
        fprintf(stderr, "synthpipe run: %llu of %llu frames failed (see %s/dataset.json)\n",
                (unsigned long long)failed_n, (unsigned long long)info.frame_count, a.out);
        rc = EXIT_FAILED_FRAMES;
    }
done:
    if (lock_fd >= 0)
        close(lock_fd);
    for (size_t g = 0; rg && g < nrg; g++) {
        sp_sampler_free(rg[g].sampler);
        free(rg[g].order);
    }
    free(rg);
    ds_info_free(&info);
    sp_renderer_free(r);
    sp_scenario_free(sc);
    sp_database_free(db);
    sp_diagnostics_free(diag);
    return rc;
}

/* --- merge --------------------------------------------------------------- */

/* dst as a hard link to src (else a copy), through a temporary name. */
static int link_or_copy(const char *src, const char *dst)
{
    char *tmp = ds_printf("%s.tmp-%ld", dst, (long)getpid());
    if (!tmp) {
        errno = ENOMEM;
        return -1;
    }
    unlink(tmp);
    int rc = link(src, tmp);
    if (rc != 0) {
        size_t len = 0;
        char *data = ds_read_file(src, &len);
        rc = data ? ds_write_atomic(tmp, data, len) : -1;
        free(data);
    }
    if (rc == 0 && rename(tmp, dst) != 0)
        rc = -1;
    if (rc != 0) {
        int e = errno;
        unlink(tmp);
        errno = e;
    }
    free(tmp);
    return rc;
}

typedef struct shard_in {
    const char *dir;
    ds_info info;
} shard_in;

static int cmp_shard(const void *x, const void *y)
{
    const shard_in *a = x, *b = y;
    uint64_t fa = a->info.frame_count ? a->info.frames[0].id : 0;
    uint64_t fb = b->info.frame_count ? b->info.frames[0].id : 0;
    return fa < fb ? -1 : fa > fb;
}

static int same_groups(const ds_info *a, const ds_info *b)
{
    if (a->group_count != b->group_count || a->frames_total != b->frames_total)
        return 0;
    for (size_t i = 0; i < a->group_count; i++)
        if (strcmp(a->groups[i].folder, b->groups[i].folder) ||
            a->groups[i].samples != b->groups[i].samples)
            return 0;
    return 1;
}

/* Copy one frame's result from the shard folder src to out. */
static int merge_frame(const ds_info *info, const ds_frame *f, const char *src,
                       const char *out, int *bad_input)
{
    const char *folder = info->groups[f->group].folder;
    char *stem = ds_stem(info, f);
    char *sdir = ds_printf("%s/%s", src, folder), *ddir = ds_printf("%s/%s", out, folder);
    char *bad = NULL, *rec = NULL, *text = NULL;
    int rc = -1;
    if (!stem || !sdir || !ddir || ds_mkdirs(ddir) != 0) {
        fprintf(stderr, "synthpipe merge: %s: %s\n", ddir ? ddir : out, strerror(errno));
        goto done;
    }
    ds_remove_frame_files(ddir, stem);
    int v = ds_verify_record(sdir, stem, &bad);
    if (v == DS_RECORD_OK) {
        rec = ds_printf("%s/%s.sha256", sdir, stem);
        text = rec ? ds_read_file(rec, NULL) : NULL;
        rc = text ? 0 : -1;
        for (char *p = text; rc == 0 && p && *p;) {
            char *nl = strchr(p, '\n');
            *nl = '\0';
            char *s = ds_printf("%s/%s", sdir, p + 66), *d = ds_printf("%s/%s", ddir, p + 66);
            if (!s || !d || link_or_copy(s, d) != 0) {
                fprintf(stderr, "%s: cannot write: %s\n", d ? d : ddir, strerror(errno));
                rc = -1;
            }
            free(s);
            free(d);
            p = nl + 1;
        }
        free(rec);
        rec = NULL;
        char *s = ds_printf("%s/%s.sha256", sdir, stem), *d = ds_printf("%s/%s.sha256", ddir, stem);
        if (rc == 0 && (!s || !d || link_or_copy(s, d) != 0)) {
            fprintf(stderr, "%s: cannot write: %s\n", d ? d : ddir, strerror(errno));
            rc = -1;
        }
        free(s);
        free(d);
        goto done;
    }
    char *s = ds_printf("%s/%s.error", sdir, stem), *d = ds_printf("%s/%s.error", ddir, stem);
    if (s && ds_exists(s) && v == DS_RECORD_MISSING) {
        rc = d && link_or_copy(s, d) == 0 ? 0 : -1;
        if (rc)
            fprintf(stderr, "%s: cannot write: %s\n", d ? d : ddir, strerror(errno));
    } else {
        *bad_input = 1;
        if (v == DS_RECORD_BAD)
            fprintf(stderr, "synthpipe merge: %s: does not match its hash; run the shard %s "
                            "again (the same synthpipe run command) to repair it\n",
                    bad, src);
        else
            fprintf(stderr, "synthpipe merge: %s: frame %llu (%s) has no result; finish the "
                            "shard first (run the same synthpipe run command again)\n",
                    src, (unsigned long long)f->id, stem);
    }
    free(s);
    free(d);
done:
    free(text);
    free(bad);
    free(stem);
    free(sdir);
    free(ddir);
    return rc;
}

int cli_cmd_merge(int argc, char **argv)
{
    const char *out = NULL;
    int quiet = 0, rc = EXIT_OK, lock_fd = -1;
    shard_in *sh = calloc((size_t)argc + 1, sizeof *sh);
    size_t n = 0;
    ds_info m = {0};
    if (!sh)
        return EXIT_INTERNAL;
    const cli_opt opts[] = {{"--out", CLI_STRING, .dest = &out}, {"--quiet", CLI_FLAG, .dest = &quiet}};
    const cli_command cmd = {"merge", cli_usage_merge, opts, 2, CLI_ANY};
    const char **operands;
    int prc = cli_parse(&cmd, argc, argv, &operands, &n);
    if (prc != CLI_GO) {
        free(sh);
        return prc;
    }
    for (size_t i = 0; i < n; i++)
        sh[i].dir = operands[i];
    free(operands);
    if (!out || !n) {
        free(sh);
        return cli_fail_usage("merge", !out ? "--out DIR is required"
                                            : "at least one shard folder is required", NULL);
    }
    double t0 = now();
    struct stat ost;
    int out_exists = stat(out, &ost) == 0;
    for (size_t i = 0; i < n; i++) {
        struct stat st;
        char *manifest = ds_printf("%s/dataset.json", sh[i].dir);
        if (out_exists && stat(sh[i].dir, &st) == 0 && st.st_dev == ost.st_dev &&
            st.st_ino == ost.st_ino) {
            fprintf(stderr, "synthpipe merge: %s: the output folder cannot be one of the shards\n",
                    out);
            rc = EXIT_BAD_INPUT;
        } else if (ds_info_read(sh[i].dir, &sh[i].info, 1) != 0) {
            fprintf(stderr, "synthpipe merge: %s: not a folder written by synthpipe run "
                            "(no readable .synthpipe/run and .synthpipe/frames)\n",
                    sh[i].dir);
            rc = EXIT_BAD_INPUT;
        } else if (!manifest || !ds_exists(manifest)) {
            fprintf(stderr, "synthpipe merge: %s: the shard is not finished (no dataset.json); "
                            "run its synthpipe run command again\n",
                    sh[i].dir);
            rc = EXIT_BAD_INPUT;
        } else if (i > 0 && (strcmp(sh[i].info.scenario_sha256, sh[0].info.scenario_sha256) ||
                             strcmp(sh[i].info.database_sha256, sh[0].info.database_sha256) ||
                             sh[i].info.spp != sh[0].info.spp ||
                             !same_groups(&sh[i].info, &sh[0].info))) {
            fprintf(stderr, "synthpipe merge: %s was run from another scenario, database or "
                            "--spp than %s\n",
                    sh[i].dir, sh[0].dir);
            rc = EXIT_BAD_INPUT;
        }
        free(manifest);
        if (rc != EXIT_OK)
            goto done;
    }
    qsort(sh, n, sizeof *sh, cmp_shard);
    /* the shards' frames must be 1..T, each once */
    uint64_t next = 1;
    for (size_t i = 0; i < n; i++) {
        for (size_t k = 0; k < sh[i].info.frame_count; k++) {
            uint64_t id = sh[i].info.frames[k].id;
            if (id != next) {
                if (id < next)
                    fprintf(stderr, "synthpipe merge: frame %llu is in %s and in an earlier "
                                    "shard\n",
                            (unsigned long long)id, sh[i].dir);
                else
                    fprintf(stderr, "synthpipe merge: frames %llu to %llu are in none of the "
                                    "shards given\n",
                            (unsigned long long)next, (unsigned long long)id - 1);
                rc = EXIT_BAD_INPUT;
                goto done;
            }
            next++;
        }
    }
    if (next != sh[0].info.frames_total + 1) {
        fprintf(stderr, "synthpipe merge: frames %llu to %llu are in none of the shards given\n",
                (unsigned long long)next, (unsigned long long)sh[0].info.frames_total);
        rc = EXIT_BAD_INPUT;
        goto done;
    }
    /* the merged dataset: the first shard's inputs, every frame, no shard */
    const ds_info *s0 = &sh[0].info;
    memcpy(m.scenario_sha256, s0->scenario_sha256, sizeof m.scenario_sha256);
    memcpy(m.database_sha256, s0->database_sha256, sizeof m.database_sha256);
    m.scenario_name = strdup(s0->scenario_name);
    m.scenario_file = strdup(s0->scenario_file);
    m.database_name = strdup(s0->database_name);
    m.database_files = s0->database_files;
    m.spp = s0->spp;
    for (size_t g = 0; g < s0->group_count; g++)
        if (ds_info_add_group(&m, s0->groups[g].split, s0->groups[g].variant,
                              s0->groups[g].samples) != 0) {
            rc = EXIT_INTERNAL;
            goto done;
        }
    m.frames = calloc(s0->frames_total ? s0->frames_total : 1, sizeof *m.frames);
    if (!m.frames || !m.scenario_name || !m.scenario_file || !m.database_name) {
        rc = EXIT_INTERNAL;
        goto done;
    }
    for (size_t i = 0; i < n; i++)
        for (size_t k = 0; k < sh[i].info.frame_count; k++)
            m.frames[m.frame_count++] = sh[i].info.frames[k];
    if ((lock_fd = ds_lock("merge", out)) < 0) {
        rc = EXIT_INTERNAL;
        goto done;
    }
    ds_remove_temporaries(out);
    for (size_t g = 0; g <= m.group_count; g++) {
        char *d = g < m.group_count ? ds_printf("%s/%s", out, m.groups[g].folder)
                                    : ds_printf("%s/.synthpipe", out);
        if (d)
            ds_remove_temporaries(d);
        free(d);
    }
    char *manifest = ds_printf("%s/dataset.json", out);
    if (manifest)
        unlink(manifest);
    free(manifest);
    if (ds_info_write(&m, out) != 0) {
        fprintf(stderr, "%s/.synthpipe: cannot write: %s\n", out, strerror(errno));
        rc = EXIT_INTERNAL;
        goto done;
    }
    size_t f = 0;
    for (size_t i = 0; i < n; i++) {
        for (size_t k = 0; k < sh[i].info.frame_count; k++, f++) {
            int bad_input = 0;
            if (merge_frame(&m, &m.frames[f], sh[i].dir, out, &bad_input) != 0) {
                rc = bad_input ? EXIT_BAD_INPUT : EXIT_INTERNAL;
                goto done;
            }
        }
    }
    for (size_t g = 0; g < m.group_count; g++) {
        const char *bad = NULL;
        if (ds_write_coco(&m, out, g, &bad) != 0) {
            fprintf(stderr, "%s: cannot write or read: %s\n", bad ? bad : out, strerror(errno));
            rc = EXIT_INTERNAL;
            goto done;
        }
    }
    uint64_t done_n = 0, failed_n = 0;
    if (ds_write_manifest(&m, out, &done_n, &failed_n) != 0) {
        fprintf(stderr, "%s/dataset.json: cannot write: %s\n", out, strerror(errno));
        rc = EXIT_INTERNAL;
        goto done;
    }
    if (!quiet) {
        char t[32];
        format_duration(t, sizeof t, now() - t0);
        printf("synthpipe merge: %zu shards, %llu frames into %s in %s (%llu done, %llu "
               "failed)\n",
               n, (unsigned long long)m.frame_count, out, t, (unsigned long long)done_n,
               (unsigned long long)failed_n);
    }
    if (failed_n) {
        fprintf(stderr, "synthpipe merge: %llu of %llu frames failed (see %s/dataset.json)\n",
                (unsigned long long)failed_n, (unsigned long long)m.frame_count, out);
        rc = EXIT_FAILED_FRAMES;
    }
done:
    if (lock_fd >= 0)
        close(lock_fd);
    for (size_t i = 0; i < n; i++)
        ds_info_free(&sh[i].info);
    free(sh);
    ds_info_free(&m);
    return rc;
}
