/*
 * module.c - the CPython extension `_synthpipe`: the synthpipe C
 * core (database, scenarios, the sampler and the batch path tracer) inside
 * Python, and so inside Blender.  API reference: docs/python-module.md.
 *
 * Multi-phase initialisation (PEP 489); every type is a heap type created
 * per module object and kept, with the exception type, in the module state,
 * so the module can be loaded in several interpreters and reloaded.
 *
 *   Error       exception; .status (e.g. "SP_ERROR_INVALID_INPUT") and
 *               .diagnostics, a list of (file, line, message); str() is the
 *               "file:line: message" lines
 *   Database    sp_database_open
 *   Scenario    sp_scenario_load
 *   Sampler     sp_sampler_new, .scene(i) -> dict (sp_sampler_resolve,
 *               sp_scene_xml, read back with the renderer's scene reader)
 *   Renderer    sp_renderer_new; .load(scene) -> Frame; .render(...) -> Frame
 *   Frame       sp_frame_load_memory / sp_frame_configure / sp_frame_render,
 *               progressive (samples accumulate), cancellable from any thread
 *   Pixels      one pass as a flat float32 buffer (buffer protocol, 'f')
 *   draw_text   the tile labels of the add-on's contact sheet (built-in
 *               6x10 bitmap font, label_font.h)
 *
 * Threads: rendering runs with the GIL released.  The progress callback of
 * sp_frame_render() is called from the rendering thread between passes; it
 * reads the cancel flags (atomics, no GIL) and takes the GIL with
 * PyGILState_Ensure() only to call a Python progress function.  One render
 * per renderer at a time (render.h): a second one raises RuntimeError.
 */
#include "module.h"

#include <time.h>

/* --- module state ------------------------------------------------------------ */

modstate *sp__py_state_of_module(PyObject *module)
{
    return (modstate *)PyModule_GetState(module);
}

/* The state of the module that defined the type of `self` (the types
 * cannot be subclassed, so the type is always the module's own). */
modstate *sp__py_state_of(PyObject *self)
{
    return (modstate *)PyType_GetModuleState(Py_TYPE(self));
}

/* tp_free of a heap type (PyType_GetSlot: the limited API has no struct
 * members). */
void sp__py_type_free(PyTypeObject *tp, void *self)
{
    freefunc f = (freefunc)PyType_GetSlot(tp, Py_tp_free);
    f(self);
}

/* TypeError "MESSAGE, not TYPENAME" for a wrong argument. */
void sp__py_type_error(const char *message, PyObject *got)
{
    PyObject *name = PyType_GetName(Py_TYPE(got));
    if (name) {
        PyErr_Format(PyExc_TypeError, "%s, not %.100U", message, name);
        Py_DECREF(name);
    }
}

/* --- errors ---------------------------------------------------------------- */

/* Raise for a failed status: MemoryError, IndexError for OUT_OF_RANGE,
 * KeyError for NOT_FOUND when asked, else Error carrying the diagnostics. */
PyObject *sp__py_raise_status(modstate *st, sp_status status, const sp_diagnostics *diag,
                              const char *what)
{
    if (status == SP_ERROR_OUT_OF_MEMORY)
        return PyErr_NoMemory();
    PyObject *list = PyList_New(0);
    PyObject *lines = PyList_New(0);
    if (!list || !lines)
        goto fail;
    size_t n = diag ? sp_diagnostics_count(diag) : 0;
    for (size_t i = 0; i < n; i++) {
        const char *file = sp_diagnostics_file(diag, i);
        int line = sp_diagnostics_line(diag, i);
        const char *msg = sp_diagnostics_message(diag, i);
        PyObject *t = Py_BuildValue("(sis)", file, line, msg);
        PyObject *s = line > 0 ? PyUnicode_FromFormat("%s:%d: %s", file, line, msg)
                               : PyUnicode_FromFormat("%s: %s", file, msg);
        if (!t || !s || PyList_Append(list, t) < 0 || PyList_Append(lines, s) < 0) {
            Py_XDECREF(t);
            Py_XDECREF(s);
            goto fail;
        }
        Py_DECREF(t);
        Py_DECREF(s);
    }
    PyObject *text;
    if (n) {
        PyObject *sep = PyUnicode_FromString("\n");
        text = sep ? PyUnicode_Join(sep, lines) : NULL;
        Py_XDECREF(sep);
    } else {
        text = PyUnicode_FromFormat("%s: %s", what, sp_status_string(status));
    }
    if (!text)
        goto fail;
    PyObject *exc = PyObject_CallFunctionObjArgs(st->error, text, NULL);
    Py_DECREF(text);
    if (!exc)
        goto fail;
    PyObject *stname = PyUnicode_FromString(sp_status_string(status));
    if (!stname || PyObject_SetAttrString(exc, "status", stname) < 0 ||
        PyObject_SetAttrString(exc, "diagnostics", list) < 0) {
        Py_XDECREF(stname);
        Py_DECREF(exc);
        goto fail;
    }
    Py_DECREF(stname);
    PyErr_SetObject(st->error, exc);
    Py_DECREF(exc);
fail:
    Py_XDECREF(list);
    Py_XDECREF(lines);
    return NULL;
}

sp_diagnostics *sp__py_new_diag(void)
{
    sp_diagnostics *d = NULL;
    if (sp_diagnostics_new(&d) != SP_OK) {
        PyErr_NoMemory();
        return NULL;
    }
    return d;
}

