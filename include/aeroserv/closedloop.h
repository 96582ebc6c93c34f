/**
 * @file closedloop.h
 * @brief A closed-loop run: the adaptive flutter-suppression loop (adaptive.h) around a flow,
 *        a structure and a deformer coupled, with its time step, its convergence accounting,
 *        its checkpoints and its envelope and verdict (docs/closed-loop.md).
 *
 * What `aeroserv closedloop` does for each of its runs (the closed loop, the open loop to
 * compare with, each seed of an ensemble), for a C program: the flow step is T_e divided by
 * the steps per sample (dual time: 8 by default; explicit: from the flow's stable step, a
 * larger one refused), the coupled system is created about the deformer's pivot and hinge,
 * the loop is created on it, and every step is counted (inner iterations, steps stopped at
 * the inner cap, flap-spring solves stopped at theirs). Checkpoints are written every
 * `checkpoint_every` steps and at the end; a run continues from one bit for bit. Units are
 * those of docs/theory.md §1: flow time c/a_inf, h/b, radians.
 *
 * The caller owns the handles and gives the flow its initial state (the steady flow about
 * the section at rest) before aeroserv_closedloop_create(); with the kinematic actuator the
 * structure has 2 DOF, with the servo 3 DOF and flap_servo (structure.h).
 *
 * Thread safety: one run serves one thread at a time; its const getters may run
 * concurrently. The borrowed handles must not be used elsewhere during the run.
 */
#ifndef AEROSERV_CLOSEDLOOP_H
#define AEROSERV_CLOSEDLOOP_H

#include <stddef.h>

#include "aeroserv/adaptive.h"
#include "aeroserv/common.h"
#include "aeroserv/coupled.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Opaque closed-loop run. */
typedef struct aeroserv_closedloop aeroserv_closedloop;

/** @brief Parameters of aeroserv_closedloop_create(). Initialise with aeroserv_closedloop_params_init(). */
typedef struct aeroserv_closedloop_params {
    size_t struct_size;                        /**< set by params_init */
    aeroserv_flow *flow;                       /**< flow (borrowed; its state is the initial flow) */
    aeroserv_structure *structure;             /**< structure (borrowed): 2 DOF, or 3 DOF with flap_servo */
    aeroserv_deformer *deformer;               /**< deformer of the flow's mesh (borrowed); its pivot is the
                                                    elastic axis and its hinge the flap hinge */
    const aeroserv_adaptive_params *adaptive;  /**< the loop's parameters (copied; required): its coupled,
                                                    structure, dt and open_loop are set by the run, its
                                                    max_samples is the run's length in samples, its log
                                                    callback is replaced by this struct's */
    int open_loop;                             /**< 1: the open loop (commands 0, the same disturbance) */
    int scheme;                                /**< AEROSERV_COUPLED_DUAL (default) or AEROSERV_COUPLED_EXPLICIT */
    long steps_per_sample;                     /**< flow steps per T_e; 0 (default): 8 in dual time, with the
                                                    explicit scheme the fewest within the flow's stable step */
    int dual_max_inner;                        /**< dual: inner iterations at most (default 30 since 0.3; 50 before) */
    double dual_orders;                        /**< dual: inner residual drop, orders (default 4 since 0.3; 2 before) */
    int dual_scheme;                           /**< dual: AEROSERV_STEADY_NEWTON (default since 0.3) or AEROSERV_STEADY_LUSGS */
    double dual_cfl;                           /**< dual: pseudo-time CFL number (default 1000) */
    int dual_passes;                           /**< dual: coupling passes per step (default 1: staggered;
                                                    aeroserv_coupled_params.dual_passes) */
    const char *checkpoint_path;               /**< checkpoint file written during the run (NULL: none) */
    long checkpoint_every;                     /**< write it every this many steps and after the last (0: none) */
    aeroserv_log_fn log;                       /**< optional log callback (the loop's warnings) */
    void *log_user;                            /**< its user pointer */
    char *error_text;                          /**< optional buffer for a failed create's message */
    size_t error_text_size;                    /**< its size */
    /** Optional: on a refusal of one parameter, the name of the refused member of this struct,
     *  of aeroserv_adaptive_params (prefixed "adaptive."), or of the coupled system's
     *  parameters (prefixed "coupled."), a static string; else NULL. */
    const char **error_field;
    int dual_start;                            /**< dual: where each step's inner iterations start, enum aeroserv_dual_start (flow.h;
                                                    default AEROSERV_DUAL_START_EXTRAPOLATED; docs/theory.md §7.4) @since 0.3 */
    /** dual: a step that stops at dual_max_inner short of dual_orders is not taken but redone
     *  as two half steps, this deep at most, 0..4 (default 3; 0: the step is kept, as before);
     *  aeroserv_coupled_params.dual_halvings, docs/theory.md §7.7. The sampling, the filter and
     *  the controller do not see it. @since 0.3 */
    int dual_halvings;
} aeroserv_closedloop_params;

