/* fmi2_glue.c -- FMI 2.0 API for all geosmc FMUs (Co-Simulation and Model
 * Exchange in one binary).  Knows only the FMI standard; the physics lives in
 * fmu_src/<Model>/model.c, the variable tables in the generated vr.h.
 *
 * Call-sequence state machine: every function checks the current state
 * against the set of states in which the FMI 2.0 standard allows it; an
 * illegal call returns fmi2Error and logs "<function>: illegal call sequence"
 * (the state is left unchanged).  Value errors (NaN/Inf, invalid parameters,
 * invalid attitude input, bad value references) return fmi2Error, log a
 * message naming the variable, and put the instance into the Error state.
 *
 * Instances are kept in a process-wide registry: fmi2FreeInstance on a
 * pointer that is not a live instance (e.g. freed twice, or garbage) is a
 * no-op, so a double free cannot crash.  (Caveat: if the allocator reuses the
 * address for a *new* instance, the second free frees that new instance.)
 *
 * Co-Simulation: fmi2DoStep(t, h) integrates the model's continuous states
 * with classical fixed-step RK4 on [t, t+h], using ceil(h/h_int) equal
 * sub-steps (h_int is a parameter of every model with states); inputs are
 * held constant over the step; model_project() is called after each sub-step.
 * Models without states (controllers, references) are evaluated at t+h.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if defined(__unix__) || defined(__APPLE__)
#include <pthread.h>
#define GLUE_HAVE_PTHREAD 1
#endif

#include "fmi2_glue.h"

#define FMI_API __attribute__((visibility("default")))
#define MAGIC_ALIVE 0x67e05a1cu

/* ------------------------------------------------------------------ registry */
typedef struct RegEntry { ModelInstance *inst; struct RegEntry *next; } RegEntry;
static RegEntry *g_registry = NULL;
#ifdef GLUE_HAVE_PTHREAD
static pthread_mutex_t g_lock = PTHREAD_MUTEX_INITIALIZER;
#define LOCK() pthread_mutex_lock(&g_lock)
#define UNLOCK() pthread_mutex_unlock(&g_lock)
#else
#define LOCK()
#define UNLOCK()
#endif

static void registry_add(ModelInstance *M, RegEntry *e) {
    LOCK();
    e->inst = M; e->next = g_registry; g_registry = e;
    UNLOCK();
}
/* remove M from the registry; returns its entry or NULL if M is not live */
static RegEntry *registry_remove(const void *M) {
    RegEntry **pp, *found = NULL;
    LOCK();
    for (pp = &g_registry; *pp; pp = &(*pp)->next) {
        if ((const void *)(*pp)->inst == M) { found = *pp; *pp = found->next; break; }
    }
    UNLOCK();
    return found;
}

/* ------------------------------------------------------------------- logging */
void fmu_log(ModelInstance *M, fmi2Status status, const char *category, const char *fmt, ...) {
    char buf[1024];
    va_list ap;
    size_t k;
    if (!M || !M->cb || !M->cb->logger) return;
    if (status == fmi2OK && !M->loggingOn) return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    for (k = 0; buf[k]; k++) if (buf[k] == '%') buf[k] = '#'; /* message is passed as a format */
    M->cb->logger(M->cb->componentEnvironment, M->instanceName ? M->instanceName : "?",
                  status, category, buf);
}

static ModelInstance *as_instance(fmi2Component c) {
    ModelInstance *M = (ModelInstance *)c;
    if (!M || M->magic != MAGIC_ALIVE) return NULL;
    return M;
}

#define ME_STATES (ST_INSTANTIATED | ST_INIT | ST_EVENT | ST_CONTINUOUS | ST_TERMINATED | ST_ERROR)
#define ALL_STATES 0x1ff

