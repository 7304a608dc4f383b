/* The pinhole camera's polygons, compiled (optional).
 *
 * polygons() computes what PinholeCamera._reference_polygons computes in Python
 * (berkeley/cameras/pinhole.py) before OpenCV fills: the camera's frame for a pose
 * (its origin clamped inside the walls, its rotation), the room's faces moved into it,
 * clipped to the frustum (Sutherland-Hodgman, as clip_polygon) and projected to fixed
 * point, and the ball's polygon (the ellipse, or its clipped outline; nothing behind
 * the camera; only the ball for a camera inside it).
 *
 * Bit for bit the same as the Python: the same operations in the same order (+ - * /,
 * sqrt, and the C library's cos and sin, which Python's math calls), nearbyint for
 * Python's round (both round half to even in the default rounding mode), and no fused
 * multiply-add (pyproject.toml builds this file with -ffp-contract=off). Each line below
 * names the Python expression it repeats where the order matters.
 *
 * Built by pip install (an optional extension in pyproject.toml) where a C compiler is
 * there; without one the install goes on and the camera draws through the Python path.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

/* The SHA-256 of this file, which the build sets (berkeley/_kernel_build.py); the
   library loads the kernel only if it matches today's file (berkeley/_kernels.py). */
#ifndef BERKELEY_SOURCE_SHA256
#define BERKELEY_SOURCE_SHA256 ""
#endif

#define CIRCLE 32      /* _BALL_VERTICES */
#define MAX_CLIP 512 /* room for one polygon while it is clipped: each pass at most doubles it, 32 -> 512 */
#define MAX_SPANS 16   /* polygons of one frame: the faces and the ball */

/* PinholeCamera._pack_kernel_params, in this order (all float64). */
typedef struct {
    double forward, length, width, height, cos_tilt, sin_tilt, clearance, radius, focal;
    double cx, cy, fixed_f, fixed_cx, fixed_cy, one, width_px, height_px, margin;
    double wall_code, ball_code;
    double draw[4][3]; /* the frustum's planes, with the clipping margin */
    double unit[4][3]; /* the same planes, unit normals */
    double circle[CIRCLE][2];
    double n_faces;
    double faces[][13]; /* per face: its code, then four corners (x, y, z) */
} Params;

typedef struct {
    double x, y, z;
} Vec;

typedef struct {
    int32_t *out;      /* the caller's (capacity, 2) int32 buffer */
    Py_ssize_t n, capacity;
    int spans[MAX_SPANS][3];
    int n_spans;
} Frame;

/* clip_polygon: keep the half-spaces a x + b y + c z >= 0; returns the new length. */
static int clip(Vec *poly, int n, const double planes[4][3]) {
    Vec kept[MAX_CLIP];
    double d[MAX_CLIP];
    for (int k = 0; k < 4; k++) {
        double a = planes[k][0], b = planes[k][1], c = planes[k][2];
        if (n == 0) continue;
        int any_out = 0, any_in = 0;
        for (int i = 0; i < n; i++) {
            d[i] = a * poly[i].x + b * poly[i].y + c * poly[i].z;
            if (d[i] < 0) any_out = 1; else any_in = 1;
        }
        if (!any_out) continue; /* min(d) >= 0 */
        if (!any_in) return 0;  /* max(d) < 0 */
        if (2 * n > MAX_CLIP) return -1;
        int m = 0;
        Vec p = poly[n - 1];
        double dp = d[n - 1];
        for (int i = 0; i < n; i++) {
            Vec q = poly[i];
            double dq = d[i];
            if ((dp >= 0) != (dq >= 0)) { /* t = dp / (dp - dq); p + t * (q - p) */
                double t = dp / (dp - dq);
                kept[m].x = p.x + t * (q.x - p.x);
                kept[m].y = p.y + t * (q.y - p.y);
                kept[m].z = p.z + t * (q.z - p.z);
                m++;
            }
            if (dq >= 0) kept[m++] = q;
            p = q;
            dp = dq;
        }
        memcpy(poly, kept, (size_t)m * sizeof(Vec));
        n = m;
    }
    return n;
}

