/* The panorama's moments of one frame, compiled (optional).
 *
 * The same numbers, bit for bit, as PanoramicCamera's Python path in
 * berkeley/cameras/panoramic.py (_scene, _ball, _box_rows, _box_columns, moments):
 * every float is computed by the same + - * / sqrt, comparisons, floor/ceil and libm
 * functions (cos, sin, atan2, asin, the ones Python's math module calls), in the same
 * order, and built with -ffp-contract=off so that no product and sum are fused. What
 * NumPy computes with its own code (the columns' cosines and sines of the heading, the
 * rows' tangents, cosines and sines of the elevation) is computed in Python and handed
 * in: the tables when the camera is made, the columns' cosines and sines into a buffer
 * the kernel holds, refilled by Python before each frame. The band edges are found by
 * the binary search that numpy.searchsorted(..., "right") runs, with its memory of the
 * previous key, so that rows whose tangents do not ascend (rows past the vertical) give
 * the same edges too. Every sum of pixels is an integer.
 *
 * Built by pip install (an optional extension in pyproject.toml) when a C compiler is
 * there; without one the install goes on and the panorama runs its Python path.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* The SHA-256 of this file, which the build sets (berkeley/_kernel_build.py); the
   library loads the kernel only if it matches today's file (berkeley/_kernels.py). */
#ifndef BERKELEY_SOURCE_SHA256
#define BERKELEY_SOURCE_SHA256 ""
#endif

typedef struct {
    PyObject_HEAD
    Py_ssize_t w, h;
    double length, width, half_width, goal_half; /* the field; goal_half < 0: no goals */
    double forward, clearance, oz;               /* the camera's mounting */
    double r, r2;                                /* the ball's radius and r**2 */
    double drops[3];                             /* height minus wall top, goal top, 0 */
    int boxable, full_circle;
    double per_rad, per_row, tilt, middle_w, middle_h, margin;
    double *neg_tan, *cos_el, *sin_el; /* per row */
    Py_buffer cs;                      /* (2, w): per column the heading's cos, sin */
    int has_cs;
    double *distance;       /* per column, scratch */
    int64_t *edges;         /* (3, w): last sky row + 1, goal panel's top, first floor */
    unsigned char *goal;    /* per column: it faces a goal panel */
    unsigned char *in_box;  /* per column: in the ball's box */
} Panorama;

/* ------------------------------------------------------------------ one frame */

static double clamp(double value, double low, double high) { /* min(max(v, lo), hi) */
    double m = (low > value) ? low : value;
    return (high < m) ? high : m;
}

/* numpy's "<=" for doubles in searchsorted(side="right"): not (b < a), NaN last */
static int less_equal(double a, double b) { return !(b < a || (a != a && b == b)); }

/* Per column, the wall's distance and whether a goal panel is there (_scene). */
static void walls(Panorama *p, double ox, double oy) {
    const double *c = (const double *)p->cs.buf, *s = c + p->w;
    for (Py_ssize_t u = 0; u < p->w; u++) {
        double tx = (c[u] != 0) ? ((c[u] > 0) ? p->length - ox : -ox) / c[u] : INFINITY;
        double ty = (s[u] != 0) ? ((s[u] > 0) ? p->width - oy : -oy) / s[u] : INFINITY;
        double d = (ty < tx) ? ty : tx;
        double hit_y = oy + d * s[u];
        p->distance[u] = d;
        p->goal[u] = (tx <= ty) && fabs(hit_y - p->half_width) <= p->goal_half;
    }
}

/* The band edges: numpy.searchsorted(neg_tan, drops / distance, "right") over the keys
 * in numpy's order (the three drops in turn, each over every column), with its window
 * that the previous key narrows; then a column without a goal panel gets an empty one. */
