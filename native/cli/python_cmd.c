/*
 * python_cmd.c - the commands written in Python: `synthpipe report` and
 * `synthpipe yolo` (docs/cli.md, docs/report.md, docs/training.md).
 *
 * They read datasets and draw plots, work that matplotlib, numpy and
 * OpenImageIO's Python binding do well; they live in the Python package
 * `synthpipe` shipped with the program (native/python/synthpipe).  This file
 * finds the package and runs `PYTHON -m synthpipe.MODULE ARGS...` in place
 * of the program (execv: the exit status is the Python program's).
 *
 * The package folder (the one holding synthpipe/ and, when built, the
 * native module _synthpipe.abi3.so), first found of:
 *   $SYNTHPIPE_PYTHONPATH
 *   EXE_DIR/python                 the build tree (build/synthpipe, build/python/)
 *   EXE_DIR/SP_CLI_PYTHON_REL      the installed tree (PREFIX/bin/synthpipe,
 *                                  PREFIX/lib/synthpipe/python)
 * EXE_DIR is the folder of /proc/self/exe.  The interpreter: $SYNTHPIPE_PYTHON,
 * else SP_CLI_PYTHON (the build's, /usr/bin/python3 on Debian).
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

#ifndef SP_CLI_PYTHON
#define SP_CLI_PYTHON "python3"
#endif
#ifndef SP_CLI_PYTHON_REL
#define SP_CLI_PYTHON_REL "../lib/synthpipe/python"
#endif

const char cli_usage_report[] =
    "usage: synthpipe report DATASET [--out FILE.html] [--scenario FILE --db DIR]\n"
    "                        [--tiles N] [--quiet]\n"
    "\n"
    "Writes a self-contained HTML page of a dataset (a `synthpipe run` dataset or a\n"
    "`synthpipe render` output folder): a contact sheet with the boxes drawn, class\n"
    "and material histograms, box sizes, occlusion, every scenario parameter's\n"
    "histogram against the scenario's distribution, pairs of sample coordinates.\n"
    "\n"
    "options:\n"
    "  --out FILE.html   the page (default DATASET/report.html)\n"
    "  --scenario FILE   the scenario the dataset came from (with --db: its\n"
    "  --db DIR          distributions are drawn; a run dataset names them itself)\n"
    "  --tiles N         frames on the contact sheet (default 24)\n"
    "  --quiet           print nothing but errors\n"
    "\n"
    "Runs the Python program synthpipe.report (python3-matplotlib; docs/report.md).\n";

const char cli_usage_yolo[] =
    "usage: synthpipe yolo DATASET [--out DIR] [--images link|copy|none] [--quiet]\n"
    "\n"
    "Writes YOLO text labels of a dataset: per split DIR/SPLIT/labels/NAME.txt\n"
    "(CLASS XC YC W H per visible object, normalised), the pictures in\n"
    "DIR/SPLIT/images/ and DIR/data.yaml with the class names.\n"
    "\n"
    "options:\n"
    "  --out DIR         output folder (default DATASET/yolo)\n"
    "  --images HOW      link (hard links, default), copy, or none\n"
    "  --quiet           print nothing but errors\n"
    "\n"
    "Runs the Python program synthpipe.yolo (docs/training.md).\n";

/* dir holds synthpipe/__init__.py */
static int has_package(const char *dir)
{
    char *pkg = cli_join_path(dir, "synthpipe/__init__.py");
    int ok = pkg && access(pkg, R_OK) == 0;
    free(pkg);
    return ok;
}

/* The package folder (owned), or NULL with the places looked at in tried. */
static char *find_package(char *tried, size_t cap)
{
    const char *env = getenv("SYNTHPIPE_PYTHONPATH");
    if (env && *env) {
        snprintf(tried, cap, "$SYNTHPIPE_PYTHONPATH=%s", env);
        return has_package(env) ? strdup(env) : NULL;
    }
    char exe[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) {
        snprintf(tried, cap, "/proc/self/exe: %s", strerror(errno));
        return NULL;
    }
    exe[n] = '\0';
    char *slash = strrchr(exe, '/');
    if (slash)
        *slash = '\0';
    const char *rel[] = {"python", SP_CLI_PYTHON_REL};
    tried[0] = '\0';
    for (size_t i = 0; i < sizeof rel / sizeof *rel; i++) {
        char *dir = cli_join_path(exe, rel[i]);
        if (!dir)
            return NULL;
        if (has_package(dir))
            return dir;
        size_t used = strlen(tried);
        snprintf(tried + used, cap - used, "%s%s", used ? ", " : "", dir);
        free(dir);
    }
    return NULL;
}

int cli_cmd_python(const char *command, const char *module, const char *usage, int argc,
                   char **argv)
{
    for (int i = 0; i < argc && strcmp(argv[i], "--"); i++)
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            fputs(usage, stdout);
            return 0;
        }
    char tried[3 * PATH_MAX];
    char *dir = find_package(tried, sizeof tried);
    if (!dir) {
        fprintf(stderr,
                "synthpipe %s: the Python package 'synthpipe' was not found (looked in %s); "
                "set SYNTHPIPE_PYTHONPATH to the folder that holds synthpipe/\n",
                command, tried);
        return 1;
    }
    const char *old = getenv("PYTHONPATH");
    size_t len = strlen(dir) + (old ? strlen(old) + 1 : 0) + 1;
    char *path = malloc(len);
    const char *python = getenv("SYNTHPIPE_PYTHON");
    if (!python || !*python)
        python = SP_CLI_PYTHON;
    char **args = calloc((size_t)argc + 4, sizeof *args);
    if (!path || !args) {
        fprintf(stderr, "synthpipe %s: out of memory\n", command);
        free(dir);
        free(path);
        free(args);
        return 1;
    }
    snprintf(path, len, "%s%s%s", dir, old && *old ? ":" : "", old && *old ? old : "");
    free(dir);
    if (setenv("PYTHONPATH", path, 1) != 0) {
        fprintf(stderr, "synthpipe %s: PYTHONPATH: %s\n", command, strerror(errno));
        free(path);
        free(args);
        return 1;
    }
    free(path);
    char mod[64];
    snprintf(mod, sizeof mod, "synthpipe.%s", module);
    args[0] = (char *)python;
    args[1] = "-m";
    args[2] = mod;
    for (int i = 0; i < argc; i++)
        args[3 + i] = argv[i];
    fflush(stdout);
    execvp(python, args);
    fprintf(stderr, "synthpipe %s: cannot run %s: %s (set SYNTHPIPE_PYTHON to a Python 3 "
            "with matplotlib and numpy)\n", command, python, strerror(errno));
    free(args);
    return 1;
}
