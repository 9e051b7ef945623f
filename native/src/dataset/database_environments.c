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

void sp__db_read_environment(loader *L, const char *path)
{
    struct _xmlDoc *doc = sp__db_open_file(L, path, "environment", "environments/");
    if (!doc)
        return;
    sp_database *db = L->db;
    xml_node *root = sp__xml_root(doc);
    int line = sp__xml_line(root);
    sp_environment_info *e = PUSH(L, db->environments, db->environment_count,
                                  db->environment_capacity);
    if (!e) {
        sp__xml_free(doc);
        return;
    }
    e->source_file = path;
    e->source_line = line;
    e->id = sp__db_attr(L, root, "id");
    char *ref = sp__db_attr(L, root, "file");
    if (!e->id || !ref) { /* only under OOM */
        db->environment_count--;
        sp__xml_free(doc);
        return;
    }
    e->name = sp__db_attr(L, root, "name");
    if (!e->name)
        e->name = e->id;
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
    sp__xml_free(doc);
}
