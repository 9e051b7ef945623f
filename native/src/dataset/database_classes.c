/* database_classes.c - database.xml: format, name, classes, meta
 * (docs/format-database.md). */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <string.h>

#include "dataset/database_internal.h"

int sp__db_class_name_cmp(const void *a, const void *b)
{
    const sp_class_info *x = a, *y = b;
    return strcmp(x->name, y->name);
}

void sp__db_read_database_xml(loader *L)
{
    sp_database *db = L->db;
    char *path = sp__path_join(db->dir, "database.xml");
    if (!path) {
        L->oom = 1;
        return;
    }
    if (!sp__path_exists(path)) {
        sp__db_report(L, path, 0,
                      "missing: every database folder needs a database.xml "
                      "(format, name, classes)");
        free(path);
        return;
    }
    const char *why = NULL;
    if (sp__path_inside(db->dir, "database.xml", NULL, &why) != 0) {
        sp__db_report(L, path, 0, "%s", why);
        free(path);
        return;
    }
    struct _xmlDoc *doc = sp__db_open_file(L, path, "database", "the database folder");
    if (!doc) {
        free(path);
        return;
    }
    int before = L->errors;
    xml_node *root = sp__xml_root(doc);
    char *format = sp__xml_attr(root, "format");
    if (!format || strcmp(format, "1") != 0)
        sp__db_report(L, path, sp__xml_line(root),
                      "unsupported database format '%s' (this version of synthpipe "
                      "reads format 1)", format ? format : "");
    free(format);
    char *name = sp__db_attr(L, root, "name");
    db->name = name;
    for (xml_node *n = sp__xml_first_child(root); n; n = sp__xml_next(n)) {
        int line = sp__xml_line(n);
        if (sp__xml_is(n, "class")) {
            char *cname = sp__db_attr(L, n, "name");
            char *idtext = sp__xml_attr(n, "id");
            int64_t id = 0;
            if (!cname || !idtext || sp__parse_int64(idtext, &id) != 0 ||
                id < 1 || id > (int64_t)UINT32_MAX) {
                sp__db_report(L, path, line,
                              "class id '%s' is out of range (1..4294967295; 0 is "
                              "the background)", idtext ? idtext : "");
                free(idtext);
                continue;
            }
            free(idtext);
            int dup = 0;
            for (size_t i = 0; i < db->class_count && !dup; i++) {
                const sp_class_info *c = &db->classes[i];
                if (strcmp(c->name, cname) == 0) {
                    sp__db_report(L, path, line,
                                  "class '%s' is already declared at line %d", cname,
                                  c->source_line);
                    dup = 1;
                } else if (c->id == (uint32_t)id) {
                    sp__db_report(L, path, line,
                                  "class id %u of '%s' is already used by class '%s' "
                                  "at line %d", (unsigned)id, cname, c->name,
                                  c->source_line);
                    dup = 1;
                }
            }
            if (dup)
                continue;
            sp_class_info *c =
                PUSH(L, db->classes, db->class_count, db->class_capacity);
            if (!c)
                break;
            c->name = cname;
            c->id = (uint32_t)id;
            c->source_line = line;
            sp__db_effects(L, path, n, "effects", &c->effects);
        } else if (sp__xml_is(n, "meta")) {
            char *key = sp__db_attr(L, n, "key");
            char *value = sp__db_attr(L, n, "value");
            if (!key || !value)
                continue;
            int dup = 0;
            for (size_t i = 0; i < db->meta_count && !dup; i++)
                dup = strcmp(db->meta[i].key, key) == 0;
            if (dup) {
                sp__db_report(L, path, line, "meta key '%s' is already defined", key);
                continue;
            }
            sp_meta_entry *m =
                PUSH(L, db->meta, db->meta_count, db->meta_capacity);
            if (!m)
                break;
            m->key = key;
            m->value = value;
        }
    }
    if (db->class_count > 1)
        qsort(db->classes, db->class_count, sizeof *db->classes,
              sp__db_class_name_cmp);
    if (L->errors == before)
        L->classes_ok = 1;
    sp__xml_free(doc);
    free(path);
}
