/* The nine blob features of a label image, compiled (optional).
 *
 * label_features() computes what berkeley.features.label_features computes in Python:
 * for each of three codes of a label image (red: the ball, green: the floor, white: the
 * walls), the number of its pixels and the mean column and row of them. Every sum is of
 * integers and exact (below 2**53); each mean is one division, as in Python, so the
 * result is the same bit for bit.
 *
 * Built by pip install (an optional extension in pyproject.toml) where a C compiler is
 * there; without one the install goes on and the features are summed by NumPy/OpenCV.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <string.h>

/* The SHA-256 of this file, which the build sets (berkeley/_kernel_build.py); the
   library loads the kernel only if it matches today's file (berkeley/_kernels.py). */
#ifndef BERKELEY_SOURCE_SHA256
#define BERKELEY_SOURCE_SHA256 ""
#endif

PyDoc_STRVAR(label_features_doc,
"label_features(labels, codes, out)\n\n"
"f1..f9 of a 2-D uint8 label image (any strides) into the float64 buffer out (9):\n"
"for each of the three codes (bytes), the mean column and row of its pixels and their\n"
"number; an absent code gives the image centre and 0.");

static PyObject *label_features(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "label_features takes 3 arguments");
        return NULL;
    }
    if (!PyBytes_Check(args[1]) || PyBytes_GET_SIZE(args[1]) != 3) {
        PyErr_SetString(PyExc_ValueError, "codes must be 3 bytes");
        return NULL;
    }
    const unsigned char *codes = (const unsigned char *)PyBytes_AS_STRING(args[1]);
    Py_buffer labels, out;
    if (PyObject_GetBuffer(args[0], &labels, PyBUF_STRIDES | PyBUF_FORMAT) < 0) return NULL;
    if (labels.ndim != 2 || labels.itemsize != 1 || labels.format == NULL ||
        strcmp(labels.format, "B") != 0 || labels.shape[0] == 0 || labels.shape[1] == 0) {
        PyBuffer_Release(&labels);
        PyErr_SetString(PyExc_ValueError, "labels must be a non-empty 2-D uint8 array");
        return NULL;
    }
    if (PyObject_GetBuffer(args[2], &out, PyBUF_WRITABLE | PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) {
        PyBuffer_Release(&labels);
        return NULL;
    }
    if (out.len != 9 * (Py_ssize_t)sizeof(double) || out.format == NULL || strcmp(out.format, "d") != 0) {
        PyBuffer_Release(&labels);
        PyBuffer_Release(&out);
        PyErr_SetString(PyExc_ValueError, "out must be a float64 array of 9");
        return NULL;
    }
    unsigned char which[256];
    memset(which, 3, sizeof which); /* 3: none of the codes */
    for (int k = 2; k >= 0; k--) which[codes[k]] = (unsigned char)k; /* the first code wins */
    long long count[4] = {0}, sum_x[4] = {0}, sum_y[4] = {0};
    Py_ssize_t height = labels.shape[0], width = labels.shape[1];
    const char *row = (const char *)labels.buf;
    for (Py_ssize_t i = 0; i < height; i++, row += labels.strides[0]) {
        long long row_count[4] = {0};
        const char *pixel = row;
        for (Py_ssize_t j = 0; j < width; j++, pixel += labels.strides[1]) {
            int k = which[*(const unsigned char *)pixel];
            row_count[k]++;
            sum_x[k] += j;
        }
        for (int k = 0; k < 3; k++) {
            count[k] += row_count[k];
            sum_y[k] += row_count[k] * i;
        }
    }
    double *features = (double *)out.buf;
    for (int k = 0; k < 3; k++) { /* exact integers (below 2**53), then one division */
        if (count[k]) {
            features[3 * k] = (double)sum_x[k] / (double)count[k];
            features[3 * k + 1] = (double)sum_y[k] / (double)count[k];
            features[3 * k + 2] = (double)count[k];
        } else {
            features[3 * k] = (double)(width - 1) / 2;
            features[3 * k + 1] = (double)(height - 1) / 2;
            features[3 * k + 2] = 0.0;
        }
    }
    PyBuffer_Release(&labels);
    PyBuffer_Release(&out);
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"label_features", (PyCFunction)(void (*)(void))label_features, METH_FASTCALL, label_features_doc},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_features_kernel",
    "The nine blob features of a label image, compiled (see the C source).",
    -1, methods,
};

PyMODINIT_FUNC PyInit__features_kernel(void) {
    PyObject *m = PyModule_Create(&module);
    if (m != NULL && PyModule_AddStringConstant(m, "SOURCE_SHA256", BERKELEY_SOURCE_SHA256) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
