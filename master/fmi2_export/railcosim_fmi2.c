/*
 * railcosim's FMI 2.0 co-simulation export layer: the shared library inside every
 * railcosim FMU (binaries/linux64/<modelIdentifier>.so), in place of pythonfmu 0.7.0's.
 *
 * It runs the FMU's Python slave (a subclass of pythonfmu's Fmi2Slave, railcosim's
 * ModelSlave) by calling the same methods pythonfmu's binary calls (setup_experiment,
 * enter_initialization_mode, exit_initialization_mode, do_step, terminate, get_real,
 * set_real, ..., _get_fmu_state, _set_fmu_state, _fmu_state_to_bytes,
 * _fmu_state_from_bytes, and the slave's log queue), through the small Python module
 * bridge.py, compiled into this library as RCS_BRIDGE by master/build.py.  Unlike
 * pythonfmu 0.7.0 it
 *
 *  - maps a Python exception to fmi2Error, logs its message through the host's logger
 *    (category "logStatusError") and keeps the instance for fmi2Terminate, fmi2Reset and
 *    fmi2FreeInstance; a do_step that returns False is fmi2Discard; it never returns
 *    fmi2Fatal and no exception escapes;
 *  - needs no libpython preloaded: the library has no dependency on libpython; in a host
 *    that already has Python (fmpy, libcosimpy) it uses the host's interpreter; in a host
 *    without Python it loads libpython (RAILCOSIM_LIBPYTHON, else the building
 *    interpreter's, else by its soname) with RTLD_GLOBAL, starts the interpreter without
 *    signal handlers and adds the building interpreter's site-packages;
 *  - never finalises the interpreter and registers nothing that runs at unload or at
 *    process exit, so free + instantiate again, unload + reload and process exit are safe;
 *  - takes the GIL with PyGILState_Ensure/Release in every call, from any thread;
 *  - makes one Python call per fmi2Get/Set call, the value references a tuple kept per
 *    instance (no object made when a master repeats its references); Reals the slave
 *    serves by its fast access (ModelSlave's inputs and outputs, fmus/common/
 *    fmi_access.py) are copied as one block of doubles, vectorised in Python, the others
 *    converted in C from and to the one list the slave's API takes.
 *
 * Python is reached only through the stable ABI (Py_LIMITED_API 3.10), by pointers looked
 * up at the first fmi2Instantiate, so one build serves host interpreters 3.10 and later.
 * Messages are passed to the logger as its format, with '%' doubled.
 */
#define Py_LIMITED_API 0x030A0000
#include <Python.h>

#include <dlfcn.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* RCS_BRIDGE, RCS_LIBPYTHON, RCS_LIBPYTHON_SONAME, RCS_SITE_DIRS, RCS_BUILD_PYTHON */
#include "railcosim_fmi2_generated.h"


/* ---- FMI 2.0 types (FMI 2.0 standard, fmi2TypesPlatform.h and fmi2FunctionTypes.h) ---- */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
#define fmi2True 1
#define fmi2False 0

typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum {
    fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated
} fmi2StatusKind;

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status,
                                   fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define FMI2_EXPORT __attribute__((visibility("default")))

/* ---- the Python C API, by pointer ---------------------------------------------------- */
#define RCS_PY_API(X) \
    X(Py_IsInitialized) X(Py_InitializeEx) X(PyEval_SaveThread) X(Py_GetVersion) \
    X(PyGILState_Ensure) X(PyGILState_Release) X(Py_IncRef) X(Py_DecRef) \
    X(Py_CompileString) X(PyModule_New) X(PyModule_GetDict) X(PyEval_EvalCode) \
    X(PyImport_ImportModule) X(PyDict_SetItemString) X(PyObject_GetAttrString) \
    X(PyObject_CallObject) X(PyTuple_New) X(PyTuple_SetItem) X(PyObject_IsTrue) \
    X(PyUnicode_FromString) X(PyUnicode_AsUTF8AndSize) X(PyBytes_FromStringAndSize) \
    X(PyBytes_AsStringAndSize) X(PyFloat_FromDouble) X(PyFloat_AsDouble) \
    X(PyLong_FromLong) X(PyLong_FromUnsignedLong) X(PyBool_FromLong) X(PyList_New) X(PyList_SetItem) X(PyList_Size) X(PyList_GetItem) \
    X(PyTuple_Size) X(PyTuple_GetItem) X(PyLong_AsLong) X(PyErr_Occurred) X(PyErr_Fetch) \
    X(PyErr_NormalizeException) X(PyErr_Clear) X(PyLong_AsVoidPtr) \
    X(PyUnicode_InternFromString) X(PyObject_GetAttr)

#define RCS_DECLARE(name) static __typeof__(&name) py_##name;
RCS_PY_API(RCS_DECLARE)
static PyObject *py_None;

/* the bridge's functions */
#define RCS_BRIDGE_API(X) \
    X(embedded_setup) X(load_class) X(new_slave) X(drain) X(describe)
#define RCS_BRIDGE_DECLARE(name) static PyObject *br_##name;
RCS_BRIDGE_API(RCS_BRIDGE_DECLARE)

static pthread_mutex_t g_start_lock = PTHREAD_MUTEX_INITIALIZER;
static int g_ready;            /* Python reachable and the bridge loaded */
static char g_why[1024];       /* why not, once tried */

/* ---- instances and states ------------------------------------------------------------ */
#define RCS_INSTANCE_MAGIC 0x52435346u   /* "RCSF" */
#define RCS_STATE_MAGIC 0x52435353u      /* "RCSS" */

typedef struct {
    int slot;                   /* the kind of call (VR_GET_REAL, ...); unused: no tuple */
    unsigned long used;         /* when last used (the least recent one is replaced) */
    unsigned long uses;         /* calls with these references since they were cached */
    fmi2ValueReference *vr;     /* a copy of the host's array */
    size_t n;
    PyObject *tuple;            /* the same as a tuple of ints */
    int asked;                  /* the slave was asked for a fast access of these (Reals) */
    PyObject *fast;             /* its answer (call, address, n), or NULL: none */
    PyObject *call;             /* borrowed from fast: the Python call of no argument */
    double *buffer;             /* the n doubles that call reads (set) or fills (get) */
} VrCache;

