/* database_materials.c - materials/ *.xml: parameters, textures, graphs,
 * effects (docs/format-database.md). */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <string.h>

#include "dataset/database_internal.h"

void sp_material_params_default(sp_material_params *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    p->base_color[0] = p->base_color[1] = p->base_color[2] = 0.8f;
    p->metallic = 0.0f;
    p->roughness = 0.5f;
    p->specular = 0.5f;
    p->ior = 1.45f;
    p->transmission = 0.0f;
    p->emission_strength = 0.0f;
    p->alpha = 1.0f;
    p->normal_strength = 1.0f;
    for (int i = 0; i < SP_PARAM_COUNT; i++) {
        sp_texture_ref *t = &p->texture[i];
        t->file = NULL;
        t->colorspace = (i == SP_PARAM_BASE_COLOR || i == SP_PARAM_EMISSION)
                            ? SP_COLORSPACE_SRGB
                            : SP_COLORSPACE_LINEAR;
        t->scale[0] = t->scale[1] = 1.0f;
        t->offset[0] = t->offset[1] = 0.0f;
        t->rotation = 0.0f;
    }
}

/* The <texture> child of a parameter element, if any.  1 when present. */
static int read_texture(loader *L, const char *file, xml_node *param,
                        sp_material_param which, sp_texture_ref *t)
{
    xml_node *n = sp__xml_first_child(param);
    if (!n || !sp__xml_is(n, "texture"))
        return 0;
    int line = sp__xml_line(n);
    char *ref = sp__db_attr(L, n, "file");
    if (!ref)
        return 0;
    if (sp__db_check_file(L, file, line, "texture file", ref) == 0)
        t->file = ref;
    char *cs = sp__xml_attr(n, "colorspace");
    if (cs) {
        t->colorspace = strcmp(cs, "srgb") == 0 ? SP_COLORSPACE_SRGB
                                                : SP_COLORSPACE_LINEAR;
        if (which == SP_PARAM_NORMAL && t->colorspace != SP_COLORSPACE_LINEAR)
            sp__db_report(L, file, line,
                          "a normal map holds data, not colors: its colorspace must "
                          "be 'linear'");
        free(cs);
    }
    sp__db_numbers(L, file, n, "scale", 2, RANGE_NONZERO, t->scale);
    sp__db_numbers(L, file, n, "offset", 2, RANGE_ANY, t->offset);
    sp__db_numbers(L, file, n, "rotation", 1, RANGE_ANY, &t->rotation);
    return 1;
}

typedef struct scalar_param {
    const char *element;
    sp_material_param which;
    size_t offset;   /* of the float in sp_material_params */
    range_kind range;
} scalar_param;

static const scalar_param scalar_params[] = {
    {"metallic", SP_PARAM_METALLIC, offsetof(sp_material_params, metallic), RANGE_UNIT},
    {"roughness", SP_PARAM_ROUGHNESS, offsetof(sp_material_params, roughness), RANGE_UNIT},
    {"specular", SP_PARAM_SPECULAR, offsetof(sp_material_params, specular), RANGE_UNIT},
    {"ior", SP_PARAM_IOR, offsetof(sp_material_params, ior), RANGE_AT_LEAST_1},
    {"transmission", SP_PARAM_TRANSMISSION, offsetof(sp_material_params, transmission), RANGE_UNIT},
    {"alpha", SP_PARAM_ALPHA, offsetof(sp_material_params, alpha), RANGE_UNIT},
};

static void read_params(loader *L, const char *file, xml_node *root,
                        sp_material_params *p)
{
    sp_material_params_default(p);
    for (xml_node *n = sp__xml_first_child(root); n; n = sp__xml_next(n)) {
        if (sp__xml_is(n, "base_color")) {
            int tex = read_texture(L, file, n, SP_PARAM_BASE_COLOR,
                                   &p->texture[SP_PARAM_BASE_COLOR]);
            if (tex) /* the texture is multiplied by the color: default white */
                p->base_color[0] = p->base_color[1] = p->base_color[2] = 1.0f;
            sp__db_numbers(L, file, n, "value", 3, RANGE_NONNEG, p->base_color);
        } else if (sp__xml_is(n, "emission")) {
            int tex = read_texture(L, file, n, SP_PARAM_EMISSION,
                                   &p->texture[SP_PARAM_EMISSION]);
            if (tex)
                p->emission_color[0] = p->emission_color[1] =
                    p->emission_color[2] = 1.0f;
            sp__db_numbers(L, file, n, "color", 3, RANGE_NONNEG, p->emission_color);
            sp__db_numbers(L, file, n, "strength", 1, RANGE_NONNEG,
                           &p->emission_strength);
        } else if (sp__xml_is(n, "normal")) {
            read_texture(L, file, n, SP_PARAM_NORMAL,
                         &p->texture[SP_PARAM_NORMAL]);
            sp__db_numbers(L, file, n, "strength", 1, RANGE_NONNEG,
                           &p->normal_strength);
        } else {
            for (size_t i = 0; i < sizeof scalar_params / sizeof *scalar_params;
                 i++) {
                const scalar_param *s = &scalar_params[i];
                if (!sp__xml_is(n, s->element))
                    continue;
                read_texture(L, file, n, s->which, &p->texture[s->which]);
                sp__db_numbers(L, file, n, "value", 1, s->range,
                               (float *)((char *)p + s->offset));
                break;
            }
        }
    }
}

