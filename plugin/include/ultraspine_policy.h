/*
 * ultraspine_policy.h: the C ABI of UltraSpine policy plugins.
 *
 * A plugin is a shared library (.so) that exports the five functions below. UltraSpine loads
 * it at run time (`ultraspine bench --policy plugin:PATH.so`, or `PluginPolicy::load` in
 * Rust) and calls it once per control step, exactly like a built-in controller:
 *
 *   ultraspine_policy_abi_version()   must return ULTRASPINE_POLICY_ABI_VERSION; a plugin
 *                                     built against another version is refused.
 *   ultraspine_policy_dimensions()    the (n_states, n_cables) the plugin supports; 0 means
 *                                     "any". A plugin whose dimensions do not match the task
 *                                     is refused before it is created.
 *   ultraspine_policy_create()        one policy instance for one task; NULL on failure, with
 *                                     a NUL-terminated message written to `error`.
 *   ultraspine_policy_reset()         start an episode; `seed` drives any randomness.
 *   ultraspine_policy_act()           the rest lengths for the next control period.
 *   ultraspine_policy_destroy()       free the instance.
 *
 * Units: SI (m, s, rad). State layout: 2D [x, z, theta, dx, dz, dtheta]; 3D per moving
 * vertebra [x y z T G P dx dy dz dT dG dP], bottom vertebra first. Inputs: the absolute rest
 * length of every cable, m, in the model's cable order.
 *
 * Threading: one instance is used from one thread at a time; different instances may be used
 * from different threads. Every pointer passed in stays valid only for the duration of the
 * call (copy what must be kept; `ultraspine_policy_create` must copy the task arrays).
 * Return codes: 0 = success; any other value = failure.
 *
 * A failure ends the episode: a non-zero return from act (or from the reset before it), or a
 * rest length that is NaN, infinite or not positive, stops the run at that control step with
 * an error naming the plugin, the step and the reason ("act returned error code 2", "act
 * returned a non-finite rest length: cable 3 is NaN m"); `ultraspine bench` records that
 * policy's run as failed (status "failed", the reason in "error", exit code 1), exactly as for
 * a Python policy that raises or returns NaN. UltraSpine does not substitute an input for a
 * plugin that did not give one: a benchmark score must be the plugin's own. (The built-in MPCs
 * are different: an unsolved QP is part of their documented behaviour, they answer with their
 * fallback input and the step is counted in "solver_failures". A plugin that wants that
 * behaviour implements its own fallback and returns 0.) Positive rest lengths outside the
 * cables' range are applied as given.
 */
#ifndef ULTRASPINE_POLICY_H
#define ULTRASPINE_POLICY_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define ULTRASPINE_POLICY_ABI_VERSION 1u

/* The task a policy instance is created for. Arrays are row-major, one row per sample. */
typedef struct UltraspineTask {
    uint32_t n_states;              /* length of a state vector */
    uint32_t n_cables;              /* length of a rest-length vector */
    uint32_t n_vertebrae;           /* moving vertebrae (2D: 1) */
    uint32_t n_steps;               /* control steps of an episode */
    uint32_t n_samples;             /* rows of the two reference arrays (>= n_steps + 1) */
    double control_period;          /* s */
    const double *reference_states; /* n_samples x n_states */
    const double *reference_inputs; /* n_samples x n_cables: inverse-statics rest lengths, m */
    const double *initial_rest_lengths; /* n_cables, m: the input before the first action */
    const char *task_name;          /* e.g. "bend2d", NUL-terminated */
} UltraspineTask;

typedef struct UltraspinePolicy UltraspinePolicy; /* opaque to UltraSpine */

uint32_t ultraspine_policy_abi_version(void);
void ultraspine_policy_dimensions(uint32_t *n_states, uint32_t *n_cables);
UltraspinePolicy *ultraspine_policy_create(const UltraspineTask *task, char *error, size_t error_len);
int32_t ultraspine_policy_reset(UltraspinePolicy *policy, uint64_t seed);
int32_t ultraspine_policy_act(UltraspinePolicy *policy, uint32_t step, const double *state, uint32_t n_states,
                              double *rest_lengths, uint32_t n_cables);
void ultraspine_policy_destroy(UltraspinePolicy *policy);

#ifdef __cplusplus
}
#endif

#endif /* ULTRASPINE_POLICY_H */
