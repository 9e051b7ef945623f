/*
 * scenario_parser.h - the state shared by the steps of reading a scenario
 * (private to the scenario*.c files of native/src/dataset).
 *
 *   scenario.c          sp_scenario_load: the steps in order; free; accessors
 *   scenario_parse.c    the element walk: one sp__param per declared parameter
 *   scenario_resolve.c  after the walk: coordinates, names, value ranges
 *   scenario_explain.c  the scenario's own words for common schema mistakes,
 *                       then RelaxNG validation
 *
 * Nothing here looks at a database (binding is sampler.c).
 */
#ifndef SP_SCENARIO_PARSER_H
#define SP_SCENARIO_PARSER_H

#include <libxml/tree.h>

#include "dataset/scenario_internal.h"

/* One load in progress: the scenario being built (owned by the load) and
 * where messages go.  Every step adds to errors; oom stops the next steps. */
typedef struct sp__scenario_parser {
    sp_scenario *s;
    sp_diagnostics *diag;
    const char *path;
    int errors;
    int oom;
    uint32_t instance;  /* the instance slot being walked (<object max>) */
} sp__scenario_parser;

/* Report "path:line: message" and count it as an error. */
#define ERR(p, line, ...)                                                     \
    do {                                                                      \
        sp__diag_addf((p)->diag, (p)->path, (line), __VA_ARGS__);             \
        (p)->errors++;                                                        \
    } while (0)

/* The index of name in names[0..n), -1 when absent. */
int sp__scenario_field_index(const char *const *names, size_t n, const char *name);

/* 1 when n is a distribution element (uniform, loguniform, normal, choice,
 * tabular, fixed). */
int sp__scenario_is_distribution(xmlNodePtr n);

/* The walk over the root's children in document order (scenario_parse.c):
 * sampling, image, camera, objects, environment, lights, params, effects,
 * post, splits and variants; then the implicit split and split offsets. */
void sp__scenario_parse_document(sp__scenario_parser *p, xmlNodePtr root);

/* After the walk (scenario_resolve.c): coordinates (explicit ones first,
 * then the lowest free one in document order); names used by <sampling
 * restart>, <order>, overrides and effects; value ranges of the built-in
 * parameters and of their overrides. */
void sp__scenario_assign_coordinates(sp__scenario_parser *p);
void sp__scenario_resolve_names(sp__scenario_parser *p, xmlNodePtr root);
void sp__scenario_check_ranges(sp__scenario_parser *p);

/* Explain common mistakes, then validate against the embedded RelaxNG
 * schema (scenario_explain.c); 0 when the document is valid. */
int sp__scenario_explain_and_validate(xmlDocPtr doc, const char *path, sp_diagnostics *diag);

#endif
