/* args.c - the shared command-line parser (args.h). */
#include "args.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "synthpipe/numbers.h"

void cli_init(cli_parser *p, const char *cmd, const cli_option *options, size_t count,
              int argc, char **argv)
{
    p->cmd = cmd;
    p->options = options;
    p->count = count;
    p->argc = argc;
    p->argv = argv;
    p->next = 0;
    p->operands_only = 0;
}

int cli_fail_usage(const char *cmd, const char *msg, const char *arg)
{
    if (arg)
        fprintf(stderr, "synthpipe %s: %s '%s'\n", cmd, msg, arg);
    else
        fprintf(stderr, "synthpipe %s: %s\n", cmd, msg);
    fprintf(stderr, "Try 'synthpipe help %s'.\n", cmd);
    return 2;
}

int cli_next(cli_parser *p, const char **value)
{
    *value = NULL;
    if (p->next >= p->argc)
        return CLI_DONE;
    const char *a = p->argv[p->next++];
    if (p->operands_only || a[0] != '-' || a[1] == '\0') {
        *value = a;
        return CLI_OPERAND;
    }
    if (!strcmp(a, "--")) {
        p->operands_only = 1;
        return cli_next(p, value);
    }
    if (!strcmp(a, "-h") || !strcmp(a, "--help"))
        return CLI_HELP;
    const char *eq = a[1] == '-' ? strchr(a, '=') : NULL;
    size_t len = eq ? (size_t)(eq - a) : strlen(a);
    for (size_t k = 0; k < p->count; k++) {
        const cli_option *o = &p->options[k];
        if (strlen(o->name) != len || strncmp(o->name, a, len) != 0)
            continue;
        if (!o->takes_value) {
            if (eq) {
                fprintf(stderr, "synthpipe %s: option '%s' takes no value, got '%s'\n", p->cmd,
                        o->name, eq + 1);
                fprintf(stderr, "Try 'synthpipe help %s'.\n", p->cmd);
                return CLI_ERROR;
            }
            return (int)k;
        }
        if (eq) {
            *value = eq + 1;
            return (int)k;
        }
        if (p->next >= p->argc) {
            cli_fail_usage(p->cmd, "missing value for", o->name);
            return CLI_ERROR;
        }
        *value = p->argv[p->next++];
        return (int)k;
    }
    if (eq) {
        /* report the option's name, not its value */
        char name[128];
        snprintf(name, sizeof name, "%.*s", (int)(len < 120 ? len : 120), a);
        cli_fail_usage(p->cmd, "unknown option", name);
    } else {
        cli_fail_usage(p->cmd, "unknown option", a);
    }
    return CLI_ERROR;
}

int cli_parse_u64(const char *s, uint64_t *out)
{
    if (!s || !*s || strspn(s, "0123456789") != strlen(s))
        return -1;
    uint64_t v = 0;
    for (; *s; s++) {
        unsigned d = (unsigned)(*s - '0');
        if (v > (UINT64_MAX - d) / 10)
            return -1;
        v = v * 10 + d;
    }
    *out = v;
    return 0;
}

int cli_parse_u32(const char *s, uint32_t *out)
{
    uint64_t v;
    if (cli_parse_u64(s, &v) != 0 || v > UINT32_MAX)
        return -1;
    *out = (uint32_t)v;
    return 0;
}

int cli_parse_pair(const char *s, char sep, uint64_t *a, uint64_t *b)
{
    const char *m = s ? strchr(s, sep) : NULL;
    if (!m || m == s || !m[1] || (size_t)(m - s) >= 32)
        return -1;
    char left[32];
    memcpy(left, s, (size_t)(m - s));
    left[m - s] = '\0';
    uint64_t x, y;
    if (cli_parse_u64(left, &x) != 0 || cli_parse_u64(m + 1, &y) != 0)
        return -1;
    *a = x;
    *b = y;
    return 0;
}

/* One option's value into its destination; 0, or the exit status of a
 * usage error (already printed). */
