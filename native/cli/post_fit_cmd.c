/*
 * post_fit_cmd.c - `synthpipe post-fit` (docs/cli.md, docs/post.md "Matching
 * a real dataset"): sensor parameters estimated from photos, printed as
 * <post> elements for a scenario.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "args.h"
#include "cli.h"
#include "synthpipe/post_fit.h"

const char cli_usage_post_fit[] =
    "usage: synthpipe post-fit IMAGES... [--levels]\n"
    "\n"
    "Estimates from photos (8- or 16-bit sRGB files: JPEG, PNG, TIFF...) of one\n"
    "camera the parameters of the image processing stage: the signal-dependent\n"
    "noise (per intensity level), the blur at straight edges and the JPEG quality\n"
    "(from the files' quantisation tables), and prints them as <post> elements\n"
    "with distributions centred on them, to paste into a scenario.\n"
    "\n"
    "options:\n"
    "  --levels   also print the noise measured per intensity level (stderr:\n"
    "             mean linear value, standard deviation, blocks)\n";

int cli_cmd_post_fit(int argc, char **argv)
{
    int show_levels = 0, rc = 0;
    path_list images = {0};
    const cli_opt opts[] = {{"--levels", CLI_FLAG, .dest = &show_levels}};
    const cli_command cmd = {"post-fit", cli_usage_post_fit, opts, 1, CLI_ANY};
    if ((rc = cli_parse_into(&cmd, argc, argv, &images)) != CLI_GO)
        return rc;
    rc = 0;
    if (!images.count) {
        list_free(&images);
        return cli_fail_usage("post-fit", "at least one image is required", NULL);
    }
    sp_diagnostics *diag = NULL;
    sp_post_fit *fit = NULL;
    if (sp_diagnostics_new(&diag) != SP_OK || sp_post_fit_new(&fit) != SP_OK) {
        rc = 1;
        goto done;
    }
    sp_status st = SP_OK;
    for (size_t i = 0; i < images.count; i++) {
        sp_status s = sp_post_fit_add(fit, images.items[i], diag);
        if (s != SP_OK && st == SP_OK)
            st = s;
    }
    if (st != SP_OK) { /* every unreadable photo is reported */
        sp_diagnostics_print(diag, stderr);
        if (sp_diagnostics_count(diag) == 0)
            fprintf(stderr, "synthpipe post-fit: %s\n", sp_status_string(st));
        rc = st == SP_ERROR_OUT_OF_MEMORY ? 1 : 2;
        goto done;
    }
    const char *xml = NULL;
    if ((st = sp_post_fit_xml(fit, &xml)) != SP_OK) {
        fprintf(stderr, "synthpipe post-fit: %s\n", sp_status_string(st));
        rc = 1;
        goto done;
    }
    fputs(xml, stdout);
    if (show_levels) {
        size_t n = sp_post_fit_level_count(fit);
        fprintf(stderr, "# level  mean(linear)  noise sd(linear)  blocks\n");
        for (size_t i = 0; i < n; i++) {
            double mean, var;
            size_t blocks;
            if (sp_post_fit_level(fit, i, &mean, &var, &blocks) == SP_OK)
                fprintf(stderr, "%zu %.6g %.6g %zu\n", i, mean, var > 0 ? sqrt(var) : 0.0,
                        blocks);
        }
    }
done:
    sp_post_fit_free(fit);
    sp_diagnostics_free(diag);
    list_free(&images);
    return rc;
}