/* value reference sets remembered per instance: a master gets its connected outputs on
 * every trial and, between them, the recorded signals and stop conditions */
#define RCS_VR_CACHE 16

typedef struct {
    unsigned magic;
    char *name;
    fmi2CallbackFunctions callbacks;
    int logging_on;
    char **categories;          /* fmi2SetDebugLogging's categories; none: all */
    size_t n_categories;
    PyObject *cls, *slave, *queue;
    PyObject *strings;          /* the str behind the last fmi2GetString's pointers */
    VrCache vr_cache[RCS_VR_CACHE];   /* recent value references of the gets and sets */
    unsigned long calls;        /* the vr_cache's clock */
    double last_successful_time;
} Instance;

typedef struct {
    unsigned magic;
    PyObject *state;            /* what _get_fmu_state returned */
    PyObject *bytes;            /* its serialisation, once asked for */
} State;

static Instance *instance_of(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    return inst != NULL && inst->magic == RCS_INSTANCE_MAGIC ? inst : NULL;
}

static State *state_of(fmi2FMUstate s)
{
    State *st = (State *)s;
    return st != NULL && st->magic == RCS_STATE_MAGIC ? st : NULL;
}

/* ---- logging ------------------------------------------------------------------------- */
static const char *default_category(fmi2Status status)
{
    switch (status) {
    case fmi2Warning: return "logStatusWarning";
    case fmi2Discard: return "logStatusDiscard";
    case fmi2Error: return "logStatusError";
    case fmi2Fatal: return "logStatusFatal";
    default: return "logAll";
    }
}

/* Messages of status warning or worse always reach the logger (they give the reason of a
 * refusal); others only with logging on and, if categories were set, in one of them. */
static void emit(const Instance *inst, fmi2Status status, const char *category,
                 const char *message)
{
    if (inst->callbacks.logger == NULL)
        return;
    if (category == NULL || category[0] == '\0')
        category = default_category(status);
    if (status == fmi2OK || status == fmi2Pending) {
        if (!inst->logging_on)
            return;
        if (inst->n_categories > 0) {
            size_t i;
            for (i = 0; i < inst->n_categories; i++)
                if (strcmp(inst->categories[i], category) == 0)
                    break;
            if (i == inst->n_categories)
                return;
        }
    }
    inst->callbacks.logger(inst->callbacks.componentEnvironment, inst->name, status,
                           category, message);
}

/* a message of this layer's own ('%' doubled for the logger's format) */
static void emitf(const Instance *inst, fmi2Status status, const char *fmt, const char *a,
                  const char *b)
{
    char text[2048], escaped[4096];
    size_t j = 0;
    snprintf(text, sizeof text, fmt, a ? a : "", b ? b : "");
    for (size_t i = 0; text[i] != '\0' && j + 2 < sizeof escaped; i++) {
        if (text[i] == '%')
            escaped[j++] = '%';
        escaped[j++] = text[i];
    }
    escaped[j] = '\0';
    emit(inst, status, NULL, escaped);
}

static fmi2Status refuse(const Instance *inst, const char *function, const char *why)
{
    emitf(inst, fmi2Error, "%s: %s", function, why);
    return fmi2Error;
}

/* ---- calling Python (GIL held) --------------------------------------------------------- */
/* call ``callable`` with n arguments, each a new reference that is consumed (NULL: an
 * argument could not be made; the error is set and the call not made) */
static PyObject *invoke(PyObject *callable, int n, ...)
{
    va_list ap;
    PyObject *args = py_PyTuple_New(n), *result = NULL;
    int ok = args != NULL;
    va_start(ap, n);
    for (int i = 0; i < n; i++) {
        PyObject *arg = va_arg(ap, PyObject *);
        if (arg == NULL || !ok) {
            ok = 0;
            if (arg != NULL)
                py_Py_DecRef(arg);
            continue;
        }
        py_PyTuple_SetItem(args, i, arg);   /* steals arg */
    }
    va_end(ap);
    if (ok)
        result = py_PyObject_CallObject(callable, args);
    if (args != NULL)
        py_Py_DecRef(args);
    return result;
}

/* obj.<name>, ``name`` a string constant of this file: its interned str is made once and
 * kept (by the constant's address), so that the calls of every trial make no str */
static PyObject *method(PyObject *obj, const char *name)
{
    static struct { const char *name; PyObject *str; } names[32];
    static size_t n_names;                 /* guarded by the GIL */
    for (size_t i = 0; i < n_names; i++)
        if (names[i].name == name)
            return py_PyObject_GetAttr(obj, names[i].str);
    if (n_names == sizeof names / sizeof *names)
        return py_PyObject_GetAttrString(obj, name);
    PyObject *str = py_PyUnicode_InternFromString(name);
    if (str == NULL)
        return NULL;
    names[n_names].name = name;
    names[n_names++].str = str;            /* kept: the interpreter is never finalised */
    return py_PyObject_GetAttr(obj, str);
}

static PyObject *ref(PyObject *obj)
{
    if (obj != NULL)
        py_Py_IncRef(obj);
    return obj;
}

static void unref(PyObject **obj)
{
    if (*obj != NULL) {
        py_Py_DecRef(*obj);
        *obj = NULL;
    }
}

/* pass the slave's queued messages to the host's logger */
static void flush_log(Instance *inst)
{
    if (inst->queue == NULL)
        return;
    Py_ssize_t queued = py_PyList_Size(inst->queue);
    if (queued == 0)
        return;
    if (queued < 0)
        py_PyErr_Clear();
    PyObject *msgs = invoke(br_drain, 1, ref(inst->queue));
    if (msgs == NULL) {
        py_PyErr_Clear();
        emit(inst, fmi2Warning, NULL, "the FMU's log messages could not be read");
        return;
    }
    Py_ssize_t n = py_PyList_Size(msgs);
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *m = py_PyList_GetItem(msgs, i);
        if (m == NULL || py_PyTuple_Size(m) != 3)
            continue;
        long status = py_PyLong_AsLong(py_PyTuple_GetItem(m, 0));
        const char *category = py_PyUnicode_AsUTF8AndSize(py_PyTuple_GetItem(m, 1), NULL);
        const char *text = py_PyUnicode_AsUTF8AndSize(py_PyTuple_GetItem(m, 2), NULL);
        if (py_PyErr_Occurred() || text == NULL) {
            py_PyErr_Clear();
            continue;
        }
        if (status < fmi2OK || status > fmi2Pending)
            status = fmi2Error;
        emit(inst, (fmi2Status)status, category, text);
    }
    py_Py_DecRef(msgs);
}

