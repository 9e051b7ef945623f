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

#endif
