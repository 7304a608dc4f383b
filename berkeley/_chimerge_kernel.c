/* The one-at-a-time ChiMerge loop of berkeley/_chimerge_engine.py, compiled (optional).
 *
 * Same merges, same order, same exact values: chi2 of a pair is the exact fraction
 * P / Q (empty classes skipped, eq. (2)), pairs are ordered by it exactly (products in
 * 256-bit integers), equal values by position (the leftmost first). P and Q are kept in
 * 128-bit integers; whenever one would not fit (>= 2**126), run() raises OverflowError
 * and the caller uses the Python loop instead.
 *
 * Built by pip install (an optional extension in pyproject.toml) when a C compiler is
 * there (GCC or Clang: 128-bit integers and __builtin_*_overflow); without one the
 * install goes on and the Python loop does everything.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* The SHA-256 of this file, which the build sets (berkeley/_kernel_build.py); the
   library loads the kernel only if it matches today's file (berkeley/_kernels.py). */
#ifndef BERKELEY_SOURCE_SHA256
#define BERKELEY_SOURCE_SHA256 ""
#endif

typedef __int128 i128;
typedef unsigned __int128 u128;
static const i128 LIMIT = (i128)1 << 126;

typedef struct {
    double x;        /* p / q to within 4 units in the last place: a quick first look */
    int32_t pos;     /* the pair: its left interval */
    int32_t version; /* stale unless equal to version[pos] */
    i128 p, q;       /* the pair's chi2, p / q, with 0 <= p and 0 < q < 2**126 */
} Item;

#define CLEARLY_BELOW(a, b) ((a) < (b) * (1.0 - 1e-15)) /* 1e-15 > twice the error of x */

/* a * b as 256 bits (hi, lo), for a, b < 2**128. */
static void mul256(u128 a, u128 b, u128 *hi, u128 *lo) {
    u128 a0 = (uint64_t)a, a1 = a >> 64, b0 = (uint64_t)b, b1 = b >> 64;
    u128 p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
    u128 mid = (p00 >> 64) + (uint64_t)p01 + (uint64_t)p10;
    *lo = (mid << 64) | (uint64_t)p00;
    *hi = p11 + (p01 >> 64) + (p10 >> 64) + (mid >> 64);
}

static const i128 SMALL = (i128)1 << 63;

/* The sign of a * b - c * d, exactly (all >= 0). */
static int compare_products(i128 a, i128 b, i128 c, i128 d) {
    if (a < SMALL && b < SMALL && c < SMALL && d < SMALL) { /* the usual case */
        u128 x = (u128)a * (u128)b, y = (u128)c * (u128)d;
        return x == y ? 0 : (x < y ? -1 : 1);
    }
    u128 h1, l1, h2, l2;
    mul256((u128)a, (u128)b, &h1, &l1);
    mul256((u128)c, (u128)d, &h2, &l2);
    if (h1 != h2) return h1 < h2 ? -1 : 1;
    return l1 == l2 ? 0 : (l1 < l2 ? -1 : 1);
}

static int before(const Item *x, const Item *y) {
    if (CLEARLY_BELOW(x->x, y->x)) return 1;
    if (CLEARLY_BELOW(y->x, x->x)) return 0;
    int s = compare_products(x->p, y->q, y->p, x->q); /* close: decide exactly */
    return s != 0 ? s < 0 : x->pos < y->pos;
}

static void sift_up(Item *h, int64_t i) {
    Item it = h[i];
    while (i > 0) {
        int64_t parent = (i - 1) / 2;
        if (!before(&it, &h[parent])) break;
        h[i] = h[parent];
        i = parent;
    }
    h[i] = it;
}

/* Put h[i] in its place below i, the way Python's heapq does: the hole goes down to a
 * leaf along the smaller children (one comparison a level), then the item rises. */
