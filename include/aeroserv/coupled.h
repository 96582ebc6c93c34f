/**
 * @file coupled.h
 * @brief Fluid-structure-mesh coupling: the typical section moved by the Euler loads.
 *
 * Two time schemes:
 * - AEROSERV_COUPLED_EXPLICIT: the paper's monolithic scheme. Flow and structure advance
 *   in the same five Runge-Kutta stages with one global time step; at every stage the
 *   structure takes the loads of the previous stage, the deformer moves the grid to the
 *   new structural position and the flow's ALE fluxes follow the grid.
 * - AEROSERV_COUPLED_DUAL: the fast mode. The flow takes a BDF2 dual-time step on the grid
 *   of a predicted structural position q + dt q' + dt^2/2 q''; the structure is then
 *   corrected by BDF2 with the new loads (a staggered scheme, second order in time).
 */
#ifndef AEROSERV_COUPLED_H
#define AEROSERV_COUPLED_H

#include "aeroserv/common.h"
#include "aeroserv/flow.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Opaque coupled system (borrows a flow, a structure and a deformer). */
typedef struct aeroserv_coupled aeroserv_coupled;
/** @brief Opaque typical section (structure.h). */
typedef struct aeroserv_structure aeroserv_structure;
/** @brief Opaque mesh deformer (deform.h). */
typedef struct aeroserv_deformer aeroserv_deformer;

/** @brief Coupled time schemes. */
enum aeroserv_coupled_scheme {
    AEROSERV_COUPLED_EXPLICIT = 0, /**< monolithic five-stage Runge-Kutta (the paper's) */
    AEROSERV_COUPLED_DUAL = 1      /**< dual time stepping, staggered BDF2 structure */
};

/** @brief Parameters of aeroserv_coupled_create(). Initialise with aeroserv_coupled_params_init(). */
typedef struct aeroserv_coupled_params {
    size_t struct_size;          /**< set by params_init */
    aeroserv_flow *flow;         /**< flow (borrowed; its state is the initial flow) */
    aeroserv_structure *structure; /**< structure (borrowed) */
    aeroserv_deformer *deformer; /**< deformer of the flow's mesh (borrowed) */
    int scheme;                  /**< AEROSERV_COUPLED_DUAL (default since 0.3, as the aeroserv program's) or
                                      AEROSERV_COUPLED_EXPLICIT (the default of 0.1-0.2) */
    double dt;                   /**< time step, flow time c/a_inf, > 0 (required) */
    double pivot_x;              /**< elastic axis in the undeformed grid, chords (default 0.4, a = -0.2).
                                      Must be the deformer's pivot (create refuses another, naming
                                      both); create sets the flow's moment point to it, overriding
                                      aeroserv_flow_params.moment_x, so C_m is about the elastic axis */
    double pivot_y;              /**< (default 0) */
    double hinge_x;              /**< flap hinge in the undeformed grid (default 0.75). Must be the
                                      deformer's hinge; create sets the flow's hinge to it (C_h) */
    double hinge_y;              /**< (default 0) */
    int dual_max_inner;          /**< dual: inner iterations at most (default 30 since 0.3, as the program's; 100 before) */
    double dual_orders;          /**< dual: inner residual drop, orders (default 4 since 0.3; 2 before) */
    aeroserv_log_fn log;         /**< optional log callback */
    void *log_user;              /**< its user pointer */
    char *error_text;            /**< optional buffer for a failed create's message */
    size_t error_text_size;      /**< its size */
    int dual_scheme;             /**< dual: inner scheme, AEROSERV_STEADY_NEWTON (default) or
                                      AEROSERV_STEADY_LUSGS (flow.h) @since 0.3 */
    double dual_cfl;             /**< dual: pseudo-time CFL number (default 1000) @since 0.3 */
    /** Optional: on a refusal of one parameter, receives the name of the refused member of
     *  this struct (a static string, spelt as here), else NULL; the case binding maps it to
     *  a case key (aeroserv_case_key_of). Default NULL. @since 0.3 */
    const char **error_field;
    /** dual: coupling passes per step, 1..8 (default 1: the staggered scheme, the structure
     *  predicted, the flow converged on its grid, the structure corrected). With k > 1 the
     *  grid is moved again to the corrected structure after each pass's inner iterations and
     *  the flow converged on it (strong coupling; aeroserv_flow_dual_opts.passes);
     *  docs/theory.md §9. @since 0.3 */
    int dual_passes;
    /** dual: where each step's inner iterations start, enum aeroserv_dual_start (flow.h; default
     *  AEROSERV_DUAL_START_EXTRAPOLATED; AEROSERV_DUAL_START_PREVIOUS: w^n, as before 0.3's
     *  predictor); docs/theory.md §7.4. @since 0.3 */
    int dual_start;
    /** dual: a step whose inner iterations stop at dual_max_inner without their orders is
     *  not taken but done again as two half steps (variable-step BDF2 in flow and structure),
     *  and a half that stops there again as two quarters, this many times deep at most,
     *  0..4 (default 3; 0: the capped step is kept, on its iterate of least residual, as
     *  before 0.3's halving). Only a (sub)step at the deepest level can end at the cap; the
     *  steps so redone are counted (aeroserv_coupled_get_halved); docs/theory.md §7.7.
     *  @since 0.3 */
    int dual_halvings;
} aeroserv_coupled_params;