/* the Python exception in flight becomes fmi2Error with its message logged */
static fmi2Status fail(Instance *inst, const char *function)
{
    PyObject *type = NULL, *value = NULL, *tb = NULL;
    py_PyErr_Fetch(&type, &value, &tb);
    py_PyErr_NormalizeException(&type, &value, &tb);
    flush_log(inst);
    PyObject *text = NULL;
    if (value != NULL || type != NULL)
        text = invoke(br_describe, 3, py_PyUnicode_FromString(function),
                      ref(value != NULL ? value : type), ref(tb != NULL ? tb : py_None));
    const char *msg = text != NULL ? py_PyUnicode_AsUTF8AndSize(text, NULL) : NULL;
    if (msg != NULL)
        emit(inst, fmi2Error, "logStatusError", msg);
    else {
        py_PyErr_Clear();
        emitf(inst, fmi2Error, "%s failed: a Python exception%s", function,
              " (its message could not be formatted)");
    }
    unref(&text);
    unref(&type);
    unref(&value);
    unref(&tb);
    return fmi2Error;
}

/* ---- starting Python ------------------------------------------------------------------ */
static void *open_libpython(void)
{
    const char *candidates[] = {getenv("RAILCOSIM_LIBPYTHON"), RCS_LIBPYTHON,
                                RCS_LIBPYTHON_SONAME};
    char tried[768] = "";
    for (size_t i = 0; i < sizeof candidates / sizeof *candidates; i++) {
        const char *path = candidates[i];
        if (path == NULL || path[0] == '\0')
            continue;
        void *h = dlopen(path, RTLD_NOW | RTLD_GLOBAL);
        if (h != NULL)
            return h;
        size_t len = strlen(tried);
        snprintf(tried + len, sizeof tried - len, "%s%s", len ? ", " : "", path);
    }
    snprintf(g_why, sizeof g_why,
             "this FMU runs Python %s (or later) in the host process: the host has no "
             "Python loaded and no libpython could be opened (tried %s); set "
             "RAILCOSIM_LIBPYTHON to the path of a libpython", RCS_BUILD_PYTHON,
             tried[0] ? tried : "nothing");
    return NULL;
}

