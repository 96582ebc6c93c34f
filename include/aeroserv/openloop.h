/**
 * @file openloop.h
 * @brief An open-loop run of the typical section: the free response of a flow, a structure
 *        and a deformer coupled, from an initial displacement or velocity, with its history,
 *        its checkpoint and the classification of its pitch response (docs/aeroelastic-runs.md).
 *
 * What `aeroserv openloop` and each run of `aeroserv flutter` do, for a C program: the time
 * step is chosen from the pitch period (dual time: `steps_per_period`, 64 by default;
 * explicit: the stable step of the flow, refused when asked for a larger one), the coupled
 * system is created about the deformer's pivot and hinge (the one source of both), the
 * initial state is set, and every step appends a row to the history. Units are those of
 * docs/theory.md §1: flow time c/a_inf, h/b, radians.
 *
 * Thread safety: one run serves one thread at a time; its const getters may run
 * concurrently. The borrowed handles must not be used elsewhere during the run.
 */
#ifndef AEROSERV_OPENLOOP_H
#define AEROSERV_OPENLOOP_H

#include <stddef.h>

#include "aeroserv/common.h"
#include "aeroserv/coupled.h"
#include "aeroserv/identify.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Opaque open-loop run. */
typedef struct aeroserv_openloop aeroserv_openloop;

/** @brief Parameters of aeroserv_openloop_create(). Initialise with aeroserv_openloop_params_init(). */
typedef struct aeroserv_openloop_params {
    size_t struct_size;              /**< set by params_init */
    aeroserv_flow *flow;             /**< flow (borrowed; its state is the initial flow) */
    aeroserv_structure *structure;   /**< structure (borrowed; 2 or 3 DOF) */
    aeroserv_deformer *deformer;     /**< deformer of the flow's mesh (borrowed); its pivot is the elastic
                                          axis and its hinge the flap hinge of the coupled system */
    int scheme;                      /**< AEROSERV_COUPLED_DUAL (default) or AEROSERV_COUPLED_EXPLICIT */
    long steps_per_period;           /**< steps per pitch period 2 pi/omega_alpha; 0 (default): 64 in dual time,
                                          the flow's stable step with the explicit scheme */
    double periods;                  /**< run length in pitch periods (default 15) */
    int dual_max_inner;              /**< dual: inner iterations at most (default 30 since 0.3; 50 before) */
    double dual_orders;              /**< dual: inner residual drop, orders (default 4 since 0.3; 2 before) */
    int dual_scheme;                 /**< dual: AEROSERV_STEADY_NEWTON (default since 0.3) or AEROSERV_STEADY_LUSGS */
    double dual_cfl;                 /**< dual: pseudo-time CFL number (default 1000) */
    double q0[3];                    /**< initial h/b, alpha, beta (rad); beta only with 3 DOF (default 0) */
    double qdot0[3];                 /**< initial velocities per flow time: d(h/b)/dt, dalpha/dt, dbeta/dt (default 0;
                                          the paper's dh/dt = -0.02 c omega_alpha is d(h/b)/dt = -0.04 omega_alpha,
                                          omega_alpha from aeroserv_structure_get_omega_alpha(); before 0.3 these
                                          were per unit omega_alpha t) */
    aeroserv_log_fn log;             /**< optional log callback */
    void *log_user;                  /**< its user pointer */
    char *error_text;                /**< optional buffer for a failed create's message */
    size_t error_text_size;          /**< its size */
    int dual_start;                  /**< dual: where each step's inner iterations start, enum aeroserv_dual_start (flow.h;
                                          default AEROSERV_DUAL_START_EXTRAPOLATED; docs/theory.md §7.4) @since 0.3 */
    int dual_halvings;               /**< dual: a step that stops at dual_max_inner short of dual_orders is
                                          redone as two half steps, this deep at most, 0..4 (default 3; 0: the
                                          step is kept); aeroserv_coupled_params.dual_halvings,
                                          docs/theory.md §7.7 @since 0.3 */
} aeroserv_openloop_params;

/** @brief One row of the history: the state after a step (row 0: the initial state). */
typedef struct aeroserv_openloop_row {
    double t;      /**< flow time */
    double h;      /**< plunge h/b */
    double alpha;  /**< pitch, rad */
    double beta;   /**< flap, rad */
    double cl;     /**< lift coefficient */
    double cm;     /**< moment coefficient about the elastic axis */
    double ch;     /**< hinge-moment coefficient */
} aeroserv_openloop_row;