/** @brief What the last step did. */
typedef struct aeroserv_coupled_report {
    long step;                   /**< steps done since create */
    double time;                 /**< flow time */
    int inner;                   /**< dual: inner iterations of the last step (0 explicit) */
    double inner_orders;         /**< dual: residual drop reached */
} aeroserv_coupled_report;

/** @brief Dual-time steps since create whose inner iterations stopped at dual_max_inner
 *         without the asked residual drop in a (sub)step that was kept: with dual_halvings
 *         > 0, one at the deepest halving (0 for the explicit scheme). @since 0.3 */
AEROSERV_API long aeroserv_coupled_get_unconverged(const aeroserv_coupled *c);

/** @brief Dual-time steps (or halves of steps) since create that stopped at dual_max_inner,
 *         were not taken and were done again as two halves (dual_halvings; 0 for the
 *         explicit scheme). Not kept by a checkpoint. @since 0.3 */
AEROSERV_API long aeroserv_coupled_get_halved(const aeroserv_coupled *c);

/** @brief Dual-time grid moves since create whose flap-spring solve (to 1e-10, at most
 *         100 000 SOR sweeps) stopped at its cap; the grid of its last sweep is used, and a
 *         warning is logged each time (0 for the explicit scheme, whose springs are relaxed
 *         a few sweeps per stage by design). Not kept by a checkpoint. @since 0.3 */
AEROSERV_API long aeroserv_coupled_get_spring_unconverged(const aeroserv_coupled *c);

/** @brief Whether the last step's inner iterations reached dual_orders (1; also for the
 *         explicit scheme, which has none, and before the first step) or stopped at
 *         dual_max_inner short of it (0). @param[in] c handle (NULL: 0). @since 0.3 */
AEROSERV_API int aeroserv_coupled_last_step_converged(const aeroserv_coupled *c);

/** @brief How one step's inner iterations went: what a run records for each of its steps
 *         (aeroserv_openloop_get_step_convergence(), aeroserv_forced_get_step_convergence(),
 *         aeroserv_adaptive_get_step_convergence()), so that the steps that stopped at the cap
 *         can be found, not only counted (docs/theory.md §7.7). @since 0.3 */
typedef struct aeroserv_step_convergence {
    size_t struct_size; /**< set by the caller to sizeof; the library writes only fields inside it */
    int known;          /**< 1 when recorded; 0 for step 0 and for the steps restored from a checkpoint
                             (which does not keep them) */
    int inner;          /**< inner iterations of the step, its attempts redone as halves included
                             (0 for the explicit scheme) */
    double orders;      /**< residual drop reached by the step's last (sub)step (0 explicit) */
    int at_cap;         /**< 1 when a (sub)step of it was kept at dual_max_inner short of dual_orders */
    int halved;         /**< (sub)steps of it that stopped at the cap and were redone as two halves */
    int entropy_redone; /**< (sub)steps of it whose converged state lost entropy (an expansion shock)
                             and were done again with the held JST switch raised to that state's
                             (aeroserv_flow_get_entropy_redo_total(), docs/theory.md §7.3) */
} aeroserv_step_convergence;

/**
 * @brief How the last step's inner iterations went (all fields 0 but struct_size and known = 0
 *        before the first step).
 * @param[in] c handle. @param[out] sc record (set sc->struct_size first).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, struct_size below that of struct_size
 *         and known).
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_coupled_get_step_convergence(const aeroserv_coupled *c,
                                                                   aeroserv_step_convergence *sc);

/** @brief Defaults. @param[out] p parameters. @since 0.1 */
AEROSERV_API void aeroserv_coupled_params_init(aeroserv_coupled_params *p);

/**
 * @brief Couple a flow, a structure and a deformer. The structure starts at rest at
 *        q = 0 and the grid is put there.
 * @param[in] p parameters. @param[out] out new handle, NULL on failure.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (a missing handle); AEROSERV_ERR_OUT_OF_RANGE
 *         (dt, scheme; or handles that disagree: the flow's Mach number against the one the
 *         structure was made for, the pivot or hinge against the deformer's, each message
 *         naming both values); a failure of the deformer; AEROSERV_ERR_NO_MEMORY.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_coupled_create(const aeroserv_coupled_params *p, aeroserv_coupled **out);

/** @brief Destroy (NULL accepted); the borrowed handles are not touched. @param[in] c handle. @since 0.1 */
AEROSERV_API void aeroserv_coupled_destroy(aeroserv_coupled *c);

