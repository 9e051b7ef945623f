/*
 * draw_text.c - _synthpipe.draw_text: ASCII labels into an RGBA float32
 * buffer with the built-in 6x10 bitmap font (label_font.h).
 */
#include "module.h"

#include <string.h>

#include "label_font.h"

/* --- draw_text ------------------------------------------------------------- */

PyObject *sp__py_mod_draw_text(PyObject *Py_UNUSED(module), PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"buffer", "width", "height", "x", "y", "text", "color",
                             "scale", "flip", "background", NULL};
    Py_buffer view;
    int width, height, x, y, scale = 1, flip = 0;
    const char *text;
    float color[4] = {1, 1, 1, 1}, bg[4] = {0, 0, 0, 0};
    PyObject *color_obj = NULL, *bg_obj = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "w*iiiis|$OipO:draw_text", kwlist, &view, &width,
                                     &height, &x, &y, &text, &color_obj, &scale, &flip, &bg_obj))
        return NULL;
    PyObject *out = NULL;
    int has_bg = 0;
    if (view.itemsize != 4 || (view.format && strcmp(view.format, "f") != 0)) {
        PyErr_SetString(PyExc_TypeError, "buffer must hold float32 ('f') values");
        goto done;
    }
    if (width <= 0 || height <= 0 ||
        (Py_ssize_t)width * height * 4 * 4 != view.len) {
        PyErr_Format(PyExc_ValueError, "buffer must hold width x height x 4 floats (%d x %d x 4)",
                     width, height);
        goto done;
    }
    if (scale < 1 || scale > 64) {
        PyErr_Format(PyExc_ValueError, "scale must be 1 .. 64, not %d", scale);
        goto done;
    }
    PyObject *objs[2] = {color_obj, bg_obj};
    float *dst[2] = {color, bg};
    for (int k = 0; k < 2; k++) {
        if (!objs[k] || objs[k] == Py_None)
            continue;
        PyObject *seq = PySequence_Fast(objs[k], "color must be a sequence of 3 or 4 numbers");
        if (!seq)
            goto done;
        Py_ssize_t n = PySequence_Size(seq);
        if (n != 3 && n != 4) {
            Py_DECREF(seq);
            if (n >= 0)
                PyErr_SetString(PyExc_ValueError, "color must be a sequence of 3 or 4 numbers");
            goto done;
        }
        for (Py_ssize_t i = 0; i < n; i++) {
            PyObject *item = PySequence_GetItem(seq, i);
            double v = item ? PyFloat_AsDouble(item) : -1.0;
            Py_XDECREF(item);
            if (v == -1.0 && PyErr_Occurred()) {
                Py_DECREF(seq);
                goto done;
            }
            dst[k][i] = (float)v;
        }
        Py_DECREF(seq);
        if (k == 1)
            has_bg = 1;
    }
    float *px = view.buf;
    /* (x, y): the top-left corner of the first character, in top-down
     * coordinates; flip: the buffer's rows are bottom row first */
    int cx = x, cy = y;
    for (const unsigned char *s = (const unsigned char *)text; *s; s++) {
        if (*s == '\n') {
            cx = x;
            cy += (SP_LABEL_FONT_H)*scale;
            continue;
        }
        unsigned c = *s >= 32 && *s < 127 ? *s : '?';
        const unsigned char *g = sp_label_font[c - 32];
        for (int gy = 0; gy < SP_LABEL_FONT_H * scale; gy++) {
            int py = cy + gy;
            if (py < 0 || py >= height)
                continue;
            int row = flip ? height - 1 - py : py;
            for (int gx = 0; gx < SP_LABEL_FONT_W * scale; gx++) {
                int pxx = cx + gx;
                if (pxx < 0 || pxx >= width)
                    continue;
                int on = (g[gy / scale] >> (7 - gx / scale)) & 1;
                if (!on && !has_bg)
                    continue;
                float *p = px + 4 * ((size_t)row * width + pxx);
                const float *col = on ? color : bg;
                float a = col[3];
                for (int i = 0; i < 3; i++)
                    p[i] = p[i] * (1 - a) + col[i] * a;
                p[3] = p[3] * (1 - a) + a;
            }
        }
        cx += SP_LABEL_FONT_W * scale;
    }
    out = Py_NewRef(Py_None);
done:
    PyBuffer_Release(&view);
    return out;
}

int sp__py_add_font_constants(PyObject *module)
{
    if (PyModule_AddIntConstant(module, "FONT_WIDTH", SP_LABEL_FONT_W) < 0 ||
        PyModule_AddIntConstant(module, "FONT_HEIGHT", SP_LABEL_FONT_H) < 0)
        return -1;
    return 0;
}