/* Obtain the instance and check the FMU kind and the call sequence. */
#define ANY_KIND -1
#define BEGIN_KIND(fname, allowed, kind)                                        \
    ModelInstance *M = as_instance(c);                                          \
    if (!M) return fmi2Error;                                                   \
    if ((kind) != ANY_KIND && (int)M->type != (kind)) {                         \
        LOG_ERROR(M, "%s: only available for %s", fname,                        \
                  (kind) == (int)fmi2ModelExchange ? "Model Exchange" : "Co-Simulation"); \
        return fmi2Error;                                                       \
    }                                                                           \
    if (!(M->state & (allowed))) {                                              \
        LOG_ERROR(M, "%s: illegal call sequence (not allowed in state 0x%x)",    \
                  fname, (unsigned)M->state);                                   \
        return fmi2Error;                                                       \
    }
#define BEGIN(fname, allowed) BEGIN_KIND(fname, allowed, ANY_KIND)
#define BEGIN_ME(fname, allowed) BEGIN_KIND(fname, allowed, (int)fmi2ModelExchange)
#define BEGIN_CS(fname, allowed) BEGIN_KIND(fname, allowed, (int)fmi2CoSimulation)

static fmi2Status fail(ModelInstance *M) { M->state = ST_ERROR; return fmi2Error; }

static void reset_values(ModelInstance *M) {
    int k;
    for (k = 0; k < N_REAL; k++) M->r[k] = REAL_START[k];
    for (k = 0; k < N_INTEGER; k++) M->i[k] = INTEGER_START[k];
    for (k = 0; k < MODEL_AUX_SIZE; k++) M->aux[k] = 0.0;
    M->time = 0.0;
    M->dirty = 1;
    M->initialized = 0;
}

/* Make sure parameters are checked, the model initialized and outputs current. */
static int ensure_evaluated(ModelInstance *M) {
    if (!M->initialized) {
        if (model_check_parameters(M) != 0) return -1;
        model_initialize(M);
        M->initialized = 1;
        M->dirty = 1;
    }
    if (M->dirty) {
        if (model_evaluate(M) != 0) return -1;
        M->dirty = 0;
    }
    return 0;
}

/* ------------------------------------------------------- common functions */
FMI_API const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
FMI_API const char *fmi2GetVersion(void) { return fmi2Version; }

FMI_API fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                                       const fmi2String categories[]) {
    BEGIN("fmi2SetDebugLogging", ALL_STATES & ~ST_FATAL)
    (void)nCategories; (void)categories;
    M->loggingOn = loggingOn;
    return fmi2OK;
}

FMI_API fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                      fmi2String fmuResourceLocation,
                                      const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                                      fmi2Boolean loggingOn) {
    ModelInstance *M;
    RegEntry *e;
    size_t n;
    (void)fmuResourceLocation; (void)visible;
    if (!functions) return NULL;
    if (functions->allocateMemory)
        M = (ModelInstance *)functions->allocateMemory(1, sizeof(ModelInstance));
    else
        M = (ModelInstance *)calloc(1, sizeof(ModelInstance));
    if (!M) return NULL;
    memset(M, 0, sizeof *M);
    M->cb = functions;
    M->loggingOn = loggingOn;
    n = instanceName ? strlen(instanceName) : 0;
    M->instanceName = (char *)calloc(n + 1, 1);
    e = (RegEntry *)calloc(1, sizeof(RegEntry));
    if (!M->instanceName || !e) {
        free(M->instanceName); free(e);
        if (functions->freeMemory) functions->freeMemory(M); else free(M);
        return NULL;
    }
    if (n) memcpy(M->instanceName, instanceName, n);
    M->magic = MAGIC_ALIVE;
    M->type = fmuType;
    if (!instanceName || !*instanceName) {
        LOG_ERROR(M, "fmi2Instantiate: missing instance name");
    }
    if (fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange) {
        LOG_ERROR(M, "fmi2Instantiate: unknown fmuType %d", (int)fmuType);
        goto fail;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        LOG_ERROR(M, "fmi2Instantiate: GUID mismatch (expected %s)", MODEL_GUID);
        goto fail;
    }
    reset_values(M);
    M->state = ST_INSTANTIATED;
    registry_add(M, e);
    return (fmi2Component)M;
fail:
    M->magic = 0;
    free(M->instanceName); free(e);
    if (functions->freeMemory) functions->freeMemory(M); else free(M);
    return NULL;
}

