/*
 * type_renderer.c - _synthpipe.Renderer: sp_renderer_new, loading frames;
 * rendering with the GIL released (progress callback, cancellation).
 */
#include "module.h"

#include <string.h>
#include <time.h>

/* --- Renderer and Frame ---------------------------------------------------- */

static int Renderer_init(RendererObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"database", "threads", "cache_mb", NULL};
    modstate *st = sp__py_state_of((PyObject *)self);
    PyObject *db;
    int threads = 0;
    long long cache_mb = 0;
    if (!st || !PyArg_ParseTupleAndKeywords(args, kw, "O!|$iL:Renderer", kwlist,
                                            st->database_type, &db, &threads, &cache_mb))
        return -1;
    if (self->renderer) {
        PyErr_SetString(PyExc_RuntimeError, "Renderer is already created");
        return -1;
    }
    if (threads < 0 || threads > 4096) {
        PyErr_Format(PyExc_ValueError, "threads must be 0 (one per core) .. 4096, not %d", threads);
        return -1;
    }
    if (cache_mb < 0 || cache_mb > (1LL << 40)) {
        PyErr_Format(PyExc_ValueError, "cache_mb must be >= 0, not %lld", cache_mb);
        return -1;
    }
    if (!sp__py_db_ready((DatabaseObject *)db))
        return -1;
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    opt.threads = (uint32_t)threads;
    opt.cache_bytes = (uint64_t)cache_mb << 20;
    sp_status status = sp_renderer_new(((DatabaseObject *)db)->db, &opt, &self->renderer);
    if (status != SP_OK) {
        self->renderer = NULL;
        sp__py_raise_status(st, status, NULL, "sp_renderer_new");
        return -1;
    }
    self->database = Py_NewRef(db);
    atomic_init(&self->busy, 0);
    self->current = NULL;
    return 0;
}

static void Renderer_dealloc(RendererObject *self)
{
    PyTypeObject *tp = Py_TYPE((PyObject *)self);
    PyObject_GC_UnTrack(self);
    sp_renderer_free(self->renderer);
    Py_CLEAR(self->database);
    sp__py_type_free(tp, self);
    Py_DECREF(tp);
}

static int Renderer_traverse(RendererObject *self, visitproc visit, void *arg)
{
    Py_VISIT((PyObject *)Py_TYPE((PyObject *)self));
    Py_VISIT(self->database);
    return 0;
}

static int renderer_ready(RendererObject *self)
{
    if (!self->renderer) {
        PyErr_SetString(PyExc_ValueError, "Renderer is not created");
        return 0;
    }
    return 1;
}

int sp__py_acquire(RendererObject *r)
{
    int expected = 0;
    if (!atomic_compare_exchange_strong(&r->busy, &expected, 1)) {
        PyErr_SetString(PyExc_RuntimeError,
                        "the renderer is busy in another thread (one render at a time)");
        return 0;
    }
    return 1;
}

void sp__py_release(RendererObject *r)
{
    atomic_store(&r->busy, 0);
}

/* The XML text of a scene argument: a dict with "xml" (Sampler.scene), str or
 * bytes.  Returns a new reference to a bytes object. */
static PyObject *scene_bytes(PyObject *scene)
{
    PyObject *x = scene;
    if (PyDict_Check(scene)) {
        x = PyDict_GetItemString(scene, "xml");
        if (!x) {
            PyErr_SetString(PyExc_ValueError, "scene dict has no 'xml' (use Sampler.scene())");
            return NULL;
        }
    }
    if (PyUnicode_Check(x))
        return PyUnicode_AsUTF8String(x);
    if (PyBytes_Check(x))
        return Py_NewRef(x);
    sp__py_type_error("scene must be a dict from Sampler.scene(), or XML text (str or bytes)", x);
    return NULL;
}

static int check_size(const char *what, long long v, long long max)
{
    if (v < 0 || v > max) {
        PyErr_Format(PyExc_ValueError, "%s must be 0 (the scene's) .. %lld, not %lld", what, max, v);
        return -1;
    }
    return 0;
}