/** @brief What the run did so far. */
typedef struct aeroserv_closedloop_result {
    size_t struct_size;                  /**< set by the caller to sizeof; the library writes only fields inside it */
    long samples;                        /**< samples recorded */
    long steps;                          /**< flow steps done (with those before a restart) */
    long total_steps;                    /**< steps of the whole run (samples × steps per sample) */
    long restart_step;                   /**< steps restored from a checkpoint; -1: started afresh */
    long inner_total;                    /**< dual: inner iterations of all steps (with those before a restart) */
    long unconverged;                    /**< dual: steps that stopped at dual_max_inner short of dual_orders */
    long spring_unconverged;             /**< grid moves whose flap-spring solve stopped at its cap (this process) */
    aeroserv_adaptive_envelope envelope; /**< the pitch envelope and verdict of the record */
    aeroserv_adaptive_loads loads;       /**< what the actuator delivered */
    long halved;                         /**< dual: steps (or halves) that stopped at the cap and were redone as
                                              two halves (dual_halvings; this process) @since 0.3 */
} aeroserv_closedloop_result;

/** @brief Called by aeroserv_closedloop_run() after every step; non-zero stops the run. */
typedef int (*aeroserv_closedloop_step_fn)(void *user, const aeroserv_closedloop *run, long step);

/** @brief Defaults. @param[out] p parameters. @since 0.3 */
AEROSERV_API void aeroserv_closedloop_params_init(aeroserv_closedloop_params *p);

/**
 * @brief The flow steps per sampling time that aeroserv_closedloop_create() takes: @p
 *        steps_per_sample when > 0; else 8 in dual time, and with the explicit scheme the
 *        fewest whose step T_e/n is within @p dt_stable (read only then). Whether an explicit
 *        step is stable is not judged here (create refuses it).
 * @param[in] scheme AEROSERV_COUPLED_DUAL or AEROSERV_COUPLED_EXPLICIT.
 * @param[in] steps_per_sample >= 0. @param[in] t_e sampling time, flow time, > 0.
 * @param[in] dt_stable the flow's stable explicit step (aeroserv_flow_get_stable_dt()).
 * @param[out] nps the steps per sample.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, steps_per_sample < 0, t_e not > 0);
 *         AEROSERV_ERR_OUT_OF_RANGE (more than 1e8 steps per sample). @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_closedloop_choose_steps(int scheme, long steps_per_sample, double t_e,
                                                              double dt_stable, long *nps);

/**
 * @brief Create the run: choose the flow step, couple the handles, create the loop.
 * @param[in] p parameters. @param[out] out new run, NULL on failure.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (a missing handle or adaptive);
 *         AEROSERV_ERR_OUT_OF_RANGE (steps_per_sample, checkpoint_every, the inner settings;
 *         `steps_per_sample = N: the time step ... exceeds the explicit stability limit ...`;
 *         too many steps); a refusal of aeroserv_coupled_create() or aeroserv_adaptive_create();
 *         AEROSERV_ERR_NO_MEMORY.
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_closedloop_create(const aeroserv_closedloop_params *p,
                                                        aeroserv_closedloop **out);

/** @brief Destroy (NULL accepted); the borrowed handles are not touched. @param[in] r run. @since 0.3 */
AEROSERV_API void aeroserv_closedloop_destroy(aeroserv_closedloop *r);

/** @brief Latest failure text. @param[in] r run. @since 0.3 */
AEROSERV_API const char *aeroserv_closedloop_last_error(const aeroserv_closedloop *r);

