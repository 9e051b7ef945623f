/*
 * compile.h - a shader graph (dataset/graph.h) compiled once into a register
 * program for the VM (svm.h); docs/format-graph.md "Evaluation".
 *
 * Compilation walks the graph from the surface output: only nodes that
 * the output uses are compiled, each once per evaluation point, in
 * dependency (topological) order.  Every value lives in a flat float
 * register file (a float socket takes 1 register, a vector 3, a colour 4).
 * An operand names either a register or a constant: unlinked inputs and the
 * outputs of Value and RGB nodes are constants held in the program's
 * constant table (never copied per hit); a slot's <set> values replace the
 * constants of exposed inputs (sp__program_constants).  Links between
 * sockets of different types get a conversion instruction (Cycles'
 * implicit conversions, node_math.h).  Pure nodes whose inputs are all
 * constants are evaluated at compile time and their outputs become
 * constants (constant folding), except where an exposed input flows in.
 *
 * Shader sockets are not values: Mix Shader and Add Shader are compiled as
 * weights (a Mix Shader computes w (1 - fac) and w fac for its two inputs,
 * as Cycles' svm_node_mix_closure), and each closure node becomes an
 * instruction that appends a closure with the weight reaching it.  A closure
 * reached along two paths is emitted twice.
 *
 * Bump (and a displacement output, rendered as bump) evaluate the nodes
 * feeding their height three times: at the shading point and at two points
 * offset along the surface (finite differences; svm.h).
 *
 * Ownership: the program owns everything; it refers to nothing of the graph
 * after compilation except strings it copied.  Immutable and thread-safe
 * after compilation.
 */
#ifndef SP_SHADER_COMPILE_H
#define SP_SHADER_COMPILE_H

#include <stddef.h>
#include <stdint.h>

#include "dataset/graph.h"
#include "render/shader/node_color.h"
#include "synthpipe/status.h"

#define SP__SVM_MAX_IN 27        /* the most inputs of a node (Principled: 26 + weight) */
#define SP__SVM_MAX_OUT 13       /* the most outputs (Light Path) */
#define SP__SVM_CONST 0x8000u    /* operand flag: index into the constants */
#define SP__SVM_NONE 0xFFFFu     /* no operand / output not used */
#define SP__SVM_MAX_REGS 4096    /* floats of the register file */

typedef struct sp__svm_insn {
    uint16_t op;                 /* sp__svm_op (svm.c) */
    uint16_t node;               /* graph node index, for messages */
    uint16_t in[SP__SVM_MAX_IN]; /* operands, in the node's input socket order */
    uint16_t out[SP__SVM_MAX_OUT]; /* first register of each output socket */
    uint16_t weight;             /* closures: the weight operand */
    int32_t ip[6];               /* parsed enum / int props */
    float fp[2];                 /* float props */
    int32_t data;                /* index into ramps / curves / images, -1 none */
} sp__svm_insn;

typedef struct sp__svm_image {
    char *file;                  /* relative to the database folder */
    int colorspace;              /* SP__GRAPH_CS_* */
} sp__svm_image;

typedef struct sp__program {
    sp__svm_insn *code;
    size_t code_count;
    float *constants;            /* the graph's own values */
    size_t constant_count;
    uint16_t reg_count;          /* floats of the register file used */
    /* exposed inputs: expose i replaces constants[expose_const[i] ..
     * + expose_size[i]]; SP__SVM_NONE when the expose is not used */
    uint16_t *expose_const;
    int *expose_size;
    size_t expose_count;
    sp__svm_ramp_table *ramps;
    size_t ramp_count;
    sp__svm_curve_table *curves;
    size_t curve_count;
    sp__svm_image *images;       /* loaded by the renderer per frame (cache) */
    size_t image_count;
    int uses_uv;                 /* some node reads the UV map */
    int uses_color;              /* some Attribute node reads the colour attribute */
    int uses_topology;           /* Geometry Pointiness or Random Per Island is read
                                    (sp__mesh_topology) */
    int uses_tangent;            /* the UV map's MikkTSpace tangents are read: a Normal
                                    Map in tangent space, a Tangent node of UV-map
                                    direction (sp__mesh_tangents) */
    int has_emission;            /* some closure may emit */
    float emission_rgb[3];       /* the sum of the constant emissions (colour x
                                    strength x weight), for emitter sampling */
    int emission_varies;         /* some emission is not constant */
    int has_transparency;        /* Transparent closure or Principled alpha */
    int has_holdout;
} sp__program;

/* Compile graph g.  Problems (nodes the VM cannot evaluate, unsupported
 * property values) go to diag as file:line: message naming the node;
 * returns SP_ERROR_INVALID_INPUT then, SP_OK with *out, or
 * SP_ERROR_OUT_OF_MEMORY. */
sp_status sp__program_compile(const sp__graph *g, const char *material_id, sp_diagnostics *diag,
                              sp__program **out);
void sp__program_free(sp__program *p);

/* The constants for one slot: the program's with the slot's <set> values in
 * place of the exposed inputs'.  out holds p->constant_count floats. */
void sp__program_constants(const sp__program *p, const sp__graph *g, const char *const *set_names,
                           const float (*set_values)[4], size_t set_count, float *out);

#endif