static void sift_down(Item *h, int64_t n, int64_t i) {
    Item it = h[i];
    int64_t c;
    while ((c = 2 * i + 1) < n) {
        if (c + 1 < n && before(&h[c + 1], &h[c])) c++;
        h[i] = h[c];
        i = c;
    }
    h[i] = it;
    sift_up(h, i);
}

static i128 gcd128(i128 a, i128 b) {
    if (a < 0) a = -a;
    if (a < SMALL && b < SMALL) { /* 64-bit division is much quicker */
        uint64_t x = (uint64_t)a, y = (uint64_t)b;
        while (y) {
            uint64_t t = x % y;
            x = y;
            y = t;
        }
        return x;
    }
    while (b) {
        i128 t = a % b;
        a = b;
        b = t;
    }
    return a;
}

static uint64_t gcd64(uint64_t x, uint64_t y) { /* binary GCD: shifts, no division */
    if (x == 0) return y;
    if (y == 0) return x;
    int shift = __builtin_ctzll(x | y);
    x >>= __builtin_ctzll(x);
    do {
        y >>= __builtin_ctzll(y);
        if (x > y) {
            uint64_t t = y;
            y = x;
            x = t;
        }
        y -= x;
    } while (y);
    return x << shift;
}

#define MUL(r, a, b) if (__builtin_mul_overflow((a), (b), &(r))) return -1
#define ADD(r, a, b) if (__builtin_add_overflow((a), (b), &(r))) return -1

/* Exact chi2 of rows a, b (n classes, totals Ra, Rb), classes empty in both skipped:
 * chi2 = N T / (Ra Rb) - N, T = sum_j (a_j^2 Rb + b_j^2 Ra) / (a_j + b_j), as P / Q in
 * integers of type T_ (int64_t first, quick; __int128 if that overflows). 0, or -1 if
 * a number does not fit. */
#define PAIR_CHI2(name, T_, GCD)                                                          \
    static int name(const int64_t *a, int64_t Ra, const int64_t *b, int64_t Rb, int64_t n, \
                    T_ *P, T_ *Q) {                                                       \
        T_ W = 0, F = 0, L = 1, t, u, num; /* T = W + F / L */                           \
        for (int64_t j = 0; j < n; j++) {                                                 \
            T_ x = a[j], y = b[j];                                                        \
            if (y == 0) {                                                                 \
                MUL(t, x, (T_)Rb);                                                        \
                ADD(W, W, t);                                                             \
            } else if (x == 0) {                                                          \
                MUL(t, y, (T_)Ra);                                                        \
                ADD(W, W, t);                                                             \
            } else {                                                                      \
                T_ d = x + y, g = GCD(L, d);                                              \
                MUL(t, x * x, (T_)Rb);                                                    \
                MUL(u, y * y, (T_)Ra);                                                    \
                ADD(num, t, u);                                                           \
                MUL(t, F, d / g);                                                         \
                MUL(u, num, L / g);                                                       \
                ADD(F, t, u);                                                             \
                MUL(L, L, d / g);                                                         \
            }                                                                             \
        }                                                                                 \
        T_ N = (T_)Ra + Rb, q, p;                                                         \
        MUL(q, (T_)Ra, (T_)Rb);                                                           \
        MUL(q, q, L);                                                                     \
        MUL(t, W, L);                                                                     \
        ADD(t, t, F);                                                                     \
        MUL(p, N, t - q);                                                                 \
        *P = p;                                                                           \
        *Q = q;                                                                           \
        return 0;                                                                         \
    }

#define GCD64(x, y) ((int64_t)gcd64((uint64_t)(x), (uint64_t)(y)))
PAIR_CHI2(pair_chi2_64, int64_t, GCD64)
PAIR_CHI2(pair_chi2_128, i128, gcd128)