FMI_API void fmi2FreeInstance(fmi2Component c) {
    RegEntry *e;
    ModelInstance *M;
    if (!c) return;
    e = registry_remove(c);
    if (!e) return;  /* not a live instance (double free or garbage): ignore */
    M = e->inst;
    free(e);
    M->magic = 0;
    free(M->instanceName);
    M->instanceName = NULL;
    if (M->cb && M->cb->freeMemory) M->cb->freeMemory(M); else free(M);
}

FMI_API fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                       fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    BEGIN("fmi2SetupExperiment", ST_INSTANTIATED)
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    if (!isfinite(startTime)) { LOG_ERROR(M, "fmi2SetupExperiment: startTime is not finite"); return fail(M); }
    M->time = startTime;
    M->dirty = 1;
    return fmi2OK;
}

FMI_API fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    BEGIN("fmi2EnterInitializationMode", ST_INSTANTIATED)
    M->state = ST_INIT;
    return fmi2OK;
}

FMI_API fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    BEGIN("fmi2ExitInitializationMode", ST_INIT)
    if (ensure_evaluated(M) != 0) {
        LOG_ERROR(M, "fmi2ExitInitializationMode: initialization failed");
        return fail(M);
    }
    M->state = (M->type == fmi2CoSimulation) ? ST_STEP_COMPLETE : ST_EVENT;
    return fmi2OK;
}

FMI_API fmi2Status fmi2Terminate(fmi2Component c) {
    BEGIN("fmi2Terminate", ST_STEP_COMPLETE | ST_STEP_FAILED | ST_EVENT | ST_CONTINUOUS)
    M->state = ST_TERMINATED;
    return fmi2OK;
}

FMI_API fmi2Status fmi2Reset(fmi2Component c) {
    BEGIN("fmi2Reset", ALL_STATES & ~ST_FATAL)
    reset_values(M);
    M->state = ST_INSTANTIATED;
    return fmi2OK;
}

/* ------------------------------------------------------------ get / set */
static const unsigned g_n_integer = N_INTEGER;  /* a variable, so N_INTEGER == 0 does not trip -Wtype-limits */
static int integer_vr_valid(unsigned v) { return v < g_n_integer; }

#define GET_STATES (ST_INIT | ST_STEP_COMPLETE | ST_STEP_FAILED | ST_EVENT | ST_CONTINUOUS | ST_TERMINATED | ST_ERROR)
#define SET_INPUT_STATES (ST_INSTANTIATED | ST_INIT | ST_STEP_COMPLETE | ST_EVENT | ST_CONTINUOUS)
#define SET_PARAM_STATES (ST_INSTANTIATED | ST_INIT)

FMI_API fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    size_t k;
    BEGIN("fmi2GetReal", GET_STATES)
    if (nvr > 0 && (!vr || !value)) { LOG_ERROR(M, "fmi2GetReal: NULL argument"); return fail(M); }
    for (k = 0; k < nvr; k++) {
        if (vr[k] >= (fmi2ValueReference)N_REAL) {
            LOG_ERROR(M, "fmi2GetReal: unknown value reference %u", (unsigned)vr[k]);
            return fail(M);
        }
    }
    if (M->state != ST_ERROR && M->state != ST_TERMINATED && ensure_evaluated(M) != 0) {
        LOG_ERROR(M, "fmi2GetReal: evaluation failed");
        return fail(M);
    }
    for (k = 0; k < nvr; k++) value[k] = M->r[vr[k]];
    return fmi2OK;
}

