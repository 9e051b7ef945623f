/* args.c - the shared command-line parser (args.h). */
#include "args.h"

#include <stdio.h>
#include <string.h>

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