static void band_edges(Panorama *p) {
    const Py_ssize_t w = p->w, n = p->h;
    Py_ssize_t lo = 0, hi = n;
    double last = p->drops[0] / p->distance[0];
    for (int k = 0; k < 3; k++) {
        for (Py_ssize_t u = 0; u < w; u++) {
            double key = p->drops[k] / p->distance[u];
            if (less_equal(last, key)) {
                hi = n;
            } else {
                lo = 0;
                hi = (hi < n) ? hi + 1 : n;
            }
            last = key;
            while (lo < hi) {
                Py_ssize_t mid = lo + ((hi - lo) >> 1);
                if (less_equal(p->neg_tan[mid], key)) {
                    lo = mid + 1;
                } else {
                    hi = mid;
                }
            }
            p->edges[k * w + u] = lo;
        }
    }
    for (Py_ssize_t u = 0; u < w; u++) {
        if (!p->goal[u]) p->edges[w + u] = p->edges[2 * w + u];
    }
}

/* Mark columns first .. last (whole numbers as doubles) of the ball's box (_box_columns). */
static void box_columns(Panorama *p, double phi, double half) {
    const Py_ssize_t w = p->w;
    memset(p->in_box, 0, (size_t)w);
    if (p->full_circle) { /* the columns wrap round at the seam */
        double first = ceil(p->middle_w - (phi + half) * p->per_rad - p->margin);
        double last = floor(p->middle_w - (phi - half) * p->per_rad + p->margin);
        if (last - first + 1 >= (double)w) {
            memset(p->in_box, 1, (size_t)w);
            return;
        }
        for (int64_t k = (int64_t)first; k <= (int64_t)last; k++) {
            p->in_box[((k % w) + w) % w] = 1;
        }
        return;
    }
    const double shifts[3] = {-2 * M_PI, 0.0, 2 * M_PI}; /* a sector: phi - 2 pi, phi + 2 pi */
    for (int i = 0; i < 3; i++) {
        double first = ceil(p->middle_w - (phi + shifts[i] + half) * p->per_rad - p->margin);
        double last = floor(p->middle_w - (phi + shifts[i] - half) * p->per_rad + p->margin);
        first = (first > 0) ? first : 0;
        last = (last < (double)(w - 1)) ? last : (double)(w - 1);
        for (int64_t k = (int64_t)first; k <= (int64_t)last; k++) p->in_box[k] = 1;
    }
}

/* The ball's box of rows, [*first, *stop) (_box_rows). */
static void box_rows(Panorama *p, double elevation, double half, Py_ssize_t *first,
                     Py_ssize_t *stop) {
    double h = (double)p->h;
    double a = ceil(p->middle_h - (elevation + half + p->tilt) / p->per_row - p->margin);
    double b = floor(p->middle_h - (elevation - half + p->tilt) / p->per_row + p->margin) + 1;
    a = (a > 0) ? a : 0;
    b = (b > 0) ? b : 0;
    *first = (Py_ssize_t)((h < a) ? h : a);
    *stop = (Py_ssize_t)((h < b) ? h : b);
}

/* Each colour's (count, sum of x, sum of y) of one frame into out (red, green, white);
   -1 with a Python error set on failure. */
