/**
 * @file forced.h
 * @brief A forced-motion run: prescribed pitch, plunge and flap oscillations of the airfoil
 *        on a deforming mesh, with the load history and its harmonic analysis per cycle
 *        (docs/aeroelastic-runs.md, "Forced motion"; the AGARD CT cases, the paper's Figs 5-6).
 *
 * The motion, with t counted from the start of the run (flow time c/a_inf):
 *   alpha(t) = alpha0 + alpha1 sin(omega t)       (pitch, nose up, about the deformer's pivot)
 *   h(t)/b   = h1 sin(omega t + phase_h)          (plunge, positive down)
 *   beta(t)  = beta0 + beta1 sin(omega t + phase_beta)   (flap, about the deformer's hinge)
 * Angles in radians, h in semichords (docs/theory.md §1). The reduced frequency of the case
 * files, k = omega b / U_inf, gives omega = 2 k M.
 *
 * Use: aeroserv_forced_create() moves the grid to the motion's starting position and sets
 * the flow to the freestream; solve the steady flow there if wanted (aeroserv_flow_solve_steady
 * on the borrowed flow), then aeroserv_forced_begin() chooses the time step and
 * aeroserv_forced_step() / aeroserv_forced_run() advance it, one history row per step.
 *
 * Thread safety: one run serves one thread at a time; its const getters may run
 * concurrently. The borrowed flow and deformer must not be used elsewhere during the run.
 */
#ifndef AEROSERV_FORCED_H
#define AEROSERV_FORCED_H

#include <stddef.h>

#include "aeroserv/common.h"
#include "aeroserv/coupled.h"
#include "aeroserv/deform.h"
#include "aeroserv/flow.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Opaque forced-motion run. */
typedef struct aeroserv_forced aeroserv_forced;

/** @brief Parameters of aeroserv_forced_create(). Initialise with aeroserv_forced_params_init(). */
typedef struct aeroserv_forced_params {
    size_t struct_size;            /**< set by params_init */
    aeroserv_flow *flow;           /**< flow (borrowed; reset to the freestream at create); its moment
                                        and hinge points of create (aeroserv_flow_get_body_points) move
                                        with the airfoil */
    aeroserv_deformer *deformer;   /**< deformer of the flow's mesh (borrowed); its pivot and hinge are the
                                        motion's; its hinge must be the flow's */
    double omega;                  /**< circular frequency, rad per flow time, > 0 */
    double alpha0;                 /**< pitch mean, rad (default 0) */
    double alpha1;                 /**< pitch amplitude, rad (default 0) */
    double h1;                     /**< plunge amplitude h/b (default 0) */
    double phase_h;                /**< plunge phase, rad (default 0) */
    double beta0;                  /**< flap mean, rad (default 0) */
    double beta1;                  /**< flap amplitude, rad (default 0) */
    double phase_beta;             /**< flap phase, rad (default 0) */
    int scheme;                    /**< AEROSERV_COUPLED_DUAL (default) or AEROSERV_COUPLED_EXPLICIT */
    long steps_per_cycle;          /**< 0 (default): 64 in dual time, the stable step with the explicit scheme */
    long cycles;                   /**< cycles to run, >= 1 (default 3) */
    int dual_max_inner;            /**< dual: inner iterations at most (default 30 since 0.3; 50 before) */
    double dual_orders;            /**< dual: inner residual drop, orders (default 4 since 0.3; 2 before) */
    int dual_scheme;               /**< dual: AEROSERV_STEADY_NEWTON (default since 0.3) or AEROSERV_STEADY_LUSGS */
    double dual_cfl;               /**< dual: pseudo-time CFL number (default 1000) */
    aeroserv_log_fn log;           /**< optional log callback */
    void *log_user;                /**< its user pointer */
    char *error_text;              /**< optional buffer for a failed create's message */
    size_t error_text_size;        /**< its size */
    const char **error_field;      /**< optional: the refused member's name (see aeroserv_case_key_of) */
    int dual_start;                /**< dual: where each step's inner iterations start, enum aeroserv_dual_start (flow.h;
                                        default AEROSERV_DUAL_START_EXTRAPOLATED; docs/theory.md §7.4) @since 0.3 */
    int dual_halvings;             /**< dual: a step that stops at dual_max_inner short of dual_orders is redone
                                        as two half steps (variable-step BDF2), this deep at most, 0..4 (default 3;
                                        0: the step is kept); docs/theory.md §7.7 @since 0.3 */
} aeroserv_forced_params;

/** @brief One row of the history: the motion and the loads after a step. */
typedef struct aeroserv_forced_row {
    double t;      /**< flow time since the start */
    double alpha;  /**< pitch, rad */
    double h;      /**< plunge h/b */
    double beta;   /**< flap, rad */
    double cl;     /**< lift coefficient */
    double cd;     /**< drag coefficient */
    double cm;     /**< moment coefficient about the moving moment point */
    double ch;     /**< hinge-moment coefficient */
} aeroserv_forced_row;

/** @brief First harmonic of a load over one cycle: y = mean + amplitude sin(omega t + phase). */
typedef struct aeroserv_forced_harmonic {
    double mean;       /**< mean over the cycle */
    double amplitude;  /**< first-harmonic amplitude */
    double phase;  /**< rad in (-pi, pi], relative to the motion's reference (see aeroserv_forced_cycle) */
} aeroserv_forced_harmonic;

/** @brief The harmonic analysis of one cycle. */
typedef struct aeroserv_forced_cycle {
    size_t struct_size;           /**< set by the caller to sizeof; the library writes only fields inside it */
    long cycle;                   /**< 0-based */
    int reference;                /**< the phase reference: 0 alpha(t), 1 h(t)/b, 2 beta(t) (the first that moves) */
    aeroserv_forced_harmonic cl;  /**< lift coefficient */
    aeroserv_forced_harmonic cm;  /**< moment coefficient */
    aeroserv_forced_harmonic ch;  /**< hinge-moment coefficient */
} aeroserv_forced_cycle;