/* Load (and configure) a frame; returns a new Frame or NULL. */
static FrameObject *load_frame(RendererObject *self, PyObject *scene, const char *name,
                               long long width, long long height, long long spp,
                               long long bounces)
{
    modstate *st = sp__py_state_of((PyObject *)self);
    if (!renderer_ready(self) || check_size("width", width, 65536) < 0 ||
        check_size("height", height, 65536) < 0 || check_size("spp", spp, 1 << 24) < 0 ||
        check_size("max_bounces", bounces, 1024) < 0)
        return NULL;
    if ((width == 0) != (height == 0)) {
        PyErr_SetString(PyExc_ValueError, "give both width and height, or neither");
        return NULL;
    }
    PyObject *bytes = scene_bytes(scene);
    if (!bytes)
        return NULL;
    char namebuf[64];
    if (!name) {
        PyObject *idx = PyDict_Check(scene) ? PyDict_GetItemString(scene, "index") : NULL;
        if (idx && PyLong_Check(idx))
            snprintf(namebuf, sizeof namebuf, "<scene %llu>", PyLong_AsUnsignedLongLong(idx));
        else
            snprintf(namebuf, sizeof namebuf, "<scene>");
        PyErr_Clear();
        name = namebuf;
    }
    sp_diagnostics *diag = sp__py_new_diag();
    if (!diag || !sp__py_acquire(self)) {
        sp_diagnostics_free(diag);
        Py_DECREF(bytes);
        return NULL;
    }
    sp_frame *frame = NULL;
    sp_status status;
    const char *xml = PyBytes_AsString(bytes);
    size_t len = (size_t)PyBytes_Size(bytes);
    Py_BEGIN_ALLOW_THREADS
    status = sp_frame_load_memory(self->renderer, xml, len, name, diag, &frame);
    if (status == SP_OK) {
        sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
        fs.width = (uint32_t)width;
        fs.height = (uint32_t)height;
        fs.spp = (uint32_t)spp;
        fs.max_bounces = (uint32_t)bounces;
        status = sp_frame_configure(frame, &fs);
    }
    Py_END_ALLOW_THREADS
    sp__py_release(self);
    Py_DECREF(bytes);
    if (status != SP_OK) {
        sp_frame_free(frame);
        sp__py_raise_status(st, status, diag, name);
        sp_diagnostics_free(diag);
        return NULL;
    }
    sp_diagnostics_free(diag);
    FrameObject *f = PyObject_GC_New(FrameObject, st->frame_type);
    if (!f) {
        sp_frame_free(frame);
        return NULL;
    }
    f->frame = frame;
    f->renderer = (RendererObject *)Py_NewRef((PyObject *)self);
    PyObject_GC_Track(f);
    return f;
}

static PyObject *Renderer_load(RendererObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"scene", "width", "height", "spp", "max_bounces", "name", NULL};
    PyObject *scene;
    long long w = 0, h = 0, spp = 0, b = 0;
    const char *name = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|$LLLLz:load", kwlist, &scene, &w, &h, &spp,
                                     &b, &name))
        return NULL;
    return (PyObject *)load_frame(self, scene, name, w, h, spp, b);
}

/* --- rendering with the GIL released ----------------------------------------------- */

typedef struct progress_ctx {
    FrameObject *frame;
    PyObject *callback;      /* borrowed; may be NULL */
    uint32_t done_before;    /* samples of this call before the current step */
    uint32_t total;          /* samples of this call */
    uint32_t step;
    int failed;              /* the callback raised: exception saved below */
    PyObject *exc_type, *exc_value, *exc_tb;
    int stop;                /* the callback returned true */
} progress_ctx;

/* sp_progress_fn: called by sp_frame_render() from this (the rendering)
 * thread, without the GIL, between passes. */
