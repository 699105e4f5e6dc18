/*
 * ivpc.runtime._solver — the CPython glue around solver_c (the C IvP solver).
 *
 * Thin on purpose: it checks the buffers it is given (the buffer protocol, so the build needs
 * no numpy headers), points an ivp_problem at them without copying, and calls ivp_solve.
 * The Python side (ivpc/runtime/solver.py) packs the arrays and owns the workspace.
 *
 *   workspace_size(points, counts, weights, lo, hi, coef, method, cell_width, tie, grids) -> int
 *   function_range(lo, hi, coef, dim) -> (min, max)   (one unweighted function, degree 1)
 *   solve(points, counts, weights, lo, hi, coef, seed, method, cell_width, tie, grids, workspace, reps)
 *       -> (found, index, value, method, nodes, leaves, cells, cells_searched, times_ns)
 *
 * points int32[dim]; counts int32[k]; weights float64[k]; lo/hi int32[pieces*dim];
 * coef float64[pieces*(dim+1)] (degree 1 layout); seed None or int32[dim]; cell_width None or
 * int32[dim]; tie an ivp_tie; grids None or int32[k*dim] (each function's gel box high index
 * per dimension); workspace a writable buffer of at least workspace_size() bytes; reps >= 1
 * solves are run back to back and each is timed (CLOCK_MONOTONIC), the last result is returned.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <string.h>
#include <time.h>

#include "ivp_solver.h"

typedef struct {
    Py_buffer points, counts, weights, lo, hi, coef, seed, cell_width, grids;
    int have_seed, have_width;
    ivp_var vars[IVP_MAX_DIM];
    ivp_function *funcs;
    ivp_problem problem;
    ivp_options options;
} call_t;

static int get_buffer(PyObject *obj, Py_buffer *view, Py_ssize_t itemsize, char kind, const char *name) {
    if (PyObject_GetBuffer(obj, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) != 0) return -1;
    const char *fmt = view->format ? view->format : "B";
    size_t n = strlen(fmt);
    char last = n ? fmt[n - 1] : 'B';
    int ok = view->itemsize == itemsize &&
             (kind == 'd' ? last == 'd' : (last == 'i' || last == 'l' || last == 'I'));
    if (!ok) {
        PyErr_Format(PyExc_TypeError, "%s: expected a contiguous %s array, got format '%s' itemsize %zd", name,
                     kind == 'd' ? "float64" : "int32", fmt, view->itemsize);
        PyBuffer_Release(view);
        view->obj = NULL;
        return -1;
    }
    return 0;
}

static void release_call(call_t *c) {
    Py_buffer *views[] = {&c->points,     &c->counts, &c->weights, &c->lo,   &c->hi,
                          &c->coef,       &c->seed,   &c->cell_width, &c->grids};
    for (size_t i = 0; i < sizeof views / sizeof views[0]; i++)
        if (views[i]->obj) PyBuffer_Release(views[i]);
    PyMem_Free(c->funcs);
    c->funcs = NULL;
}

static int build_call(call_t *c, PyObject *points, PyObject *counts, PyObject *weights, PyObject *lo, PyObject *hi,
                      PyObject *coef, PyObject *seed, int method, PyObject *cell_width, int tie, PyObject *grids) {
    memset(c, 0, sizeof *c);
    if (get_buffer(points, &c->points, 4, 'i', "points") || get_buffer(counts, &c->counts, 4, 'i', "counts") ||
        get_buffer(weights, &c->weights, 8, 'd', "weights") || get_buffer(lo, &c->lo, 4, 'i', "lo") ||
        get_buffer(hi, &c->hi, 4, 'i', "hi") || get_buffer(coef, &c->coef, 8, 'd', "coef"))
        return -1;
    Py_ssize_t dim = c->points.len / 4, k = c->counts.len / 4;
    if (dim < 1 || dim > IVP_MAX_DIM) {
        PyErr_Format(PyExc_ValueError, "the domain must have 1 to %d variables, got %zd", IVP_MAX_DIM, dim);
        return -1;
    }
    if (c->weights.len / 8 != k) {
        PyErr_SetString(PyExc_ValueError, "weights and counts differ in length");
        return -1;
    }
    if (seed != Py_None) {
        if (get_buffer(seed, &c->seed, 4, 'i', "seed")) return -1;
        if (c->seed.len / 4 != dim) {
            PyErr_SetString(PyExc_ValueError, "the seed must have one index per domain variable");
            return -1;
        }
        c->have_seed = 1;
    }
    if (cell_width != Py_None) {
        if (get_buffer(cell_width, &c->cell_width, 4, 'i', "cell_width")) return -1;
        if (c->cell_width.len / 4 != dim) {
            PyErr_SetString(PyExc_ValueError, "cell_width must have one entry per domain variable");
            return -1;
        }
        c->have_width = 1;
    }
    const int32_t *grid = NULL;
    if (grids != Py_None) {
        if (get_buffer(grids, &c->grids, 4, 'i', "grids")) return -1;
        if (c->grids.len / 4 != k * dim) {
            PyErr_SetString(PyExc_ValueError, "grids must have one entry per function and domain variable");
            return -1;
        }
        grid = (const int32_t *)c->grids.buf;
    }
    const int32_t *pts = (const int32_t *)c->points.buf;
    const int32_t *cnt = (const int32_t *)c->counts.buf;
    const double *wts = (const double *)c->weights.buf;
    Py_ssize_t total = 0;
    for (Py_ssize_t f = 0; f < k; f++) {
        if (cnt[f] < 0) {
            PyErr_SetString(PyExc_ValueError, "negative piece count");
            return -1;
        }
        total += cnt[f];
    }
    if (c->lo.len / 4 != total * dim || c->hi.len / 4 != total * dim || c->coef.len / 8 != total * (dim + 1)) {
        PyErr_SetString(PyExc_ValueError, "lo/hi/coef sizes do not match the piece counts");
        return -1;
    }
    c->funcs = PyMem_Calloc((size_t)(k > 0 ? k : 1), sizeof(ivp_function));
    if (!c->funcs) {
        PyErr_NoMemory();
        return -1;
    }
    const int32_t *plo = (const int32_t *)c->lo.buf, *phi = (const int32_t *)c->hi.buf;
    const double *pcoef = (const double *)c->coef.buf;
    Py_ssize_t at = 0;
    for (Py_ssize_t f = 0; f < k; f++) {
        c->funcs[f].npieces = cnt[f];
        c->funcs[f].degree = 1;
        c->funcs[f].weight = wts[f];
        c->funcs[f].lo = plo + at * dim;
        c->funcs[f].hi = phi + at * dim;
        c->funcs[f].coef = pcoef + at * (dim + 1);
        c->funcs[f].grid = grid ? grid + f * dim : NULL;
        at += cnt[f];
    }
    for (Py_ssize_t d = 0; d < dim; d++) {
        c->vars[d].name = "";
        c->vars[d].low = 0;
        c->vars[d].high = pts[d] > 1 ? pts[d] - 1 : 0;
        c->vars[d].points = pts[d];
    }
    c->problem.dim = (int32_t)dim;
    c->problem.vars = c->vars;
    c->problem.nfuncs = (int32_t)k;
    c->problem.funcs = c->funcs;
    c->options.method = (ivp_method)method;
    c->options.tie = (ivp_tie)tie;
    if (c->have_width)
        for (Py_ssize_t d = 0; d < dim; d++) c->options.cell_width[d] = ((const int32_t *)c->cell_width.buf)[d];
    return 0;
}

static PyObject *solver_error(int rc) {
    PyErr_Format(PyExc_ValueError, "ivp solver: %s", ivp_strerror(rc));
    return NULL;
}

static PyObject *py_workspace_size(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *points, *counts, *weights, *lo, *hi, *coef, *cell_width, *grids;
    int method, tie;
    if (!PyArg_ParseTuple(args, "OOOOOOiOiO", &points, &counts, &weights, &lo, &hi, &coef, &method, &cell_width,
                          &tie, &grids))
        return NULL;
    call_t c;
    if (build_call(&c, points, counts, weights, lo, hi, coef, Py_None, method, cell_width, tie, grids)) {
        release_call(&c);
        return NULL;
    }
    int rc = ivp_validate(&c.problem);
    size_t n = rc == IVP_OK ? ivp_workspace_size(&c.problem, &c.options) : 0;
    release_call(&c);
    if (rc != IVP_OK) return solver_error(rc);
    if (n == 0) return solver_error(IVP_ERR_TOO_LARGE);
    return PyLong_FromSize_t(n);
}

static PyObject *py_solve(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *points, *counts, *weights, *lo, *hi, *coef, *seed, *cell_width, *grids, *workspace;
    int method, tie, reps;
    if (!PyArg_ParseTuple(args, "OOOOOOOiOiOOi", &points, &counts, &weights, &lo, &hi, &coef, &seed, &method,
                          &cell_width, &tie, &grids, &workspace, &reps))
        return NULL;
    if (reps < 1) {
        PyErr_SetString(PyExc_ValueError, "reps must be at least 1");
        return NULL;
    }
    call_t c;
    if (build_call(&c, points, counts, weights, lo, hi, coef, seed, method, cell_width, tie, grids)) {
        release_call(&c);
        return NULL;
    }
    Py_buffer ws;
    if (PyObject_GetBuffer(workspace, &ws, PyBUF_WRITABLE | PyBUF_C_CONTIGUOUS) != 0) {
        release_call(&c);
        return NULL;
    }
    PyObject *times = PyTuple_New(reps);
    if (!times) {
        PyBuffer_Release(&ws);
        release_call(&c);
        return NULL;
    }
    long long *ns = PyMem_Malloc(sizeof(long long) * (size_t)reps);
    if (!ns) {
        Py_DECREF(times);
        PyBuffer_Release(&ws);
        release_call(&c);
        return PyErr_NoMemory();
    }
    ivp_result r;
    int rc = IVP_OK;
    const int32_t *seed_pt = c.have_seed ? (const int32_t *)c.seed.buf : NULL;
    Py_BEGIN_ALLOW_THREADS
    for (int i = 0; i < reps && rc == IVP_OK; i++) {
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        rc = ivp_solve(&c.problem, seed_pt, &c.options, ws.buf, (size_t)ws.len, &r);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        ns[i] = (long long)(t1.tv_sec - t0.tv_sec) * 1000000000LL + (t1.tv_nsec - t0.tv_nsec);
    }
    Py_END_ALLOW_THREADS
    PyBuffer_Release(&ws);
    int32_t dim = c.problem.dim;
    release_call(&c);
    if (rc != IVP_OK) {
        PyMem_Free(ns);
        Py_DECREF(times);
        return solver_error(rc);
    }
    for (int i = 0; i < reps; i++) PyTuple_SET_ITEM(times, i, PyLong_FromLongLong(ns[i]));
    PyMem_Free(ns);
    PyObject *index = PyTuple_New(dim);
    if (!index) {
        Py_DECREF(times);
        return NULL;
    }
    for (int32_t d = 0; d < dim; d++) PyTuple_SET_ITEM(index, d, PyLong_FromLong(r.index[d]));
    return Py_BuildValue("(iNdiLLLLN)", r.found, index, r.value, r.method, (long long)r.nodes, (long long)r.leaves,
                         (long long)r.cells, (long long)r.cells_searched, times);
}

static PyObject *py_function_range(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *lo, *hi, *coef;
    int dim;
    if (!PyArg_ParseTuple(args, "OOOi", &lo, &hi, &coef, &dim)) return NULL;
    if (dim < 1 || dim > IVP_MAX_DIM) {
        PyErr_Format(PyExc_ValueError, "the domain must have 1 to %d variables, got %d", IVP_MAX_DIM, dim);
        return NULL;
    }
    Py_buffer vlo, vhi, vcoef;
    memset(&vlo, 0, sizeof vlo);
    memset(&vhi, 0, sizeof vhi);
    memset(&vcoef, 0, sizeof vcoef);
    PyObject *out = NULL;
    if (get_buffer(lo, &vlo, 4, 'i', "lo") || get_buffer(hi, &vhi, 4, 'i', "hi") ||
        get_buffer(coef, &vcoef, 8, 'd', "coef"))
        goto done;
    Py_ssize_t pieces = vlo.len / 4 / dim;
    if (vlo.len / 4 != pieces * dim || vhi.len != vlo.len || vcoef.len / 8 != pieces * (dim + 1) || pieces > INT32_MAX) {
        PyErr_SetString(PyExc_ValueError, "lo/hi/coef sizes do not describe one function");
        goto done;
    }
    ivp_function fn = {(int32_t)pieces, 1, 1.0, vlo.buf, vhi.buf, vcoef.buf, NULL};
    double mn, mx;
    int rc = ivp_function_range(&fn, dim, &mn, &mx);
    if (rc != IVP_OK) {
        solver_error(rc);
        goto done;
    }
    out = Py_BuildValue("(dd)", mn, mx);
done:
    if (vlo.obj) PyBuffer_Release(&vlo);
    if (vhi.obj) PyBuffer_Release(&vhi);
    if (vcoef.obj) PyBuffer_Release(&vcoef);
    return out;
}

static PyMethodDef methods[] = {
    {"function_range", py_function_range, METH_VARARGS, "Least and greatest piece value of one function."},
    {"workspace_size", py_workspace_size, METH_VARARGS, "Bytes of workspace a solve of this problem needs."},
    {"solve", py_solve, METH_VARARGS, "Solve an IvP problem given as packed arrays (see the module doc)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_solver", "CPython glue around the C IvP solver (solver_c).", -1, methods,
    NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__solver(void) { return PyModule_Create(&module); }