static int load_bridge(int started_here)
{
    PyObject *code = py_Py_CompileString(RCS_BRIDGE, "railcosim_fmi2_bridge", Py_file_input);
    PyObject *module = code ? py_PyModule_New("railcosim_fmi2_bridge") : NULL;
    PyObject *builtins = module ? py_PyImport_ImportModule("builtins") : NULL;
    PyObject *dict = module ? py_PyModule_GetDict(module) : NULL;   /* borrowed */
    PyObject *done = NULL;
    int ok = 0;
    if (builtins != NULL && dict != NULL
        && py_PyDict_SetItemString(dict, "__builtins__", builtins) == 0)
        done = py_PyEval_EvalCode(code, dict, dict);
    if (done != NULL) {
        ok = 1;
#define RCS_BRIDGE_RESOLVE(name) \
        if (ok && (br_##name = py_PyObject_GetAttrString(module, #name)) == NULL) ok = 0;
        RCS_BRIDGE_API(RCS_BRIDGE_RESOLVE)
    }
    if (ok && started_here) {
        PyObject *r = invoke(br_embedded_setup, 2, py_PyUnicode_FromString(RCS_SITE_DIRS),
                             py_PyUnicode_FromString(RCS_BUILD_PYTHON));
        ok = r != NULL;
        unref(&r);
    }
    if (!ok)
        snprintf(g_why, sizeof g_why, "the FMU's Python bridge could not be loaded");
    py_PyErr_Clear();
    unref(&done);
    unref(&builtins);
    unref(&module);   /* the bridge's functions keep its globals */
    unref(&code);
    return ok;
}

static void start_python(void)
{
    void *h = RTLD_DEFAULT;
    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized") == NULL && (h = open_libpython()) == NULL)
        return;
#define RCS_RESOLVE(name) \
    if ((py_##name = (__typeof__(py_##name))dlsym(h, #name)) == NULL) { \
        snprintf(g_why, sizeof g_why, "the host's Python lacks %s", #name); return; }
    RCS_PY_API(RCS_RESOLVE)
    if ((py_None = (PyObject *)dlsym(h, "_Py_NoneStruct")) == NULL) {
        snprintf(g_why, sizeof g_why, "the host's Python lacks _Py_NoneStruct");
        return;
    }
    int major = 0, minor = 0;
    if (sscanf(py_Py_GetVersion(), "%d.%d", &major, &minor) != 2
        || major * 100 + minor < 310) {
        snprintf(g_why, sizeof g_why, "this FMU needs Python 3.10 or later in the host; "
                 "the host runs %.20s", py_Py_GetVersion());
        return;
    }
    int started_here = !py_Py_IsInitialized();
    if (started_here)
        py_Py_InitializeEx(0);   /* no signal handlers: the host keeps its own */
    PyGILState_STATE gil = py_PyGILState_Ensure();
    g_ready = load_bridge(started_here);
    py_PyGILState_Release(gil);
    if (started_here)
        py_PyEval_SaveThread();  /* let any thread take the GIL; never finalised */
}

static int ensure_python(void)
{
    pthread_mutex_lock(&g_start_lock);
    if (!g_ready && g_why[0] == '\0')
        start_python();
    int ready = g_ready;
    pthread_mutex_unlock(&g_start_lock);
    return ready;
}

/* the host's Python may have been finalised before it frees its instances */
#define RCS_PYTHON_ALIVE() (g_ready && py_Py_IsInitialized())

/* ---- resources ------------------------------------------------------------------------- */
static int hexval(char ch)
{
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    return -1;
}

/* the folder of fmuResourceLocation (a file URI, or a path); without one, the resources
 * folder beside this library's binaries/<platform>/ */
static char *resource_folder(const char *location)
{
    char *out;
    if (location == NULL || location[0] == '\0') {
        Dl_info info;
        if (!dladdr((void *)&resource_folder, &info) || info.dli_fname == NULL)
            return NULL;
        out = malloc(strlen(info.dli_fname) + 16);
        if (out == NULL)
            return NULL;
        strcpy(out, info.dli_fname);
        for (int up = 0; up < 3; up++) {
            char *slash = strrchr(out, '/');
            if (slash == NULL)
                break;
            *slash = '\0';
        }
        strcat(out, "/resources");
        return out;
    }
    const char *p = location;
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (strncmp(p, "localhost/", 10) == 0)
            p += 9;
    } else if (strncmp(p, "file:", 5) == 0) {
        p += 5;
    }
    out = malloc(strlen(p) + 1);
    if (out == NULL)
        return NULL;
    size_t j = 0;
    for (size_t i = 0; p[i] != '\0'; i++) {
        int hi, lo;
        if (p[i] == '%' && (hi = hexval(p[i + 1])) >= 0 && (lo = hexval(p[i + 2])) >= 0) {
            out[j++] = (char)(hi * 16 + lo);
            i += 2;
        } else {
            out[j++] = p[i];
        }
    }
    while (j > 1 && out[j - 1] == '/')
        j--;
    out[j] = '\0';
    return out;
}

/* ---- the FMI 2.0 functions ------------------------------------------------------------- */
#define RCS_BEGIN(function) \
    Instance *inst = instance_of(c); \
    if (inst == NULL) return fmi2Error; \
    if (!RCS_PYTHON_ALIVE()) return refuse(inst, function, "the host's Python is gone"); \
    PyGILState_STATE gil_ = py_PyGILState_Ensure(); \
    fmi2Status status = fmi2OK;
#define RCS_END() \
    py_PyGILState_Release(gil_); \
    return status;

FMI2_EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }

FMI2_EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

static void release_instance(Instance *inst)
{
    if (RCS_PYTHON_ALIVE()) {
        PyGILState_STATE gil = py_PyGILState_Ensure();
        unref(&inst->strings);
        for (size_t i = 0; i < RCS_VR_CACHE; i++) {
            unref(&inst->vr_cache[i].tuple);
            unref(&inst->vr_cache[i].fast);
        }
        unref(&inst->queue);
        unref(&inst->slave);
        unref(&inst->cls);
        py_PyGILState_Release(gil);
    }
    for (size_t i = 0; i < RCS_VR_CACHE; i++)
        free(inst->vr_cache[i].vr);
    for (size_t i = 0; i < inst->n_categories; i++)
        free(inst->categories[i]);
    free(inst->categories);
    free(inst->name);
    inst->magic = 0;
    free(inst);
}

/* a new slave object of inst->cls, in inst->slave and inst->queue (GIL held) */
static int new_slave(Instance *inst, const char *resources, int visible)
{
    PyObject *slave = invoke(br_new_slave, 4, ref(inst->cls),
                             py_PyUnicode_FromString(inst->name),
                             py_PyUnicode_FromString(resources),
                             py_PyLong_FromLong(visible));
    if (slave == NULL)
        return 0;
    PyObject *queue = method(slave, "log_queue");
    if (queue == NULL) {
        py_Py_DecRef(slave);
        return 0;
    }
    unref(&inst->slave);
    unref(&inst->queue);
    for (size_t i = 0; i < RCS_VR_CACHE; i++) {   /* they belong to the old slave */
        unref(&inst->vr_cache[i].fast);
        inst->vr_cache[i].asked = 0;
    }
    inst->slave = slave;
    inst->queue = queue;
    inst->last_successful_time = 0.0;
    return 1;
}

FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                          fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                          const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)fmuGUID;   /* the modelDescription's GUID is not compiled in */
    Instance *inst = calloc(1, sizeof *inst);
    if (inst == NULL)
        return NULL;
    inst->magic = RCS_INSTANCE_MAGIC;
    inst->name = strdup(instanceName != NULL ? instanceName : "");
    if (functions != NULL)
        inst->callbacks = *functions;
    inst->logging_on = loggingOn == fmi2True;
    if (inst->name == NULL) {
        free(inst);
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        refuse(inst, "fmi2Instantiate", "this FMU is for co-simulation only "
               "(fmuType must be fmi2CoSimulation)");
        release_instance(inst);
        return NULL;
    }
    char *resources = resource_folder(fmuResourceLocation);
    if (resources == NULL) {
        refuse(inst, "fmi2Instantiate", "no resources folder (fmuResourceLocation)");
        release_instance(inst);
        return NULL;
    }
    if (!ensure_python()) {
        refuse(inst, "fmi2Instantiate", g_why);
        free(resources);
        release_instance(inst);
        return NULL;
    }
    PyGILState_STATE gil = py_PyGILState_Ensure();
    inst->cls = invoke(br_load_class, 1, py_PyUnicode_FromString(resources));
    int ok = inst->cls != NULL && new_slave(inst, resources, visible == fmi2True);
    if (ok)
        flush_log(inst);
    else
        fail(inst, "fmi2Instantiate");
    py_PyGILState_Release(gil);
    free(resources);
    if (!ok) {
        release_instance(inst);
        return NULL;
    }
    return inst;
}

FMI2_EXPORT void fmi2FreeInstance(fmi2Component c)
{
    Instance *inst = instance_of(c);
    if (inst != NULL)
        release_instance(inst);
}

FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                           size_t nCategories, const fmi2String categories[])
{
    Instance *inst = instance_of(c);
    if (inst == NULL)
        return fmi2Error;
    if (nCategories > 0 && categories == NULL)
        return refuse(inst, "fmi2SetDebugLogging", "nCategories > 0 but categories is NULL");
    for (size_t i = 0; i < inst->n_categories; i++)
        free(inst->categories[i]);
    free(inst->categories);
    inst->categories = NULL;
    inst->n_categories = 0;
    inst->logging_on = loggingOn == fmi2True;
    if (nCategories > 0) {
        inst->categories = calloc(nCategories, sizeof *inst->categories);
        if (inst->categories == NULL)
            return refuse(inst, "fmi2SetDebugLogging", "out of memory");
        for (size_t i = 0; i < nCategories; i++)
            if (categories[i] != NULL
                && (inst->categories[inst->n_categories] = strdup(categories[i])) != NULL)
                inst->n_categories++;
    }
    return fmi2OK;
}

