/* test_cli_args.c - the command line's shared parser (native/cli/args.c). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <string.h>

#include "args.h"

enum { DB, OUT, QUIET };
static const cli_option opts[] = {{"--db", 1}, {"--out", 1}, {"--quiet", 0}};

/* Parse argv; the kinds and values seen, in order. */
static int parse(int argc, char **argv, int *kinds, const char **values, int max)
{
    cli_parser p;
    cli_init(&p, "test", opts, 3, argc, argv);
    int n = 0;
    const char *v;
    for (int k; n < max && (k = cli_next(&p, &v)) != CLI_DONE;) {
        kinds[n] = k;
        values[n++] = v;
        if (k == CLI_ERROR)
            break;
    }
    return n;
}

static void test_both_forms(void **state)
{
    (void)state;
    char *argv[] = {"scene.xml", "--db", "a b", "--out=x=y", "--quiet", "--db=", "-", NULL};
    int kinds[16];
    const char *values[16];
    int n = parse(7, argv, kinds, values, 16);
    assert_int_equal(n, 6);
    assert_int_equal(kinds[0], CLI_OPERAND);
    assert_string_equal(values[0], "scene.xml");
    assert_int_equal(kinds[1], DB);
    assert_string_equal(values[1], "a b");
    assert_int_equal(kinds[2], OUT);
    assert_string_equal(values[2], "x=y");   /* only the first '=' splits */
    assert_int_equal(kinds[3], QUIET);
    assert_null(values[3]);
    assert_int_equal(kinds[4], DB);
    assert_string_equal(values[4], "");      /* --db= gives an empty value */
    assert_int_equal(kinds[5], CLI_OPERAND);
    assert_string_equal(values[5], "-");
}

static void test_values_that_look_like_options(void **state)
{
    (void)state;
    /* --opt VALUE takes the next argument whatever it is; -- ends the options */
    char *argv[] = {"--db", "--quiet", "--", "--out", "-h", NULL};
    int kinds[16];
    const char *values[16];
    int n = parse(5, argv, kinds, values, 16);
    assert_int_equal(n, 3);
    assert_int_equal(kinds[0], DB);
    assert_string_equal(values[0], "--quiet");
    assert_int_equal(kinds[1], CLI_OPERAND);
    assert_string_equal(values[1], "--out");
    assert_int_equal(kinds[2], CLI_OPERAND);
    assert_string_equal(values[2], "-h");
}

static void test_errors(void **state)
{
    (void)state;
    int kinds[16];
    const char *values[16];
    char *a1[] = {"--bogus=3", NULL};
    assert_int_equal(parse(1, a1, kinds, values, 16), 1);
    assert_int_equal(kinds[0], CLI_ERROR);
    char *a2[] = {"--out", NULL};
    assert_int_equal(parse(1, a2, kinds, values, 16), 1);
    assert_int_equal(kinds[0], CLI_ERROR);
    char *a3[] = {"--quiet=yes", NULL};
    assert_int_equal(parse(1, a3, kinds, values, 16), 1);
    assert_int_equal(kinds[0], CLI_ERROR);
    char *a4[] = {"--d", "x", NULL};   /* no abbreviations */
    assert_int_equal(parse(2, a4, kinds, values, 16), 1);
    assert_int_equal(kinds[0], CLI_ERROR);
    char *a5[] = {"-x", NULL};
    assert_int_equal(parse(1, a5, kinds, values, 16), 1);
    assert_int_equal(kinds[0], CLI_ERROR);
    char *a6[] = {"--help", NULL};
    assert_int_equal(parse(1, a6, kinds, values, 16), 1);
    assert_int_equal(kinds[0], CLI_HELP);
    char *a7[] = {"--db=x", "-h", NULL};
    assert_int_equal(parse(2, a7, kinds, values, 16), 2);
    assert_int_equal(kinds[1], CLI_HELP);
}

static void test_numbers(void **state)
{
    (void)state;
    uint64_t a = 0, b = 0;
    uint32_t u = 0;
    assert_int_equal(cli_parse_u64("18446744073709551615", &a), 0);
    assert_true(a == UINT64_MAX);
    assert_int_equal(cli_parse_u64("18446744073709551616", &a), -1);
    assert_int_equal(cli_parse_u64("-1", &a), -1);
    assert_int_equal(cli_parse_u64("+1", &a), -1);
    assert_int_equal(cli_parse_u64(" 1", &a), -1);
    assert_int_equal(cli_parse_u64("", &a), -1);
    assert_int_equal(cli_parse_u32("4294967295", &u), 0);
    assert_true(u == UINT32_MAX);
    assert_int_equal(cli_parse_u32("4294967296", &u), -1);
    assert_int_equal(cli_parse_pair("3:10", ':', &a, &b), 0);
    assert_true(a == 3 && b == 10);
    assert_int_equal(cli_parse_pair("1/4", '/', &a, &b), 0);
    assert_true(a == 1 && b == 4);
    assert_int_equal(cli_parse_pair(":4", ':', &a, &b), -1);
    assert_int_equal(cli_parse_pair("4:", ':', &a, &b), -1);
    assert_int_equal(cli_parse_pair("1:2:3", ':', &a, &b), -1);
    assert_int_equal(cli_parse_pair("12", ':', &a, &b), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_both_forms),
        cmocka_unit_test(test_values_that_look_like_options),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_numbers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