FMI_API fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    size_t k;
    BEGIN("fmi2GetInteger", GET_STATES)
    if (nvr > 0 && (!vr || !value)) { LOG_ERROR(M, "fmi2GetInteger: NULL argument"); return fail(M); }
    for (k = 0; k < nvr; k++) {
        if (!integer_vr_valid(vr[k])) {
            LOG_ERROR(M, "fmi2GetInteger: unknown value reference %u", (unsigned)vr[k]);
            return fail(M);
        }
        value[k] = M->i[vr[k]];
    }
    return fmi2OK;
}

FMI_API fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    BEGIN("fmi2GetBoolean", GET_STATES)
    (void)vr; (void)value;
    if (nvr > 0) { LOG_ERROR(M, "fmi2GetBoolean: unknown value reference %u (model has no Boolean variables)", (unsigned)vr[0]); return fail(M); }
    return fmi2OK;
}

FMI_API fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    BEGIN("fmi2GetString", GET_STATES)
    (void)vr; (void)value;
    if (nvr > 0) { LOG_ERROR(M, "fmi2GetString: unknown value reference %u (model has no String variables)", (unsigned)vr[0]); return fail(M); }
    return fmi2OK;
}

FMI_API fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    size_t k;
    BEGIN("fmi2SetReal", SET_INPUT_STATES)
    if (nvr > 0 && (!vr || !value)) { LOG_ERROR(M, "fmi2SetReal: NULL argument"); return fail(M); }
    for (k = 0; k < nvr; k++) {
        unsigned v = vr[k];
        if (v >= (unsigned)N_REAL) {
            LOG_ERROR(M, "fmi2SetReal: unknown value reference %u", v);
            return fail(M);
        }
        if (REAL_KIND[v] == VK_INPUT) {
            /* always allowed in SET_INPUT_STATES */
        } else if (REAL_KIND[v] == VK_PARAMETER) {
            if (!(M->state & SET_PARAM_STATES)) {
                LOG_ERROR(M, "fmi2SetReal: parameter %s (fixed) cannot be changed after initialization", REAL_NAME[v]);
                return fmi2Error;
            }
        } else {
            LOG_ERROR(M, "fmi2SetReal: variable %s is not an input or parameter and cannot be set", REAL_NAME[v]);
            return fail(M);
        }
        if (!isfinite(value[k])) {
            LOG_ERROR(M, "fmi2SetReal: non-finite value (%s) for variable %s rejected",
                      isnan(value[k]) ? "NaN" : "Inf", REAL_NAME[v]);
            return fail(M);
        }
    }
    for (k = 0; k < nvr; k++) {
        M->r[vr[k]] = value[k];
        if (REAL_KIND[vr[k]] == VK_PARAMETER) M->initialized = 0;
    }
    M->dirty = 1;
    return fmi2OK;
}

FMI_API fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    size_t k;
    BEGIN("fmi2SetInteger", SET_INPUT_STATES)
    if (nvr > 0 && (!vr || !value)) { LOG_ERROR(M, "fmi2SetInteger: NULL argument"); return fail(M); }
    for (k = 0; k < nvr; k++) {
        unsigned v = vr[k];
        if (!integer_vr_valid(v)) { LOG_ERROR(M, "fmi2SetInteger: unknown value reference %u", v); return fail(M); }
        if (INTEGER_KIND[v] == VK_PARAMETER) {
            if (!(M->state & SET_PARAM_STATES)) {
                LOG_ERROR(M, "fmi2SetInteger: parameter %s (fixed) cannot be changed after initialization", INTEGER_NAME[v]);
                return fmi2Error;
            }
        } else if (INTEGER_KIND[v] != VK_INPUT) {
            LOG_ERROR(M, "fmi2SetInteger: variable %s cannot be set", INTEGER_NAME[v]);
            return fail(M);
        }
    }
    for (k = 0; k < nvr; k++) {
        M->i[vr[k]] = value[k];
        if (INTEGER_KIND[vr[k]] == VK_PARAMETER) M->initialized = 0;
    }
    M->dirty = 1;
    return fmi2OK;
}