/* round(value) into an int32, or -1 with Python's error set. */
static int fixed_point(double value, int32_t *out) {
    double r = nearbyint(value);
    if (!(fabs(r) < 2147483648.0)) {
        PyErr_Format(PyExc_OverflowError, "a vertex lies out of int32's range: %g", value);
        return -1;
    }
    *out = (int32_t)r;
    return 0;
}

static int add_vertex(Frame *fr, double u, double v) {
    if (fr->n >= fr->capacity) {
        PyErr_SetString(PyExc_ValueError, "vertices must have room for the frame's vertices");
        return -1;
    }
    int32_t *slot = fr->out + 2 * fr->n;
    if (fixed_point(u, slot) < 0 || fixed_point(v, slot + 1) < 0) return -1;
    fr->n++;
    return 0;
}

static int add_span(Frame *fr, Py_ssize_t start, int code) {
    if (fr->n_spans >= MAX_SPANS) {
        PyErr_SetString(PyExc_ValueError, "too many polygons in one frame");
        return -1;
    }
    fr->spans[fr->n_spans][0] = (int)start;
    fr->spans[fr->n_spans][1] = (int)fr->n;
    fr->spans[fr->n_spans][2] = code;
    fr->n_spans++;
    return 0;
}

/* PinholeCamera._project_clipped */
static int project_clipped(const Params *P, Vec *poly, int n, int code, Frame *fr) {
    n = clip(poly, n, P->draw);
    if (n < 0) {
        PyErr_SetString(PyExc_RuntimeError, "a clipped polygon outgrew the kernel's buffer");
        return -1;
    }
    if (n < 3) return 0;
    Py_ssize_t start = fr->n;
    for (int i = 0; i < n; i++) {
        if (poly[i].z == 0.0) {
            PyErr_SetString(PyExc_ZeroDivisionError, "float division by zero");
            return -1;
        }
        /* round(cx + f * x / z), round(cy + f * y / z) */
        double u = P->fixed_cx + P->fixed_f * poly[i].x / poly[i].z;
        double v = P->fixed_cy + P->fixed_f * poly[i].y / poly[i].z;
        if (add_vertex(fr, u, v) < 0) return -1;
    }
    return add_span(fr, start, code);
}

/* PinholeCamera._ball_outline, then _project_clipped */
static int ball_outline(const Params *P, double x, double y, double z, Frame *fr) {
    double r = P->radius;
    double dist = sqrt(x * x + y * y + z * z);
    double e1x, e1y, e1z;
    if (x * x + z * z > 1e-12 * dist * dist) {
        e1x = -z; e1y = 0.0; e1z = x;
    } else {
        e1x = 0.0; e1y = z; e1z = -y;
    }
    double norm = sqrt(e1x * e1x + e1y * e1y + e1z * e1z);
    e1x = e1x / norm; e1y = e1y / norm; e1z = e1z / norm;
    double e2x = (y * e1z - z * e1y) / dist;
    double e2y = (z * e1x - x * e1z) / dist;
    double e2z = (x * e1y - y * e1x) / dist;
    double radius = r * sqrt(dist * dist - r * r) / dist;
    double shrink = 1 - r * r / (dist * dist);
    double mx = x * shrink, my = y * shrink, mz = z * shrink;
    double ax = radius * e1x, ay = radius * e1y, az = radius * e1z;
    double bx = radius * e2x, by = radius * e2y, bz = radius * e2z;
    Vec poly[MAX_CLIP];
    for (int k = 0; k < CIRCLE; k++) {
        double cu = P->circle[k][0], su = P->circle[k][1];
        poly[k].x = mx + (cu * ax + su * bx);
        poly[k].y = my + (cu * ay + su * by);
        poly[k].z = mz + (cu * az + su * bz);
    }
    return project_clipped(P, poly, CIRCLE, (int)P->ball_code, fr);
}