/* A material's <graph> (dataset/graph.c reports its problems). */
static void read_graph(loader *L, const char *path, xml_node *n, sp_material_info *m)
{
    sp_database *db = L->db;
    sp__graph *g = NULL;
    size_t before = sp_diagnostics_count(L->diag);
    sp_status st = sp__graph_parse(n, path, db->dir, L->diag, &g);
    if (st == SP_ERROR_OUT_OF_MEMORY) {
        L->oom = 1;
        return;
    }
    if (st != SP_OK) {
        size_t after = sp_diagnostics_count(L->diag);
        L->errors += after > before ? (int)(after - before) : 1;
        return;
    }
    if (sp__grow((void **)&db->graphs, &db->graph_capacity, db->graph_count + 1,
                 sizeof *db->graphs) != SP_OK) {
        sp__graph_free(g);
        L->oom = 1;
        return;
    }
    db->graphs[db->graph_count++] = g;
    m->graph = g;
    /* the graph's "base colour" (its palette input), for palette filters */
    if (g->palette_expose >= 0)
        memcpy(m->params.base_color, g->exposes[g->palette_expose].value,
               sizeof m->params.base_color);
}

static int read_material(loader *L, const char *path, xml_node *root, void *item)
{
    sp_material_info *m = item;
    int line = m->source_line;
    char *kind = sp__xml_attr(root, "kind");
    if (!kind || strcmp(kind, "fixed") == 0)
        m->kinds = 0;
    else if (strcmp(kind, "universal") == 0)
        m->kinds = SP_KIND_UNIVERSAL;
    else if (strcmp(kind, "targeted") == 0)
        m->kinds = SP_KIND_TARGETED;
    else
        m->kinds = SP_KIND_UNIVERSAL | SP_KIND_TARGETED;
    int has_tags = sp__db_list(L, root, "tags", &m->tags, &m->tag_count, NULL);
    int has_targets =
        sp__db_list(L, root, "targets", &m->targets, &m->target_count, NULL);
    if ((m->kinds & SP_KIND_UNIVERSAL) && !has_tags)
        sp__db_report(L, path, line,
                      "material '%s' has kind '%s' but no tags: a universal material "
                      "needs tags", m->id, kind);
    if ((m->kinds & SP_KIND_TARGETED) && !has_targets)
        sp__db_report(L, path, line,
                      "material '%s' has kind '%s' but no targets: a targeted "
                      "material needs targets", m->id, kind);
    if (!(m->kinds & SP_KIND_UNIVERSAL) && has_tags)
        sp__db_report(L, path, line,
                      "material '%s' has kind '%s' and tags: only universal "
                      "materials (kind universal or both) have tags", m->id,
                      kind ? kind : "");
    if (!(m->kinds & SP_KIND_TARGETED) && has_targets)
        sp__db_report(L, path, line,
                      "material '%s' has kind '%s' and targets: only targeted "
                      "materials (kind targeted or both) have targets", m->id,
                      kind ? kind : "");
    free(kind);
    m->pools = sp__db_pools(L, root);
    read_params(L, path, root, &m->params);
    for (xml_node *n = sp__xml_first_child(root); n; n = sp__xml_next(n))
        if (sp__xml_is(n, "effects"))
            m->has_effects = sp__db_effects(L, path, n, "accept", &m->effects);
        else if (sp__xml_is(n, "graph"))
            read_graph(L, path, n, m);
    return 0;
}

SP__DB_ITEM_CMP(material_cmp, sp_material_info)

const sp__db_kind sp__db_materials = SP__DB_KIND(
    sp_material_info, materials, material, "material", "materials", 1, material_cmp,
    read_material);
