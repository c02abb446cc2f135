/* TimeEvents test model: identifier, token, value references, instance data. */
#ifndef CONFIG_H
#define CONFIG_H

#include <stdint.h>

#define MODEL_IDENTIFIER "TimeEvents"
#define HAS_MODEL_EXCHANGE 1
#define HAS_CO_SIMULATION 1 /* doStep: plant_models/common/cosim.h */
#define CS_SUBSTEPS 10

#define INSTANTIATION_TOKEN "{1fd86c25-c546-41ba-855a-2c93c4b20b6b}"

#define NX 1 /* x */
#define NZ 0

typedef enum {
    vr_time = 0,
    vr_x = 1,
    vr_der_x = 2,
    vr_k = 3,
    vr_period = 4,
    N_VARIABLES = 5
} ValueReferences;

typedef struct {
    double x;      /* continuous state */
    double period; /* parameter */
    int32_t k;     /* discrete state: number of time events so far */
} ModelData;

#endif /* CONFIG_H */