static int frame_moments(Panorama *p, double x, double y, double theta, double bx, double by,
                         int64_t *out) {
    const Py_ssize_t w = p->w, h = p->h;
    const double *c = (const double *)p->cs.buf, *s = c + w;
    double ox = clamp(x + p->forward * cos(theta), p->clearance, p->length - p->clearance);
    double oy = clamp(y + p->forward * sin(theta), p->clearance, p->width - p->clearance);
    walls(p, ox, oy);
    band_edges(p);
    const int64_t *sky = p->edges, *goal_top = p->edges + w, *floor_ = p->edges + 2 * w;

    /* per edge: its sum over the columns, the same weighted by the column, of squares */
    int64_t n[3] = {0, 0, 0}, xs[3] = {0, 0, 0}, q[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) {
        for (Py_ssize_t u = 0; u < w; u++) {
            int64_t e = p->edges[k * w + u];
            n[k] += e;
            xs[k] += e * u;
            q[k] += e * e;
        }
    }
    int64_t W = w, H = h;
    int64_t area[3] = {0, W * H - n[2], n[1] - n[0]}; /* red, green (floor), white (wall) */
    int64_t sum_x[3] = {0, H * (W * (W - 1) / 2) - xs[2], xs[1] - xs[0]};
    int64_t sum_y[3] = {0, (W * H * (H - 1) - q[2] + n[2]) / 2, (q[1] - n[1] - q[0] + n[0]) / 2};

    /* the ball, in its box: a ray meets it if d . v > 0 and |v|^2 - (d . v)^2 < r^2 */
    const double r = p->r;
    double vx = bx - ox, vy = by - oy, vz = r - p->oz;
    double rho2 = vx * vx + vy * vy;
    Py_ssize_t row0 = 0, row1 = h;
    if (p->boxable && rho2 > r * r) {
        double rho = sqrt(rho2);
        double phi = atan2(vy, vx) - theta;
        phi -= 2 * M_PI * floor((phi + M_PI) / (2 * M_PI)); /* in [-pi, pi) */
        double across = r / rho, down = r / sqrt(rho2 + vz * vz);
        if (!(across <= 1.0) || !(down <= 1.0)) { /* Python's math.asin would refuse */
            PyErr_SetString(PyExc_ValueError, "math domain error");
            return -1;
        }
        box_columns(p, phi, asin(across));
        box_rows(p, atan2(vz, rho), asin(down), &row0, &row1);
    } else { /* within the ball's vertical cylinder, or rows past the vertical: test all */
        memset(p->in_box, 1, (size_t)w);
    }
    double k2 = vx * vx + vy * vy + vz * vz, r2 = p->r2;
    for (Py_ssize_t u = 0; u < w; u++) {
        if (!p->in_box[u]) continue;
        double a = vx * c[u] + vy * s[u];
        for (Py_ssize_t v = row0; v < row1; v++) {
            double along = p->cos_el[v] * a + p->sin_el[v] * vz;
            if (!(along > 0 && k2 - along * along < r2)) continue;
            area[0] += 1;
            sum_x[0] += u;
            sum_y[0] += v;
            int band = (v >= floor_[u]) ? 1 : (sky[u] <= v && v < goal_top[u]) ? 2 : 0;
            if (band) {
                area[band] -= 1;
                sum_x[band] -= u;
                sum_y[band] -= v;
            }
        }
    }
    for (int k = 0; k < 3; k++) {
        out[3 * k] = area[k];
        out[3 * k + 1] = sum_x[k];
        out[3 * k + 2] = sum_y[k];
    }
    return 0;
}

/* ------------------------------------------------------------------ the type */

static double *copy_table(Py_buffer *view, Py_ssize_t n, const char *name) {
    if (view->len != n * (Py_ssize_t)sizeof(double)) {
        PyErr_Format(PyExc_ValueError, "%s must hold %zd float64 values", name, n);
        return NULL;
    }
    double *out = PyMem_Malloc((size_t)n * sizeof(double));
    if (out == NULL) {
        PyErr_NoMemory();
        return NULL;
    }
    memcpy(out, view->buf, (size_t)n * sizeof(double));
    return out;
}