/* PinholeCamera._ball_polygon (with ball_ellipse and _inside_image): the code the image
 * starts as, or -1 with Python's error set. */
static int ball_polygon(const Params *P, double x, double y, double z, Frame *fr) {
    double r = P->radius;
    if (x * x + y * y + z * z <= r * r) { /* the camera is inside the ball */
        fr->n = 0;
        fr->n_spans = 0;
        return (int)P->ball_code;
    }
    for (int k = 0; k < 4; k++) {
        const double *p = P->unit[k];
        if (p[0] * x + p[1] * y + p[2] * z < -r) return (int)P->wall_code;
    }
    double a = z * z - r * r;
    if (!(z <= r || a <= 0)) { /* ball_ellipse is not None */
        double rho2 = x * x + y * y, f = P->focal;
        double k = f * z / a;
        double major = f * r * sqrt(rho2 + a) / a, minor = f * r / sqrt(a);
        double rho = sqrt(rho2);
        double ex = 1.0, ey = 0.0;
        if (rho > 0) {
            ex = x / rho;
            ey = y / rho;
        }
        double u0 = P->cx + k * x, v0 = P->cy + k * y;
        double low = -0.5 - P->margin + major; /* _inside_image(u0, v0, major) */
        if (low <= u0 && u0 <= P->width_px - 1 - low && low <= v0 &&
            v0 <= P->height_px - 1 - low) {
            double a00 = major * ex, a01 = major * ey, a10 = -minor * ey, a11 = minor * ex;
            double one = P->one, ou = one * u0, ov = one * v0;
            Py_ssize_t start = fr->n;
            for (int i = 0; i < CIRCLE; i++) {
                double cu = P->circle[i][0], su = P->circle[i][1];
                if (add_vertex(fr, one * (cu * a00 + su * a10) + ou,
                               one * (cu * a01 + su * a11) + ov) < 0)
                    return -1;
            }
            if (add_span(fr, start, (int)P->ball_code) < 0) return -1;
            return (int)P->wall_code;
        }
    }
    if (ball_outline(P, x, y, z, fr) < 0) return -1;
    return (int)P->wall_code;
}

static const Params *read_params(PyObject *obj) {
    if (!PyBytes_Check(obj)) {
        PyErr_SetString(PyExc_TypeError, "params must be bytes (PinholeCamera._pack_kernel_params)");
        return NULL;
    }
    Py_ssize_t size = PyBytes_GET_SIZE(obj);
    const Params *P = (const Params *)PyBytes_AS_STRING(obj);
    if (size < (Py_ssize_t)sizeof(Params) ||
        size != (Py_ssize_t)(sizeof(Params) + (size_t)P->n_faces * 13 * sizeof(double)) ||
        P->n_faces > MAX_SPANS - 1) {
        PyErr_SetString(PyExc_ValueError, "params must be PinholeCamera._pack_kernel_params()");
        return NULL;
    }
    return P;
}

static int read_doubles(PyObject *const *args, int n, double *out) {
    for (int i = 0; i < n; i++) {
        out[i] = PyFloat_AsDouble(args[i]);
        if (out[i] == -1.0 && PyErr_Occurred()) return -1;
    }
    return 0;
}

PyDoc_STRVAR(polygons_doc,
"polygons(params, vertices, x, y, theta, bx, by) -> (background, spans)\n\n"
"One frame's polygons, as PinholeCamera._reference_polygons: the fixed-point vertices\n"
"are written into the int32 buffer vertices (rows of (u, v)); spans holds per polygon\n"
"(start, stop, code), its rows and its region's code; background is the code the\n"
"image starts as.");

