/* test_cli_options.c - the table-driven option parser of the command line
 * (cli_parse, native/cli/args.c): every kind in both forms, the messages
 * and exit statuses of bad values, help, operands. */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "args.h"

typedef struct values {
    const char *db;
    int quiet, has_range;
    uint32_t spp, camera;
    uint64_t first, range_a, range_b, shard_i, shard_n;
    double height;
    const char *list[16];
    size_t nlist;
    const char *tags;
} values;

static int no_x(const char *v)
{
    return strchr(v, 'x') ? -1 : 0;
}

static char captured[4096];

/* cli_parse over the test table with stdout and stderr captured (into
 * captured: stdout first, then stderr). */
static int run(values *o, size_t max_operands, int argc, char **argv, const char ***ops,
               size_t *n)
{
    memset(o, 0, sizeof *o);
    o->height = 1.5;
    const cli_opt opts[] = {
        {"--db", CLI_STRING, .dest = &o->db},
        {"--quiet", CLI_FLAG, .dest = &o->quiet},
        {"--spp", CLI_POSITIVE_U32, .dest = &o->spp},
        {"--camera", CLI_U32, .dest = &o->camera, .max = 3, .bad = "--camera needs 0 to 3, got"},
        {"--first", CLI_U64, .dest = &o->first},
        {"--height", CLI_DOUBLE, .dest = &o->height},
        {"--range", CLI_RANGE, .dest = &o->range_a, .dest2 = &o->range_b,
         .given = &o->has_range},
        {"--shard", CLI_SHARD, .dest = &o->shard_i, .dest2 = &o->shard_n},
        {"--item", CLI_STRINGS, .dest = o->list, .count = &o->nlist},
        {"--tags", CLI_STRING, .dest = &o->tags, .check = no_x, .bad = "--tags without x, got"},
    };
    const cli_command cmd = {"test", "usage: synthpipe test\n", opts,
                             sizeof opts / sizeof *opts, max_operands};
    fflush(stdout);
    fflush(stderr);
    FILE *tmp = tmpfile();
    assert_non_null(tmp);
    int out = dup(1), err = dup(2);
    dup2(fileno(tmp), 1);
    dup2(fileno(tmp), 2);
    int rc = cli_parse(&cmd, argc, argv, ops, n);
    fflush(stdout);
    fflush(stderr);
    dup2(out, 1);
    dup2(err, 2);
    close(out);
    close(err);
    rewind(tmp);
    size_t len = fread(captured, 1, sizeof captured - 1, tmp);
    captured[len] = '\0';
    fclose(tmp);
    return rc;
}

static void test_kinds_in_both_forms(void **state)
{
    (void)state;
    char *argv[] = {"a.xml", "--db", "x y", "--quiet", "--spp=16", "--camera", "3",
                    "--first=18446744073709551615", "--height", "-0.25", "--range=2:5",
                    "--shard", "1/4", "--item", "p", "--item=q", "--tags=ab", "b.xml",
                    "--db=", NULL};
    values o;
    const char **ops;
    size_t n;
    assert_int_equal(run(&o, CLI_ANY, 19, argv, &ops, &n), CLI_GO);
    assert_string_equal(captured, "");
    assert_string_equal(o.db, "");           /* the last one given */
    assert_int_equal(o.quiet, 1);
    assert_int_equal(o.spp, 16);
    assert_int_equal(o.camera, 3);
    assert_true(o.first == UINT64_MAX);
    assert_true(o.height == -0.25);
    assert_int_equal(o.has_range, 1);
    assert_true(o.range_a == 2 && o.range_b == 5);
    assert_true(o.shard_i == 1 && o.shard_n == 4);
    assert_int_equal(o.nlist, 2);
    assert_string_equal(o.list[0], "p");
    assert_string_equal(o.list[1], "q");
    assert_string_equal(o.tags, "ab");
    assert_int_equal(n, 2);
    assert_string_equal(ops[0], "a.xml");
    assert_string_equal(ops[1], "b.xml");
    assert_null(ops[2]);
    free(ops);
}

