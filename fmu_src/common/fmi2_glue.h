/* fmi2_glue.h -- the FMI 2.0 side of every geosmc FMU.
 *
 * fmi2_glue.c implements the whole fmi2Functions.h API (CS and ME in one
 * binary, call-sequence state machine, logger, value storage, a fixed-step
 * RK4 co-simulation driver).  It knows nothing about the physics: every model
 * supplies the four functions declared at the bottom, and its variable tables
 * come from the generated vr.h (fmu_src/tools/generate.py).
 */
#ifndef GEOSMC_FMI2_GLUE_H
#define GEOSMC_FMI2_GLUE_H

#include <stddef.h>
#include "fmi2Functions.h"
#include "vr.h"

#define MODEL_AUX_SIZE 64

typedef enum {
    ST_INSTANTIATED = 1 << 0,
    ST_INIT         = 1 << 1,
    ST_STEP_COMPLETE= 1 << 2,   /* CS */
    ST_STEP_FAILED  = 1 << 3,   /* CS */
    ST_EVENT        = 1 << 4,   /* ME */
    ST_CONTINUOUS   = 1 << 5,   /* ME */
    ST_TERMINATED   = 1 << 6,
    ST_ERROR        = 1 << 7,
    ST_FATAL        = 1 << 8
} ModelState;

typedef struct ModelInstance {
    unsigned magic;
    char *instanceName;
    fmi2Type type;
    const fmi2CallbackFunctions *cb;
    fmi2Boolean loggingOn;
    ModelState state;
    double time;
    double r[N_REAL];            /* all Real variables, indexed by value reference */
    int    i[N_INTEGER_ALLOC];   /* all Integer variables */
    int    dirty;                /* outputs/derivatives must be recomputed */
    int    initialized;          /* model_initialize has run */
    double aux[MODEL_AUX_SIZE];  /* model-private precomputed data (inverses ...) */
} ModelInstance;

/* Logging (formats the message itself; the callback receives no varargs). */
void fmu_log(ModelInstance *M, fmi2Status status, const char *category, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
#define LOG_ERROR(M, ...) fmu_log((M), fmi2Error, "logStatusError", __VA_ARGS__)

/* ---- to be implemented by each fmu_src/<Model>/model.c ------------------- */

/* Validate the parameters. Log every violated rule (naming the parameter and
 * the rule) with LOG_ERROR and return nonzero if any is violated. */
int model_check_parameters(ModelInstance *M);

/* Precompute aux[] from the parameters and set the states from their
 * start parameters.  Called once parameters are known to be valid. */
void model_initialize(ModelInstance *M);

/* Compute all outputs and (for plants) der(...) of the states at M->time from
 * the current states and inputs.  Return nonzero (after LOG_ERROR) when the
 * inputs are invalid (e.g. not a rotation matrix); outputs are then left at
 * their previous (finite) values. */
int model_evaluate(ModelInstance *M);

/* Called by the CS driver after each internal RK4 sub-step (e.g. to
 * re-normalize a quaternion).  Not called in ME. */
void model_project(ModelInstance *M);

#endif
