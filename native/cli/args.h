/*
 * args.h - the command-line parser shared by the subcommands of the
 * synthpipe program (docs/cli.md, "Options").
 *
 * Options are long options: `--name value` or `--name=value` for those that
 * take a value, `--name` for flags; `-h`/`--help` asks for the usage; `--`
 * ends the options (every later argument is an operand, even one starting
 * with '-'); a lone `-` is an operand.  Every mistake (an unknown option, a
 * missing value, a value given to a flag) is printed as
 * "synthpipe CMD: MESSAGE 'ARG'" with a hint to stderr, and the caller
 * returns exit status 2.
 *
 * Every command declares its options in a table and calls cli_parse, which
 * stores each value where the table says, checks it by its kind, prints the
 * usage for -h/--help and collects the operands:
 *
 *   const char *db = NULL; uint32_t spp = 0; int quiet = 0;
 *   const cli_opt opts[] = {{"--db", CLI_STRING, .dest = &db},
 *                           {"--spp", CLI_POSITIVE_U32, .dest = &spp},
 *                           {"--quiet", CLI_FLAG, .dest = &quiet}};
 *   const cli_command cmd = {"render", usage, opts, 3, CLI_ANY};
 *   const char **operands; size_t n;
 *   int rc = cli_parse(&cmd, argc, argv, &operands, &n);
 *   if (rc != CLI_GO) return rc;      (0 after the usage, 2 or 1)
 *   ... free(operands);
 *
 * Underneath, cli_next reads one argument at a time:
 *
 *   static const cli_option opts[] = {{"--db", 1}, {"--quiet", 0}};
 *   cli_parser p;
 *   cli_init(&p, "check", opts, 2, argc, argv);
 *   const char *v;
 *   for (int k; (k = cli_next(&p, &v)) != CLI_DONE;) {
 *       if (k == CLI_ERROR) return 2;
 *       if (k == CLI_HELP) ...;
 *       if (k == CLI_OPERAND) ... v ...;
 *       else ... opts[k], v (NULL for a flag) ...
 *   }
 *
 * Ownership: values point into argv.
 */
#ifndef SP_CLI_ARGS_H
#define SP_CLI_ARGS_H

#include <stddef.h>
#include <stdint.h>

typedef struct cli_option {
    const char *name;   /* "--db" */
    int takes_value;    /* 1: --name VALUE or --name=VALUE; 0: a flag */
} cli_option;

typedef struct cli_parser {
    const char *cmd;
    const cli_option *options;
    size_t count;
    int argc;
    char **argv;
    int next;
    int operands_only;  /* after "--" */
} cli_parser;

enum {
    CLI_DONE = -1,      /* no more arguments */
    CLI_OPERAND = -2,   /* *value is an operand */
    CLI_HELP = -3,      /* -h or --help */
    CLI_ERROR = -4      /* a usage error, already printed */
};

void cli_init(cli_parser *p, const char *cmd, const cli_option *options, size_t count,
              int argc, char **argv);
/* The next argument: the index of an option in options[] (with *value its
 * value, or NULL for a flag), or one of the CLI_* codes above. */
int cli_next(cli_parser *p, const char **value);

/* Print "synthpipe CMD: MSG 'ARG'" (or without ARG) and a hint to stderr;
 * returns 2, the exit status of a usage error. */
int cli_fail_usage(const char *cmd, const char *msg, const char *arg);

/* Strict unsigned decimal numbers (digits only, no sign, no spaces, no
 * overflow).  0 on success, -1 otherwise. */
int cli_parse_u64(const char *s, uint64_t *out);
int cli_parse_u32(const char *s, uint32_t *out);
/* "A<sep>B" of two such numbers (e.g. "0:10", "1/4"). */
int cli_parse_pair(const char *s, char sep, uint64_t *a, uint64_t *b);

/* ---- the table-driven parser ---- */

typedef enum cli_kind {
    CLI_FLAG,          /* int: set to 1 */
    CLI_STRING,        /* const char *: the value (the last one given) */
    CLI_STRINGS,       /* const char *[]: every value, in order; the array
                        * has room for argc entries, *count is their number */
    CLI_U32,           /* uint32_t: unsigned decimal, at most max (if max) */
    CLI_U64,           /* uint64_t: unsigned decimal, at most max (if max) */
    CLI_POSITIVE_U32,  /* uint32_t: unsigned decimal > 0 */
    CLI_DOUBLE,        /* double: a finite number, C locale (sp_parse_double) */
    CLI_RANGE,         /* "A:B", 0 <= A <= B: A into dest, B into dest2 (uint64_t) */
    CLI_SHARD          /* "I/N", 0 <= I < N: I into dest, N into dest2 (uint64_t) */
} cli_kind;

typedef struct cli_opt {
    const char *name;   /* "--spp" */
    cli_kind kind;
    void *dest;         /* where the value goes, of the kind's type */
    /* Optional: */
    void *dest2;        /* CLI_RANGE, CLI_SHARD: the second number */
    int *given;         /* set to 1 when the option is given */
    size_t *count;      /* CLI_STRINGS: the number of values */
    uint64_t max;       /* CLI_U32, CLI_U64: the largest value (0: the type's) */
    /* CLI_STRING: a check of the value, 0 when good */
    int (*check)(const char *value);
    /* The message of a bad value, printed as "synthpipe CMD: MSG 'VALUE'";
     * NULL: the kind's own: "needs a positive integer: '--NAME'"
     * (CLI_POSITIVE_U32), "expected a number, got 'V'" (CLI_DOUBLE, and the
     * unsigned kinds), "--NAME needs A:B with 0 <= A <= B, got 'V'"
     * (CLI_RANGE), "--NAME needs I/N with 0 <= I < N, got 'V'" (CLI_SHARD). */
    const char *bad;
} cli_opt;

#define CLI_ANY ((size_t)-1)   /* no limit to the operands */

typedef struct cli_command {
    const char *name;        /* "render", in the messages */
    const char *usage;       /* printed to stdout by -h / --help */
    const cli_opt *options;
    size_t count;
    size_t max_operands;     /* more is "unexpected argument 'X'"; CLI_ANY */
} cli_command;

#define CLI_GO (-1)          /* cli_parse: go on with the command */

/* Parse argv by the command's table, in order: every option stored and
 * checked as soon as it is read (the first mistake is the one reported).
 * Returns CLI_GO with *operands (owned by the caller, free(); NULL-ended,
 * room for argc) and *noperands set, or else the exit status the command
 * returns at once: 0 after printing the usage, 2 after a usage error, 1 when
 * out of memory; *operands is then NULL. */
int cli_parse(const cli_command *cmd, int argc, char **argv, const char ***operands,
              size_t *noperands);

#endif