/* slave.<name>(*args) with n consumed arguments; its result dropped */
static fmi2Status call_slave(Instance *inst, const char *function, const char *name, int n,
                             PyObject *a, PyObject *b, PyObject *d)
{
    PyObject *m = method(inst->slave, name);
    PyObject *r = NULL;
    if (m == NULL) {
        unref(&a);
        unref(&b);
        unref(&d);
    } else if (n == 0) {
        r = invoke(m, 0);
    } else if (n == 3) {
        r = invoke(m, 3, a, b, d);
    }
    unref(&m);
    if (r == NULL)
        return fail(inst, function);
    py_Py_DecRef(r);
    flush_log(inst);
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                           fmi2Real tolerance, fmi2Real startTime,
                                           fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    RCS_BEGIN("fmi2SetupExperiment")
    status = call_slave(inst, "fmi2SetupExperiment", "setup_experiment", 3,
                        py_PyFloat_FromDouble(startTime),
                        stopTimeDefined ? py_PyFloat_FromDouble(stopTime) : ref(py_None),
                        toleranceDefined ? py_PyFloat_FromDouble(tolerance) : ref(py_None));
    if (status == fmi2OK)
        inst->last_successful_time = startTime;
    RCS_END()
}

FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    RCS_BEGIN("fmi2EnterInitializationMode")
    status = call_slave(inst, "fmi2EnterInitializationMode", "enter_initialization_mode", 0,
                        NULL, NULL, NULL);
    RCS_END()
}

FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    RCS_BEGIN("fmi2ExitInitializationMode")
    status = call_slave(inst, "fmi2ExitInitializationMode", "exit_initialization_mode", 0,
                        NULL, NULL, NULL);
    RCS_END()
}

FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c)
{
    RCS_BEGIN("fmi2Terminate")
    status = call_slave(inst, "fmi2Terminate", "terminate", 0, NULL, NULL, NULL);
    RCS_END()
}

FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c)
{
    RCS_BEGIN("fmi2Reset")
    PyObject *resources = method(inst->slave, "resources");
    const char *folder = resources ? py_PyUnicode_AsUTF8AndSize(resources, NULL) : NULL;
    PyObject *visible = folder ? method(inst->slave, "visible") : NULL;
    int vis = visible ? py_PyObject_IsTrue(visible) : -1;
    if (vis < 0 || !new_slave(inst, folder, vis))
        status = fail(inst, "fmi2Reset");
    else
        flush_log(inst);
    unref(&visible);
    unref(&resources);
    RCS_END()
}

/* ---- values -------------------------------------------------------------------------- */
/* One Python call per fmi2Get/Set call, with the value references as a tuple kept per
 * instance and kind of call (a master asks for the same references every step: no object
 * is made then).
 *
 * Reals take a fast path where the slave offers one: the second time it sees a set of
 * references while they are still cached (a host that cycles through more sets than the
 * cache holds stays on the general path, cheaper than making a fast access on every
 * call), this layer asks slave._rcs_real_access(setting, vrs) (fmus/common/
 * fmi_access.py) for (call, address, n): a Python call of no argument and the address of
 * the n doubles it fills (a get) or reads (a set), in memory the answer keeps alive.  A
 * get is then call() and a copy of the doubles; a set of finite values a copy and call().
 * No Python list, float or getter per variable.  A None answer (a reference the fast path
 * does not serve, or a slave without the method) keeps these references on the general
 * path: slave.get_real(vrs) / slave.set_real(vrs, values) as pythonfmu's binary makes them,
 * the values converted in C from and to the one list that API takes.  So does a set with
 * a value that is not finite: the slave refuses it there, with its own messages. */
enum { VR_GET_REAL, VR_GET_INTEGER, VR_GET_BOOLEAN, VR_GET_STRING,
       VR_SET_REAL, VR_SET_INTEGER, VR_SET_BOOLEAN, VR_SET_STRING };

/* the cache entry of these references for this kind of call, its tuple made (GIL held;
 * NULL: out of memory, a Python error set) */
static VrCache *vr_entry(Instance *inst, int slot, const fmi2ValueReference vr[], size_t nvr)
{
    VrCache *oldest = &inst->vr_cache[0];   /* an unused entry, else the least recent */
    inst->calls++;
    for (size_t i = 0; i < RCS_VR_CACHE; i++) {
        VrCache *k = &inst->vr_cache[i];
        if (k->tuple != NULL && k->slot == slot && k->n == nvr
            && memcmp(k->vr, vr, nvr * sizeof *vr) == 0) {
            k->used = inst->calls;
            k->uses++;
            return k;
        }
        if ((k->tuple ? k->used : 0) < (oldest->tuple ? oldest->used : 0))
            oldest = k;
    }
    PyObject *t = py_PyTuple_New((Py_ssize_t)nvr);
    for (size_t i = 0; t != NULL && i < nvr; i++) {
        PyObject *item = py_PyLong_FromUnsignedLong(vr[i]);
        if (item == NULL)
            unref(&t);
        else
            py_PyTuple_SetItem(t, (Py_ssize_t)i, item);   /* steals item */
    }
    fmi2ValueReference *copy = t != NULL ? malloc(nvr * sizeof *vr) : NULL;
    if (copy == NULL) {
        unref(&t);
        return NULL;
    }
    memcpy(copy, vr, nvr * sizeof *vr);
    VrCache *k = oldest;
    free(k->vr);
    unref(&k->tuple);
    unref(&k->fast);
    k->slot = slot;
    k->vr = copy;
    k->n = nvr;
    k->tuple = t;
    k->asked = 0;
    k->used = inst->calls;
    k->uses = 1;
    return k;
}

/* the slave's fast access of a Real get or set of k's references into k (GIL held);
 * 0 with a Python error set if asking failed */
