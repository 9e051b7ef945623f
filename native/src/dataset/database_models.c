/* database_models.c - models/ *.xml: geometry, supports, slots checked
 * against classes and materials (docs/format-database.md). */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <string.h>

#include "dataset/database_internal.h"

static int material_id_cmp(const void *key, const void *elem)
{
    return strcmp(key, ((const sp_material_info *)elem)->id);
}

static const char *const primitive_names[SP_PRIMITIVE_COUNT] = {
    "plane", "cube", "sphere", "cylinder"};

/* The cross-reference checks of one slot against the materials. */
static void check_slot(loader *L, const sp_model_info *m, sp_slot_info *s,
                       const char *written_tags)
{
    sp_database *db = L->db;
    if (!L->materials_ok) {
        s->material = SIZE_MAX;
        return;
    }
    if (s->kind == SP_SLOT_FIXED) {
        const sp_material_info *f =
            db->material_count
                ? bsearch(s->material_id, db->materials, db->material_count,
                          sizeof *db->materials, material_id_cmp)
                : NULL;
        if (f) {
            s->material = (size_t)(f - db->materials);
        } else {
            s->material = SIZE_MAX;
            sp__db_report(L, m->source_file, s->source_line,
                          "slot '%s' of model '%s': there is no material '%s'",
                          s->name, m->id, s->material_id);
        }
        return;
    }
    s->material = SIZE_MAX;
    for (size_t i = 0; i < db->material_count; i++)
        if (sp_material_fits_slot(&db->materials[i], s))
            return;
    if (s->kind == SP_SLOT_TAGS)
        sp__db_report(L, m->source_file, s->source_line,
                      "slot '%s' of model '%s': no universal material has any of "
                      "the tags %s", s->name, m->id, written_tags);
    else
        sp__db_report(L, m->source_file, s->source_line,
                      "slot '%s' of model '%s': no targeted material for target '%s'",
                      s->name, m->id, s->target);
}

static int read_model(loader *L, const char *path, xml_node *root, void *item)
{
    sp_model_info *m = item;
    sp_database *db = L->db;
    int line = m->source_line;
    m->class_name = sp__db_attr(L, root, "class");
    if (!m->class_name) /* only under OOM */
        return -1;
    sp__db_list(L, root, "tags", &m->tags, &m->tag_count, NULL);
    m->pools = sp__db_pools(L, root);
    m->class_index = SIZE_MAX;
    if (L->classes_ok) {
        sp_class_info key = {m->class_name, 0, 0, 0};
        const sp_class_info *c =
            db->class_count ? bsearch(&key, db->classes, db->class_count,
                                      sizeof *db->classes, sp__db_class_name_cmp)
                            : NULL;
        if (c)
            m->class_index = (size_t)(c - db->classes);
        else
            sp__db_report(L, path, line,
                          "model '%s': class '%s' is not declared in database.xml",
                          m->id, m->class_name);
    }
    m->primitive_size = 1.0f;

    size_t nslots = 0, nsup = 0;
    for (xml_node *n = sp__xml_first_child(root); n; n = sp__xml_next(n)) {
        nslots += sp__xml_is(n, "slot");
        nsup += sp__xml_is(n, "support");
    }
    sp_support_info *sups = nsup ? sp__db_alloc(db, nsup * sizeof *sups) : NULL;
    if (nsup && !sups) {
        L->oom = 1;
        return 0;
    }
    m->supports = sups;
    sp_slot_info *slots =
        nslots ? sp__db_alloc(db, nslots * sizeof *slots) : NULL;
    if (nslots && !slots) {
        L->oom = 1;
        return 0;
    }
    m->slots = slots;
    size_t k = 0;
    for (xml_node *n = sp__xml_first_child(root); n; n = sp__xml_next(n)) {
        int nline = sp__xml_line(n);
        if (sp__xml_is(n, "mesh")) {
            m->geometry = SP_GEOMETRY_MESH;
            char *ref = sp__db_attr(L, n, "file");
            if (ref && sp__db_check_file(L, path, nline, "mesh file", ref) == 0)
                m->mesh_file = ref;
        } else if (sp__xml_is(n, "primitive")) {
            m->geometry = SP_GEOMETRY_PRIMITIVE;
            char *shape = sp__xml_attr(n, "shape");
            for (int i = 0; shape && i < SP_PRIMITIVE_COUNT; i++)
                if (strcmp(shape, primitive_names[i]) == 0)
                    m->primitive = (sp_primitive)i;
            free(shape);
            sp__db_numbers(L, path, n, "size", 1, RANGE_POSITIVE,
                           &m->primitive_size);
        } else if (sp__xml_is(n, "support") && m->support_count < nsup) {
            sp_support_info *su = &sups[m->support_count];
            memset(su, 0, sizeof *su);
            su->source_line = nline;
            su->name = sp__db_attr(L, n, "name");
            if (!su->name)
                continue; /* only under OOM */
            sp__db_numbers(L, path, n, "min", 2, RANGE_ANY, su->min);
            sp__db_numbers(L, path, n, "max", 2, RANGE_ANY, su->max);
            sp__db_numbers(L, path, n, "z", 1, RANGE_ANY, &su->z);
            int dup = 0;
            for (size_t j = 0; j < m->support_count && !dup; j++)
                if (strcmp(sups[j].name, su->name) == 0) {
                    sp__db_report(L, path, nline,
                                  "model '%s': support name '%s' is already used at line %d",
                                  m->id, su->name, sups[j].source_line);
                    dup = 1;
                }
            if (dup)
                continue;
            if (!(su->min[0] <= su->max[0] && su->min[1] <= su->max[1]))
                sp__db_report(L, path, nline, "model '%s': support '%s': min must not exceed max",
                              m->id, su->name);
            m->support_count++;
        } else if (sp__xml_is(n, "slot") && k < nslots) {
            sp_slot_info *s = &slots[k];
            memset(s, 0, sizeof *s);
            s->source_line = nline;
            s->name = sp__db_attr(L, n, "name");
            if (!s->name)
                continue; /* only under OOM */
            int dup = 0;
            for (size_t j = 0; j < k && !dup; j++)
                if (strcmp(slots[j].name, s->name) == 0) {
                    sp__db_report(L, path, nline,
                                  "model '%s': slot name '%s' is already used at "
                                  "line %d", m->id, s->name, slots[j].source_line);
                    dup = 1;
                }
            if (dup)
                continue;
            char *written = NULL;
            s->material = SIZE_MAX;
            if (sp__db_list(L, n, "tags", &s->tags, &s->tag_count, &written)) {
                s->kind = SP_SLOT_TAGS;
            } else if ((s->target = sp__db_attr(L, n, "target")) != NULL) {
                s->kind = SP_SLOT_TARGET;
            } else if ((s->material_id = sp__db_attr(L, n, "material")) != NULL) {
                s->kind = SP_SLOT_FIXED;
            } else {
                continue; /* only under OOM */
            }
            k++;
            m->slot_count = k;
            check_slot(L, m, s, written ? written : "");
        }
    }
    return 0;
}

SP__DB_ITEM_CMP(model_cmp, sp_model_info)

const sp__db_kind sp__db_models = SP__DB_KIND(
    sp_model_info, models, model, "model", "models", 0, model_cmp, read_model);