/* chi2 of a pair as 128-bit P / Q, both below LIMIT; 0, or -1 if that is impossible. */
static int pair_chi2(const int64_t *a, int64_t Ra, const int64_t *b, int64_t Rb, int64_t n,
                     i128 *P, i128 *Q) {
    int64_t p, q;
    if (pair_chi2_64(a, Ra, b, Rb, n, &p, &q) == 0) {
        *P = p;
        *Q = q;
        return 0;
    }
    if (pair_chi2_128(a, Ra, b, Rb, n, P, Q) != 0) return -1;
    if (*P >= LIMIT || *Q >= LIMIT) { /* reduce only when too large to compare */
        i128 g = gcd128(*P, *Q);
        *P /= g;
        *Q /= g;
        if (*P >= LIMIT || *Q >= LIMIT) return -1;
    }
    return 0;
}

typedef struct {
    Py_buffer view;
    int acquired;
} Buffer;

static int64_t *get(PyObject *obj, Buffer *b, int writable, Py_ssize_t n) {
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, &b->view, flags) < 0) return NULL;
    b->acquired = 1;
    if (b->view.itemsize != 8 || b->view.len != n * 8) {
        PyErr_SetString(PyExc_ValueError, "expected a C-contiguous int64 array of the right size");
        return NULL;
    }
    return (int64_t *)b->view.buf;
}

/* A fraction p / q as 4 uint64: p's high and low 64 bits, then q's. */
static void put(uint64_t *out, i128 p, i128 q) {
    out[0] = (uint64_t)((u128)p >> 64);
    out[1] = (uint64_t)p;
    out[2] = (uint64_t)((u128)q >> 64);
    out[3] = (uint64_t)q;
}

/* run(counts, P0, Q0, tn, td, min_intervals, max_intervals, left, right, merged, kept)
 * -> (merges, pairs left). max_intervals < 0 means no limit; merged and kept get 4
 * uint64 per fraction (see put). */
