/* cli.h - shared by the subcommands of the synthpipe command line. */
#ifndef SP_CLI_H
#define SP_CLI_H

/* dir/name with one '/' between them; owned (free()), NULL when out of
 * memory. */
char *cli_join_path(const char *dir, const char *name);

#include <stddef.h>

#include "synthpipe/status.h"
#include "args.h"

/* A growable list of owned strings (scene files). */
typedef struct path_list {
    char **items;
    size_t count, capacity;
} path_list;
/* Append a copy of s: 0, or -1 when out of memory. */
int list_push(path_list *l, const char *s);
void list_free(path_list *l);

/* cli_parse (args.h) with the operands appended to *operands (render_cmd.c):
 * CLI_GO, or the exit status to return (*operands then freed). */
int cli_parse_into(const cli_command *cmd, int argc, char **argv, path_list *operands);

/* The scene files of the operands (render_cmd.c): files as they are,
 * folders by their manifest(s) (or every scene_*.xml by name); a missing
 * one goes to diag (SP_ERROR_INVALID_INPUT). */
sp_status cli_collect_scenes(const path_list *inputs, path_list *scenes, sp_diagnostics *diag);

/* Create and take the output folder (an flock held until the process ends);
 * the descriptor, or -1 after a message "synthpipe CMD: ...". */
int cli_lock_out_dir(const char *cmd, const char *out_dir);

/* `synthpipe render` (render_cmd.c). */
extern const char cli_usage_render[];
int cli_cmd_render(int argc, char **argv);

/* `synthpipe post` (post_cmd.c). */
extern const char cli_usage_post[];
int cli_cmd_post(int argc, char **argv);

/* `synthpipe post-fit` (post_fit_cmd.c). */
extern const char cli_usage_post_fit[];
int cli_cmd_post_fit(int argc, char **argv);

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

/* `synthpipe import-kitti` (import_cmd.c). */
extern const char cli_usage_import_kitti[];
int cli_cmd_import_kitti(int argc, char **argv);

#endif
