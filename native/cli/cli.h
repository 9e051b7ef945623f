/* cli.h - shared by the subcommands of the synthpipe command line. */
#ifndef SP_CLI_H
#define SP_CLI_H

/* dir/name with one '/' between them; owned (free()), NULL when out of
 * memory. */
char *cli_join_path(const char *dir, const char *name);

/* `synthpipe render` (render_cmd.c). */
extern const char cli_usage_render[];
int cli_cmd_render(int argc, char **argv);

/* `synthpipe run` and `synthpipe merge` (run_cmd.c). */
extern const char cli_usage_run[];
extern const char cli_usage_merge[];
int cli_cmd_run(int argc, char **argv);
int cli_cmd_merge(int argc, char **argv);

/* `synthpipe report` and `synthpipe yolo` (python_cmd.c): run the Python
 * program synthpipe.MODULE of the package shipped with the program, in place
 * of this process; returns only on failure (exit status 1) or for --help. */
extern const char cli_usage_report[];
extern const char cli_usage_yolo[];
int cli_cmd_python(const char *command, const char *module, const char *usage, int argc,
                   char **argv);

#endif
