/*
 * synthpipe - the command line (docs/cli.md).
 *
 * Exit status: 0 success, 2 bad input (arguments, database, scenario),
 * 1 an I/O or internal error.  Problems in files are printed as
 * file:line: message on standard error.  Nothing is written unless every
 * input is valid; every file is written to a temporary name and renamed.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "args.h"
#include "cli.h"
#include "synthpipe/database.h"
#include "synthpipe/images.h"
#include "synthpipe/manifest.h"
#include "synthpipe/numbers.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "synthpipe/status.h"
#include "synthpipe/version.h"

enum { EXIT_OK = 0, EXIT_INTERNAL = 1, EXIT_BAD_INPUT = 2 };

static const char usage_main[] =
    "usage: synthpipe COMMAND [ARGS]\n"
    "\n"
    "commands:\n"
    "  check    validate a materials database and scenarios\n"
    "  sample   resolve a scenario's samples into scene descriptions\n"
    "  run      scenario to finished dataset: sample, render, post, annotate (resumable)\n"
    "  merge    join the folders of sharded runs into one dataset\n"
    "  render   render scene descriptions: images, ground-truth passes, annotations\n"
    "  post     re-process rendered frames with other image processing (<post>)\n"
    "  post-fit estimate noise, blur and JPEG quality from photos as <post> elements\n"
    "  report   write an HTML report of a dataset (plots; Python)\n"
    "  yolo     write YOLO text labels of a dataset (Python)\n"
    "  import-kitti  a folder of the KITTI object benchmark into database backgrounds\n"
    "  help     show help for a command\n"
    "\n"
    "  synthpipe --version    print the version\n"
    "  synthpipe help COMMAND for a command's options (see also docs/cli.md)\n";

static const char usage_check[] =
    "usage: synthpipe check --db DIR [--scenario FILE]...\n"
    "\n"
    "Validates the materials database in DIR and each scenario against it\n"
    "(every split and variant).  Every problem is printed as file:line: message.\n"
    "Exit status 0 when everything is valid, 2 when a problem was found.\n";

static const char usage_sample[] =
    "usage: synthpipe sample SCENARIO --db DIR --out DIR [options]\n"
    "\n"
    "Resolves the scenario's samples into scene descriptions\n"
    "OUT/scene_NNNNNNNN.xml and a manifest listing them in render order.\n"
    "\n"
    "options:\n"
    "  --split NAME      sample one split (default: every split, each into OUT/NAME/)\n"
    "  --variant NAME    apply an ablation variant\n"
    "  --range A:B       only sample indices A <= i < B\n"
    "  --shard I/N       only the I-th of N contiguous slices of the render order\n"
    "  --print-vectors   print 'index x0 x1 ...' per sample (then --out is optional)\n"
    "  --quiet           no summary line\n";

char *cli_join_path(const char *dir, const char *name)
{
    size_t n = strlen(dir), m = strlen(name);
    int slash = n && dir[n - 1] == '/';
    char *r = malloc(n + m + 2);
    if (r)
        snprintf(r, n + m + 2, "%s%s%s", dir, slash ? "" : "/", name);
    return r;
}

static int exit_for(sp_status st)
{
    if (st == SP_OK)
        return EXIT_OK;
    if (st == SP_ERROR_INVALID_INPUT || st == SP_ERROR_NOT_FOUND)
        return EXIT_BAD_INPUT;
    return EXIT_INTERNAL;
}

static int report(sp_diagnostics *diag, sp_status st, const char *what)
{
    sp_diagnostics_print(diag, stderr);
    if (sp_diagnostics_count(diag) == 0 && st != SP_OK)
        fprintf(stderr, "synthpipe: %s: %s\n", what, sp_status_string(st));
    return exit_for(st);
}

/* check ------------------------------------------------------------------- */

/* Add the sampler's warnings to warn, each distinct one once. */
static void collect_warnings(const sp_sampler *s, sp_diagnostics *warn)
{
    const sp_diagnostics *w = sp_sampler_warnings(s);
    for (size_t i = 0; i < sp_diagnostics_count(w); i++) {
        int seen = 0;
        for (size_t k = 0; k < sp_diagnostics_count(warn) && !seen; k++)
            seen = sp_diagnostics_line(warn, k) == sp_diagnostics_line(w, i) &&
                   !strcmp(sp_diagnostics_message(warn, k), sp_diagnostics_message(w, i)) &&
                   !strcmp(sp_diagnostics_file(warn, k), sp_diagnostics_file(w, i));
        if (!seen)
            sp_diagnostics_add(warn, sp_diagnostics_file(w, i), sp_diagnostics_line(w, i),
                               sp_diagnostics_message(w, i));
    }
}