/**
 * @brief One flow step of the loop, counted, and the checkpoint when one is due.
 * @return AEROSERV_OK; AEROSERV_ERR_STATE (the run is complete); a failure of the loop's step
 *         or of the checkpoint (the records up to it are kept; the loop's failure is sticky).
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_closedloop_step(aeroserv_closedloop *r);

/**
 * @brief Step to the end, calling @p fn (optional) after every step; a non-zero return stops
 *        the run early (AEROSERV_OK; it can be continued by another call).
 * @return AEROSERV_OK; the failure of a step (see aeroserv_closedloop_step()).
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_closedloop_run(aeroserv_closedloop *r, aeroserv_closedloop_step_fn fn,
                                                     void *user);

/**
 * @brief Continue from a checkpoint written by a run of the same configuration: the coupled
 *        system, the loop and the run's counts. Refused without a change (the loop's
 *        refusals, adaptive.h; `not of a closed-loop run` for a loop checkpoint with another
 *        application blob), except for a loop checkpoint whose blob has this run's size but
 *        not its tag: its state is taken before the tag is seen, so the run must be destroyed.
 * @param[in,out] r a run with no step done. @param[in] path the checkpoint.
 * @return AEROSERV_OK; AEROSERV_ERR_STATE (steps done already); the refusals of
 *         aeroserv_adaptive_checkpoint_read() (AEROSERV_ERR_SIZE_MISMATCH: the checkpoint holds
 *         more samples than the run); AEROSERV_ERR_PARSE.
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_closedloop_checkpoint_read(aeroserv_closedloop *r, const char *path);

/**
 * @brief Write a checkpoint of the run now (atomically), besides those of checkpoint_every.
 * @return AEROSERV_OK; the failure of aeroserv_adaptive_checkpoint_write(). @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_closedloop_checkpoint_write(aeroserv_closedloop *r, const char *path);

/**
 * @brief What the run did so far: counts, the envelope and verdict, the loads.
 * @param[in] r run. @param[out] res result (set res->struct_size first).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG. @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_closedloop_get_result(const aeroserv_closedloop *r,
                                                            aeroserv_closedloop_result *res);

/** @brief Flow steps per sampling time of the run. @since 0.3 */
AEROSERV_API long aeroserv_closedloop_get_steps_per_sample(const aeroserv_closedloop *r);
/** @brief The flow step, flow time. @since 0.3 */
AEROSERV_API double aeroserv_closedloop_get_dt(const aeroserv_closedloop *r);
/** @brief The flow's explicit stable step when the run was created, flow time. @since 0.3 */
AEROSERV_API double aeroserv_closedloop_get_stable_dt(const aeroserv_closedloop *r);
/** @brief The loop the run steps (borrowed, alive as long as the run): its records. @since 0.3 */
AEROSERV_API aeroserv_adaptive *aeroserv_closedloop_get_adaptive(const aeroserv_closedloop *r);
/** @brief The coupled system (borrowed, alive as long as the run). @since 0.3 */
AEROSERV_API aeroserv_coupled *aeroserv_closedloop_get_coupled(const aeroserv_closedloop *r);

/* ---- ensembles ---------------------------------------------------------------------------- */

/**
 * @defgroup closedloop_ensemble Closed-loop ensembles
 * An adaptive loop with saturation amplifies small differences, so one run of it is judged
 * by an ensemble: the same case run with N learning-excitation seeds
 * (aeroserv_adaptive_params.seed). The ensemble takes one run's result at a time, in any
 * order (from threads or MPI ranks), and gives the count of verdicts, the mean, spread,
 * standard error and range of the envelope figures, and the envelope's statistics per
 * pitch period (docs/closed-loop.md §4, "Ensembles"). What `aeroserv closedloop --seeds N` prints and
 * writes comes from it.
 * @{
 */

/** @brief Mean, spread and range of one figure over the members of an ensemble. */
typedef struct aeroserv_closedloop_stat {
    long n;           /**< members it is over */
    double mean;      /**< their mean (0 when n = 0) */
    double sd;        /**< sample standard deviation, n - 1 in the denominator (0 when n < 2) */
    double std_error; /**< sd / sqrt(n) (0 when n < 2) */
    double min;       /**< smallest (0 when n = 0) */
    double max;       /**< largest (0 when n = 0) */
} aeroserv_closedloop_stat;

/** @brief One run of an ensemble, as aeroserv_closedloop_ensemble_add() takes it. */
typedef struct aeroserv_closedloop_member {
    size_t struct_size;                  /**< set by the caller to sizeof */
    long seed;                           /**< its learning-excitation seed; unique in an ensemble */
    int failed;                          /**< 1: a step of the run failed; its envelope is that of the
                                              record up to the failure and its verdict is not counted */
    aeroserv_adaptive_envelope envelope; /**< aeroserv_closedloop_result.envelope */
    long steps;                          /**< flow steps done */
    long inner_total;                    /**< dual time: inner iterations of all steps */
    long unconverged;                    /**< dual time: steps that stopped at the inner cap */
    double wall_s;                       /**< the run's wall time, s (the caller's measure; summed only) */
    long n_periods;                      /**< entries of period_max */
    const double *period_max;            /**< max |alpha| per pitch period (aeroserv_adaptive_get_period_envelope()),
                                              rad; copied by add; from get_member, owned by the ensemble */
    long halved;                         /**< dual time: steps (or halves) at the inner cap redone as two halves
                                              (aeroserv_closedloop_result.halved) @since 0.3 */
} aeroserv_closedloop_member;