static PyObject *run(PyObject *self, PyObject *args) {
    PyObject *o[7];
    long long tn, td, min_intervals, max_intervals;
    if (!PyArg_ParseTuple(args, "OOOLLLLOOOO", &o[0], &o[1], &o[2], &tn, &td, &min_intervals,
                          &max_intervals, &o[3], &o[4], &o[5], &o[6]))
        return NULL;
    Buffer buf[7] = {0};
    PyObject *result = NULL;
    int64_t *rows = NULL, *R = NULL, *nxt = NULL, *prv = NULL, *version = NULL;
    i128 *cp = NULL, *cq = NULL;
    Item *heap = NULL;
    if (PyObject_GetBuffer(o[0], &buf[0].view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | PyBUF_ND) < 0)
        return NULL;
    buf[0].acquired = 1;
    if (buf[0].view.ndim != 2 || buf[0].view.itemsize != 8) {
        PyErr_SetString(PyExc_ValueError, "counts must be a 2-D int64 array");
        goto done;
    }
    int64_t k = buf[0].view.shape[0], c = buf[0].view.shape[1];
    if (k >= INT32_MAX / 4) { /* positions and versions are kept in 32 bits */
        PyErr_SetString(PyExc_OverflowError, "too many intervals for the compiled loop");
        goto done;
    }
    int64_t *P0 = get(o[1], &buf[1], 0, k - 1), *Q0 = get(o[2], &buf[2], 0, k - 1);
    int64_t *left = get(o[3], &buf[3], 1, k - 1), *right = get(o[4], &buf[4], 1, k - 1);
    uint64_t *merged = (uint64_t *)get(o[5], &buf[5], 1, 4 * (k - 1));
    uint64_t *kept = (uint64_t *)get(o[6], &buf[6], 1, 4 * (k - 1));
    if (!P0 || !Q0 || !left || !right || !merged || !kept) goto done;
    rows = malloc(k * c * 8);
    R = calloc(k, 8);
    nxt = malloc(k * 8);
    prv = malloc(k * 8);
    cp = malloc(k * sizeof(i128));
    cq = malloc(k * sizeof(i128));
    version = calloc(k, 8);
    heap = malloc((3 * k + 1) * sizeof(Item));
    if (!rows || !R || !nxt || !prv || !cp || !cq || !version || !heap) {
        PyErr_NoMemory();
        goto done;
    }
    memcpy(rows, buf[0].view.buf, k * c * 8);
    for (int64_t i = 0; i < k; i++) {
        for (int64_t j = 0; j < c; j++) R[i] += rows[i * c + j];
        nxt[i] = i + 1 < k ? i + 1 : -1;
        prv[i] = i - 1;
    }
    int unbounded = max_intervals < 0 || max_intervals >= k;
#define BELOW(p, q) (compare_products((p), td, tn, (q)) < 0)
#define PUSH(i)                                                           \
    do {                                                                  \
        if (!unbounded || BELOW(cp[i], cq[i])) {                          \
            heap[hn] = (Item){(double)cp[i] / (double)cq[i], (int32_t)(i),  \
                              (int32_t)version[i], cp[i], cq[i]};            \
            sift_up(heap, hn++);                                          \
        }                                                                 \
    } while (0)
    int64_t hn = 0, n = k, merges = 0, overflow = 0;
    for (int64_t i = 0; i < k - 1; i++) {
        if (P0[i] < 0 || Q0[i] <= 0 || tn < 0 || td <= 0) {
            overflow = 1;
            break;
        }
        cp[i] = P0[i];
        cq[i] = Q0[i];
        PUSH(i);
    }
    while (!overflow && hn > 0 && n > min_intervals) {
        Item top = heap[0];
        heap[0] = heap[--hn];
        if (hn) sift_down(heap, hn, 0);
        int64_t i = top.pos;
        if (top.version != version[i]) continue; /* stale */
        if ((unbounded || n <= max_intervals) && !BELOW(top.p, top.q)) break;
        int64_t j = nxt[i], t = nxt[j];
        for (int64_t m = 0; m < c; m++) rows[i * c + m] += rows[j * c + m];
        R[i] += R[j];
        version[j]++;
        nxt[i] = t;
        if (t != -1) prv[t] = i;
        n--;
        left[merges] = i;
        right[merges] = j;
        put(merged + 4 * merges, top.p, top.q);
        merges++;
        version[i]++;
        int64_t s = prv[i];
        if (s != -1) {
            version[s]++;
            if (pair_chi2(rows + s * c, R[s], rows + i * c, R[i], c, &cp[s], &cq[s])) {
                overflow = 1;
                break;
            }
            PUSH(s);
        }
        if (t != -1) {
            if (pair_chi2(rows + i * c, R[i], rows + t * c, R[t], c, &cp[i], &cq[i])) {
                overflow = 1;
                break;
            }
            PUSH(i);
        }
    }
    if (overflow) {
        PyErr_SetString(PyExc_OverflowError, "a chi2 does not fit in 126 bits");
        goto done;
    }
    int64_t remaining = 0;
    for (int64_t i = 0; nxt[i] != -1; i = nxt[i]) {
        put(kept + 4 * remaining, cp[i], cq[i]);
        remaining++;
    }
    result = Py_BuildValue("LL", (long long)merges, (long long)remaining);
done:
    for (int b = 0; b < 7; b++)
        if (buf[b].acquired) PyBuffer_Release(&buf[b].view);
    free(rows);
    free(R);
    free(nxt);
    free(prv);
    free(cp);
    free(cq);
    free(version);
    free(heap);
    return result;
}

static PyMethodDef methods[] = {
    {"run", run, METH_VARARGS, "The one-at-a-time ChiMerge loop (see the module comment)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_chimerge_kernel", NULL, -1, methods};

PyMODINIT_FUNC PyInit__chimerge_kernel(void) {
    PyObject *m = PyModule_Create(&module);
    if (m != NULL && PyModule_AddStringConstant(m, "SOURCE_SHA256", BERKELEY_SOURCE_SHA256) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
