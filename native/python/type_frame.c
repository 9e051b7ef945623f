/*
 * type_frame.c - _synthpipe.Frame: a loaded scene, progressive rendering,
 * its passes as Pixels, writing the outputs.
 */
#include "module.h"

#include <string.h>
#include <time.h>

/* --- Frame ------------------------------------------------------------------ */

static void Frame_dealloc(FrameObject *self)
{
    PyTypeObject *tp = Py_TYPE((PyObject *)self);
    PyObject_GC_UnTrack(self);
    if (self->frame) {
        /* another frame of the renderer may be rendering in another thread:
         * a renderer serves one thread at a time, so wait for it */
        int expected = 0;
        while (!atomic_compare_exchange_strong(&self->renderer->busy, &expected, 1)) {
            expected = 0;
            Py_BEGIN_ALLOW_THREADS
            struct timespec ts = {0, 1000000};
            nanosleep(&ts, NULL);
            Py_END_ALLOW_THREADS
        }
        sp_frame_free(self->frame);
        sp__py_release(self->renderer);
    }
    self->frame = NULL;
    Py_CLEAR(self->renderer);
    PyObject_GC_Del(self);
    Py_DECREF(tp);
}

static int Frame_traverse(FrameObject *self, visitproc visit, void *arg)
{
    Py_VISIT((PyObject *)Py_TYPE((PyObject *)self));
    Py_VISIT(self->renderer);
    return 0;
}

static int frame_ready(FrameObject *self)
{
    if (!self->frame) {
        PyErr_SetString(PyExc_ValueError, "Frame is closed");
        return 0;
    }
    return 1;
}

static PyObject *Frame_render(FrameObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"samples", "progress", "step", NULL};
    long long samples = 0, step = 1;
    PyObject *progress = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|L$OL:render", kwlist, &samples, &progress,
                                     &step))
        return NULL;
    if (samples < 0 || samples > (1 << 24)) {
        PyErr_Format(PyExc_ValueError, "samples must be 0 (up to the target) .. %d, not %lld",
                     1 << 24, samples);
        return NULL;
    }
    if (step < 1 || step > (1 << 24)) {
        PyErr_Format(PyExc_ValueError, "step must be 1 .. %d, not %lld", 1 << 24, step);
        return NULL;
    }
    if (!frame_ready(self))
        return NULL;
    int r = sp__py_render_frame(self, (uint32_t)samples, (uint32_t)step, progress);
    if (r < 0)
        return NULL;
    return PyBool_FromLong(r);
}

static PyObject *Frame_cancel(FrameObject *self, PyObject *Py_UNUSED(ignored))
{
    if (self->frame)
        sp_frame_cancel(self->frame);
    Py_RETURN_NONE;
}

const char *const sp__py_pass_names[SP_PASS_COUNT] = {"beauty",   "depth", "normal",  "albedo",
                                                      "instance", "class", "material", "shadow_catcher"};

static PyObject *frame_pixels(FrameObject *self, int pass, int flip)
{
    modstate *st = sp__py_state_of((PyObject *)self);
    if (!sp__py_acquire(self->renderer))
        return NULL;
    const float *src = NULL;
    int ch = 0;
    uint32_t w, h;
    sp_frame_size(self->frame, &w, &h);
    sp_status status = sp_frame_pass(self->frame, (sp_pass)pass, &src, &ch);
    if (status != SP_OK || !src) {
        sp__py_release(self->renderer);
        return sp__py_raise_status(st, status != SP_OK ? status : SP_ERROR_INVALID_ARGUMENT, NULL,
                            "sp_frame_pass");
    }
    PixelsObject *p = sp__py_pixels_new(st, w, h, ch, sp__py_pass_names[pass]);
    if (p) {
        size_t row = (size_t)w * (size_t)ch;
        for (uint32_t y = 0; y < h; y++)
            memcpy(p->data + row * y, src + row * (flip ? h - 1 - y : y), row * sizeof(float));
        p->flipped = flip;
    }
    sp__py_release(self->renderer);
    return (PyObject *)p;
}

