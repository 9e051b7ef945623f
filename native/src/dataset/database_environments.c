/* database_environments.c - environments/ *.xml: lighting environments
 * (docs/format-database.md). */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <string.h>

#include "dataset/database_internal.h"
#include <strings.h>

static int has_suffix_ci(const char *s, const char *suffix)
{
    size_t n = strlen(s), k = strlen(suffix);
    return n > k && strcasecmp(s + n - k, suffix) == 0;
}

static int read_environment(loader *L, const char *path, xml_node *root, void *item)
{
    sp_environment_info *e = item;
    int line = e->source_line;
    char *ref = sp__db_attr(L, root, "file");
    if (!ref) /* only under OOM */
        return -1;
    sp__db_list(L, root, "tags", &e->tags, &e->tag_count, NULL);
    e->pools = sp__db_pools(L, root);
    e->intensity = 1.0f;
    sp__db_numbers(L, path, root, "intensity", 1, RANGE_POSITIVE, &e->intensity);
    if (!has_suffix_ci(ref, ".exr") && !has_suffix_ci(ref, ".hdr"))
        sp__db_report(L, path, line,
                      "environment file '%s' must be an OpenEXR (.exr) or Radiance "
                      "HDR (.hdr) image", ref);
    else if (sp__db_check_file(L, path, line, "environment file", ref) == 0)
        e->file = ref;
    return 0;
}

SP__DB_ITEM_CMP(environment_cmp, sp_environment_info)

const sp__db_kind sp__db_environments = SP__DB_KIND(
    sp_environment_info, environments, environment, "environment", "environments", 0,
    environment_cmp, read_environment);