FMI_API fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    BEGIN("fmi2SetBoolean", SET_INPUT_STATES)
    (void)vr; (void)value;
    if (nvr > 0) { LOG_ERROR(M, "fmi2SetBoolean: unknown value reference %u (model has no Boolean variables)", (unsigned)vr[0]); return fail(M); }
    return fmi2OK;
}

FMI_API fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    BEGIN("fmi2SetString", SET_INPUT_STATES)
    (void)vr; (void)value;
    if (nvr > 0) { LOG_ERROR(M, "fmi2SetString: unknown value reference %u (model has no String variables)", (unsigned)vr[0]); return fail(M); }
    return fmi2OK;
}

/* ------------------------------------------------ unsupported optional API */
#define UNSUPPORTED(fname)                                                      \
    BEGIN(fname, ALL_STATES)                                                    \
    LOG_ERROR(M, "%s: not supported by this FMU", fname);                      \
    return fmi2Error;

FMI_API fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; UNSUPPORTED("fmi2GetFMUstate") }
FMI_API fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; UNSUPPORTED("fmi2SetFMUstate") }
FMI_API fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; UNSUPPORTED("fmi2FreeFMUstate") }
FMI_API fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)s; (void)n; UNSUPPORTED("fmi2SerializedFMUstateSize") }
FMI_API fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)s; (void)b; (void)n; UNSUPPORTED("fmi2SerializeFMUstate") }
FMI_API fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)s; (void)b; (void)n; UNSUPPORTED("fmi2DeSerializeFMUstate") }
FMI_API fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                                const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    UNSUPPORTED("fmi2GetDirectionalDerivative")
}
FMI_API fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                               const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    UNSUPPORTED("fmi2SetRealInputDerivatives")
}
FMI_API fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                                const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    UNSUPPORTED("fmi2GetRealOutputDerivatives")
}

/* -------------------------------------------------------- Co-Simulation */
#if N_STATES > 0
static int all_states_finite(const ModelInstance *M) {
    int k;
    for (k = 0; k < N_STATES; k++) if (!isfinite(M->r[STATE_VR[k]])) return 0;
    return 1;
}

static int eval_derivatives(ModelInstance *M, double t, const double *x, double *dx) {
    int k;
    M->time = t;
    for (k = 0; k < N_STATES; k++) M->r[STATE_VR[k]] = x[k];
    if (model_evaluate(M) != 0) return -1;
    for (k = 0; k < N_STATES; k++) dx[k] = M->r[DER_VR[k]];
    return 0;
}
#endif

FMI_API fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    BEGIN_CS("fmi2DoStep", ST_STEP_COMPLETE)
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!isfinite(t) || !isfinite(h) || h <= 0.0) {
        LOG_ERROR(M, "fmi2DoStep: communicationStepSize must be finite and > 0 (got %g)", h);
        return fail(M);
    }
    if (fabs(t - M->time) > 1e-9 * (1.0 + fabs(t))) {
        LOG_ERROR(M, "fmi2DoStep: currentCommunicationPoint %.17g does not match the FMU time %.17g", t, M->time);
        return fail(M);
    }
    if (ensure_evaluated(M) != 0) { LOG_ERROR(M, "fmi2DoStep: evaluation failed"); return fail(M); }
