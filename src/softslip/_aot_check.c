/* The argument check of softslip's ahead-of-time kernels (softslip._aot).

   A numba.pycc function converts its arguments without checking them: an int array is read
   as floats, a list crashes the process. softslip._aot calls every AOT kernel through
   check(spec, arg0, arg1, ...), which says in C, in about 20 ns per argument, whether the
   arguments are exactly of the compiled types. spec (bytes) has one item per argument:

     'f'            a float64 scalar: a Python or numpy float, int or bool
     'i'            an integer scalar: a Python or numpy int or bool
     'b'            a boolean: a Python or numpy bool, or an int
     'n'            None
     'a' T N L W    an ndarray (exactly, not a subclass) of dtype T ('d' float64, 'q' int64,
                    'i' int32, 'b' int8, 'B' uint8, '?' bool), N dimensions (a digit), layout
                    L ('C' C-contiguous, 'F' Fortran-contiguous, 'A' any), native byte order,
                    aligned, and writeable where W is 'w' ('r': read-only allowed)
     '(' ... ')'    a tuple of exactly these items

   Built by softslip._aot_build beside the kernels' extension, with the same compiler. */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <numpy/arrayscalars.h>

static int dtype_num(char c) {
    switch (c) {
    case 'd': return NPY_FLOAT64;
    case 'q': return NPY_INT64;
    case 'i': return NPY_INT32;
    case 'b': return NPY_INT8;
    case 'B': return NPY_UINT8;
    case '?': return NPY_BOOL;
    default: return -1;
    }
}

static const char *check_one(PyObject *x, const char *s);

/* the items of a tuple spec; s points after '(' */
static const char *check_tuple(PyObject *x, const char *s) {
    if (!PyTuple_CheckExact(x)) return NULL;
    Py_ssize_t n = PyTuple_GET_SIZE(x), i = 0;
    while (*s && *s != ')') {
        if (i >= n) return NULL;
        s = check_one(PyTuple_GET_ITEM(x, i++), s);
        if (s == NULL) return NULL;
    }
    if (*s != ')' || i != n) return NULL;
    return s + 1;
}

/* the pointer after x's item in s, or NULL where x does not fit it */
static const char *check_one(PyObject *x, const char *s) {
    switch (*s) {
    case 'f':
        return (PyFloat_Check(x) || PyLong_Check(x) || PyArray_IsScalar(x, Floating) ||
                PyArray_IsScalar(x, Integer) || PyArray_IsScalar(x, Bool)) ? s + 1 : NULL;
    case 'i':
        return (PyLong_Check(x) || PyArray_IsScalar(x, Integer) || PyArray_IsScalar(x, Bool))
                   ? s + 1 : NULL;
    case 'b':
        return (PyLong_Check(x) || PyArray_IsScalar(x, Bool)) ? s + 1 : NULL;
    case 'n':
        return x == Py_None ? s + 1 : NULL;
    case '(':
        return check_tuple(x, s + 1);
    case 'a': {
        if (!s[1] || !s[2] || !s[3] || !s[4]) return NULL;
        if (!PyArray_CheckExact(x)) return NULL;
        PyArrayObject *a = (PyArrayObject *)x;
        if (PyArray_TYPE(a) != dtype_num(s[1])) return NULL;
        if (PyArray_NDIM(a) != s[2] - '0') return NULL;
        if (s[3] == 'C' && !PyArray_IS_C_CONTIGUOUS(a)) return NULL;
        if (s[3] == 'F' && !PyArray_IS_F_CONTIGUOUS(a)) return NULL;
        if (!PyArray_ISNOTSWAPPED(a) || !PyArray_ISALIGNED(a)) return NULL;
        if (s[4] == 'w' && !PyArray_ISWRITEABLE(a)) return NULL;
        return s + 5;
    }
    default:
        return NULL;
    }
}

/* check(spec: bytes, *args) -> bool */
static PyObject *check(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs < 1 || !PyBytes_CheckExact(args[0])) {
        PyErr_SetString(PyExc_TypeError, "check(spec: bytes, *args)");
        return NULL;
    }
    const char *s = PyBytes_AS_STRING(args[0]);
    for (Py_ssize_t i = 1; i < nargs; i++) {
        s = check_one(args[i], s);
        if (s == NULL) Py_RETURN_FALSE;
    }
    if (*s) Py_RETURN_FALSE; /* fewer arguments than items */
    Py_RETURN_TRUE;
}

static PyMethodDef methods[] = {
    {"check", (PyCFunction)(void (*)(void))check, METH_FASTCALL,
     "check(spec, *args): whether args are exactly of the types spec names"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_softslip_aot_check",
    "The argument check of softslip's ahead-of-time kernels.", -1, methods,
};

PyMODINIT_FUNC PyInit__softslip_aot_check(void) {
    import_array();
    return PyModule_Create(&module);
}