static int ask_fast(Instance *inst, VrCache *k, int setting)
{
    k->asked = 1;
    PyObject *m = method(inst->slave, "_rcs_real_access");
    if (m == NULL) {                      /* not a railcosim slave: the general path */
        py_PyErr_Clear();
        return 1;
    }
    PyObject *r = invoke(m, 2, py_PyBool_FromLong(setting), ref(k->tuple));
    py_Py_DecRef(m);
    if (r == NULL)
        return 0;
    if (r == py_None) {
        py_Py_DecRef(r);
        return 1;
    }
    PyObject *call = py_PyTuple_Size(r) == 3 ? py_PyTuple_GetItem(r, 0) : NULL;
    void *address = call ? py_PyLong_AsVoidPtr(py_PyTuple_GetItem(r, 1)) : NULL;
    long n = address ? py_PyLong_AsLong(py_PyTuple_GetItem(r, 2)) : -1;
    if (n != (long)k->n || py_PyErr_Occurred()) {
        py_PyErr_Clear();
        py_Py_DecRef(r);
        emit(inst, fmi2Warning, NULL, "the slave's _rcs_real_access answered neither None "
             "nor (call, address, n) for these value references: they take the general "
             "path");
        return 1;
    }
    k->fast = r;
    k->call = call;
    k->buffer = (double *)address;
    return 1;
}

typedef enum { KIND_REAL, KIND_INTEGER, KIND_BOOLEAN, KIND_STRING } Kind;
static const char *const GETTERS[] = {"get_real", "get_integer", "get_boolean", "get_string"};
static const char *const SETTERS[] = {"set_real", "set_integer", "set_boolean", "set_string"};

/* fmi2GetReal / fmi2SetReal by the fast access of k (GIL held) */
static fmi2Status fast_real(Instance *inst, const char *function, VrCache *k, int setting,
                            fmi2Real values[])
{
    if (setting)
        memcpy(k->buffer, values, k->n * sizeof *values);
    PyObject *r = py_PyObject_CallObject(k->call, NULL);
    if (r == NULL)
        return fail(inst, function);
    py_Py_DecRef(r);
    if (!setting)
        memcpy(values, k->buffer, k->n * sizeof *values);
    flush_log(inst);
    return fmi2OK;
}

/* inst->slave.get_<kind>(vrs) into values[] (GIL held) */
static fmi2Status get_values(Instance *inst, const char *function, Kind kind,
                             const fmi2ValueReference vr[], size_t nvr, void *values)
{
    VrCache *k = vr_entry(inst, VR_GET_REAL + (int)kind, vr, nvr);
    if (k == NULL)
        return fail(inst, function);
    if (kind == KIND_REAL && !k->asked && k->uses > 1 && !ask_fast(inst, k, 0))
        return fail(inst, function);
    if (k->fast != NULL)
        return fast_real(inst, function, k, 0, values);
    PyObject *m = method(inst->slave, GETTERS[kind]);
    PyObject *list = m ? invoke(m, 1, ref(k->tuple)) : NULL;
    unref(&m);
    if (list == NULL)
        return fail(inst, function);
    Py_ssize_t n = py_PyList_Size(list);
    if (n != (Py_ssize_t)nvr) {
        py_PyErr_Clear();
        py_Py_DecRef(list);
        char why[160];
        snprintf(why, sizeof why, "the slave's %s returned %s for %zu value references",
                 GETTERS[kind], n < 0 ? "no list" : "a list of another length", nvr);
        return refuse(inst, function, why);
    }
    int ok = 1;
    for (size_t i = 0; ok && i < nvr; i++) {
        PyObject *item = py_PyList_GetItem(list, (Py_ssize_t)i);   /* borrowed */
        if (kind == KIND_REAL) {
            ((fmi2Real *)values)[i] = py_PyFloat_AsDouble(item);
        } else if (kind == KIND_INTEGER) {
            long v = py_PyLong_AsLong(item);
            if (v < INT_MIN || v > INT_MAX) {
                py_PyErr_Clear();
                py_Py_DecRef(list);
                return refuse(inst, function, "an Integer beyond the 32-bit range");
            }
            ((fmi2Integer *)values)[i] = (fmi2Integer)v;
        } else if (kind == KIND_BOOLEAN) {
            int v = py_PyObject_IsTrue(item);
            ((fmi2Boolean *)values)[i] = v > 0 ? fmi2True : fmi2False;
            ok = v >= 0;
        } else {
            const char *text = py_PyUnicode_AsUTF8AndSize(item, NULL);
            ((fmi2String *)values)[i] = text;
            ok = text != NULL;
        }
        if (kind != KIND_BOOLEAN && kind != KIND_STRING && py_PyErr_Occurred())
            ok = 0;
    }
    if (!ok) {
        py_Py_DecRef(list);
        return fail(inst, function);
    }
    if (kind == KIND_STRING) {
        unref(&inst->strings);   /* the previous call's strings are invalid from now */
        inst->strings = list;    /* the UTF-8 behind this call's pointers */
    } else {
        py_Py_DecRef(list);
    }
    flush_log(inst);
    return fmi2OK;
}

/* inst->slave.set_<kind>(vrs, values) (GIL held) */
static fmi2Status set_values(Instance *inst, const char *function, Kind kind,
                             const fmi2ValueReference vr[], size_t nvr, const void *values)
{
    VrCache *k = vr_entry(inst, VR_SET_REAL + (int)kind, vr, nvr);
    if (k == NULL)
        return fail(inst, function);
    if (kind == KIND_REAL) {
        if (!k->asked && k->uses > 1 && !ask_fast(inst, k, 1))
            return fail(inst, function);
        int finite = 1;
        for (size_t i = 0; finite && i < nvr; i++)
            finite = isfinite(((const fmi2Real *)values)[i]);
        if (k->fast != NULL && finite)
            return fast_real(inst, function, k, 1, (fmi2Real *)values);
    }
    PyObject *list = py_PyList_New((Py_ssize_t)nvr);
    for (size_t i = 0; list != NULL && i < nvr; i++) {
        PyObject *item;
        if (kind == KIND_REAL)
            item = py_PyFloat_FromDouble(((const fmi2Real *)values)[i]);
        else if (kind == KIND_INTEGER)
            item = py_PyLong_FromLong(((const fmi2Integer *)values)[i]);
        else if (kind == KIND_BOOLEAN)
            item = py_PyBool_FromLong(((const fmi2Boolean *)values)[i] != fmi2False);
        else {
            fmi2String s = ((const fmi2String *)values)[i];
            item = py_PyUnicode_FromString(s != NULL ? s : "");
        }
        if (item == NULL)
            unref(&list);
        else
            py_PyList_SetItem(list, (Py_ssize_t)i, item);   /* steals item */
    }
    PyObject *m = list != NULL ? method(inst->slave, SETTERS[kind]) : NULL;
    PyObject *r = m ? invoke(m, 2, ref(k->tuple), ref(list)) : NULL;
    unref(&m);
    unref(&list);
    if (r == NULL)
        return fail(inst, function);
    py_Py_DecRef(r);
    flush_log(inst);
    return fmi2OK;
}