/** @brief The figures over an ensemble's members (aeroserv_closedloop_ensemble_get_summary()). */
typedef struct aeroserv_closedloop_ensemble_summary {
    size_t struct_size;        /**< set by the caller to sizeof; the library writes only fields inside it */
    long members;              /**< runs added */
    long suppressed;           /**< verdicts AEROSERV_ADAPTIVE_SUPPRESSED */
    long not_suppressed;       /**< verdicts AEROSERV_ADAPTIVE_NOT_SUPPRESSED */
    long undecided;            /**< verdicts UNDECIDED_EARLY or UNDECIDED_SHORT */
    long failed;               /**< runs with a failed step */
    long steps;                /**< flow steps, summed over all runs */
    long inner_total;          /**< inner iterations, summed over all runs */
    long unconverged;          /**< steps at the inner cap, summed over all runs */
    double wall_s;             /**< wall time, s, summed over all runs */
    /* over the runs that did not fail: */
    aeroserv_closedloop_stat before;          /**< envelope.before, rad */
    aeroserv_closedloop_stat first_after;     /**< envelope.first_after, rad */
    aeroserv_closedloop_stat last;            /**< envelope.last, rad */
    aeroserv_closedloop_stat last_over_first; /**< envelope.last / envelope.first_after */
    aeroserv_closedloop_stat t_half;          /**< envelope.t_half, pitch periods, over the runs that halved */
    long halved;               /**< steps (or halves) at the inner cap redone as two halves, summed over all runs
                                    @since 0.3 */
} aeroserv_closedloop_ensemble_summary;

/** @brief Opaque ensemble of closed-loop runs. */
typedef struct aeroserv_closedloop_ensemble aeroserv_closedloop_ensemble;

/**
 * @brief An empty ensemble.
 * @param[out] out new ensemble, NULL on failure.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL out); AEROSERV_ERR_NO_MEMORY. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_closedloop_ensemble_create(aeroserv_closedloop_ensemble **out);

/** @brief Destroy (NULL accepted). @param[in] e ensemble. @since 0.3 */
AEROSERV_API void aeroserv_closedloop_ensemble_destroy(aeroserv_closedloop_ensemble *e);

/** @brief Latest failure text. @param[in] e ensemble. @since 0.3 */
AEROSERV_API const char *aeroserv_closedloop_ensemble_last_error(const aeroserv_closedloop_ensemble *e);

/**
 * @brief Add one run (copied, its period_max too). Members are kept in the order of their
 *        seeds, whatever the order they come in, so the figures do not depend on it.
 * @param[in,out] e ensemble. @param[in] m the run.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, struct_size too small, n_periods < 0,
 *         period_max NULL with n_periods > 0, a seed already added, a non-finite figure);
 *         AEROSERV_ERR_NO_MEMORY. A refusal leaves the ensemble as it was. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_closedloop_ensemble_add(aeroserv_closedloop_ensemble *e,
                                                              const aeroserv_closedloop_member *m);

/**
 * @brief Add a run as it stands: its seed, its result's envelope and counts and its
 *        envelope per pitch period, read from @p run.
 * @param[in,out] e ensemble. @param[in] run the run (completed, stopped or failed).
 * @param[in] failed 1 when a step of the run failed (the status aeroserv_closedloop_run() returned).
 * @param[in] wall_s its wall time, s (>= 0).
 * @return as aeroserv_closedloop_ensemble_add(). @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_closedloop_ensemble_add_run(aeroserv_closedloop_ensemble *e,
                                                                  const aeroserv_closedloop *run, int failed,
                                                                  double wall_s);

/** @brief Members added. @param[in] e ensemble (NULL: 0). @note Const getter. @since 0.3 */
AEROSERV_API long aeroserv_closedloop_ensemble_get_member_count(const aeroserv_closedloop_ensemble *e);

/**
 * @brief Member @p i in the order of the seeds (0 .. count - 1). Its period_max points into
 *        the ensemble, valid until the next add or destroy.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, struct_size too small, i out of range).
 * @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_closedloop_ensemble_get_member(const aeroserv_closedloop_ensemble *e, long i,
                                                                     aeroserv_closedloop_member *m);

/**
 * @brief The verdicts, the summed counts and the statistics of the envelope figures.
 * @param[in] e ensemble. @param[out] s the summary (set s->struct_size first).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG. @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_closedloop_ensemble_get_summary(const aeroserv_closedloop_ensemble *e,
                                                                      aeroserv_closedloop_ensemble_summary *s);

/** @brief Pitch periods of the longest member's record (NULL: 0). @note Const getter. @since 0.3 */
AEROSERV_API long aeroserv_closedloop_ensemble_get_period_count(const aeroserv_closedloop_ensemble *e);

/**
 * @brief The statistics of the envelope of pitch period @p p (t in (p P, (p + 1) P]) over the
 *        members whose record reaches it (a failed run's up to its failure), rad.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, p out of range). @note Const getter.
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_closedloop_ensemble_get_period_stat(const aeroserv_closedloop_ensemble *e,
                                                                          long p, aeroserv_closedloop_stat *s);

/** @} */

#ifdef __cplusplus
}
#endif

#endif