static void Panorama_dealloc(Panorama *self) {
    if (self->has_cs) PyBuffer_Release(&self->cs);
    PyMem_Free(self->neg_tan);
    PyMem_Free(self->cos_el);
    PyMem_Free(self->sin_el);
    PyMem_Free(self->distance);
    PyMem_Free(self->edges);
    PyMem_Free(self->goal);
    PyMem_Free(self->in_box);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static int Panorama_init(Panorama *self, PyObject *args, PyObject *kwargs) {
    static char *names[] = {"cs", "neg_tan", "cos_el", "sin_el", "length", "width",
                            "goal_half", "forward", "clearance", "height", "radius",
                            "radius2", "drops", "boxable", "full_circle", "per_rad",
                            "per_row", "tilt", "margin", NULL};
    Py_buffer cs, neg_tan, cos_el, sin_el;
    int ok = -1;
    if (self->has_cs) {
        PyErr_SetString(PyExc_TypeError, "a Panorama is made once");
        return -1;
    }
    if (!PyArg_ParseTupleAndKeywords(
            args, kwargs, "w*y*y*y*dddddddd(ddd)ppdddd", names, &cs, &neg_tan, &cos_el,
            &sin_el, &self->length, &self->width, &self->goal_half, &self->forward,
            &self->clearance, &self->oz, &self->r, &self->r2, &self->drops[0], &self->drops[1],
            &self->drops[2], &self->boxable, &self->full_circle, &self->per_rad, &self->per_row,
            &self->tilt, &self->margin)) {
        return -1;
    }
    self->h = neg_tan.len / (Py_ssize_t)sizeof(double);
    self->w = cs.len / (Py_ssize_t)(2 * sizeof(double));
    if (self->h < 1 || self->w < 1 || cs.len != self->w * 2 * (Py_ssize_t)sizeof(double)) {
        PyErr_SetString(PyExc_ValueError, "cs must hold 2 x width and neg_tan height float64s");
        goto done;
    }
    self->half_width = self->width / 2;
    self->middle_w = (double)(self->w - 1) / 2;
    self->middle_h = (double)(self->h - 1) / 2;
    if (!(self->neg_tan = copy_table(&neg_tan, self->h, "neg_tan"))) goto done;
    if (!(self->cos_el = copy_table(&cos_el, self->h, "cos_el"))) goto done;
    if (!(self->sin_el = copy_table(&sin_el, self->h, "sin_el"))) goto done;
    self->distance = PyMem_Malloc((size_t)self->w * sizeof(double));
    self->edges = PyMem_Malloc((size_t)(3 * self->w) * sizeof(int64_t));
    self->goal = PyMem_Malloc((size_t)self->w);
    self->in_box = PyMem_Malloc((size_t)self->w);
    if (!self->distance || !self->edges || !self->goal || !self->in_box) {
        PyErr_NoMemory();
        goto done;
    }
    self->cs = cs; /* held: Python refills it before each frame */
    self->has_cs = 1;
    ok = 0;
done:
    if (ok != 0) PyBuffer_Release(&cs);
    PyBuffer_Release(&neg_tan);
    PyBuffer_Release(&cos_el);
    PyBuffer_Release(&sin_el);
    return ok;
}

static PyObject *Panorama_moments(Panorama *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 6) {
        PyErr_SetString(PyExc_TypeError, "moments(x, y, theta, bx, by, out)");
        return NULL;
    }
    if (!self->has_cs) {
        PyErr_SetString(PyExc_TypeError, "the Panorama was not made");
        return NULL;
    }
    double v[5];
    for (int i = 0; i < 5; i++) {
        v[i] = PyFloat_AsDouble(args[i]);
        if (v[i] == -1.0 && PyErr_Occurred()) return NULL;
    }
    Py_buffer out;
    if (PyObject_GetBuffer(args[5], &out, PyBUF_WRITABLE) < 0) return NULL;
    if (out.len != 9 * (Py_ssize_t)sizeof(int64_t)) {
        PyBuffer_Release(&out);
        PyErr_SetString(PyExc_ValueError, "out must hold 9 int64 values");
        return NULL;
    }
    int failed = frame_moments(self, v[0], v[1], v[2], v[3], v[4], (int64_t *)out.buf);
    PyBuffer_Release(&out);
    if (failed) return NULL;
    Py_RETURN_NONE;
}

static PyMethodDef Panorama_methods[] = {
    {"moments", (PyCFunction)(void (*)(void))Panorama_moments, METH_FASTCALL,
     "moments(x, y, theta, bx, by, out): one frame's (count, sum x, sum y) of red, green "
     "and white into out (9 int64s), from "
     "the columns' cos and sin of the heading in the held buffer."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject PanoramaType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "berkeley.cameras._panorama_kernel.Panorama",
    .tp_basicsize = sizeof(Panorama),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "One panorama's fixed tables and scratch; see berkeley/cameras/panoramic.py.",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Panorama_init,
    .tp_dealloc = (destructor)Panorama_dealloc,
    .tp_methods = Panorama_methods,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_panorama_kernel",
    "The panorama's moments of one frame, compiled (see panoramic.py).", -1, NULL,
};

PyMODINIT_FUNC PyInit__panorama_kernel(void) {
    if (PyType_Ready(&PanoramaType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    if (PyModule_AddStringConstant(m, "SOURCE_SHA256", BERKELEY_SOURCE_SHA256) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    Py_INCREF(&PanoramaType);
    if (PyModule_AddObject(m, "Panorama", (PyObject *)&PanoramaType) < 0) {
        Py_DECREF(&PanoramaType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