#if N_STATES > 0
    {
        double hint = M->r[VR_h_int];
        double x[N_STATES], k1[N_STATES], k2[N_STATES], k3[N_STATES], k4[N_STATES], xt[N_STATES];
        long n = (long)ceil(h / hint * (1.0 - 1e-12));
        long s;
        int k;
        double dt, ts;
        if (n < 1) n = 1;
        dt = h / (double)n;
        for (k = 0; k < N_STATES; k++) x[k] = M->r[STATE_VR[k]];
        for (s = 0; s < n; s++) {
            ts = t + (double)s * dt;
            if (eval_derivatives(M, ts, x, k1)) goto step_fail;
            for (k = 0; k < N_STATES; k++) xt[k] = x[k] + 0.5 * dt * k1[k];
            if (eval_derivatives(M, ts + 0.5 * dt, xt, k2)) goto step_fail;
            for (k = 0; k < N_STATES; k++) xt[k] = x[k] + 0.5 * dt * k2[k];
            if (eval_derivatives(M, ts + 0.5 * dt, xt, k3)) goto step_fail;
            for (k = 0; k < N_STATES; k++) xt[k] = x[k] + dt * k3[k];
            if (eval_derivatives(M, ts + dt, xt, k4)) goto step_fail;
            for (k = 0; k < N_STATES; k++) {
                x[k] += dt / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
                M->r[STATE_VR[k]] = x[k];
            }
            model_project(M);
            for (k = 0; k < N_STATES; k++) x[k] = M->r[STATE_VR[k]];
            if (!all_states_finite(M)) {
                LOG_ERROR(M, "fmi2DoStep: states became non-finite at t=%g", ts + dt);
                return fail(M);
            }
        }
    }
#endif
    M->time = t + h;
    M->dirty = 1;
    if (ensure_evaluated(M) != 0) { LOG_ERROR(M, "fmi2DoStep: evaluation failed at t=%g", M->time); return fail(M); }
    return fmi2OK;
#if N_STATES > 0
step_fail:
    LOG_ERROR(M, "fmi2DoStep: evaluation failed inside the step");
    return fail(M);
#endif
}

FMI_API fmi2Status fmi2CancelStep(fmi2Component c) {
    BEGIN_CS("fmi2CancelStep", ST_STEP_COMPLETE)
    LOG_ERROR(M, "fmi2CancelStep: fmi2DoStep never returns fmi2Pending");
    return fmi2Error;
}

FMI_API fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    BEGIN_CS("fmi2GetStatus", ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED | ST_ERROR)
    (void)s;
    if (value) *value = fmi2OK;
    return fmi2Discard;
}
FMI_API fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    BEGIN_CS("fmi2GetRealStatus", ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED | ST_ERROR)
    if (s == fmi2LastSuccessfulTime && value) { *value = M->time; return fmi2OK; }
    return fmi2Discard;
}
FMI_API fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    BEGIN_CS("fmi2GetIntegerStatus", ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED | ST_ERROR)
    (void)s; (void)value;
    return fmi2Discard;
}
FMI_API fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    BEGIN_CS("fmi2GetBooleanStatus", ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED | ST_ERROR)
    if (s == fmi2Terminated && value) { *value = fmi2False; return fmi2OK; }
    return fmi2Discard;
}
FMI_API fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    BEGIN_CS("fmi2GetStringStatus", ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED | ST_ERROR)
    (void)s; (void)value;
    return fmi2Discard;
}

/* -------------------------------------------------------- Model Exchange */
FMI_API fmi2Status fmi2EnterEventMode(fmi2Component c) {
    BEGIN_ME("fmi2EnterEventMode", ST_EVENT | ST_CONTINUOUS)
    M->state = ST_EVENT;
    return fmi2OK;
}

FMI_API fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    BEGIN_ME("fmi2NewDiscreteStates", ST_EVENT)
    if (!info) { LOG_ERROR(M, "fmi2NewDiscreteStates: NULL eventInfo"); return fail(M); }
    info->newDiscreteStatesNeeded = fmi2False;   /* the models have no events */
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

FMI_API fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    BEGIN_ME("fmi2EnterContinuousTimeMode", ST_EVENT)
    M->state = ST_CONTINUOUS;
    return fmi2OK;
}

