/* The moments of a label image's colours, compiled (optional).
 *
 * label_moments() computes what berkeley.features.label_moments computes in Python: for
 * each code of a label image (red: the ball, green: the floor, white: the walls), the
 * number of its pixels and the sums of their columns and rows, exact integers. Which
 * moments make which feature is berkeley.features' schema alone (from_moments).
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

#define MAX_CODES 16

PyDoc_STRVAR(label_moments_doc,
"label_moments(labels, codes, out)\n\n"
"Moments of a 2-D uint8 label image (any strides) into the int64 buffer out (3 per code):\n"
"for each code (bytes), the number of its pixels, the sum of their columns and of their\n"
"rows.");

static PyObject *label_moments(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "label_moments takes 3 arguments");
        return NULL;
    }
    if (!PyBytes_Check(args[1]) || PyBytes_GET_SIZE(args[1]) < 1 ||
        PyBytes_GET_SIZE(args[1]) > MAX_CODES) {
        PyErr_SetString(PyExc_ValueError, "codes must be 1 to 16 bytes");
        return NULL;
    }
    const unsigned char *codes = (const unsigned char *)PyBytes_AS_STRING(args[1]);
    int n_codes = (int)PyBytes_GET_SIZE(args[1]);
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
    if (out.len != 3 * n_codes * (Py_ssize_t)sizeof(long long) || out.format == NULL ||
        (strcmp(out.format, "q") != 0 && strcmp(out.format, "l") != 0) || out.itemsize != 8) {
        PyBuffer_Release(&labels);
        PyBuffer_Release(&out);
        PyErr_SetString(PyExc_ValueError, "out must be an int64 array of 3 per code");
        return NULL;
    }
    unsigned char which[256];
    memset(which, MAX_CODES, sizeof which); /* MAX_CODES: none of the codes */
    for (int k = n_codes - 1; k >= 0; k--) which[codes[k]] = (unsigned char)k; /* first wins */
    long long count[MAX_CODES + 1] = {0}, sum_x[MAX_CODES + 1] = {0}, sum_y[MAX_CODES + 1] = {0};
    Py_ssize_t height = labels.shape[0], width = labels.shape[1];
    const char *row = (const char *)labels.buf;
    for (Py_ssize_t i = 0; i < height; i++, row += labels.strides[0]) {
        long long row_count[MAX_CODES + 1] = {0};
        const char *pixel = row;
        for (Py_ssize_t j = 0; j < width; j++, pixel += labels.strides[1]) {
            int k = which[*(const unsigned char *)pixel];
            row_count[k]++;
            sum_x[k] += j;
        }
        for (int k = 0; k < n_codes; k++) {
            count[k] += row_count[k];
            sum_y[k] += row_count[k] * i;
        }
    }
    long long *moments = (long long *)out.buf;
    for (int k = 0; k < n_codes; k++) {
        moments[3 * k] = count[k];
        moments[3 * k + 1] = sum_x[k];
        moments[3 * k + 2] = sum_y[k];
    }
    PyBuffer_Release(&labels);
    PyBuffer_Release(&out);
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"label_moments", (PyCFunction)(void (*)(void))label_moments, METH_FASTCALL, label_moments_doc},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_features_kernel",
    "The moments of a label image's colours, compiled (see the C source).",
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
