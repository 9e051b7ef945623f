/*
 * graph.h - shader-graph materials (docs/format-graph.md): the <graph> of a
 * material file parsed and checked into plain structs.  Internal (sp__);
 * the public view is sp_graph in synthpipe/database.h (the database hands
 * out `const sp_graph *`, which is this struct).
 *
 * Checked here, each reported as `file:line: message` (the message texts
 * are in docs/format-graph.md, "Validation"): unknown node types, duplicate
 * node ids, unknown props and prop values, unknown sockets, input values of
 * the wrong size, links from or to unknown nodes (dangling ids) or sockets,
 * links between a shader and a non-shader socket, an input linked twice,
 * cycles, a missing or non-shader surface output, a displacement output
 * that is a shader, node children (ramp, curves, image) on nodes that take
 * none, exposed inputs naming unknown or linked sockets, of the wrong type,
 * or more than one palette input.  Image files must exist inside the
 * database folder.  <dropped> entries are kept (warnings, not errors).
 *
 * Ownership: sp__graph_parse() returns a graph that owns every string and
 * array it points to; sp__graph_free() releases it.  A parsed graph is
 * immutable and may be read by several threads.
 */
#ifndef SP_GRAPH_H
#define SP_GRAPH_H

#include <stddef.h>

#include "dataset/graph_nodes.h"
#include "synthpipe/database.h"
#include "synthpipe/status.h"

/* The colour space of a graph's image (<image colorspace>). */
typedef enum sp__graph_colorspace {
    SP__GRAPH_CS_SRGB = 0,      /* 8/16-bit colour: decoded from sRGB */
    SP__GRAPH_CS_LINEAR,        /* linear colour (Blender "Linear", "Linear Rec.709") */
    SP__GRAPH_CS_NONCOLOR       /* data, no transform ("Non-Color", "Raw") */
} sp__graph_colorspace;

typedef struct sp__graph_prop {
    const char *name, *value;
    int line;
} sp__graph_prop;

typedef struct sp__graph_value {   /* an <input> or a Value/RGB <output> */
    int socket;                    /* index into the node's inputs / outputs */
    float v[4];                    /* sp__socket_type_size() floats used */
    int line;
} sp__graph_value;

typedef struct sp__graph_stop {
    float position;
    float color[4];
} sp__graph_stop;

typedef struct sp__graph_ramp {    /* ValToRGB's color ramp */
    const char *interpolation;     /* LINEAR EASE B_SPLINE CARDINAL CONSTANT */
    const char *color_mode;        /* RGB HSV HSL */
    const char *hue_interpolation; /* NEAR FAR CW CCW */
    sp__graph_stop *stops;         /* in file order (positions ascending) */
    size_t stop_count;
} sp__graph_ramp;

/* A curve node's curve mapping as Cycles renders it (<curve>): Blender's
 * curves sampled at SP__GRAPH_CURVE_SIZE points t_i = min_x + i/(N-1) (max_x -
 * min_x), three channels per point (RGB Curves: R, G, B of the combined
 * curve; Vector Curves: X, Y, Z; Float Curve: the first). */
#define SP__GRAPH_CURVE_SIZE 256
typedef struct sp__graph_curve {
    float min_x, max_x;
    int extrapolate;               /* extend="EXTRAPOLATED" (else HORIZONTAL) */
    float *values;                 /* 3 * SP__GRAPH_CURVE_SIZE, point-major */
} sp__graph_curve;

typedef struct sp__graph_image {
    const char *file;              /* relative to the database folder; exists */
    sp__graph_colorspace colorspace;
} sp__graph_image;

typedef struct sp__graph_node {
    const char *id, *label;        /* label: may be NULL */
    const sp__node_def *def;       /* the registry's definition */
    sp__graph_prop *props;         /* as written (checked against def) */
    size_t prop_count;
    sp__graph_value *inputs;       /* <input>: unlinked input values */
    size_t input_count;
    sp__graph_value *outputs;      /* <output>: Value / RGB node values */
    size_t output_count;
    sp__graph_ramp *ramp;          /* ValToRGB, else NULL */
    sp__graph_curve *curve;        /* curve nodes, else NULL */
    sp__graph_image *image;        /* TexImage, else NULL */
    int line;
} sp__graph_node;

typedef struct sp__graph_link {
    size_t from_node;              /* index into nodes */
    int from_socket;               /* output index */
    size_t to_node;
    int to_socket;                 /* input index */
    int line;
} sp__graph_link;

typedef struct sp__graph_expose {
    const char *name;              /* token, unique in the material */
    size_t node;
    int socket;                    /* input index, or output index when is_output */
    int is_output;                 /* a Value / RGB node's output */
    sp__socket_type type;          /* float or color (vector allowed) */
    int palette;                   /* the colour a palette drives */
    int has_min, has_max;
    float min, max;
    float value[4];                /* the graph's own value of that socket */
    int line;
} sp__graph_expose;

typedef struct sp__graph_dropped {
    const char *node, *type, *reason;
    int line;
} sp__graph_dropped;

struct sp_graph {
    const char *file;              /* the material file, for messages */
    int line;                      /* of <graph> */
    sp__graph_node *nodes;         /* in file order */
    size_t node_count;
    sp__graph_link *links;
    size_t link_count;
    size_t surface_node;           /* <output surface="NODE.SOCKET"> */
    int surface_socket;
    int has_displacement;
    size_t displacement_node;
    int displacement_socket;
    sp__graph_expose *exposes;     /* in file order */
    size_t expose_count;
    int palette_expose;            /* index of the palette="1" expose, -1: none */
    sp__graph_dropped *dropped;
    size_t dropped_count;
    int volume_dropped;            /* <output volume="1">: a Volume input was dropped */
};
typedef struct sp_graph sp__graph;

struct _xmlNode;
/* Parse and check the <graph> element `elem` of material file `file`
 * (validated against the schema already).  db_dir: the database folder, for
 * image files.  Every problem goes to diag; returns SP_ERROR_INVALID_INPUT
 * when there was any (and *out = NULL), SP_ERROR_OUT_OF_MEMORY, or SP_OK. */
sp_status sp__graph_parse(struct _xmlNode *elem, const char *file, const char *db_dir,
                          sp_diagnostics *diag, sp__graph **out);
void sp__graph_free(sp__graph *g);

/* The index of the node with id, or -1. */
long sp__graph_find_node(const sp__graph *g, const char *id);
/* The link into input `socket` of node `node`, or NULL when unlinked. */
const sp__graph_link *sp__graph_input_link(const sp__graph *g, size_t node, int socket);
/* The value of an unlinked input: the <input> written, else the registry's
 * default (4 floats). */
void sp__graph_input_value(const sp__graph *g, size_t node, int socket, float out[4]);
/* The index of the expose with that name, or -1. */
long sp__graph_find_expose(const sp__graph *g, const char *name);

/* The warnings of a graph (one per <dropped>, one for a dropped Volume),
 * added to diag as file:line: warning: ... */
void sp__graph_warnings(const sp__graph *g, const char *material_id, sp_diagnostics *diag);

#endif