static fmi2Status exchange(fmi2Component c, const char *function, Kind kind, int set,
                           const fmi2ValueReference vr[], size_t nvr, const void *values)
{
    Instance *inst = instance_of(c);
    if (inst == NULL)
        return fmi2Error;
    if (nvr == 0)
        return fmi2OK;
    if (vr == NULL || values == NULL)
        return refuse(inst, function, "vr or value is NULL");
    if (!RCS_PYTHON_ALIVE())
        return refuse(inst, function, "the host's Python is gone");
    PyGILState_STATE gil = py_PyGILState_Ensure();
    fmi2Status status = set ? set_values(inst, function, kind, vr, nvr, values)
                            : get_values(inst, function, kind, vr, nvr, (void *)values);
    py_PyGILState_Release(gil);
    return status;
}

FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   fmi2Real value[])
{
    return exchange(c, "fmi2GetReal", KIND_REAL, 0, vr, nvr, value);
}

FMI2_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                      size_t nvr, fmi2Integer value[])
{
    return exchange(c, "fmi2GetInteger", KIND_INTEGER, 0, vr, nvr, value);
}

FMI2_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[],
                                      size_t nvr, fmi2Boolean value[])
{
    return exchange(c, "fmi2GetBoolean", KIND_BOOLEAN, 0, vr, nvr, value);
}

FMI2_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[],
                                     size_t nvr, fmi2String value[])
{
    return exchange(c, "fmi2GetString", KIND_STRING, 0, vr, nvr, value);
}

FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   const fmi2Real value[])
{
    return exchange(c, "fmi2SetReal", KIND_REAL, 1, vr, nvr, value);
}

FMI2_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                      size_t nvr, const fmi2Integer value[])
{
    return exchange(c, "fmi2SetInteger", KIND_INTEGER, 1, vr, nvr, value);
}

FMI2_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[],
                                      size_t nvr, const fmi2Boolean value[])
{
    return exchange(c, "fmi2SetBoolean", KIND_BOOLEAN, 1, vr, nvr, value);
}

FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[],
                                     size_t nvr, const fmi2String value[])
{
    return exchange(c, "fmi2SetString", KIND_STRING, 1, vr, nvr, value);
}

/* ---- stepping ------------------------------------------------------------------------ */
FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize,
                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    RCS_BEGIN("fmi2DoStep")
    PyObject *m = method(inst->slave, "do_step");
    PyObject *r = m ? invoke(m, 2, py_PyFloat_FromDouble(currentCommunicationPoint),
                             py_PyFloat_FromDouble(communicationStepSize)) : NULL;
    int done = r != NULL ? py_PyObject_IsTrue(r) : -1;
    if (done < 0) {
        status = fail(inst, "fmi2DoStep");
    } else {
        flush_log(inst);
        if (done) {
            inst->last_successful_time = currentCommunicationPoint + communicationStepSize;
        } else {
            status = fmi2Discard;   /* the slave kept its state at the last good point */
            inst->last_successful_time = currentCommunicationPoint;
        }
    }
    unref(&r);
    unref(&m);
    RCS_END()
}

FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c)
{
    Instance *inst = instance_of(c);
    if (inst == NULL)
        return fmi2Error;
    return refuse(inst, "fmi2CancelStep", "no step is pending: fmi2DoStep always completes "
                  "before it returns");
}

FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s,
                                     fmi2Status *value)
{
    (void)s;
    (void)value;
    /* only asked after an fmi2DoStep that returned fmi2Pending, which never happens */
    return instance_of(c) != NULL ? fmi2Discard : fmi2Error;
}

FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s,
                                         fmi2Real *value)
{
    Instance *inst = instance_of(c);
    if (inst == NULL)
        return fmi2Error;
    if (s != fmi2LastSuccessfulTime || value == NULL)
        return fmi2Discard;
    *value = inst->last_successful_time;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Integer *value)
{
    (void)s;
    (void)value;
    return instance_of(c) != NULL ? fmi2Discard : fmi2Error;
}

FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Boolean *value)
{
    if (instance_of(c) == NULL)
        return fmi2Error;
    if (s != fmi2Terminated || value == NULL)
        return fmi2Discard;
    *value = fmi2False;   /* a discarded step may be retried (from a restored state) */
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2String *value)
{
    (void)s;
    (void)value;
    return instance_of(c) != NULL ? fmi2Discard : fmi2Error;
}

/* ---- what the model description says these FMUs do not provide ------------------------ */
FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                    const fmi2ValueReference vUnknown_ref[],
                                                    size_t nUnknown,
                                                    const fmi2ValueReference vKnown_ref[],
                                                    size_t nKnown, const fmi2Real dvKnown[],
                                                    fmi2Real dvUnknown[])
{
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown,
        (void)dvUnknown;
    Instance *inst = instance_of(c);
    return inst ? refuse(inst, "fmi2GetDirectionalDerivative", "not provided "
                         "(providesDirectionalDerivative is false)") : fmi2Error;
}

FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c,
                                                   const fmi2ValueReference vr[], size_t nvr,
                                                   const fmi2Integer order[],
                                                   const fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    Instance *inst = instance_of(c);
    return inst ? refuse(inst, "fmi2SetRealInputDerivatives", "not provided "
                         "(canInterpolateInputs is false; the FMU extrapolates its inputs "
                         "itself, see the parameter coupling.input_order)") : fmi2Error;
}

FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                                    const fmi2ValueReference vr[],
                                                    size_t nvr, const fmi2Integer order[],
                                                    fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    Instance *inst = instance_of(c);
    return inst ? refuse(inst, "fmi2GetRealOutputDerivatives", "not provided "
                         "(maxOutputDerivativeOrder is 0)") : fmi2Error;
}

/* ---- FMU state ------------------------------------------------------------------------ */
/* a new State holding ``obj`` (consumed), or ``obj`` put into the host's existing one */
static fmi2Status keep_state(Instance *inst, const char *function, PyObject *obj,
                             fmi2FMUstate *FMUstate)
{
    State *st = state_of(*FMUstate);
    if (st == NULL) {
        st = calloc(1, sizeof *st);
        if (st == NULL) {
            py_Py_DecRef(obj);
            return refuse(inst, function, "out of memory");
        }
        st->magic = RCS_STATE_MAGIC;
        *FMUstate = st;
    }
    unref(&st->state);
    unref(&st->bytes);
    st->state = obj;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    if (FMUstate == NULL && instance_of(c) != NULL)
        return refuse(instance_of(c), "fmi2GetFMUstate", "FMUstate is NULL");
    RCS_BEGIN("fmi2GetFMUstate")
    PyObject *m = method(inst->slave, "_get_fmu_state");
    PyObject *obj = m ? invoke(m, 0) : NULL;
    status = obj ? keep_state(inst, "fmi2GetFMUstate", obj, FMUstate)
                 : fail(inst, "fmi2GetFMUstate");
    if (obj != NULL)
        flush_log(inst);
    unref(&m);
    RCS_END()
}

FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    State *st = state_of(FMUstate);
    if (st == NULL && instance_of(c) != NULL)
        return refuse(instance_of(c), "fmi2SetFMUstate", "not a state of this FMU");
    RCS_BEGIN("fmi2SetFMUstate")
    PyObject *m = method(inst->slave, "_set_fmu_state");
    PyObject *r = m ? invoke(m, 1, ref(st->state)) : NULL;
    if (r == NULL)
        status = fail(inst, "fmi2SetFMUstate");
    else
        flush_log(inst);
    unref(&r);
    unref(&m);
    RCS_END()
}

FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    if (FMUstate == NULL || *FMUstate == NULL)
        return fmi2OK;
    State *st = state_of(*FMUstate);
    if (st == NULL)
        return instance_of(c) ? refuse(instance_of(c), "fmi2FreeFMUstate",
                                       "not a state of this FMU") : fmi2Error;
    if (RCS_PYTHON_ALIVE()) {
        PyGILState_STATE gil = py_PyGILState_Ensure();
        unref(&st->state);
        unref(&st->bytes);
        py_PyGILState_Release(gil);
    }
    st->magic = 0;
    free(st);
    *FMUstate = NULL;
    return fmi2OK;
}

/* st->bytes from _fmu_state_to_bytes, once (GIL held) */
static fmi2Status serialise(Instance *inst, const char *function, State *st)
{
    if (st->bytes != NULL)
        return fmi2OK;
    PyObject *m = method(inst->slave, "_fmu_state_to_bytes");
    st->bytes = m ? invoke(m, 1, ref(st->state)) : NULL;
    unref(&m);
    char *data;
    Py_ssize_t len;
    if (st->bytes == NULL || py_PyBytes_AsStringAndSize(st->bytes, &data, &len) != 0) {
        unref(&st->bytes);
        return fail(inst, function);
    }
    flush_log(inst);
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate,
                                                  size_t *size)
{
    State *st = state_of(FMUstate);
    if ((st == NULL || size == NULL) && instance_of(c) != NULL)
        return refuse(instance_of(c), "fmi2SerializedFMUstateSize",
                      "not a state of this FMU, or size is NULL");
    RCS_BEGIN("fmi2SerializedFMUstateSize")
    status = serialise(inst, "fmi2SerializedFMUstateSize", st);
    if (status == fmi2OK) {
        char *data;
        Py_ssize_t len;
        py_PyBytes_AsStringAndSize(st->bytes, &data, &len);
        *size = (size_t)len;
    }
    RCS_END()
}

FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                             fmi2Byte serializedState[], size_t size)
{
    State *st = state_of(FMUstate);
    if ((st == NULL || serializedState == NULL) && instance_of(c) != NULL)
        return refuse(instance_of(c), "fmi2SerializeFMUstate",
                      "not a state of this FMU, or serializedState is NULL");
    RCS_BEGIN("fmi2SerializeFMUstate")
    status = serialise(inst, "fmi2SerializeFMUstate", st);
    if (status == fmi2OK) {
        char *data;
        Py_ssize_t len;
        py_PyBytes_AsStringAndSize(st->bytes, &data, &len);
        if ((size_t)len > size)
            status = refuse(inst, "fmi2SerializeFMUstate", "the buffer is smaller than "
                            "fmi2SerializedFMUstateSize");
        else
            memcpy(serializedState, data, (size_t)len);
    }
    RCS_END()
}

FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c,
                                               const fmi2Byte serializedState[], size_t size,
                                               fmi2FMUstate *FMUstate)
{
    if ((FMUstate == NULL || (serializedState == NULL && size > 0)) && instance_of(c) != NULL)
        return refuse(instance_of(c), "fmi2DeSerializeFMUstate",
                      "serializedState or FMUstate is NULL");
    RCS_BEGIN("fmi2DeSerializeFMUstate")
    PyObject *m = method(inst->slave, "_fmu_state_from_bytes");
    PyObject *obj = m ? invoke(m, 1, py_PyBytes_FromStringAndSize(serializedState,
                                                                  (Py_ssize_t)size)) : NULL;
    status = obj ? keep_state(inst, "fmi2DeSerializeFMUstate", obj, FMUstate)
                 : fail(inst, "fmi2DeSerializeFMUstate");
    if (obj != NULL)
        flush_log(inst);
    unref(&m);
    RCS_END()
}
