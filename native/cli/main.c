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

#include "cli.h"
#include "base/internal.h"
#include "sp_version.h"
#include "synthpipe/database.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "synthpipe/status.h"

enum { EXIT_OK = 0, EXIT_INTERNAL = 1, EXIT_BAD_INPUT = 2 };

static const char usage_main[] =
    "usage: synthpipe COMMAND [ARGS]\n"
    "\n"
    "commands:\n"
    "  check    validate a materials database and scenarios\n"
    "  sample   resolve a scenario's samples into scene descriptions\n"
    "  render   render scene descriptions: images, ground-truth passes, annotations\n"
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

int sp__fail_usage(const char *cmd, const char *msg, const char *arg)
{
    if (arg)
        fprintf(stderr, "synthpipe %s: %s '%s'\n", cmd, msg, arg);
    else
        fprintf(stderr, "synthpipe %s: %s\n", cmd, msg);
    fprintf(stderr, "Try 'synthpipe help %s'.\n", cmd);
    return EXIT_BAD_INPUT;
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

/* Parse "A:B" or "I/N" into two unsigned numbers. */
static int parse_pair(const char *s, char sep, uint64_t *a, uint64_t *b)
{
    const char *m = strchr(s, sep);
    if (!m || m == s || !m[1])
        return -1;
    char *left = sp__strndup(s, (size_t)(m - s));
    if (!left)
        return -1;
    int64_t x, y;
    int ok = sp__parse_int64(left, &x) == 0 && sp__parse_int64(m + 1, &y) == 0 &&
             x >= 0 && y >= 0 && strspn(left, "0123456789") == strlen(left) &&
             strspn(m + 1, "0123456789") == strlen(m + 1);
    free(left);
    if (!ok)
        return -1;
    *a = (uint64_t)x;
    *b = (uint64_t)y;
    return 0;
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
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(usage_check, stdout);
            free(scen);
            return EXIT_OK;
        } else if (!strcmp(argv[i], "--db") && i + 1 < argc) {
            db_dir = argv[++i];
        } else if (!strcmp(argv[i], "--scenario") && i + 1 < argc) {
            scen[nscen++] = argv[++i];
        } else if (!strcmp(argv[i], "--db") || !strcmp(argv[i], "--scenario")) {
            free(scen);
            return sp__fail_usage("check", "missing value for", argv[i]);
        } else {
            free(scen);
            return sp__fail_usage("check", "unexpected argument", argv[i]);
        }
    }
    if (!db_dir) {
        free(scen);
        return sp__fail_usage("check", "--db DIR is required", NULL);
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
    printf("%s: %zu materials, %zu models, %zu environments, %zu classes: ok\n",
           db_dir, sp_database_material_count(db), sp_database_model_count(db),
           sp_database_environment_count(db), sp_database_class_count(db));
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

static sp_status write_split(const sample_args *a, const sp_scenario *sc,
                             sp_sampler *s, const char *split_name,
                             const char *out_dir, int *rc)
{
    uint64_t count = sp_sampler_count(s);
    uint32_t dims = sp_sampler_dimensions(s);
    uint64_t *order = malloc((count ? count : 1) * sizeof *order);
    double *u = malloc(dims * sizeof *u);
    sp__buf manifest = {0};
    sp_status st = SP_OK;
    if (!order || !u) {
        st = SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    if ((st = sp_sampler_order(s, order)) != SP_OK)
        goto done;
    /* --range keeps indices in [A, B), in render order. */
    uint64_t n = 0;
    for (uint64_t i = 0; i < count; i++)
        if (!a->has_range || (order[i] >= a->range_a && order[i] < a->range_b))
            order[n++] = order[i];
    uint64_t first = 0, last = n;
    if (a->has_shard) {
        first = n * a->shard_i / a->shard_n;
        last = n * (a->shard_i + 1) / a->shard_n;
    }
    if (out_dir && (st = sp__mkdirs(out_dir)) != SP_OK) {
        fprintf(stderr, "synthpipe sample: %s: cannot create the folder: %s\n",
                out_dir, strerror(errno));
        *rc = EXIT_INTERNAL;
        goto done;
    }
    sp__buf_puts(&manifest, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<manifest format=\"1\"");
    sp__buf_puts(&manifest, " scenario=\"");
    sp__buf_xml_escaped(&manifest, sp_scenario_name(sc));
    sp__buf_puts(&manifest, "\"");
    if (split_name) {
        sp__buf_puts(&manifest, " split=\"");
        sp__buf_xml_escaped(&manifest, split_name);
        sp__buf_puts(&manifest, "\"");
    }
    if (a->variant) {
        sp__buf_puts(&manifest, " variant=\"");
        sp__buf_xml_escaped(&manifest, a->variant);
        sp__buf_puts(&manifest, "\"");
    }
    sp__buf_printf(&manifest, " samples=\"%llu\" dimensions=\"%u\"",
                   (unsigned long long)count, dims);
    if (a->has_range)
        sp__buf_printf(&manifest, " range=\"%llu:%llu\"", (unsigned long long)a->range_a,
                       (unsigned long long)a->range_b);
    if (a->has_shard)
        sp__buf_printf(&manifest, " shard=\"%llu/%llu\"", (unsigned long long)a->shard_i,
                       (unsigned long long)a->shard_n);
    sp__buf_puts(&manifest, ">\n");
    if (a->print_vectors && split_name && !a->split)
        printf("# split %s\n", split_name);
    for (uint64_t k = first; k < last; k++) {
        uint64_t idx = order[k];
        if (a->print_vectors) {
            if ((st = sp_sampler_vector(s, idx, u)) != SP_OK)
                goto done;
            printf("%llu", (unsigned long long)idx);
            for (uint32_t d = 0; d < dims; d++) {
                char t[32];
                sp__format_double(t, u[d]);
                printf(" %s", t);
            }
            putchar('\n');
        }
        if (!out_dir)
            continue;
        sp_scene *scene = NULL;
        if ((st = sp_sampler_resolve(s, idx, &scene)) != SP_OK)
            goto done;
        const char *xml;
        size_t len;
        st = sp_scene_xml(scene, &xml, &len);
        char name[40];
        snprintf(name, sizeof name, "scene_%08llu.xml", (unsigned long long)idx);
        char *path = st == SP_OK ? sp__path_join(out_dir, name) : NULL;
        if (st == SP_OK && !path)
            st = SP_ERROR_OUT_OF_MEMORY;
        if (st == SP_OK && (st = sp__write_file_atomic(path, xml, len)) != SP_OK) {
            fprintf(stderr, "synthpipe sample: %s: cannot write: %s\n", path, strerror(errno));
            *rc = EXIT_INTERNAL;
        }
        free(path);
        sp_scene_free(scene);
        if (st != SP_OK)
            goto done;
        sp__buf_printf(&manifest, "  <scene index=\"%llu\" file=\"%s\"/>\n",
                       (unsigned long long)idx, name);
    }
    sp__buf_puts(&manifest, "</manifest>\n");
    if (manifest.failed) {
        st = SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    if (out_dir) {
        char mname[96];
        if (a->has_shard)
            snprintf(mname, sizeof mname, "manifest-shard-%llu-of-%llu.xml",
                     (unsigned long long)a->shard_i, (unsigned long long)a->shard_n);
        else
            snprintf(mname, sizeof mname, "manifest.xml");
        char *mpath = sp__path_join(out_dir, mname);
        if (!mpath) {
            st = SP_ERROR_OUT_OF_MEMORY;
            goto done;
        }
        st = sp__write_file_atomic(mpath, manifest.data, manifest.len);
        if (st != SP_OK) {
            fprintf(stderr, "synthpipe sample: %s: cannot write: %s\n", mpath, strerror(errno));
            *rc = EXIT_INTERNAL;
        }
        free(mpath);
        if (st == SP_OK && !a->quiet)
            fprintf(stderr, "synthpipe sample: %llu scene descriptions in %s\n",
                    (unsigned long long)(last - first), out_dir);
    }
done:
    free(order);
    free(u);
    sp__buf_free(&manifest);
    return st;
}

static int cmd_sample(int argc, char **argv)
{
    sample_args a = {0};
    for (int i = 0; i < argc; i++) {
        const char *o = argv[i];
        int has_val = i + 1 < argc;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            fputs(usage_sample, stdout);
            return EXIT_OK;
        } else if (!strcmp(o, "--db") && has_val) {
            a.db = argv[++i];
        } else if (!strcmp(o, "--out") && has_val) {
            a.out = argv[++i];
        } else if (!strcmp(o, "--split") && has_val) {
            a.split = argv[++i];
        } else if (!strcmp(o, "--variant") && has_val) {
            a.variant = argv[++i];
        } else if (!strcmp(o, "--range") && has_val) {
            a.has_range = 1;
            if (parse_pair(argv[++i], ':', &a.range_a, &a.range_b) != 0 || a.range_a > a.range_b)
                return sp__fail_usage("sample", "--range needs A:B with 0 <= A <= B, got", argv[i]);
        } else if (!strcmp(o, "--shard") && has_val) {
            a.has_shard = 1;
            if (parse_pair(argv[++i], '/', &a.shard_i, &a.shard_n) != 0 || a.shard_n == 0 ||
                a.shard_i >= a.shard_n)
                return sp__fail_usage("sample", "--shard needs I/N with 0 <= I < N, got", argv[i]);
        } else if (!strcmp(o, "--print-vectors")) {
            a.print_vectors = 1;
        } else if (!strcmp(o, "--quiet")) {
            a.quiet = 1;
        } else if (o[0] == '-' && o[1]) {
            static const char *const with_value[] = {"--db", "--out", "--split",
                                                     "--variant", "--range", "--shard"};
            int known = 0;
            for (size_t k = 0; k < sizeof with_value / sizeof *with_value; k++)
                known |= !strcmp(o, with_value[k]);
            return sp__fail_usage("sample", known ? "missing value for" : "unknown option", o);
        } else if (!a.scenario) {
            a.scenario = o;
        } else {
            return sp__fail_usage("sample", "unexpected argument", o);
        }
    }
    if (!a.scenario)
        return sp__fail_usage("sample", "a SCENARIO file is required", NULL);
    if (!a.db)
        return sp__fail_usage("sample", "--db DIR is required", NULL);
    if (!a.out && !a.print_vectors)
        return sp__fail_usage("sample", "--out DIR is required (or --print-vectors)", NULL);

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
            dir = all_splits ? sp__path_join(a.out, split_name) : sp__strdup(a.out);
            if (!dir) {
                rc = EXIT_INTERNAL;
                goto done;
            }
        }
        st = write_split(&a, sc, samplers[i], split_name, dir, &rc);
        free(dir);
        if (st != SP_OK) {
            if (rc == EXIT_OK)
                rc = report(diag, st, a.scenario);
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
        printf("synthpipe %s\n", SP__VERSION_STRING);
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
            fputs(sp__usage_render, stdout);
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
        return sp__cmd_render(argc - 2, argv + 2);
    fprintf(stderr, "synthpipe: unknown command '%s'\n%s", cmd, usage_main);
    return EXIT_BAD_INPUT;
}