static int parse_pass(PyObject *name)
{
    if (!PyUnicode_Check(name)) {
        sp__py_type_error("pass must be a str", name);
        return -1;
    }
    const char *s = PyUnicode_AsUTF8AndSize(name, NULL);
    if (!s)
        return -1;
    for (int i = 0; i < SP_PASS_COUNT; i++)
        if (!strcmp(s, sp__py_pass_names[i]))
            return i;
    PyErr_Format(PyExc_ValueError,
                 "unknown pass '%s' (beauty, depth, normal, albedo, instance, class, material)", s);
    return -1;
}

static PyObject *Frame_pixels(FrameObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"name", "flip", NULL};
    PyObject *name = NULL;
    int flip = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|O$p:pixels", kwlist, &name, &flip))
        return NULL;
    int pass = SP_PASS_BEAUTY;
    if (name && (pass = parse_pass(name)) < 0)
        return NULL;
    if (!frame_ready(self))
        return NULL;
    return frame_pixels(self, pass, flip);
}

static PyObject *Frame_passes(FrameObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"flip", NULL};
    int flip = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|$p:passes", kwlist, &flip))
        return NULL;
    if (!frame_ready(self))
        return NULL;
    PyObject *d = PyDict_New();
    for (int i = 0; d && i < SP_PASS_COUNT; i++)
        if (sp__py_put(d, sp__py_pass_names[i], frame_pixels(self, i, flip)) < 0)
            Py_CLEAR(d);
    return d;
}

static PyObject *Frame_write(FrameObject *self, PyObject *arg)
{
    if (!frame_ready(self))
        return NULL;
    PyObject *bytes = sp__py_fs_path(arg);
    if (!bytes)
        return NULL;
    sp_diagnostics *diag = sp__py_new_diag();
    if (!diag || !sp__py_acquire(self->renderer)) {
        sp_diagnostics_free(diag);
        Py_DECREF(bytes);
        return NULL;
    }
    sp_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sp_frame_write(self->frame, PyBytes_AsString(bytes), diag);
    Py_END_ALLOW_THREADS
    sp__py_release(self->renderer);
    PyObject *out = status == SP_OK ? Py_NewRef(Py_None)
                                    : sp__py_raise_status(sp__py_state_of((PyObject *)self), status, diag,
                                                   PyBytes_AsString(bytes));
    sp_diagnostics_free(diag);
    Py_DECREF(bytes);
    return out;
}

static PyObject *Frame_close(FrameObject *self, PyObject *Py_UNUSED(ignored))
{
    if (self->frame) {
        if (!sp__py_acquire(self->renderer))
            return NULL;
        sp_frame_free(self->frame);
        self->frame = NULL;
        sp__py_release(self->renderer);
    }
    Py_RETURN_NONE;
}

static PyObject *Frame_get(FrameObject *self, void *closure)
{
    if (!frame_ready(self))
        return NULL;
    uint32_t w, h;
    sp_frame_size(self->frame, &w, &h);
    if (!strcmp(closure, "width"))
        return PyLong_FromUnsignedLong(w);
    if (!strcmp(closure, "height"))
        return PyLong_FromUnsignedLong(h);
    if (!strcmp(closure, "size"))
        return Py_BuildValue("(II)", w, h);
    uint32_t ow, oh, margin[4];
    sp_frame_picture(self->frame, &ow, &oh, margin);
    if (!strcmp(closure, "out_width"))
        return PyLong_FromUnsignedLong(ow);
    if (!strcmp(closure, "out_height"))
        return PyLong_FromUnsignedLong(oh);
    if (!strcmp(closure, "out_size"))
        return Py_BuildValue("(II)", ow, oh);
    if (!strcmp(closure, "overscan"))
        return Py_BuildValue("(IIII)", margin[0], margin[1], margin[2], margin[3]);
    if (!strcmp(closure, "samples"))
        return PyLong_FromUnsignedLong(sp_frame_samples(self->frame));
    if (!strcmp(closure, "target_samples"))
        return PyLong_FromUnsignedLong(sp_frame_target_samples(self->frame));
    if (!strcmp(closure, "complete"))
        return PyBool_FromLong(sp_frame_samples(self->frame) >=
                               sp_frame_target_samples(self->frame));
    return Py_NewRef((PyObject *)self->renderer);
}

