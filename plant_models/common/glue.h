/*
 * Helpers shared by fmi2_glue.c and fmi3_glue.c: mode masks, variable access rules and the
 * FMU-state snapshot. Nothing here depends on an FMI version's types.
 */
#ifndef GLUE_H
#define GLUE_H

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"

#define GLUE_UNUSED(x) ((void)(x))
#define GLUE_MESSAGE_SIZE 1024

#define MASK_ANY \
    (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS | MODE_TERMINATED)
#define MASK_BEFORE_INIT_END (MODE_INSTANTIATED | MODE_INITIALIZATION)
#define MASK_RUNNING (MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS)
#define MASK_EVALUATE (MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS | MODE_TERMINATED)

static inline const char *glue_mode_name(Mode mode)
{
    switch (mode) {
    case MODE_INSTANTIATED: return "Instantiated";
    case MODE_INITIALIZATION: return "Initialization Mode";
    case MODE_EVENT: return "Event Mode";
    case MODE_CONTINUOUS: return "Continuous-Time Mode";
    case MODE_TERMINATED: return "Terminated";
    }
    return "an unknown mode";
}

/* Why reading (set = false) or writing variable vr as `type` in `mode` is refused, or NULL. */
static inline const char *glue_access_problem(Mode mode, ValueReference vr, VariableType type,
                                              bool set)
{
    if (vr >= N_VARIABLES) {
        return "unknown value reference";
    }
    const VariableInfo *v = &MODEL_VARIABLES[vr];
    if (v->type != type) {
        return "the variable has another type";
    }
    if (!set) {
        return NULL;
    }
    switch (v->kind) {
    case KIND_PARAMETER:
    case KIND_STATE:
        return (mode & MASK_BEFORE_INIT_END) ? NULL
                                             : "can only be set before exitInitializationMode";
    case KIND_INPUT: {
        unsigned allowed = MASK_BEFORE_INIT_END | MODE_EVENT;
        if (type == TYPE_FLOAT64) {
            allowed |= MODE_CONTINUOUS;
        }
        return (mode & allowed) ? NULL : "cannot be set in the current mode";
    }
    case KIND_INDEPENDENT:
    case KIND_CALCULATED:
        break;
    }
    return "is not settable (neither a parameter, an input nor a state's start value)";
}

/* "fn: variable 'name' (value reference vr): problem" into buf. */
static inline void glue_access_message(char *buf, size_t size, const char *fn, ValueReference vr,
                                       const char *problem)
{
    if (vr < N_VARIABLES) {
        snprintf(buf, size, "%s: variable '%s' (value reference %u): %s", fn,
                 MODEL_VARIABLES[vr].name, vr, problem);
    } else {
        snprintf(buf, size, "%s: value reference %u: %s", fn, vr, problem);
    }
}

/* Copy src to dst doubling every '%', since FMI 2 loggers treat the message as a format. */
static inline void glue_escape_percent(char *dst, size_t size, const char *src)
{
    size_t j = 0;
    for (size_t i = 0; src[i] != '\0' && j + 2 < size; i++) {
        dst[j++] = src[i];
        if (src[i] == '%') {
            dst[j++] = '%';
        }
    }
    dst[j] = '\0';
}

/* ---- FMU state: a tagged copy of the ModelInstance (valid for the same binary only) -------- */

#define GLUE_SNAPSHOT_MAGIC 0x464d5253u /* "FMRS" */

typedef struct {
    uint32_t magic;
    uint32_t size;
    ModelInstance state;
} GlueSnapshot;

static inline GlueSnapshot *glue_snapshot_new(const ModelInstance *m)
{
    GlueSnapshot *s = calloc(1, sizeof(GlueSnapshot));
    if (s) {
        s->magic = GLUE_SNAPSHOT_MAGIC;
        s->size = (uint32_t)sizeof(ModelInstance);
        s->state = *m;
    }
    return s;
}

static inline bool glue_snapshot_valid(const GlueSnapshot *s)
{
    return s && s->magic == GLUE_SNAPSHOT_MAGIC && s->size == (uint32_t)sizeof(ModelInstance);
}

/* Deserialise bytes into a new snapshot; NULL if they are not a snapshot of this model. */
static inline GlueSnapshot *glue_snapshot_from_bytes(const void *bytes, size_t size)
{
    if (!bytes || size != sizeof(GlueSnapshot)) {
        return NULL;
    }
    GlueSnapshot *s = malloc(sizeof(GlueSnapshot));
    if (!s) {
        return NULL;
    }
    memcpy(s, bytes, sizeof(GlueSnapshot));
    if (!glue_snapshot_valid(s)) {
        free(s);
        return NULL;
    }
    return s;
}

/* ---- the FMU-state functions of both glues: NULL on success, else why not ---------------- */

/* Copy the instance into *state (overwriting a snapshot the caller got earlier). */
static inline const char *glue_get_state(const ModelInstance *m, void **state)
{
    if (!state) {
        return "NULL pointer argument";
    }
    GlueSnapshot *s = *state;
    if (s && glue_snapshot_valid(s)) {
        s->state = *m;
        return NULL;
    }
    s = glue_snapshot_new(m);
    if (!s) {
        return "out of memory";
    }
    *state = s;
    return NULL;
}

static inline const char *glue_set_state(ModelInstance *m, const void *state)
{
    const GlueSnapshot *s = state;
    if (!glue_snapshot_valid(s)) {
        return "not an FMU state of this model";
    }
    *m = s->state;
    return NULL;
}

static inline void glue_free_state(void **state)
{
    if (state) {
        free(*state);
        *state = NULL;
    }
}

static inline const char *glue_state_size(const void *state, size_t *size)
{
    if (!glue_snapshot_valid(state) || !size) {
        return "invalid FMU state or size pointer";
    }
    *size = sizeof(GlueSnapshot);
    return NULL;
}

static inline const char *glue_serialize_state(const void *state, void *bytes, size_t size)
{
    if (!glue_snapshot_valid(state) || !bytes || size < sizeof(GlueSnapshot)) {
        return "invalid FMU state or buffer too small";
    }
    memcpy(bytes, state, sizeof(GlueSnapshot));
    return NULL;
}

/* A snapshot from serialised bytes into *state (reusing a snapshot the caller got earlier). */
static inline const char *glue_deserialize_state(const void *bytes, size_t size, void **state)
{
    GlueSnapshot *s = glue_snapshot_from_bytes(bytes, size);
    if (!s || !state) {
        free(s);
        return "the bytes are not an FMU state of this model";
    }
    if (glue_snapshot_valid(*state)) {
        memcpy(*state, s, sizeof(GlueSnapshot));
        free(s);
    } else {
        *state = s;
    }
    return NULL;
}

#endif /* GLUE_H */