/** @brief Latest failure text. @param[in] c handle. @since 0.1 */
AEROSERV_API const char *aeroserv_coupled_last_error(const aeroserv_coupled *c);

/**
 * @brief Set the structural state (displacements q and velocities q', n_dof values each:
 *        h/b, alpha, beta in radians; velocities per flow time) and move the grid there.
 * @param[in,out] c handle. @param[in] q displacements. @param[in] qdot velocities.
 * @return AEROSERV_OK, AEROSERV_ERR_INVALID_ARG, a deformer failure.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_coupled_set_state(aeroserv_coupled *c, const double *q, const double *qdot);

/**
 * @brief Impulse: add @p dqdot to the structural velocities now (e.g. the paper's
 *        plunge-velocity disturbance dh'/b).
 * @param[in,out] c handle. @param[in] dqdot n_dof velocity increments.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_coupled_add_velocity(aeroserv_coupled *c, const double *dqdot);

/** @brief Structural state (n_dof values each; either may be NULL). @param[in] c handle.
 *  @param[out] q displacements. @param[out] qdot velocities. @since 0.1 */
AEROSERV_API aeroserv_status aeroserv_coupled_get_state(const aeroserv_coupled *c, double *q, double *qdot);

/**
 * @brief Flap angle (radians) of a 2-DOF structure, reached at the end of the next step and
 *        interpolated linearly within it: the actuator's command. Ignored with 3 DOF.
 * @param[in,out] c handle. @param[in] beta flap angle at the end of the next step.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_coupled_set_flap(aeroserv_coupled *c, double beta);

/** @brief Current flap angle, radians. @param[in] c handle. @param[out] beta angle. @since 0.1 */
AEROSERV_API aeroserv_status aeroserv_coupled_get_flap(const aeroserv_coupled *c, double *beta);

/**
 * @brief The servo's reference over the next step, for a structure with flap_servo: the
 *        actuator output (beta_a, beta_a') now and at the end of the next step, both radians
 *        and radians per flow time. Within the step both are interpolated linearly; after it
 *        @p next is the reference of the new instant (the sensor's acceleration uses it). Not
 *        part of the coupled checkpoint: set it again after a restart (the adaptive loop does,
 *        from its actuator's state). Without a servo the call is refused.
 * @param[in,out] c handle. @param[in] now (beta_a, beta_a') at the current instant.
 * @param[in] next (beta_a, beta_a') at the end of the next step.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL); AEROSERV_ERR_STATE (no servo);
 *         AEROSERV_ERR_OUT_OF_RANGE (not finite).
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_coupled_set_servo(aeroserv_coupled *c, const double now[2],
                                                        const double next[2]);

/**
 * @brief One coupled time step. Dual time: a step whose inner iterations stop at
 *        dual_max_inner is done again as two halves (dual_halvings, docs/theory.md §7.7).
 * @param[in,out] c handle.
 * @return AEROSERV_OK; a flow failure (AEROSERV_ERR_NONPHYSICAL ... with the flow's message,
 *         the flow and structure kept at the step's start, or, where halves of the step
 *         were taken before a later half failed, at the end of the last half taken; the
 *         next step then returns AEROSERV_ERR_STATE until aeroserv_coupled_set_state() or
 *         a checkpoint read); a deformer
 *         failure (AEROSERV_ERR_BAD_MESH: the motion folds the grid).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_coupled_step(aeroserv_coupled *c);

/** @brief What the last step did. @param[in] c handle. @param[out] r report. @since 0.1 */
AEROSERV_API aeroserv_status aeroserv_coupled_get_report(const aeroserv_coupled *c, aeroserv_coupled_report *r);

/** @brief Loads of the current state (C_m about the elastic axis). @param[in] c handle.
 *  @param[out] loads loads. @since 0.1 */
AEROSERV_API aeroserv_status aeroserv_coupled_get_loads(const aeroserv_coupled *c, aeroserv_flow_loads *loads);

/**
 * @brief Vertical displacement (positive up, in chords) of the point of the chord at
 *        x/c = @p x_station in the current state (small-angle kinematics):
 *        -h - (x - x_ea) alpha, h = (h/b)/2 in chords.
 * @param[in] c handle. @param[in] x_station chord station. @param[out] z displacement.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (a NULL pointer).
 * @since 0.2
 */
AEROSERV_API aeroserv_status aeroserv_coupled_get_displacement(const aeroserv_coupled *c, double x_station,
                                                               double *z);

/**
 * @brief Vertical acceleration (positive up, in a_inf^2/c) of the point of the chord at
 *        x/c = @p x_station, from the structural accelerations of the current state
 *        (small-angle kinematics): -h'' - (x - x_ea) alpha''.
 * @param[in] c handle. @param[in] x_station chord station. @param[out] acc acceleration.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_coupled_get_acceleration(const aeroserv_coupled *c, double x_station,
                                                               double *acc);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_COUPLED_H */