static PyMethodDef Frame_methods[] = {
    {"render", (PyCFunction)(void (*)(void))Frame_render, METH_VARARGS | METH_KEYWORDS,
     "render(samples=0, *, progress=None, step=1) -> bool\n\nAdd `samples` samples per pixel "
     "(0: up to the target spp), in sp_frame_render() passes of `step` samples, with the GIL "
     "released.  progress(fraction, samples_so_far) is called after every pass, with the GIL; "
     "a true return value or an exception stops the render (the exception is re-raised).  "
     "Returns True when all samples were taken, False when cancelled (cancel(), "
     "Renderer.cancel() or progress); the film keeps the finished passes and a later render() "
     "continues from them, with the same pixels as one uninterrupted render."},
    {"cancel", (PyCFunction)Frame_cancel, METH_NOARGS,
     "cancel()\n\nStop this frame's render from any thread (sp_frame_cancel): render() "
     "returns False within one image row of work per render thread.  If no render runs, the "
     "next render() stops at once.  The interrupted pass is completed by the next render(), "
     "so the final pixels do not depend on cancellations."},
    {"pixels", (PyCFunction)(void (*)(void))Frame_pixels, METH_VARARGS | METH_KEYWORDS,
     "pixels(name='beauty', *, flip=False) -> Pixels\n\nA copy of one pass: beauty (RGBA), "
     "depth, normal (XYZ), albedo (RGB), instance, class, material.  flip=True: bottom row "
     "first, as Blender's Image.pixels wants."},
    {"passes", (PyCFunction)(void (*)(void))Frame_passes, METH_VARARGS | METH_KEYWORDS,
     "passes(*, flip=False) -> dict\n\nEvery pass: {name: Pixels}."},
    {"write", (PyCFunction)Frame_write, METH_O,
     "write(out_dir)\n\nWrite the outputs of `synthpipe render` (EXR, PNGs, JSON; "
     "docs/format-outputs.md) into out_dir (sp_frame_write)."},
    {"close", (PyCFunction)Frame_close, METH_NOARGS,
     "close()\n\nFree the frame's film and resources now (later calls raise ValueError)."},
    {NULL, NULL, 0, NULL}};

static PyGetSetDef Frame_getset[] = {
    {"width", (getter)Frame_get, NULL,
     "width of the passes (the film: the picture and its overscan margins)", "width"},
    {"height", (getter)Frame_get, NULL,
     "height of the passes (the film: the picture and its overscan margins)", "height"},
    {"size", (getter)Frame_get, NULL, "(width, height) of the passes", "size"},
    {"out_width", (getter)Frame_get, NULL, "the picture's width (width without the margins)",
     "out_width"},
    {"out_height", (getter)Frame_get, NULL, "the picture's height (height without the margins)",
     "out_height"},
    {"out_size", (getter)Frame_get, NULL, "(out_width, out_height)", "out_size"},
    {"overscan", (getter)Frame_get, NULL,
     "(left, top, right, bottom): the overscan margins in pixels of the passes, all 0 without "
     "overscan; the picture's pixel (x, y) is the passes' (x + left, y + top)", "overscan"},
    {"samples", (getter)Frame_get, NULL, "samples per pixel taken so far", "samples"},
    {"target_samples", (getter)Frame_get, NULL, "the configured spp", "target_samples"},
    {"complete", (getter)Frame_get, NULL, "samples >= target_samples", "complete"},
    {"renderer", (getter)Frame_get, NULL, "the Renderer", "renderer"},
    {NULL, NULL, NULL, NULL, NULL}};

static PyType_Slot Frame_slots[] = {
    {Py_tp_doc, "A scene loaded for rendering with its film (sp_frame); made by "
                "Renderer.load() or Renderer.render()."},
    {Py_tp_dealloc, Frame_dealloc},
    {Py_tp_traverse, Frame_traverse},
    {Py_tp_methods, Frame_methods},
    {Py_tp_getset, Frame_getset},
    {0, NULL}};

PyType_Spec Frame_spec = {"_synthpipe.Frame", sizeof(FrameObject), 0,
                                 Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC |
                                     Py_TPFLAGS_IMMUTABLETYPE |
                                     Py_TPFLAGS_DISALLOW_INSTANTIATION,
                                 Frame_slots};
