/*
 * An example third-party controller as an UltraSpine policy plugin: the inverse-statics
 * reference input plus a PD correction of every vertebra's height. A vertebra below its
 * reference shortens all the cables that hold it (and lengthens them when above), in
 * proportion to the height and height-rate errors. Build:
 *
 *   cc -shared -fPIC -O2 -I plugin/include plugin/examples/pd_policy.c -o pd_policy.so
 *
 * -DPD_WRONG_ABI and -DPD_WRONG_DIMS build deliberately incompatible plugins, and (for tests)
 * -DPD_FAIL_AT_STEP=k one whose act returns an error code at step k, -DPD_NAN_AT_STEP=k and
 * -DPD_NEGATIVE_AT_STEP=k one that answers a NaN or a negative rest length there, and
 * -DPD_FAIL_RESET one whose reset fails. Each makes the episode fail at that step.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ultraspine_policy.h"

struct UltraspinePolicy {
    UltraspineTask task; /* scalars; the arrays below are our own copies */
    double *reference_states;
    double *reference_inputs;
    double kp, kd;        /* m of rest length per m of height error, per m/s */
    uint32_t dof;         /* 3 (2D) or 6 (3D) */
    uint32_t z_index;     /* index of z in a vertebra's coordinates */
};

uint32_t ultraspine_policy_abi_version(void) {
#ifdef PD_WRONG_ABI
    return ULTRASPINE_POLICY_ABI_VERSION + 41u;
#else
    return ULTRASPINE_POLICY_ABI_VERSION;
#endif
}

void ultraspine_policy_dimensions(uint32_t *n_states, uint32_t *n_cables) {
#ifdef PD_WRONG_DIMS
    *n_states = 7;
    *n_cables = 5;
#else
    *n_states = 0; /* any model */
    *n_cables = 0;
#endif
}

UltraspinePolicy *ultraspine_policy_create(const UltraspineTask *task, char *error, size_t error_len) {
    if (task->n_samples < 1 || task->n_vertebrae < 1 || task->n_states % (2 * task->n_vertebrae) != 0) {
        snprintf(error, error_len, "pd_policy: inconsistent task dimensions");
        return NULL;
    }
    UltraspinePolicy *p = calloc(1, sizeof *p);
    size_t ns = (size_t)task->n_samples * task->n_states, nu = (size_t)task->n_samples * task->n_cables;
    p->reference_states = malloc(ns * sizeof(double));
    p->reference_inputs = malloc(nu * sizeof(double));
    if (!p->reference_states || !p->reference_inputs) {
        snprintf(error, error_len, "pd_policy: out of memory");
        free(p->reference_states);
        free(p->reference_inputs);
        free(p);
        return NULL;
    }
    memcpy(p->reference_states, task->reference_states, ns * sizeof(double));
    memcpy(p->reference_inputs, task->reference_inputs, nu * sizeof(double));
    p->task = *task;
    p->task.reference_states = NULL;
    p->task.reference_inputs = NULL;
    p->task.initial_rest_lengths = NULL;
    p->task.task_name = NULL;
    p->dof = task->n_states / (2 * task->n_vertebrae);
    p->z_index = p->dof == 3 ? 1 : 2;
    p->kp = 0.5;
    p->kd = 0.002;
    return p;
}

int32_t ultraspine_policy_reset(UltraspinePolicy *policy, uint64_t seed) {
    (void)policy;
    (void)seed; /* deterministic */
#ifdef PD_FAIL_RESET
    return 3;
#else
    return 0;
#endif
}

int32_t ultraspine_policy_act(UltraspinePolicy *p, uint32_t step, const double *state, uint32_t n_states,
                              double *rest_lengths, uint32_t n_cables) {
    if (n_states != p->task.n_states || n_cables != p->task.n_cables) return 1;
#ifdef PD_FAIL_AT_STEP
    if (step == PD_FAIL_AT_STEP) return 2;
#endif
    uint32_t k = step < p->task.n_samples ? step : p->task.n_samples - 1;
    const double *x_ref = p->reference_states + (size_t)k * n_states;
    const double *u_ref = p->reference_inputs + (size_t)k * n_cables;
    uint32_t per_vertebra = n_cables / p->task.n_vertebrae;
    for (uint32_t j = 0; j < n_cables; ++j) {
        uint32_t b = j / per_vertebra; /* the vertebra this cable holds from below */
        uint32_t off = 2 * p->dof * b;
        double e = x_ref[off + p->z_index] - state[off + p->z_index];
        double de = x_ref[off + p->dof + p->z_index] - state[off + p->dof + p->z_index];
        double u = u_ref[j] - p->kp * e - p->kd * de;
        rest_lengths[j] = u > 1e-3 ? u : 1e-3; /* rest lengths stay positive */
    }
#ifdef PD_NAN_AT_STEP
    if (step == PD_NAN_AT_STEP) rest_lengths[n_cables - 1] = NAN;
#endif
#ifdef PD_NEGATIVE_AT_STEP
    if (step == PD_NEGATIVE_AT_STEP) rest_lengths[0] = -0.01;
#endif
    return 0;
}

void ultraspine_policy_destroy(UltraspinePolicy *p) {
    if (!p) return;
    free(p->reference_states);
    free(p->reference_inputs);
    free(p);
}