static PyObject *polygons(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 7) {
        PyErr_SetString(PyExc_TypeError, "polygons takes 7 arguments");
        return NULL;
    }
    const Params *P = read_params(args[0]);
    double in[5];
    if (P == NULL || read_doubles(args + 2, 5, in) < 0) return NULL;
    Py_buffer view;
    if (PyObject_GetBuffer(args[1], &view, PyBUF_WRITABLE | PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0)
        return NULL;
    if (view.itemsize != 4 || view.format == NULL || strchr("il", view.format[strlen(view.format) - 1]) == NULL) {
        PyBuffer_Release(&view);
        PyErr_SetString(PyExc_ValueError, "vertices must be an int32 array");
        return NULL;
    }
    Frame fr = {.out = (int32_t *)view.buf, .n = 0, .capacity = view.len / 8, .n_spans = 0};
    double x = in[0], y = in[1], theta = in[2], bx = in[3], by = in[4];

    /* _pose_frame */
    /* cos and sin as Python's math calls them: read through a volatile, so that the
     * compiler cannot merge the two into one sincos (another libm's may differ) */
    volatile double heading = theta;
    double c = cos(heading), s = sin(heading);
    double ct = P->cos_tilt, st = P->sin_tilt;
    double ox = x + P->forward * c, oy = y + P->forward * s, oz = P->height;
    double hi;
    if (P->clearance > ox) ox = P->clearance; /* min(max(ox, clearance), length - clearance) */
    hi = P->length - P->clearance;
    if (hi < ox) ox = hi;
    if (P->clearance > oy) oy = P->clearance;
    hi = P->width - P->clearance;
    if (hi < oy) oy = hi;
    double R[3][3] = {{s, -c, 0.0}, {-st * c, -st * s, -ct}, {ct * c, ct * s, -st}};

    int background = -1;
    Vec poly[MAX_CLIP];
    for (int f = 0; f < (int)P->n_faces; f++) {
        const double *face = P->faces[f];
        for (int i = 0; i < 4; i++) { /* to_camera */
            double dx = face[1 + 3 * i] - ox, dy = face[2 + 3 * i] - oy, dz = face[3 + 3 * i] - oz;
            poly[i].x = R[0][0] * dx + R[0][1] * dy + R[0][2] * dz;
            poly[i].y = R[1][0] * dx + R[1][1] * dy + R[1][2] * dz;
            poly[i].z = R[2][0] * dx + R[2][1] * dy + R[2][2] * dz;
        }
        if (project_clipped(P, poly, 4, (int)face[0], &fr) < 0) goto done;
    }
    {
        double dx = bx - ox, dy = by - oy, dz = P->radius - oz;
        double cx = R[0][0] * dx + R[0][1] * dy + R[0][2] * dz;
        double cy = R[1][0] * dx + R[1][1] * dy + R[1][2] * dz;
        double cz = R[2][0] * dx + R[2][1] * dy + R[2][2] * dz;
        background = ball_polygon(P, cx, cy, cz, &fr);
    }
done:
    PyBuffer_Release(&view);
    if (background < 0) return NULL;
    PyObject *spans = PyTuple_New(fr.n_spans);
    if (spans == NULL) return NULL;
    for (int i = 0; i < fr.n_spans; i++) {
        PyObject *span = Py_BuildValue("(iii)", fr.spans[i][0], fr.spans[i][1], fr.spans[i][2]);
        if (span == NULL) {
            Py_DECREF(spans);
            return NULL;
        }
        PyTuple_SET_ITEM(spans, i, span);
    }
    PyObject *result = Py_BuildValue("(iN)", background, spans);
    return result;
}

static PyMethodDef methods[] = {
    {"polygons", (PyCFunction)(void (*)(void))polygons, METH_FASTCALL, polygons_doc},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_pinhole_kernel",
    "The pinhole camera's polygons, compiled (see the C source).",
    -1, methods,
};

PyMODINIT_FUNC PyInit__pinhole_kernel(void) {
    PyObject *m = PyModule_Create(&module);
    if (m != NULL && PyModule_AddStringConstant(m, "SOURCE_SHA256", BERKELEY_SOURCE_SHA256) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
