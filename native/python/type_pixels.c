/*
 * type_pixels.c - _synthpipe.Pixels: one pass as a flat float32 buffer
 * (buffer protocol, format 'f').
 */
#include "module.h"

#include <string.h>

/* --- Pixels ------------------------------------------------------------------- */

PixelsObject *sp__py_pixels_new(modstate *st, uint32_t width, uint32_t height, int channels,
                                const char *pass)
{
    PixelsObject *p = PyObject_New(PixelsObject, st->pixels_type);
    if (!p)
        return NULL;
    p->count = (Py_ssize_t)width * height * channels;
    p->data = PyMem_Malloc((p->count ? (size_t)p->count : 1) * sizeof(float));
    p->width = width;
    p->height = height;
    p->channels = channels;
    p->flipped = 0;
    p->pass = pass;
    p->exports = 0;
    if (!p->data) {
        Py_DECREF(p);
        PyErr_NoMemory();
        return NULL;
    }
    return p;
}

static void Pixels_dealloc(PixelsObject *self)
{
    PyTypeObject *tp = Py_TYPE((PyObject *)self);
    PyMem_Free(self->data);
    PyObject_Free(self);
    Py_DECREF(tp);
}

static int Pixels_getbuffer(PixelsObject *self, Py_buffer *view, int flags)
{
    if (PyBuffer_FillInfo(view, (PyObject *)self, self->data,
                          self->count * (Py_ssize_t)sizeof(float), 0, flags) < 0)
        return -1;
    view->itemsize = sizeof(float);
    view->format = (flags & PyBUF_FORMAT) ? "f" : NULL;
    if (flags & PyBUF_ND) {
        view->ndim = 1;
        view->shape = &self->count;
    }
    self->exports++;
    return 0;
}

static void Pixels_releasebuffer(PixelsObject *self, Py_buffer *Py_UNUSED(view))
{
    self->exports--;
}

static Py_ssize_t Pixels_len(PixelsObject *self)
{
    return self->count;
}

static PyObject *Pixels_item(PixelsObject *self, Py_ssize_t i)
{
    if (i < 0 || i >= self->count) {
        PyErr_SetString(PyExc_IndexError, "pixel index out of range");
        return NULL;
    }
    return PyFloat_FromDouble(self->data[i]);
}

static PyObject *Pixels_get(PixelsObject *self, void *closure)
{
    if (!strcmp(closure, "width"))
        return PyLong_FromUnsignedLong(self->width);
    if (!strcmp(closure, "height"))
        return PyLong_FromUnsignedLong(self->height);
    if (!strcmp(closure, "channels"))
        return PyLong_FromLong(self->channels);
    if (!strcmp(closure, "flipped"))
        return PyBool_FromLong(self->flipped);
    return PyUnicode_FromString(self->pass);
}

static PyObject *Pixels_repr(PixelsObject *self)
{
    return PyUnicode_FromFormat("<_synthpipe.Pixels %s %ux%u x%d%s>", self->pass,
                                (unsigned)self->width, (unsigned)self->height, self->channels,
                                self->flipped ? " bottom-up" : "");
}

static PyGetSetDef Pixels_getset[] = {
    {"width", (getter)Pixels_get, NULL, "image width", "width"},
    {"height", (getter)Pixels_get, NULL, "image height", "height"},
    {"channels", (getter)Pixels_get, NULL, "floats per pixel", "channels"},
    {"flipped", (getter)Pixels_get, NULL, "True: bottom row first (Blender's order)", "flipped"},
    {"name", (getter)Pixels_get, NULL, "the pass name", "name"},
    {NULL, NULL, NULL, NULL, NULL}};

static PyType_Slot Pixels_slots[] = {
    {Py_tp_doc, "A pass of a rendered frame: width x height x channels float32 values, "
                "row-major, channels interleaved, top row first (or bottom row first when "
                "taken with flip=True).  Supports the buffer protocol as a flat, writable 'f' "
                "buffer: Image.pixels.foreach_set(pixels), numpy.frombuffer(pixels, "
                "numpy.float32), memoryview(pixels).  Its own copy: later renders do not "
                "change it."},
    {Py_tp_dealloc, Pixels_dealloc},
    {Py_bf_getbuffer, Pixels_getbuffer},
    {Py_bf_releasebuffer, Pixels_releasebuffer},
    {Py_sq_length, Pixels_len},
    {Py_sq_item, Pixels_item},
    {Py_tp_getset, Pixels_getset},
    {Py_tp_repr, Pixels_repr},
    {0, NULL}};

PyType_Spec Pixels_spec = {"_synthpipe.Pixels", sizeof(PixelsObject), 0,
                                  Py_TPFLAGS_DEFAULT | Py_TPFLAGS_IMMUTABLETYPE |
                                      Py_TPFLAGS_DISALLOW_INSTANTIATION,
                                  Pixels_slots};