static int on_progress(void *user, double fraction)
{
    progress_ctx *c = user;
    if (!c->callback)
        return 0;
    PyGILState_STATE g = PyGILState_Ensure();
    double done = ((double)c->done_before + fraction * c->step) / (c->total ? c->total : 1);
    PyObject *r = PyObject_CallFunction(c->callback, "dI", done,
                                        sp_frame_samples(c->frame->frame));
    int stop = 0;
    if (!r) {
        c->failed = 1;
        PyErr_Fetch(&c->exc_type, &c->exc_value, &c->exc_tb);
        stop = 1;
    } else {
        stop = PyObject_IsTrue(r) == 1;
        Py_DECREF(r);
        PyErr_Clear();
        if (stop)
            c->stop = 1;
    }
    PyGILState_Release(g);
    return stop;
}

/* Render `samples` more samples (0: up to the target) in passes of at most
 * `step` samples; returns 1 when complete, 0 when cancelled, -1 on error. */
int sp__py_render_frame(FrameObject *f, uint32_t samples, uint32_t step, PyObject *callback)
{
    modstate *st = sp__py_state_of((PyObject *)f);
    if (!f->frame) {
        PyErr_SetString(PyExc_ValueError, "Frame is closed");
        return -1;
    }
    if (callback == Py_None)
        callback = NULL;
    if (callback && !PyCallable_Check(callback)) {
        sp__py_type_error("progress must be callable or None", callback);
        return -1;
    }
    if (!sp__py_acquire(f->renderer))
        return -1;
    Py_INCREF((PyObject *)f);
    uint32_t have = sp_frame_samples(f->frame), target = sp_frame_target_samples(f->frame);
    if (samples == 0)
        samples = target > have ? target - have : 0;
    if (step == 0)
        step = 1;
    progress_ctx c = {f, callback, 0, samples, 0, 0, NULL, NULL, NULL, 0};
    sp_status status = SP_OK;
    int was_cancelled = 0;
    f->renderer->current = f->frame;
    Py_BEGIN_ALLOW_THREADS
    if (samples == 0) /* nothing to add: the ground-truth passes, if not done yet */
        status = sp_frame_render(f->frame, 0, NULL, NULL);
    while (status == SP_OK && c.done_before < samples) {
        if (c.stop || c.failed)
            break;
        c.step = samples - c.done_before < step ? samples - c.done_before : step;
        status = sp_frame_render(f->frame, c.step, on_progress, &c);
        /* a cancelled step keeps the samples of its finished passes */
        c.done_before = sp_frame_samples(f->frame) - have;
    }
    if (status == SP_ERROR_CANCELLED)
        status = SP_OK;
    if (c.done_before < samples)
        was_cancelled = 1;
    Py_END_ALLOW_THREADS
    f->renderer->current = NULL;
    sp__py_release(f->renderer);
    Py_DECREF(f);
    if (c.failed) {
        PyErr_Restore(c.exc_type, c.exc_value, c.exc_tb);
        return -1;
    }
    if (status != SP_OK) {
        sp__py_raise_status(st, status, NULL, "sp_frame_render");
        return -1;
    }
    return was_cancelled ? 0 : 1;
}

static PyObject *Renderer_render(RendererObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"scene", "width", "height", "spp", "max_bounces", "name",
                             "progress", "step", NULL};
    PyObject *scene, *progress = Py_None;
    long long w = 0, h = 0, spp = 0, b = 0, step = 1;
    const char *name = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|$LLLLzOL:render", kwlist, &scene, &w, &h, &spp,
                                     &b, &name, &progress, &step))
        return NULL;
    if (step < 1 || step > (1 << 24)) {
        PyErr_Format(PyExc_ValueError, "step must be 1 .. %d, not %lld", 1 << 24, step);
        return NULL;
    }
    if (progress != Py_None && !PyCallable_Check(progress)) {
        sp__py_type_error("progress must be callable or None", progress);
        return NULL;
    }
    FrameObject *f = load_frame(self, scene, name, w, h, spp, b);
    if (!f)
        return NULL;
    if (sp__py_render_frame(f, 0, (uint32_t)step, progress) < 0) {
        Py_DECREF(f);
        return NULL;
    }
    return (PyObject *)f;
}

