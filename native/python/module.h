/*
 * module.h - shared by the source files of the CPython extension `_synthpipe`
 * (native/python; API reference docs/python-module.md).  Not installed.
 *
 *   module.c         the module: state, errors, type creation, functions
 *   type_database.c  Database       type_scenario.c  Scenario
 *   type_sampler.c   Sampler        scene_dict.c     scene descriptions as dicts
 *   type_renderer.c  Renderer, rendering with the GIL released
 *   type_frame.c     Frame          type_pixels.c    Pixels
 *   draw_text.c      draw_text (the add-on's contact-sheet labels)
 *
 * Every file is a client of synthpipe's public API only (tests/api.cmake).
 */
#ifndef SP_PYTHON_MODULE_H
#define SP_PYTHON_MODULE_H

/* The stable ABI of CPython 3.11 (PEP 384): one binary, _synthpipe.abi3.so,
 * for every CPython from 3.11 on, so for every Blender from 4.2 (3.11) to
 * 5.x (3.13).  Only calls of the limited API are used. */
#define Py_LIMITED_API 0x030B0000
#define PY_SSIZE_T_CLEAN
#include <Python.h>


#include <stdatomic.h>
#include <stdint.h>

#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "synthpipe/scene.h"
#include "synthpipe/status.h"

/* The module state: the exception and the heap types, one set per module
 * object (PEP 489). */
typedef struct modstate {
    PyObject *error;
    PyTypeObject *database_type, *scenario_type, *sampler_type;
    PyTypeObject *renderer_type, *frame_type, *pixels_type;
} modstate;

typedef struct DatabaseObject {
    PyObject_HEAD
    sp_database *db;
    PyObject *path;   /* str */
} DatabaseObject;

typedef struct ScenarioObject {
    PyObject_HEAD
    sp_scenario *sc;
} ScenarioObject;

typedef struct PixelsObject {
    PyObject_HEAD
    float *data;
    Py_ssize_t count;          /* floats */
    uint32_t width, height;
    int channels;
    int flipped;
    const char *pass;          /* static */
    Py_ssize_t exports;
} PixelsObject;

typedef struct RendererObject {
    PyObject_HEAD
    sp_renderer *renderer;
    PyObject *database;
    atomic_int busy;       /* a render or load runs (the GIL is released) */
    sp_frame *current;     /* the frame rendering now; set and read with the GIL */
} RendererObject;

typedef struct FrameObject {
    PyObject_HEAD
    sp_frame *frame;
    RendererObject *renderer;
} FrameObject;

/* The type specs (each type file) and the pass names of Frame.pixels(). */
extern PyType_Spec Database_spec, Scenario_spec, Sampler_spec, Renderer_spec, Frame_spec,
    Pixels_spec;
extern const char *const sp__py_pass_names[SP_PASS_COUNT];

modstate *sp__py_state_of_module(PyObject *module);
modstate *sp__py_state_of(PyObject *self);
void sp__py_type_free(PyTypeObject *tp, void *self);
void sp__py_type_error(const char *message, PyObject *got);
PyObject *sp__py_raise_status(modstate *st, sp_status status, const sp_diagnostics *diag,
                              const char *what);
sp_diagnostics *sp__py_new_diag(void);
PyObject *sp__py_fs_path(PyObject *arg);
int sp__py_db_ready(DatabaseObject *self);
int sp__py_put(PyObject *d, const char *key, PyObject *value);
PyObject *sp__py_child_dict(PyObject *parent, const char *key);
int sp__py_sc_ready(ScenarioObject *self);
PyObject *sp__py_dtuple(const double *v, int n);
PyObject *sp__py_scene_dict_from_xml(modstate *st, const char *xml, size_t len, const char *name);
PyObject *sp__py_mod_parse_scene(PyObject *module, PyObject *args, PyObject *kw);
PixelsObject *sp__py_pixels_new(modstate *st, uint32_t width, uint32_t height, int channels,
                                const char *pass);
int sp__py_acquire(RendererObject *r);
void sp__py_release(RendererObject *r);
int sp__py_render_frame(FrameObject *f, uint32_t samples, uint32_t step, PyObject *callback);
PyObject *sp__py_mod_draw_text(PyObject *module, PyObject *args, PyObject *kw);
/* draw_text.c: FONT_WIDTH and FONT_HEIGHT on the module; -1 with an
 * exception set on failure. */
int sp__py_add_font_constants(PyObject *module);

#endif
