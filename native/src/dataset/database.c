/*
 * database.c - reading and validating a materials database folder
 * (docs/format-database.md, docs/schemas/database.rng).
 *
 * Reading order, which is also the order of the diagnostics:
 *   1. database.xml (format, name, classes, meta); classes are then sorted by
 *      name;
 *   2. materials/ *.xml, files in byte-wise name order; then the materials are
 *      sorted by id and duplicate ids reported;
 *   3. models/ *.xml, each checked against the classes and the materials as
 *      soon as it is read (unknown class, missing fixed material, slots
 *      without any candidate); then sorted by id, duplicates reported;
 *   4. environments/ *.xml; sorted by id, duplicates reported.
 * Every file is parsed with sp__xml_read (no DTD, no entities) and validated
 * against the embedded "database" schema before its semantic checks.  A file
 * that fails to parse or validate is skipped, and the checks that would
 * depend on it (class references when database.xml is unusable; fixed
 * materials and candidate checks when a material file is unusable) are left
 * out, so that one mistake does not produce a cascade of follow-on errors.
 *
 * The files: database.c (the database, its arena, the reading order),
 * database_load.c (the loader helpers every item kind uses),
 * database_classes.c (database.xml), database_materials.c,
 * database_models.c, database_environments.c, database_backgrounds.c (one
 * item kind each), database_lookup.c (accessors and look-ups by id),
 * database_compat.c (the compatibility rule); database_internal.h is what
 * they share.
 *
 * Memory: every string and array handed out lives in an arena owned by the
 * database, so an item that fails half-way needs no clean-up of its own.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <string.h>

#include "dataset/database_internal.h"
#include "dataset/effect_types.h"

_Static_assert(SP_EFFECT_DIRT == 1u << SP__EFFECT_DIRT &&
                   SP_EFFECT_RUST == 1u << SP__EFFECT_RUST &&
                   SP_EFFECT_SCRATCHES == 1u << SP__EFFECT_SCRATCHES &&
                   SP_EFFECT_ICING == 1u << SP__EFFECT_ICING &&
                   SP_EFFECT_ALL == (1u << SP__EFFECT_COUNT) - 1,
               "SP_EFFECT_* bits follow sp__effect_type");

/* ---------------------------------------------------------------------- */
/* The database and its arena                                             */

#define ARENA_CHUNK_SIZE 65536u

/* Zeroed, aligned memory that lives as long as the database; NULL on OOM. */
void *sp__db_alloc(sp_database *db, size_t n)
{
    const size_t align = _Alignof(max_align_t);
    if (n == 0)
        n = 1;
    if (n > SIZE_MAX - align - sizeof(arena_chunk))
        return NULL;
    n = (n + align - 1) / align * align;
    arena_chunk *c = db->arena;
    if (!c || c->size - c->used < n) {
        size_t size = n > ARENA_CHUNK_SIZE ? n : ARENA_CHUNK_SIZE;
        c = malloc(sizeof *c + size);
        if (!c)
            return NULL;
        c->size = size;
        c->used = 0;
        if (db->arena && n > ARENA_CHUNK_SIZE) {
            /* A large block: keep filling the current chunk afterwards. */
            c->next = db->arena->next;
            db->arena->next = c;
        } else {
            c->next = db->arena;
            db->arena = c;
        }
    }
    void *p = (char *)c->data + c->used;
    c->used += n;
    memset(p, 0, n);
    return p;
}

void sp_database_free(sp_database *db)
{
    if (!db)
        return;
    arena_chunk *c = db->arena;
    while (c) {
        arena_chunk *next = c->next;
        free(c);
        c = next;
    }
    for (size_t i = 0; i < db->graph_count; i++)
        sp__graph_free(db->graphs[i]);
    free(db->graphs);
    free(db->dir);
    free(db->meta);
    free(db->classes);
    free(db->materials);
    free(db->models);
    free(db->environments);
    free(db->backgrounds);
    free(db);
}

/* ---------------------------------------------------------------------- */
/* Opening                                                                */

/* The files of DIR/folder, as arena paths.  Reports unreadable folders. */
static void list_folder(loader *L, const char *folder, sp__strlist *names)
{
    char *dir = sp__path_join(L->db->dir, folder);
    if (!dir) {
        L->oom = 1;
        return;
    }
    sp_status st = sp__list_dir(dir, ".xml", names);
    if (st == SP_ERROR_OUT_OF_MEMORY)
        L->oom = 1;
    else if (st != SP_OK)
        sp__db_report(L, dir, 0, "cannot list the folder");
    free(dir);
}

/* The path of folder/name (arena), after checking it stays inside. */
static char *item_path(loader *L, const char *folder, const char *name)
{
    char *rel = sp__asprintf("%s/%s", folder, name);
    char *full = NULL;
    const char *why = NULL;
    char *r = NULL;
    if (!rel) {
        L->oom = 1;
        return NULL;
    }
    if (sp__path_inside(L->db->dir, rel, &full, &why) != 0) {
        char *shown = sp__path_join(L->db->dir, rel);
        sp__db_report(L, shown ? shown : rel, 0, "%s", why);
        free(shown);
    } else if (full) {
        r = sp__db_strdup(L, full);
    }
    free(full);
    free(rel);
    return r;
}

static void read_folder(loader *L, const sp__db_kind *k)
{
    sp__strlist names = {0};
    list_folder(L, k->folder, &names);
    for (size_t i = 0; i < names.count && !L->oom; i++) {
        char *path = item_path(L, k->folder, names.items[i]);
        if (path)
            sp__db_read_item(L, k, path);
        else if (k->slots_depend)
            L->materials_ok = 0;
    }
    sp__strlist_free(&names);
}

sp_status sp_database_open(const char *dir, sp_diagnostics *diag,
                           sp_database **out)
{
    if (out)
        *out = NULL;
    if (!dir || !diag || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!sp__dir_exists(dir)) {
        sp__diag_addf(diag, dir, 0,
                      "the database folder does not exist or is not a folder");
        return SP_ERROR_INVALID_INPUT;
    }
    sp_database *db = calloc(1, sizeof *db);
    if (!db)
        return SP_ERROR_OUT_OF_MEMORY;
    db->dir = sp__strdup(dir);
    if (!db->dir) {
        sp_database_free(db);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    loader L = {db, diag, 0, 0, 0, 1};

    static const sp__db_kind *const kinds[] = {
        &sp__db_materials, &sp__db_models, &sp__db_environments, &sp__db_backgrounds};

    sp__db_read_database_xml(&L);
    if (!db->name && !L.oom)
        db->name = sp__db_strdup(&L, sp__db_base_name(dir));
    for (size_t k = 0; k < sizeof kinds / sizeof *kinds && !L.oom; k++) {
        read_folder(&L, kinds[k]);
        if (!L.oom)
            sp__db_sort_unique(&L, kinds[k]);
    }
    if (!L.oom)
        sp__db_check_background_refs(&L);

    if (L.oom) {
        sp_database_free(db);
        sp__diag_addf(diag, dir, 0, "out of memory while reading the database");
        return SP_ERROR_OUT_OF_MEMORY;
    }
    if (L.errors) {
        sp_database_free(db);
        return SP_ERROR_INVALID_INPUT;
    }
    *out = db;
    return SP_OK;
}