/** @brief What the run did, and the classification of its pitch history. */
typedef struct aeroserv_openloop_result {
    size_t struct_size;                 /**< set by the caller to sizeof; the library writes only fields inside it */
    long steps;                         /**< steps done */
    long inner_total;                   /**< dual: inner iterations of all steps */
    long unconverged;                   /**< dual: steps that stopped at dual_max_inner short of dual_orders */
    int classified;                     /**< 1 if the record was long enough to classify */
    aeroserv_response_kind kind;        /**< decaying, growing, limit cycle, divergence, neutral, unknown */
    aeroserv_damping_estimate dominant; /**< dominant mode: zeta, omega in units of omega_alpha */
    double lco_amplitude;               /**< limit cycle: pitch amplitude, rad */
    int unstable;                       /**< the verdict (see verdict): 1 unstable, 0 stable (since 0.3 from
                                             every mode when @ref modal_classified, before from the pitch
                                             history alone); after a breakdown see @ref breakdown_growing
                                             (1, or -1: no verdict) */
    int modal_classified;               /**< 1 if @ref modal is set (since 0.3) */
    aeroserv_modal_response modal;      /**< every structural mode (in vacuo, aeroserv_structure_get_frequencies):
                                             aeroserv_identify_classify_modes() of the h/b, alpha (, beta)
                                             history, time in 1/omega_alpha; the transient and its end state
                                             apart (since 0.3) */
    int verdict_modal;                  /**< 1: the verdict is the modes' (modal.dominant decides), 0: the pitch
                                             history's (kind, dominant) (since 0.3) */
    aeroserv_response_kind verdict;     /**< the verdict in a word: with the modes
                                             (aeroserv_identify_modal_verdict()), unstable: GROWING, LIMIT_CYCLE
                                             (the modal classification's end state) or DIVERGENCE; stable:
                                             DECAYING, or NEUTRAL when |verdict_zeta| <= 1e-3; without them
                                             @ref kind (since 0.3) */
    double verdict_zeta;                /**< the deciding damping ratio (the least stable aeroelastic mode's,
                                             docs/identify.md "The verdict"); else dominant.zeta. What a flutter
                                             search interpolates (since 0.3) */
    double verdict_omega;               /**< its frequency, omega/omega_alpha (since 0.3) */
    int breakdown;                      /**< 1: a step failed and the record ends at it (aeroserv_openloop_last_error()
                                             says why: a negative density, an inverted cell of the deformed grid);
                                             the fields above describe the record up to it (since 0.3) */
    int breakdown_growing;              /**< with breakdown: 1 when the record was growing before it (the verdict
                                             above is growing, a limit cycle or divergence, or the peak |alpha| or
                                             |h/b| over the record's last quarter is at least five times that over
                                             its first quarter, over at least half a pitch period): the run counts
                                             unstable, @ref unstable is 1. 0: the breakdown says nothing about
                                             stability and @ref unstable is -1 (what aeroserv_flutter_search_feed()
                                             takes as a failed run) (since 0.3) */
    long halved;                        /**< dual: steps (or halves) that stopped at the cap and were redone as
                                             two halves (dual_halvings; this process) (since 0.3) */
} aeroserv_openloop_result;

/** @brief Called by aeroserv_openloop_run() after every step; non-zero stops the run. */
typedef int (*aeroserv_openloop_step_fn)(void *user, const aeroserv_openloop *run, long step);

/** @brief Defaults. @param[out] p parameters. @since 0.3 */
AEROSERV_API void aeroserv_openloop_params_init(aeroserv_openloop_params *p);

/**
 * @brief Create the run: choose the time step, couple the handles, set the initial state,
 *        record row 0.
 * @param[in] p parameters. @param[out] out new run, NULL on failure.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (a missing handle); AEROSERV_ERR_OUT_OF_RANGE
 *         (periods, steps_per_period, the inner settings; `steps_per_period = N: the time step
 *         ... exceeds the explicit stability limit ...` for an explicit step above the stable
 *         one; too many steps); a refusal of aeroserv_coupled_create(); AEROSERV_ERR_NO_MEMORY.
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_openloop_create(const aeroserv_openloop_params *p, aeroserv_openloop **out);

/** @brief Destroy (NULL accepted); the borrowed handles are not touched. @param[in] r run. @since 0.3 */
AEROSERV_API void aeroserv_openloop_destroy(aeroserv_openloop *r);