/* Bind one scenario for every split and variant; problems go to diag,
 * warnings (once each) to warn. */
static sp_status check_scenario(const sp_scenario *sc, const sp_database *db,
                                sp_diagnostics *diag, sp_diagnostics *warn,
                                uint64_t *samples)
{
    sp_status worst = SP_OK;
    size_t nsplit = sp_scenario_split_count(sc);
    size_t nvar = sp_scenario_variant_count(sc);
    *samples = 0;
    for (size_t i = 0; i < (nsplit ? nsplit : 1); i++) {
        for (size_t v = 0; v <= nvar; v++) {
            sp_sampler_options opt = SP_SAMPLER_OPTIONS_DEFAULT;
            opt.read_map = sp_image_read_map; /* a background's depth and occupancy maps */
            opt.split = nsplit ? sp_scenario_split_name(sc, i) : NULL;
            opt.variant = v ? sp_scenario_variant_name(sc, v - 1) : NULL;
            size_t before = sp_diagnostics_count(diag);
            sp_sampler *s = NULL;
            sp_status st = sp_sampler_new(sc, db, &opt, diag, &s);
            if (st == SP_OK && v == 0)
                *samples += sp_sampler_count(s);
            if (st == SP_OK)
                collect_warnings(s, warn);
            sp_sampler_free(s);
            if (st != SP_OK && worst == SP_OK)
                worst = st;
            /* The same binding problem shows in every variant: report the
             * base's problems once. */
            if (st != SP_OK && v == 0 && sp_diagnostics_count(diag) > before)
                break;
        }
    }
    return worst;
}

static int cmd_check(int argc, char **argv)
{
    const char *db_dir = NULL;
    const char **scen = calloc((size_t)argc + 1, sizeof *scen);
    size_t nscen = 0;
    if (!scen)
        return EXIT_INTERNAL;
    const cli_opt opts[] = {{"--db", CLI_STRING, .dest = &db_dir},
                            {"--scenario", CLI_STRINGS, .dest = scen, .count = &nscen}};
    const cli_command cmd = {"check", usage_check, opts, 2, 0};
    const char **operands;
    size_t noperands;
    int prc = cli_parse(&cmd, argc, argv, &operands, &noperands);
    free(operands);
    if (prc != CLI_GO) {
        free(scen);
        return prc;
    }
    if (!db_dir) {
        free(scen);
        return cli_fail_usage("check", "--db DIR is required", NULL);
    }
    sp_diagnostics *diag;
    if (sp_diagnostics_new(&diag) != SP_OK) {
        free(scen);
        return EXIT_INTERNAL;
    }
    sp_database *db = NULL;
    sp_status st = sp_database_open(db_dir, diag, &db);
    int rc = EXIT_OK;
    if (st != SP_OK) {
        rc = report(diag, st, db_dir);
        /* Scenarios are still parsed on their own, to report their syntax
         * problems too. */
        for (size_t i = 0; i < nscen; i++) {
            sp_diagnostics_clear(diag);
            sp_scenario *sc = NULL;
            sp_status s2 = sp_scenario_load(scen[i], diag, &sc);
            sp_diagnostics_print(diag, stderr);
            if (s2 != SP_OK && s2 != SP_ERROR_INVALID_INPUT)
                rc = EXIT_INTERNAL;
            sp_scenario_free(sc);
        }
        goto done;
    }
    /* the background images against their declared sizes (render library) */
    st = sp_database_check_backgrounds(db, diag);
    if (st != SP_OK) {
        rc = report(diag, st, db_dir);
        goto done;
    }
    {   /* backgrounds are named only where there are some */
        char bg[48] = "";
        if (sp_database_background_count(db))
            snprintf(bg, sizeof bg, " %zu backgrounds,", sp_database_background_count(db));
        printf("%s: %zu materials, %zu models, %zu environments,%s %zu classes: ok\n", db_dir,
               sp_database_material_count(db), sp_database_model_count(db),
               sp_database_environment_count(db), bg, sp_database_class_count(db));
    }
    {   /* warnings (e.g. nodes a graph material lost in the export) */
        sp_diagnostics *dw = NULL;
        if (sp_diagnostics_new(&dw) == SP_OK) {
            sp_database_warnings(db, dw);
            sp_diagnostics_print(dw, stderr);
            sp_diagnostics_free(dw);
        }
    }
    for (size_t i = 0; i < nscen; i++) {
        sp_diagnostics_clear(diag);
        sp_scenario *sc = NULL;
        st = sp_scenario_load(scen[i], diag, &sc);
        uint64_t samples = 0;
        sp_diagnostics *warn = NULL;
        if (st == SP_OK && sp_diagnostics_new(&warn) != SP_OK)
            st = SP_ERROR_OUT_OF_MEMORY;
        if (st == SP_OK)
            st = check_scenario(sc, db, diag, warn, &samples);
        sp_diagnostics_print(warn, stderr);
        sp_diagnostics_free(warn);
        if (st != SP_OK) {
            int r = report(diag, st, scen[i]);
            if (rc == EXIT_OK || r == EXIT_INTERNAL)
                rc = r;
        } else {
            printf("%s: %llu samples, %u dimensions, %zu parameters, %zu splits, %zu variants: ok\n",
                   scen[i], (unsigned long long)samples, sp_scenario_dimensions(sc),
                   sp_scenario_param_count(sc), sp_scenario_split_count(sc),
                   sp_scenario_variant_count(sc));
        }
        sp_scenario_free(sc);
    }
done:
    sp_database_free(db);
    sp_diagnostics_free(diag);
    free(scen);
    return rc;
}

