/* Faulty test model: fails, diverges or crashes on demand (ME and CS, FMI 2 only). */
#ifndef CONFIG_H
#define CONFIG_H

#include <stdint.h>

#define MODEL_IDENTIFIER "Faulty"
#define HAS_MODEL_EXCHANGE 1
#define HAS_CO_SIMULATION 1 /* doStep: plant_models/common/cosim.h */
#define CS_SUBSTEPS 2

#define INSTANTIATION_TOKEN "{6b1e0c3a-4f2d-4c8e-9a71-d05b3e8f2a94}"

#define NX 1 /* x */
#define NZ 0

typedef enum {
    vr_time = 0,
    vr_u = 1,
    vr_x = 2,
    vr_der_x = 3,
    vr_fail_at = 4,
    vr_fail_time = 5,
    vr_crash = 6,
    N_VARIABLES = 7
} ValueReferences;

/* fail_at: what goes wrong (at fail_time where a time applies) */
enum {
    FAIL_NONE = 0,
    FAIL_INITIALIZATION = 1, /* fmi2ExitInitializationMode returns Error with a log line */
    FAIL_NAN = 2,            /* the derivative is NaN from fail_time on (a numerical fault) */
    FAIL_TERMINATE = 3,      /* the model asks to terminate at fail_time (CS: doStep Discard) */
    FAIL_SET_INPUT = 4,      /* setting u from fail_time on returns Error with a log line */
    FAIL_DERIVATIVE_DISCARD = 5, /* fmi2GetDerivatives returns Discard from fail_time on */
    FAIL_DERIVATIVE_ERROR = 6,   /* ... returns Error */
    FAIL_DERIVATIVE_FATAL = 7    /* ... returns Fatal */
};
#define HAS_DERIVATIVE_CHECK 1

typedef struct {
    double u;         /* input */
    double x;         /* continuous state, x' = u */
    int32_t fail_at;  /* parameter: FAIL_* */
    double fail_time; /* parameter */
    int32_t crash;    /* parameter: 0 none, 1 segfault, 2 abort, 3 hang, at fail_time */
} ModelData;

#endif /* CONFIG_H */