/** @brief Defaults. @param[out] p parameters. @since 0.3 */
AEROSERV_API void aeroserv_forced_params_init(aeroserv_forced_params *p);

/**
 * @brief Create the run: move the grid to the motion's position at t = 0 (the flap springs
 *        converged), set the flow to the freestream there and the moment and hinge points.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (a missing handle); AEROSERV_ERR_OUT_OF_RANGE
 *         (omega, a motion value not finite, cycles, steps_per_cycle, the inner settings);
 *         a failure of the deformer or the flow at the starting position; AEROSERV_ERR_NO_MEMORY.
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_forced_create(const aeroserv_forced_params *p, aeroserv_forced **out);

/** @brief Destroy (NULL accepted); the borrowed handles are not touched. @since 0.3 */
AEROSERV_API void aeroserv_forced_destroy(aeroserv_forced *r);

/** @brief Latest failure text. @since 0.3 */
AEROSERV_API const char *aeroserv_forced_last_error(const aeroserv_forced *r);

/**
 * @brief Choose the time step from the flow as it is now (after an optional steady solve)
 *        and allocate the history; called by the first step when not called before.
 * @return AEROSERV_OK; AEROSERV_ERR_STATE (already begun); AEROSERV_ERR_OUT_OF_RANGE
 *         (`steps_per_cycle = N: ... exceeds the explicit stability limit`, or too many steps:
 *         at most 2e7); AEROSERV_ERR_NO_MEMORY.
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_forced_begin(aeroserv_forced *r);

/**
 * @brief One step of the motion.
 * @return AEROSERV_OK (dual time: also when the inner iterations stopped at the cap; they
 *         are counted, aeroserv_forced_get_unconverged()); AEROSERV_ERR_STATE (the run is
 *         complete, or a step failed before); a failure of the flow step or the deformer,
 *         with the step and the phase in the message (the history up to it is kept).
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_forced_step(aeroserv_forced *r);

/** @brief Called by aeroserv_forced_run() after every step; non-zero stops the run. */
typedef int (*aeroserv_forced_step_fn)(void *user, const aeroserv_forced *run, long step);

/** @brief Step to the end, calling @p fn (optional) after every step. @since 0.3 */
AEROSERV_API aeroserv_status aeroserv_forced_run(aeroserv_forced *r, aeroserv_forced_step_fn fn, void *user);

/** @brief Steps per cycle (0 before aeroserv_forced_begin()). @since 0.3 */
AEROSERV_API long aeroserv_forced_get_steps_per_cycle(const aeroserv_forced *r);
/** @brief Steps of the whole run (0 before aeroserv_forced_begin()). @since 0.3 */
AEROSERV_API long aeroserv_forced_get_total_steps(const aeroserv_forced *r);
/** @brief Steps done. @since 0.3 */
AEROSERV_API long aeroserv_forced_get_step_count(const aeroserv_forced *r);
/** @brief The time step, flow time (0 before aeroserv_forced_begin()). @since 0.3 */
AEROSERV_API double aeroserv_forced_get_dt(const aeroserv_forced *r);
/** @brief The flow's explicit stable step at aeroserv_forced_begin(), flow time. @since 0.3 */
AEROSERV_API double aeroserv_forced_get_stable_dt(const aeroserv_forced *r);
/** @brief Dual time: inner iterations of all steps. @since 0.3 */
AEROSERV_API long aeroserv_forced_get_inner_total(const aeroserv_forced *r);
/** @brief Dual time: steps that stopped at dual_max_inner short of dual_orders. @since 0.3 */
AEROSERV_API long aeroserv_forced_get_unconverged(const aeroserv_forced *r);

/** @brief Dual-time steps (or halves) that stopped at the inner cap and were redone as two
 *         halves (dual_halvings). @param[in] r run (NULL: 0). @since 0.3 */
AEROSERV_API long aeroserv_forced_get_halved(const aeroserv_forced *r);
/** @brief Dual time: grid moves whose flap-spring solve (1e-10, at most 100 000 sweeps) stopped at
 *  its cap (the last sweep's grid is used). @since 0.3 */
AEROSERV_API long aeroserv_forced_get_spring_unconverged(const aeroserv_forced *r);

/**
 * @brief Row @p step of the history (1 .. aeroserv_forced_get_step_count()).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL); AEROSERV_ERR_OUT_OF_RANGE (not recorded).
 * @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_forced_get_row(const aeroserv_forced *r, long step, aeroserv_forced_row *row);

/**
 * @brief How the inner iterations of step @p step (1 .. aeroserv_forced_get_step_count())
 *        went: the record to find the steps that stopped at the cap.
 * @param[in] r run. @param[in] step step number. @param[out] sc record (set sc->struct_size first).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, struct_size too small);
 *         AEROSERV_ERR_OUT_OF_RANGE (not recorded).
 * @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_forced_get_step_convergence(const aeroserv_forced *r, long step,
                                                                  aeroserv_step_convergence *sc);

/**
 * @brief The first harmonic of C_l, C_m and C_h over cycle @p cycle (0-based; the steps
 *        cycle·N+1 .. (cycle+1)·N), by Fourier projection on the N samples of the cycle.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, struct_size too small);
 *         AEROSERV_ERR_OUT_OF_RANGE (the cycle is not complete).
 * @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_forced_get_cycle(const aeroserv_forced *r, long cycle,
                                                       aeroserv_forced_cycle *out);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_FORCED_H */