/* sample ------------------------------------------------------------------ */

typedef struct sample_args {
    const char *scenario, *db, *out, *split, *variant;
    int has_range, has_shard, print_vectors, quiet;
    uint64_t range_a, range_b, shard_i, shard_n;
} sample_args;

/* This machine's memory in bytes, 0 when unknown. */
static uint64_t physical_memory(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
    return pages > 0 && size > 0 ? (uint64_t)pages * (uint64_t)size : 0;
}

static sp_status write_split(const sample_args *a, const sp_scenario *sc,
                             sp_sampler *s, const char *split_name,
                             const char *out_dir, sp_diagnostics *diag, int *rc)
{
    uint64_t count = sp_sampler_count(s);
    uint32_t dims = sp_sampler_dimensions(s);
    /* --range keeps indices in [A, B), in render order: only the range is
     * ordered (work and memory proportional to the range). */
    uint64_t lo = 0, n = count;
    if (a->has_range) {
        lo = a->range_a < count ? a->range_a : count;
        n = (a->range_b < count ? a->range_b : count) - lo;
    }
    uint64_t *order = NULL;
    double *u = NULL;
    sp_manifest *manifest = NULL;
    sp_status st = SP_OK;
    uint64_t need = sp_sampler_order_bytes(s, n), have = physical_memory();
    if (have && need > have) {
        fprintf(stderr, "synthpipe sample: %s: ordering %llu samples needs %.1f GiB, more than "
                        "this machine's memory (%.1f GiB); sample it in ranges (--range A:B)\n",
                sp_scenario_path(sc), (unsigned long long)n, (double)need / 1073741824.0,
                (double)have / 1073741824.0);
        *rc = EXIT_INTERNAL;
        st = SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    order = n <= SIZE_MAX / sizeof *order ? malloc((n ? n : 1) * sizeof *order) : NULL;
    u = malloc((dims ? dims : 1) * sizeof *u);
    if (!order || !u) {
        st = SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    if ((st = sp_sampler_order_range(s, lo, n, order)) != SP_OK)
        goto done;
    uint64_t first = 0, last = n;
    if (a->has_shard) {
        first = n * a->shard_i / a->shard_n;
        last = n * (a->shard_i + 1) / a->shard_n;
    }
    if (out_dir) {
        st = sp_manifest_create(out_dir, sp_scenario_name(sc), split_name, a->variant, count,
                                dims, diag, &manifest);
        if (st == SP_OK && a->has_range)
            st = sp_manifest_set_range(manifest, a->range_a, a->range_b);
        if (st == SP_OK && a->has_shard)
            st = sp_manifest_set_shard(manifest, a->shard_i, a->shard_n);
        if (st != SP_OK) {
            *rc = exit_for(st);
            goto done;
        }
    }
    if (a->print_vectors && split_name && !a->split)
        printf("# split %s\n", split_name);
    for (uint64_t k = first; k < last; k++) {
        uint64_t idx = order[k];
        if (a->print_vectors) {
            if ((st = sp_sampler_vector(s, idx, u)) != SP_OK)
                goto done;
            printf("%llu", (unsigned long long)idx);
            for (uint32_t d = 0; d < dims; d++) {
                char t[SP_DOUBLE_BUFSIZE];
                sp_format_double(t, u[d]);
                printf(" %s", t);
            }
            putchar('\n');
        }
        if (!out_dir)
            continue;
        sp_scene *scene = NULL;
        if ((st = sp_sampler_resolve(s, idx, &scene)) != SP_OK)
            goto done;
        st = sp_manifest_add_scene(manifest, scene, diag);
        sp_scene_free(scene);
        if (st != SP_OK) {
            *rc = exit_for(st);
            goto done;
        }
    }
    if (out_dir) {
        char mname[96];
        if (a->has_shard)
            snprintf(mname, sizeof mname, "manifest-shard-%llu-of-%llu.xml",
                     (unsigned long long)a->shard_i, (unsigned long long)a->shard_n);
        else
            snprintf(mname, sizeof mname, "manifest.xml");
        st = sp_manifest_write(manifest, mname, diag);
        if (st != SP_OK) {
            *rc = exit_for(st);
            goto done;
        }
        if (!a->quiet)
            fprintf(stderr, "synthpipe sample: %llu scene descriptions in %s\n",
                    (unsigned long long)(last - first), out_dir);
    }
done:
    free(order);
    free(u);
    sp_manifest_free(manifest);
    return st;
}

static int cmd_sample(int argc, char **argv)
{
    sample_args a = {0};
    const cli_opt opts[] = {
        {"--db", CLI_STRING, .dest = &a.db},
        {"--out", CLI_STRING, .dest = &a.out},
        {"--split", CLI_STRING, .dest = &a.split},
        {"--variant", CLI_STRING, .dest = &a.variant},
        {"--range", CLI_RANGE, .dest = &a.range_a, .dest2 = &a.range_b, .given = &a.has_range},
        {"--shard", CLI_SHARD, .dest = &a.shard_i, .dest2 = &a.shard_n, .given = &a.has_shard},
        {"--print-vectors", CLI_FLAG, .dest = &a.print_vectors},
        {"--quiet", CLI_FLAG, .dest = &a.quiet}};
    const cli_command cmd = {"sample", usage_sample, opts, sizeof opts / sizeof *opts, 1};
    const char **operands;
    size_t noperands;
    int prc = cli_parse(&cmd, argc, argv, &operands, &noperands);
    if (prc != CLI_GO)
        return prc;
    a.scenario = operands[0];
    free(operands);
    if (!a.scenario)
        return cli_fail_usage("sample", "a SCENARIO file is required", NULL);
    if (!a.db)
        return cli_fail_usage("sample", "--db DIR is required", NULL);
    if (!a.out && !a.print_vectors)
        return cli_fail_usage("sample", "--out DIR is required (or --print-vectors)", NULL);

    sp_diagnostics *diag;
    if (sp_diagnostics_new(&diag) != SP_OK)
        return EXIT_INTERNAL;
    sp_database *db = NULL;
    sp_scenario *sc = NULL;
    sp_sampler **samplers = NULL;
    size_t nsamplers = 0;
    int rc = EXIT_OK;
    sp_status st = sp_database_open(a.db, diag, &db);
    sp_status st2 = sp_scenario_load(a.scenario, diag, &sc);
    if (st != SP_OK || st2 != SP_OK) {
        rc = report(diag, st != SP_OK ? st : st2, st != SP_OK ? a.db : a.scenario);
        if (st == SP_OK && st2 != SP_OK)
            rc = exit_for(st2);
        goto done;
    }
    /* Bind every split to be written before writing anything. */
    size_t nsplit = sp_scenario_split_count(sc);
    int all_splits = nsplit > 0 && !a.split;
    nsamplers = all_splits ? nsplit : 1;
    samplers = calloc(nsamplers, sizeof *samplers);
    if (!samplers) {
        rc = EXIT_INTERNAL;
        goto done;
    }
    for (size_t i = 0; i < nsamplers; i++) {
        sp_sampler_options opt = SP_SAMPLER_OPTIONS_DEFAULT;
        opt.read_map = sp_image_read_map; /* a background's depth and occupancy maps */
        opt.split = all_splits ? sp_scenario_split_name(sc, i) : a.split;
        opt.variant = a.variant;
        st = sp_sampler_new(sc, db, &opt, diag, &samplers[i]);
        if (st != SP_OK) {
            rc = report(diag, st, a.scenario);
            goto done;
        }
    }
    for (size_t i = 0; i < nsamplers; i++) {
        const char *split_name = all_splits ? sp_scenario_split_name(sc, i) : a.split;
        char *dir = NULL;
        if (a.out) {
            dir = all_splits ? cli_join_path(a.out, split_name) : strdup(a.out);
            if (!dir) {
                rc = EXIT_INTERNAL;
                goto done;
            }
        }
        st = write_split(&a, sc, samplers[i], split_name, dir, diag, &rc);
        free(dir);
        if (st != SP_OK) {
            if (rc == EXIT_OK)
                rc = report(diag, st, a.scenario);
            else
                sp_diagnostics_print(diag, stderr);
            goto done;
        }
    }
done:
    for (size_t i = 0; i < nsamplers && samplers; i++)
        sp_sampler_free(samplers[i]);
    free(samplers);
    sp_scenario_free(sc);
    sp_database_free(db);
    sp_diagnostics_free(diag);
    if (fflush(stdout) != 0 && rc == EXIT_OK)
        rc = EXIT_INTERNAL;
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fputs(usage_main, stderr);
        return EXIT_BAD_INPUT;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--version") || !strcmp(cmd, "version")) {
        printf("synthpipe %s\n", sp_version_string());
        return EXIT_OK;
    }
    if (!strcmp(cmd, "help") || !strcmp(cmd, "--help") || !strcmp(cmd, "-h")) {
        const char *topic = argc > 2 ? argv[2] : NULL;
        if (!topic)
            fputs(usage_main, stdout);
        else if (!strcmp(topic, "check"))
            fputs(usage_check, stdout);
        else if (!strcmp(topic, "sample"))
            fputs(usage_sample, stdout);
        else if (!strcmp(topic, "render"))
            fputs(cli_usage_render, stdout);
        else if (!strcmp(topic, "post"))
            fputs(cli_usage_post, stdout);
        else if (!strcmp(topic, "post-fit"))
            fputs(cli_usage_post_fit, stdout);
        else if (!strcmp(topic, "run"))
            fputs(cli_usage_run, stdout);
        else if (!strcmp(topic, "merge"))
            fputs(cli_usage_merge, stdout);
        else if (!strcmp(topic, "report"))
            fputs(cli_usage_report, stdout);
        else if (!strcmp(topic, "yolo"))
            fputs(cli_usage_yolo, stdout);
        else if (!strcmp(topic, "import-kitti"))
            fputs(cli_usage_import_kitti, stdout);
        else {
            fprintf(stderr, "synthpipe help: unknown command '%s'\n", topic);
            return EXIT_BAD_INPUT;
        }
        return EXIT_OK;
    }
    if (!strcmp(cmd, "check"))
        return cmd_check(argc - 2, argv + 2);
    if (!strcmp(cmd, "sample"))
        return cmd_sample(argc - 2, argv + 2);
    if (!strcmp(cmd, "render"))
        return cli_cmd_render(argc - 2, argv + 2);
    if (!strcmp(cmd, "post"))
        return cli_cmd_post(argc - 2, argv + 2);
    if (!strcmp(cmd, "post-fit"))
        return cli_cmd_post_fit(argc - 2, argv + 2);
    if (!strcmp(cmd, "run"))
        return cli_cmd_run(argc - 2, argv + 2);
    if (!strcmp(cmd, "merge"))
        return cli_cmd_merge(argc - 2, argv + 2);
    if (!strcmp(cmd, "report"))
        return cli_cmd_python("report", "report", cli_usage_report, argc - 2, argv + 2);
    if (!strcmp(cmd, "yolo"))
        return cli_cmd_python("yolo", "yolo", cli_usage_yolo, argc - 2, argv + 2);
    if (!strcmp(cmd, "import-kitti"))
        return cli_cmd_import_kitti(argc - 2, argv + 2);
    fprintf(stderr, "synthpipe: unknown command '%s'\n%s", cmd, usage_main);
    return EXIT_BAD_INPUT;
}