static void test_defaults_stay(void **state)
{
    (void)state;
    char *argv[] = {NULL};
    values o;
    const char **ops;
    size_t n;
    assert_int_equal(run(&o, 1, 0, argv, &ops, &n), CLI_GO);
    assert_int_equal(n, 0);
    assert_null(ops[0]);
    assert_null(o.db);
    assert_int_equal(o.has_range, 0);
    assert_true(o.height == 1.5);
    free(ops);
}

/* One bad argument list: exit status and the whole message. */
static void expect(int want_rc, const char *want, int argc, char **argv)
{
    values o;
    const char **ops = (const char **)argv;
    size_t n = 99;
    assert_int_equal(run(&o, 1, argc, argv, &ops, &n), want_rc);
    assert_string_equal(captured, want);
    assert_null(ops);
    assert_int_equal(n, 0);
}

static void test_bad_values(void **state)
{
    (void)state;
#define HINT "Try 'synthpipe help test'.\n"
    char *a1[] = {"--spp", "0"};
    expect(2, "synthpipe test: needs a positive integer: '--spp'\n" HINT, 2, a1);
    char *a2[] = {"--spp=4294967296"};
    expect(2, "synthpipe test: needs a positive integer: '--spp'\n" HINT, 1, a2);
    char *a3[] = {"--camera=4"};
    expect(2, "synthpipe test: --camera needs 0 to 3, got '4'\n" HINT, 1, a3);
    char *a4[] = {"--first", "-1"};
    expect(2, "synthpipe test: expected a number, got '-1'\n" HINT, 2, a4);
    char *a5[] = {"--height=1,5"};
    expect(2, "synthpipe test: expected a number, got '1,5'\n" HINT, 1, a5);
    char *a6[] = {"--range", "5:2"};
    expect(2, "synthpipe test: --range needs A:B with 0 <= A <= B, got '5:2'\n" HINT, 2, a6);
    char *a7[] = {"--shard=4/4"};
    expect(2, "synthpipe test: --shard needs I/N with 0 <= I < N, got '4/4'\n" HINT, 1, a7);
    char *a8[] = {"--tags", "axb"};
    expect(2, "synthpipe test: --tags without x, got 'axb'\n" HINT, 2, a8);
    char *a9[] = {"--quiet=1"};
    expect(2, "synthpipe test: option '--quiet' takes no value, got '1'\n" HINT, 1, a9);
    char *a10[] = {"--db"};
    expect(2, "synthpipe test: missing value for '--db'\n" HINT, 1, a10);
    char *a11[] = {"--bogus=1"};
    expect(2, "synthpipe test: unknown option '--bogus'\n" HINT, 1, a11);
    /* operands beyond the command's limit, reported where they stand */
    char *a12[] = {"a", "b", "--bogus"};
    expect(2, "synthpipe test: unexpected argument 'b'\n" HINT, 3, a12);
    /* the first mistake is the one reported */
    char *a13[] = {"--spp=0", "--camera=9"};
    expect(2, "synthpipe test: needs a positive integer: '--spp'\n" HINT, 2, a13);
#undef HINT
}

static void test_help_and_operands(void **state)
{
    (void)state;
    char *a1[] = {"--db=x", "--help", "--bogus"};
    expect(0, "usage: synthpipe test\n", 3, a1);
    char *a2[] = {"-h"};
    expect(0, "usage: synthpipe test\n", 1, a2);
    /* after "--" every argument is an operand; a lone "-" is one */
    char *a3[] = {"--", "--db", "-", NULL};
    values o;
    const char **ops;
    size_t n;
    assert_int_equal(run(&o, CLI_ANY, 3, a3, &ops, &n), CLI_GO);
    assert_int_equal(n, 2);
    assert_string_equal(ops[0], "--db");
    assert_string_equal(ops[1], "-");
    assert_null(o.db);
    free(ops);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kinds_in_both_forms),
        cmocka_unit_test(test_defaults_stay),
        cmocka_unit_test(test_bad_values),
        cmocka_unit_test(test_help_and_operands),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