static PyObject *Renderer_cancel(RendererObject *self, PyObject *Py_UNUSED(ignored))
{
    /* current is set and cleared with the GIL held, which this call holds:
     * the frame cannot go away under it */
    if (self->current)
        sp_frame_cancel(self->current);
    Py_RETURN_NONE;
}

static PyObject *Renderer_get(RendererObject *self, void *closure)
{
    if (!renderer_ready(self))
        return NULL;
    if (!strcmp(closure, "database"))
        return Py_NewRef(self->database);
    if (!strcmp(closure, "busy"))
        return PyBool_FromLong(atomic_load(&self->busy));
    sp_cache_stats cs;
    sp_renderer_cache_stats(self->renderer, &cs);
    return Py_BuildValue("{sKsKsKsKsK}", "loads", (unsigned long long)cs.loads, "hits",
                         (unsigned long long)cs.hits, "evictions",
                         (unsigned long long)cs.evictions, "bytes_read",
                         (unsigned long long)cs.bytes_read, "bytes_held",
                         (unsigned long long)cs.bytes_held);
}

static PyMethodDef Renderer_methods[] = {
    {"load", (PyCFunction)(void (*)(void))Renderer_load, METH_VARARGS | METH_KEYWORDS,
     "load(scene, *, width=0, height=0, spp=0, max_bounces=0, name=None) -> Frame\n\n"
     "Load a scene (a dict from Sampler.scene(), or scene XML text) for rendering: "
     "sp_frame_load_memory + sp_frame_configure.  0 keeps the scene's setting.  Bad scenes "
     "raise Error with file:line: message (name, default '<scene N>', is the file name in "
     "messages); bad numbers ValueError."},
    {"render", (PyCFunction)(void (*)(void))Renderer_render, METH_VARARGS | METH_KEYWORDS,
     "render(scene, *, width=0, height=0, spp=0, max_bounces=0, name=None, progress=None, "
     "step=1) -> Frame\n\nload() then Frame.render(): the frame rendered to its spp (unless "
     "cancelled: see Frame.complete)."},
    {"cancel", (PyCFunction)Renderer_cancel, METH_NOARGS,
     "cancel()\n\nStop the render running on this renderer now, from any thread "
     "(sp_frame_cancel): it returns within one image row of work.  No effect when no render "
     "runs."},
    {NULL, NULL, 0, NULL}};

static PyGetSetDef Renderer_getset[] = {
    {"database", (getter)Renderer_get, NULL, "the Database", "database"},
    {"busy", (getter)Renderer_get, NULL, "True while a load or render runs", "busy"},
    {"cache_stats", (getter)Renderer_get, NULL, "the resource cache's counters (dict)", "stats"},
    {NULL, NULL, NULL, NULL, NULL}};

static PyType_Slot Renderer_slots[] = {
    {Py_tp_doc, "Renderer(database, *, threads=0, cache_mb=0)\n--\n\nThe batch path tracer "
                "of `synthpipe render` (sp_renderer): same code, same pixels.  threads 0: one "
                "per core; cache_mb 0: 2 GiB.  One render at a time (RuntimeError otherwise); "
                "rendering releases the GIL."},
    {Py_tp_init, Renderer_init},
    {Py_tp_dealloc, Renderer_dealloc},
    {Py_tp_traverse, Renderer_traverse},
    {Py_tp_methods, Renderer_methods},
    {Py_tp_getset, Renderer_getset},
    {Py_tp_new, PyType_GenericNew},
    {0, NULL}};

PyType_Spec Renderer_spec = {"_synthpipe.Renderer", sizeof(RendererObject), 0,
                                    Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC |
                                        Py_TPFLAGS_IMMUTABLETYPE,
                                    Renderer_slots};