/** @brief Latest failure text. @param[in] r run. @since 0.3 */
AEROSERV_API const char *aeroserv_openloop_last_error(const aeroserv_openloop *r);

/**
 * @brief One step (the next of aeroserv_openloop_get_total_steps()).
 * @return AEROSERV_OK; AEROSERV_ERR_STATE (the run is complete, or a step failed before);
 *         a failure of the coupled step, with the step and its phase in the message (the
 *         history up to it is kept).
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_openloop_step(aeroserv_openloop *r);

/**
 * @brief Step to the end, calling @p fn (optional) after every step; a non-zero return stops
 *        the run early (AEROSERV_OK; it can be continued by another call).
 * @return AEROSERV_OK; the failure of a step (see aeroserv_openloop_step()).
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_openloop_run(aeroserv_openloop *r, aeroserv_openloop_step_fn fn, void *user);

/** @brief Steps per pitch period of the run. @since 0.3 */
AEROSERV_API long aeroserv_openloop_get_steps_per_period(const aeroserv_openloop *r);
/** @brief Steps of the whole run (periods × steps per period). @since 0.3 */
AEROSERV_API long aeroserv_openloop_get_total_steps(const aeroserv_openloop *r);
/** @brief Steps done (0 after create; the checkpoint's step after a restart). @since 0.3 */
AEROSERV_API long aeroserv_openloop_get_step_count(const aeroserv_openloop *r);
/** @brief The time step, flow time. @since 0.3 */
AEROSERV_API double aeroserv_openloop_get_dt(const aeroserv_openloop *r);
/** @brief The flow's explicit stable step when the run was created, flow time. @since 0.3 */
AEROSERV_API double aeroserv_openloop_get_stable_dt(const aeroserv_openloop *r);
/** @brief omega_alpha of the structure, per flow time. @since 0.3 */
AEROSERV_API double aeroserv_openloop_get_omega_alpha(const aeroserv_openloop *r);
/** @brief The coupled system the run steps (borrowed, alive as long as the run). @since 0.3 */
AEROSERV_API aeroserv_coupled *aeroserv_openloop_get_coupled(const aeroserv_openloop *r);

/**
 * @brief Row @p step of the history (0 .. aeroserv_openloop_get_step_count()).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL); AEROSERV_ERR_OUT_OF_RANGE (not recorded).
 * @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_openloop_get_row(const aeroserv_openloop *r, long step,
                                                       aeroserv_openloop_row *row);

/**
 * @brief How the inner iterations of step @p step (1 .. the steps done) went: the record to
 *        find the steps that stopped at the cap (step 0, and the steps before a restart,
 *        have known = 0).
 * @param[in] r run. @param[in] step step number. @param[out] sc record (set sc->struct_size first).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, struct_size too small);
 *         AEROSERV_ERR_OUT_OF_RANGE (a step not done).
 * @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_openloop_get_step_convergence(const aeroserv_openloop *r, long step,
                                                                    aeroserv_step_convergence *sc);

/**
 * @brief What the run did so far, and the classification of its pitch history
 *        (aeroserv_identify_classify() on the history, decimated to at most about 64 samples
 *        per pitch period) and of every mode; also after a failed step (a breakdown), whose
 *        record counts unstable when it was growing (@ref aeroserv_openloop_result::breakdown_growing),
 *        so that a flutter search goes on past a run that broke down in its flutter.
 * @param[in] r run. @param[out] res result (set res->struct_size first).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, struct_size too small); AEROSERV_ERR_NO_MEMORY.
 * @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_openloop_get_result(const aeroserv_openloop *r, aeroserv_openloop_result *res);

/**
 * @brief Write a checkpoint: the coupled checkpoint of aeroserv_checkpoint_write() whose user
 *        blob holds the run's history and counters, little-endian (docs/checkpoint.md);
 *        written atomically.
 * @return AEROSERV_OK; a failure of aeroserv_checkpoint_write().
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_openloop_checkpoint_write(aeroserv_openloop *r, const char *path);

/**
 * @brief Continue from a checkpoint of a run of the same set-up (mesh, step, steps per
 *        period; its step at most this run's total); nothing changes when it is refused.
 * @return AEROSERV_OK; the refusals of aeroserv_checkpoint_read(); AEROSERV_ERR_PARSE (not an
 *         open-loop checkpoint); AEROSERV_ERR_SIZE_MISMATCH (another step, steps per period, or
 *         a longer run), each with a message naming the file.
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_openloop_checkpoint_read(aeroserv_openloop *r, const char *path);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_OPENLOOP_H */
