/*
 * post_cmd.c - `synthpipe post` (docs/cli.md, docs/post.md): the image
 * processing of scene descriptions applied to frames already rendered,
 * from their EXRs, without rendering again.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "args.h"
#include "cli.h"
#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "synthpipe/scene.h"

const char cli_usage_post[] =
    "usage: synthpipe post SCENES... --in RENDER_DIR --out DIR --db DIR [options]\n"
    "\n"
    "Re-processes frames already rendered into RENDER_DIR (by `synthpipe render`)\n"
    "with the image processing (<post>) of the scene descriptions SCENES (files,\n"
    "or folders written by `synthpipe sample`, e.g. the same samples of another\n"
    "variant), without rendering again: the linear EXR RENDER_DIR/scene_NNNNNNNN.exr\n"
    "of each scene is the input.  OUT receives exactly what `synthpipe render`\n"
    "would have written for SCENES: the EXR (copied), the picture, the id PNGs, the\n"
    "JSON, _post.exr when the lens moves pixels, and OUT/coco_instances.json.\n"
    "A scene with a <background> is composited again into its photo (read from\n"
    "the database), with _composite.exr and _kitti.txt.\n"
    "A scene may differ from the rendered one only in its <post>.\n"
    "\n"
    "options:\n"
    "  --composite-hook CMD  run CMD IMAGE MASK OUT on the composite of every scene\n"
    "                  with a <background> (as `synthpipe render`)\n"
    "  --quiet         no progress or summary\n";

static int same_dir(const char *a, const char *b)
{
    struct stat sa, sb;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
           sa.st_ino == sb.st_ino;
}

int cli_cmd_post(int argc, char **argv)
{
    const char *db_dir = NULL, *in_dir = NULL, *out_dir = NULL, *hook = NULL;
    int quiet = 0;
    path_list inputs = {0}, scenes = {0};
    int rc = 0, lock_fd = -1;
    const cli_opt opts[] = {{"--db", CLI_STRING, .dest = &db_dir},
                            {"--in", CLI_STRING, .dest = &in_dir},
                            {"--out", CLI_STRING, .dest = &out_dir},
                            {"--quiet", CLI_FLAG, .dest = &quiet},
                            {"--composite-hook", CLI_STRING, .dest = &hook}};
    const cli_command cmd = {"post", cli_usage_post, opts, sizeof opts / sizeof *opts, CLI_ANY};
    if ((rc = cli_parse_into(&cmd, argc, argv, &inputs)) != CLI_GO)
        return rc;
    rc = 0;
    const char *missing = !inputs.count ? "at least one scene file or folder is required"
                          : !in_dir     ? "--in RENDER_DIR is required"
                          : !out_dir    ? "--out DIR is required"
                          : !db_dir     ? "--db DIR is required"
                                        : NULL;
    if (missing) {
        list_free(&inputs);
        return cli_fail_usage("post", missing, NULL);
    }
    struct stat st_in;
    if (stat(in_dir, &st_in) != 0 || !S_ISDIR(st_in.st_mode)) {
        fprintf(stderr, "%s: no such render folder\n", in_dir);
        list_free(&inputs);
        return 2;
    }
    if (same_dir(in_dir, out_dir)) {
        list_free(&inputs);
        return cli_fail_usage("post", "--out must be another folder than --in (the rendered "
                                      "files are the input), got", out_dir);
    }
    sp_diagnostics *diag = NULL;
    sp_database *db = NULL;
    sp_coco *coco = NULL;
    sp_renderer *r = NULL;
    char *exr = NULL;
    if (sp_diagnostics_new(&diag) != SP_OK) {
        rc = 1;
        goto done;
    }
    sp_status st = sp_database_open(db_dir, diag, &db);
    if (st == SP_OK)
        st = cli_collect_scenes(&inputs, &scenes, diag);
    if (st != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        rc = st == SP_ERROR_INVALID_INPUT ? 2 : 1;
        goto done;
    }
    if ((lock_fd = cli_lock_out_dir("post", out_dir)) < 0) {
        rc = 1;
        goto done;
    }
    sp_render_options ro = SP_RENDER_OPTIONS_DEFAULT;
    ro.composite_hook = hook;
    if ((st = sp_coco_new(db, &coco)) != SP_OK || (st = sp_renderer_new(db, &ro, &r)) != SP_OK) {
        fprintf(stderr, "synthpipe post: %s\n", sp_status_string(st));
        rc = 1;
        goto done;
    }
    for (size_t i = 0; i < scenes.count; i++) {
        sp_diagnostics_clear(diag);
        /* the EXR of the scene's sample index */
        sp_scene_desc *sd = NULL;
        st = sp_scene_desc_read(scenes.items[i], diag, &sd);
        if (st == SP_OK) {
            char name[40];
            snprintf(name, sizeof name, "scene_%08llu.exr",
                     (unsigned long long)sp_scene_desc_header(sd)->index);
            free(exr);
            exr = cli_join_path(in_dir, name);
            st = exr ? SP_OK : SP_ERROR_OUT_OF_MEMORY;
        }
        sp_scene_desc_free(sd);
        sp_frame *f = NULL;
        if (st == SP_OK)
            st = sp_frame_load_rendered(r, scenes.items[i], exr, diag, &f);
        if (st == SP_OK)
            st = sp_frame_write(f, out_dir, diag);
        if (st == SP_OK)
            st = sp_coco_add(coco, f, NULL);
        sp_frame_free(f);
        if (st != SP_OK) {
            sp_diagnostics_print(diag, stderr);
            if (sp_diagnostics_count(diag) == 0)
                fprintf(stderr, "%s: %s\n", scenes.items[i], sp_status_string(st));
            rc = st == SP_ERROR_INVALID_INPUT || st == SP_ERROR_NOT_FOUND ? 2 : 1;
            goto done;
        }
        if (!quiet)
            fprintf(stderr, "synthpipe post: %zu/%zu %s\n", i + 1, scenes.count,
                    scenes.items[i]);
    }
    if (cli_write_coco(coco, out_dir) != 0)
        rc = 1;
    if (rc == 0 && !quiet)
        printf("re-processed %zu frames of %s into %s\n", scenes.count, in_dir, out_dir);
done:
    if (lock_fd >= 0)
        close(lock_fd);
    free(exr);
    sp_coco_free(coco);
    sp_renderer_free(r);
    sp_database_free(db);
    sp_diagnostics_free(diag);
    list_free(&inputs);
    list_free(&scenes);
    return rc;
}
