/* Logic test model: Integer and Boolean inputs and outputs; Model Exchange and Co-Simulation. */
#ifndef CONFIG_H
#define CONFIG_H

#include <stdbool.h>
#include <stdint.h>

#define MODEL_IDENTIFIER "Logic"
#define HAS_MODEL_EXCHANGE 1
#define HAS_CO_SIMULATION 1
#define HAS_BOOLEAN 1
#define INSTANTIATION_TOKEN "{5b0c7c1e-2f7e-4c36-9a4f-6f3f1f0e2a11}"

#define NX 1 /* x */
#define NZ 0

typedef enum {
    vr_time = 0,
    vr_x = 1,
    vr_der_x = 2,
    vr_n = 3,
    vr_enable = 4,
    vr_twice = 5,
    vr_disabled = 6,
    N_VARIABLES = 7
} ValueReferences;

typedef struct {
    double x;     /* continuous state */
    int32_t n;    /* Integer input */
    bool enable;  /* Boolean input */
} ModelData;

#endif /* CONFIG_H */