/* A str or os.PathLike argument as an encoded bytes object (owned). */
PyObject *sp__py_fs_path(PyObject *arg)
{
    PyObject *out = NULL;
    if (!PyUnicode_FSConverter(arg, &out))
        return NULL;
    return out;
}

/* --- the module ---------------------------------------------------------------- */

static PyMethodDef module_methods[] = {
    {"parse_scene", (PyCFunction)(void (*)(void))sp__py_mod_parse_scene, METH_VARARGS | METH_KEYWORDS,
     "parse_scene(xml, name='<scene>') -> dict\n\nRead scene description text "
     "(docs/format-scene.md) with the renderer's own reader into the dict of "
     "Sampler.scene().  Error (name:line: message) when it is not a valid scene."},
    {"draw_text", (PyCFunction)(void (*)(void))sp__py_mod_draw_text, METH_VARARGS | METH_KEYWORDS,
     "draw_text(buffer, width, height, x, y, text, *, color=(1, 1, 1, 1), scale=1, "
     "flip=False, background=None)\n\nDraw ASCII text into a writable RGBA float32 buffer "
     "(width x height x 4) with the built-in 6x10 bitmap font (X11 '6x10', public domain), "
     "each font pixel scale x scale.  (x, y): top-left corner, rows counted from the top; "
     "flip=True when the buffer is bottom row first (Blender).  '\\n' starts a new line; "
     "other characters outside ASCII 32..126 draw as '?'.  color/background: RGB(A) blended "
     "over the buffer with their alpha (no background: only the glyph pixels)."},
    {NULL, NULL, 0, NULL}};

static PyTypeObject *make_type(PyObject *module, PyType_Spec *spec)
{
    return (PyTypeObject *)PyType_FromModuleAndSpec(module, spec, NULL);
}

static int module_exec(PyObject *module)
{
    modstate *st = sp__py_state_of_module(module);
    st->error = PyErr_NewExceptionWithDoc(
        "_synthpipe.Error",
        "A synthpipe call failed.  str(e) is every problem as 'file:line: message' (one a "
        "line); e.status is the sp_status name, e.diagnostics a list of (file, line, message).",
        NULL, NULL);
    if (!st->error || PyModule_AddObjectRef(module, "Error", st->error) < 0)
        return -1;
    struct {
        PyTypeObject **slot;
        PyType_Spec *spec;
        const char *name;
    } types[] = {
        {&st->database_type, &Database_spec, "Database"},
        {&st->scenario_type, &Scenario_spec, "Scenario"},
        {&st->sampler_type, &Sampler_spec, "Sampler"},
        {&st->renderer_type, &Renderer_spec, "Renderer"},
        {&st->frame_type, &Frame_spec, "Frame"},
        {&st->pixels_type, &Pixels_spec, "Pixels"},
    };
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++) {
        *types[i].slot = make_type(module, types[i].spec);
        if (!*types[i].slot ||
            PyModule_AddObjectRef(module, types[i].name, (PyObject *)*types[i].slot) < 0)
            return -1;
    }
    if (sp__py_add_font_constants(module) < 0)
        return -1;
    PyObject *passes = PyTuple_New(SP_PASS_COUNT);
    for (int i = 0; passes && i < SP_PASS_COUNT; i++) {
        PyObject *s = PyUnicode_FromString(sp__py_pass_names[i]);
        if (!s) {
            Py_CLEAR(passes);
            break;
        }
        PyTuple_SetItem(passes, i, s);
    }
    if (!passes || PyModule_AddObject(module, "PASSES", passes) < 0) {
        Py_XDECREF(passes);
        return -1;
    }
    return 0;
}

static int module_traverse(PyObject *module, visitproc visit, void *arg)
{
    modstate *st = sp__py_state_of_module(module);
    Py_VISIT(st->error);
    Py_VISIT(st->database_type);
    Py_VISIT(st->scenario_type);
    Py_VISIT(st->sampler_type);
    Py_VISIT(st->renderer_type);
    Py_VISIT(st->frame_type);
    Py_VISIT(st->pixels_type);
    return 0;
}

static int module_clear(PyObject *module)
{
    modstate *st = sp__py_state_of_module(module);
    Py_CLEAR(st->error);
    Py_CLEAR(st->database_type);
    Py_CLEAR(st->scenario_type);
    Py_CLEAR(st->sampler_type);
    Py_CLEAR(st->renderer_type);
    Py_CLEAR(st->frame_type);
    Py_CLEAR(st->pixels_type);
    return 0;
}

static void module_free(void *module)
{
    module_clear((PyObject *)module);
}

static PyModuleDef_Slot module_slots[] = {{Py_mod_exec, module_exec}, {0, NULL}};

static struct PyModuleDef sp_module_def = {
    PyModuleDef_HEAD_INIT,
    "_synthpipe",
    "synthpipe's C core in Python: databases, scenarios, the sampler and the batch path tracer "
    "of `synthpipe render` (same code, same pixels).  See docs/python-module.md.",
    sizeof(modstate),
    module_methods,
    module_slots,
    module_traverse,
    module_clear,
    module_free};

PyMODINIT_FUNC PyInit__synthpipe(void);
PyMODINIT_FUNC PyInit__synthpipe(void)
{
    return PyModuleDef_Init(&sp_module_def);
}