static int store(const char *cmd, const cli_opt *o, const char *v)
{
    char msg[160];
    const char *bad = o->bad;
    const char *shown = v;
    int ok = 1;
    switch (o->kind) {
    case CLI_FLAG:
        *(int *)o->dest = 1;
        break;
    case CLI_STRING:
        ok = !o->check || o->check(v) == 0;
        if (ok)
            *(const char **)o->dest = v;
        break;
    case CLI_STRINGS:
        ((const char **)o->dest)[(*o->count)++] = v;
        break;
    case CLI_U32: {
        uint32_t x;
        ok = cli_parse_u32(v, &x) == 0 && (!o->max || x <= o->max);
        if (ok)
            *(uint32_t *)o->dest = x;
        break;
    }
    case CLI_U64: {
        uint64_t x;
        ok = cli_parse_u64(v, &x) == 0 && (!o->max || x <= o->max);
        if (ok)
            *(uint64_t *)o->dest = x;
        break;
    }
    case CLI_POSITIVE_U32: {
        uint32_t x;
        ok = cli_parse_u32(v, &x) == 0 && x > 0;
        if (ok)
            *(uint32_t *)o->dest = x;
        else if (!bad) {
            bad = "needs a positive integer:";
            shown = o->name;
        }
        break;
    }
    case CLI_DOUBLE:
        ok = sp_parse_double(v, (double *)o->dest) == SP_OK;
        break;
    case CLI_RANGE:
    case CLI_SHARD: {
        int range = o->kind == CLI_RANGE;
        uint64_t a, b;
        ok = cli_parse_pair(v, range ? ':' : '/', &a, &b) == 0 && (range ? a <= b : a < b);
        if (ok) {
            *(uint64_t *)o->dest = a;
            *(uint64_t *)o->dest2 = b;
        } else if (!bad) {
            snprintf(msg, sizeof msg, range ? "%s needs A:B with 0 <= A <= B, got"
                                            : "%s needs I/N with 0 <= I < N, got", o->name);
            bad = msg;
        }
        break;
    }
    }
    if (!ok)
        return cli_fail_usage(cmd, bad ? bad : "expected a number, got", shown);
    if (o->given)
        *o->given = 1;
    return 0;
}

int cli_parse(const cli_command *cmd, int argc, char **argv, const char ***operands,
              size_t *noperands)
{
    *operands = NULL;
    *noperands = 0;
    cli_option *names = malloc((cmd->count ? cmd->count : 1) * sizeof *names);
    const char **ops = calloc((size_t)(argc > 0 ? argc : 0) + 1, sizeof *ops);
    if (!names || !ops) {
        fprintf(stderr, "synthpipe %s: out of memory\n", cmd->name);
        free(names);
        free(ops);
        return 1;
    }
    for (size_t i = 0; i < cmd->count; i++) {
        names[i].name = cmd->options[i].name;
        names[i].takes_value = cmd->options[i].kind != CLI_FLAG;
    }
    cli_parser p;
    cli_init(&p, cmd->name, names, cmd->count, argc, argv);
    size_t n = 0;
    int rc = CLI_GO;
    const char *v;
    for (int k; rc == CLI_GO && (k = cli_next(&p, &v)) != CLI_DONE;) {
        if (k == CLI_HELP) {
            fputs(cmd->usage, stdout);
            rc = 0;
        } else if (k == CLI_ERROR) {
            rc = 2;
        } else if (k == CLI_OPERAND) {
            if (cmd->max_operands != CLI_ANY && n >= cmd->max_operands)
                rc = cli_fail_usage(cmd->name, "unexpected argument", v);
            else
                ops[n++] = v;
        } else {
            int e = store(cmd->name, &cmd->options[k], v);
            if (e)
                rc = e;
        }
    }
    free(names);
    if (rc != CLI_GO) {
        free(ops);
        return rc;
    }
    *operands = ops;
    *noperands = n;
    return CLI_GO;
}