FMI_API fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                               fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    BEGIN_ME("fmi2CompletedIntegratorStep", ST_CONTINUOUS)
    (void)noSetFMUStatePriorToCurrentPoint;
    if (enterEventMode) *enterEventMode = fmi2False;
    if (terminateSimulation) *terminateSimulation = fmi2False;
    return fmi2OK;
}

FMI_API fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    BEGIN_ME("fmi2SetTime", ST_EVENT | ST_CONTINUOUS)
    if (!isfinite(time)) { LOG_ERROR(M, "fmi2SetTime: time is not finite"); return fail(M); }
    M->time = time;
    M->dirty = 1;
    return fmi2OK;
}

FMI_API fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    size_t k;
    BEGIN_ME("fmi2SetContinuousStates", ST_CONTINUOUS)
    if (nx != (size_t)N_STATES || (nx > 0 && !x)) {
        LOG_ERROR(M, "fmi2SetContinuousStates: expected %d states, got %u", N_STATES, (unsigned)nx);
        return fail(M);
    }
    for (k = 0; k < nx; k++) {
        if (!isfinite(x[k])) {
            LOG_ERROR(M, "fmi2SetContinuousStates: non-finite value for state %s rejected", REAL_NAME[STATE_VR[k]]);
            return fail(M);
        }
    }
    for (k = 0; k < nx; k++) M->r[STATE_VR[k]] = x[k];
    M->dirty = 1;
    return fmi2OK;
}

FMI_API fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
    size_t k;
    BEGIN_ME("fmi2GetDerivatives", ST_INIT | ST_EVENT | ST_CONTINUOUS | ST_TERMINATED | ST_ERROR)
    if (nx != (size_t)N_STATES || (nx > 0 && !dx)) {
        LOG_ERROR(M, "fmi2GetDerivatives: expected %d states, got %u", N_STATES, (unsigned)nx);
        return fail(M);
    }
    if (M->state != ST_ERROR && M->state != ST_TERMINATED && ensure_evaluated(M) != 0) {
        LOG_ERROR(M, "fmi2GetDerivatives: evaluation failed");
        return fail(M);
    }
    for (k = 0; k < nx; k++) dx[k] = M->r[DER_VR[k]];
    return fmi2OK;
}

FMI_API fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t ni) {
    BEGIN_ME("fmi2GetEventIndicators", ST_INIT | ST_EVENT | ST_CONTINUOUS | ST_TERMINATED | ST_ERROR)
    (void)z;
    if (ni != 0) { LOG_ERROR(M, "fmi2GetEventIndicators: the model has no event indicators"); return fail(M); }
    return fmi2OK;
}

FMI_API fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    size_t k;
    BEGIN_ME("fmi2GetContinuousStates", ST_INIT | ST_EVENT | ST_CONTINUOUS | ST_TERMINATED | ST_ERROR)
    if (nx != (size_t)N_STATES || (nx > 0 && !x)) {
        LOG_ERROR(M, "fmi2GetContinuousStates: expected %d states, got %u", N_STATES, (unsigned)nx);
        return fail(M);
    }
    if (M->state != ST_ERROR && M->state != ST_TERMINATED && ensure_evaluated(M) != 0) {
        LOG_ERROR(M, "fmi2GetContinuousStates: initialization failed");
        return fail(M);
    }
    for (k = 0; k < nx; k++) x[k] = M->r[STATE_VR[k]];
    return fmi2OK;
}

FMI_API fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    size_t k;
    BEGIN_ME("fmi2GetNominalsOfContinuousStates", ME_STATES)
    if (nx != (size_t)N_STATES || (nx > 0 && !x_nominal)) {
        LOG_ERROR(M, "fmi2GetNominalsOfContinuousStates: expected %d states, got %u", N_STATES, (unsigned)nx);
        return fail(M);
    }
    for (k = 0; k < nx; k++) x_nominal[k] = 1.0;
    return fmi2OK;
}
