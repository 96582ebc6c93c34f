/**
 * @file flow.h
 * @brief 2-D Euler flow on a moving, deforming mesh: node-centred edge-based central
 *        scheme with JST dissipation, characteristic far field, ALE fluxes satisfying the
 *        discrete geometric conservation law, five-stage Runge-Kutta (docs/theory.md §7).
 *
 * Units (docs/theory.md §1): lengths in chords, density in rho_inf, velocity in a_inf,
 * pressure in rho_inf a_inf^2 (p_inf = 1/gamma), time in c/a_inf.
 */
#ifndef AEROSERV_FLOW_H
#define AEROSERV_FLOW_H

#include "aeroserv/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Opaque flow solver (state, grid metrics, scratch) on one mesh. */
typedef struct aeroserv_flow aeroserv_flow;
/** @brief Opaque mesh (see mesh.h). */
typedef struct aeroserv_mesh aeroserv_mesh;

/** @brief Parameters of aeroserv_flow_create(). Initialise with aeroserv_flow_params_init(). */
typedef struct aeroserv_flow_params {
    size_t struct_size;      /**< set by params_init; fields beyond it are not read */
    /** Mesh (borrowed: must outlive the flow). Its wall and far-field markers must be
     *  mapped; its coordinates are the flow's initial grid. */
    const aeroserv_mesh *mesh;
    double mach;        /**< freestream Mach number, 0 < M < 5 (default 0.8) */
    double alpha_deg;   /**< freestream angle of attack, degrees, |alpha| < 90 (default 0) */
    double gamma;       /**< ratio of specific heats, 1 < gamma <= 3 (default 1.4) */
    double k2;          /**< JST second-difference coefficient, >= 0 (default 1/2) */
    double k4;          /**< JST fourth-difference coefficient, >= 0 (default 1/64) */
    double cfl;         /**< CFL number, 0 < cfl <= 100 (default 2.5; steady local time steps and
                             aeroserv_flow_get_stable_dt) */
    double irs_eps;     /**< implicit residual smoothing coefficient, >= 0 (default 0 = off);
                             steady Runge-Kutta solves only */
    int irs_sweeps;     /**< Jacobi sweeps of the smoothing (default 2) */
    double moment_x;    /**< moment reference point x, chords (default 0.25) */
    double moment_y;    /**< moment reference point y (default 0) */
    double hinge_x;     /**< flap hinge x in the initial grid; wall faces aft of it form the
                             flap for C_h (default 0.75; >= 1 = no flap) */
    double hinge_y;     /**< hinge y in the initial grid (default 0) */
    /** Test mode: wall markers take the far-field (freestream) condition instead of flow
     *  tangency, for the freestream-preservation check on moving meshes. Default 0. */
    int wall_as_farfield;
    aeroserv_log_fn log;     /**< optional log callback */
    void *log_user;          /**< its user pointer */
    char *error_text;        /**< optional buffer for a failed create's message */
    size_t error_text_size;  /**< its size in bytes */
    /** Threads of the flow's loops in an OpenMP build: 0 = one thread unless the environment
     *  variable OMP_NUM_THREADS is set (then OpenMP's number), n = n threads. The results are the same bit for bit for every value (the loops follow
     *  a partition fixed by the mesh; docs/performance.md). Default 0. @since 0.2 */
    int threads;
    /** Width w of the smoothed JST switches, 0 <= w <= 1 (default 0: the exact JST). With w > 0
     *  the edge's max(nu_i, nu_j) becomes a smooth maximum of width w k4/k2 and the cut-off
     *  max(0, k4 - eps2) a smooth one of width w k4, exact in smooth regions (eps4 = k4 where
     *  eps2 = 0); the residual is then differentiable at shocks, which Newton-Krylov needs
     *  there (docs/theory.md §7.1: w = 0.1 measured). It changes the scheme at shocks:
     *  validate before use. @since 0.3 */
    double jst_smoothing;
    /** Optional: on a refusal of one parameter, receives the name of the refused member of
     *  this struct (a static string, spelt as here), else NULL; the case binding maps it to
     *  a case key (aeroserv_case_key_of). Default NULL. @since 0.3 */
    const char **error_field;
    /** Where a dual-time step takes the JST pressure switch from (enum aeroserv_jst_switch;
     *  default AEROSERV_JST_SWITCH_HELD; AEROSERV_JST_SWITCH_CURRENT takes the switch of the
     *  iterate at every evaluation, the scheme of 0.1-0.2).
     *  Held and extrapolated compute it once per step and hold it over the step's inner
     *  iterations: the residual is then smooth in the state and Newton-Krylov converges at
     *  shocks in 3-5 iterations (docs/theory.md §7.3, with what it costs in time accuracy).
     *  Steady and explicit steps always take the current one. @since 0.3 */
    int jst_switch;
} aeroserv_flow_params;

/** @brief Where a dual-time step takes the JST pressure switch from (aeroserv_flow_params.jst_switch). */
enum aeroserv_jst_switch {
    /** The switch of the current iterate, at every evaluation. */
    AEROSERV_JST_SWITCH_CURRENT = 0,
    /** max(switch at t_n, switch of the extrapolation to t_{n+1}), held over the step. */
    AEROSERV_JST_SWITCH_HELD = 1,
    /** The switch of the linear extrapolation of t_{n-1}, t_n to t_{n+1}, held over the step. */
    AEROSERV_JST_SWITCH_EXTRAPOLATED = 2
};

/** @brief Integrated loads (coefficients on q_inf c, moments on q_inf c^2). */
typedef struct aeroserv_flow_loads {
    double cl;  /**< lift, normal to the freestream, positive up */
    double cd;  /**< drag, along the freestream */
    double cm;  /**< moment about the moment point, positive nose-up */
    double ch;  /**< flap hinge moment about the hinge, positive trailing-edge down */
    double cx;  /**< force coefficient along x */
    double cy;  /**< force coefficient along y */
} aeroserv_flow_loads;

/** @brief Node fields for aeroserv_flow_get_field(). */
typedef enum aeroserv_field {
    AEROSERV_FIELD_DENSITY = 0,
    AEROSERV_FIELD_VELOCITY_X = 1,
    AEROSERV_FIELD_VELOCITY_Y = 2,
    AEROSERV_FIELD_PRESSURE = 3,
    AEROSERV_FIELD_MACH = 4,
    AEROSERV_FIELD_CP = 5,
    AEROSERV_FIELD_ENTROPY = 6,  /**< (p/p_inf)/(rho/rho_inf)^gamma - 1 */
    AEROSERV_FIELD_MOMENTUM_X = 7,
    AEROSERV_FIELD_MOMENTUM_Y = 8,
    AEROSERV_FIELD_ENERGY = 9    /**< total energy per volume rho E */
} aeroserv_field;

/** @brief Options of aeroserv_flow_solve_steady(). */
typedef struct aeroserv_flow_steady_opts {
    size_t struct_size;      /**< set by steady_opts_init */
    int max_iter;            /**< iteration limit (default 20000) */
    double orders;           /**< stop when the density residual fell this many orders (10) */
    double load_tol;         /**< also stop when C_l, C_d, C_m changed less than this over
                                  load_window iterations (0 = off, default 0) */
    int load_window;         /**< window of the load criterion (default 200) */
    /** Optional progress callback, called every progress_every iterations; a non-zero
     *  return stops the solve (AEROSERV_ERR_STATE). */
    int (*progress)(void *user, int iter, double log10_residual_drop, const aeroserv_flow_loads *loads);
    void *progress_user;     /**< user pointer of the progress callback */
    int progress_every;      /**< default 50 */
    /** Iteration scheme: AEROSERV_STEADY_LUSGS (default) or AEROSERV_STEADY_RK5. */
    int scheme;
    double cfl_start;        /**< LU-SGS: first CFL number (default 10) */
    double cfl_max;          /**< LU-SGS: largest CFL number (default 1000) */
    double cfl_growth;       /**< LU-SGS: CFL factor per iteration (default 1.1) */
    double omega;            /**< LU-SGS: relaxation of the implicit spectral radius, 1..4 (default 1) */
    int krylov_max;          /**< Newton-Krylov: GMRES iterations per iteration, at most (default 30) @since 0.3 */
    double krylov_tol;       /**< Newton-Krylov: relative linear residual asked (default 0.05) @since 0.3 */
    double newton_cfl_max;   /**< Newton-Krylov: largest CFL number; it starts at cfl_start and grows as
                                  cfl_start residual0/residual (default 1e6) @since 0.3 */
    int mg_levels;           /**< LU-SGS: coarse levels of agglomeration multigrid, 0..8 (default 0: single
                                  grid); fewer when the mesh runs out of nodes (docs/theory.md §7.2) @since 0.3 */
    int mg_cycle;            /**< LU-SGS multigrid: 1 V cycle (default), 2 W cycle @since 0.3 */
    /** LU-SGS: once the residual has fallen this many orders, go on with Newton-Krylov
     *  (its pseudo-time CFL number newton_cfl_start times the residual's fall since then);
     *  where Newton-Krylov stalls (5 iterations gaining less than half an order), does not
     *  reach the orders asked within newton_max_iter iterations, or fails, LU-SGS goes on
     *  from its iterate of least residual
     *  (docs/theory.md §7.5). 0 (default): LU-SGS to the end. @since 0.3 */
    double newton_after;
    double newton_cfl_start; /**< pseudo-time CFL number of the first Newton-Krylov iteration after
                                  LU-SGS (default 100) @since 0.3 */
    int newton_max_iter;     /**< Newton-Krylov iterations after LU-SGS, at most (default 50) @since 0.3 */
    /** The round-off floor: also stop, converged, when the density residual (RMS of R_rho/V)
     *  is at most floor * DBL_EPSILON * S, S the round-off scale of the starting state (as
     *  aeroserv_flow_dual_opts.floor, without the time terms; docs/theory.md §7.6). Without
     *  it a solve started from a converged state (orders counted from its small residual)
     *  runs to max_iter. 0 = off, >= 0 (default 1). @since 0.3 */
    double floor;
} aeroserv_flow_steady_opts;

/** @brief Steady iteration schemes. */
enum aeroserv_steady_scheme {
    /** Matrix-free LU-SGS implicit smoother (symmetric Gauss-Seidel sweeps over a
     *  first-order linearisation), local time steps with a CFL ramp. */
    AEROSERV_STEADY_LUSGS = 0,
    /** Five-stage Runge-Kutta with local time steps (CFL of the params) and optional
     *  implicit residual smoothing: the paper's explicit scheme. */
    AEROSERV_STEADY_RK5 = 1,
    /** Newton-Krylov: GMRES on the full (JST) Jacobian taken matrix-free, preconditioned
     *  by a block ILU(0) of the first-order linearisation, pseudo-time steps with a CFL
     *  number (docs/theory.md §7.1). A dual-time step whose Newton-Krylov iterations turn
     *  non-physical at every pseudo-time CFL retry, or meet a singular ILU pivot, is done
     *  again by LU-SGS. @since 0.3 */
    AEROSERV_STEADY_NEWTON = 2
};

/** @brief What a steady solve did. */
typedef struct aeroserv_flow_steady_report {
    int iterations;          /**< iterations done */
    double residual0;        /**< RMS density residual of the first iteration */
    double residual;         /**< last RMS density residual */
    double orders;           /**< log10(residual0 / residual) */
    int converged;           /**< 1 if a stopping criterion was met */
} aeroserv_flow_steady_report;

/**
 * @brief Grid motion for a time-accurate step: fill the node coordinates at stage time
 *        t (the caller's deformer), given the flow state of the previous stage.
 * @param user   the pointer given to aeroserv_flow_step().
 * @param stage  aeroserv_flow_step(): 1..5; aeroserv_flow_step_dual(): 0, then 1 .. passes - 1
 *               for the further coupling passes (aeroserv_flow_dual_opts.passes).
 * @param t      stage time t_n + alpha_stage * dt.
 * @param flow   the flow at the previous stage (const getters, loads).
 * @param x,y    n_nodes coordinates to fill (preset to the previous stage's).
 * @return AEROSERV_OK or a failure that aborts the step (state restored).
 */
typedef aeroserv_status (*aeroserv_flow_motion_fn)(void *user, int stage, double t, const aeroserv_flow *flow,
                                                   double *x, double *y);

/** @brief Defaults. @since 0.1 */
AEROSERV_API void aeroserv_flow_params_init(aeroserv_flow_params *p);
/** @brief Defaults. @since 0.1 */
AEROSERV_API void aeroserv_flow_steady_opts_init(aeroserv_flow_steady_opts *o);

/**
 * @brief Create a flow on a mesh, initialised to the freestream.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG; AEROSERV_ERR_OUT_OF_RANGE (a parameter,
 *         named with its value); AEROSERV_ERR_BAD_MESH (no wall, no far field, unmapped
 *         marker); AEROSERV_ERR_NO_MEMORY.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_flow_create(const aeroserv_flow_params *p, aeroserv_flow **out);

/** @brief Destroy (NULL accepted); the mesh is not touched. @since 0.1 */
AEROSERV_API void aeroserv_flow_destroy(aeroserv_flow *flow);

/** @brief Latest failure text ("" if none). @since 0.1 */
AEROSERV_API const char *aeroserv_flow_last_error(const aeroserv_flow *flow);

/** @brief Back to the freestream on the initial grid, time 0 (no reallocation). @since 0.1 */
AEROSERV_API aeroserv_status aeroserv_flow_reset(aeroserv_flow *flow);

/**
 * @brief Converge a steady solution (local time steps, residual smoothing).
 * @param[in,out] flow the flow; its state is the initial guess and the result.
 * @param[in] opts   options (NULL = defaults).
 * @param[out] report what happened (may be NULL).
 * @return AEROSERV_OK (converged); AEROSERV_ERR_NOT_CONVERGED (iteration limit, the state
 *         is the last iterate); AEROSERV_ERR_NONPHYSICAL (breakdown: message names node,
 *         coordinates and state; the last good state is kept); AEROSERV_ERR_STATE
 *         (stopped by the progress callback).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_flow_solve_steady(aeroserv_flow *flow, const aeroserv_flow_steady_opts *opts,
                                                        aeroserv_flow_steady_report *report);

/**
 * @brief Largest stable global time step for the current state and grid: CFL times the
 *        smallest node ratio of dual area to summed spectral radii.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_flow_get_stable_dt(aeroserv_flow *flow, double *dt);

/**
 * @brief One time-accurate step of size dt (five Runge-Kutta stages, dissipation at the
 *        first two). If @p motion is not NULL it is called at each stage for the grid at
 *        that stage; ALE fluxes use the areas swept between the step's start and each
 *        stage, so uniform flow stays uniform on any moving grid (discrete GCL).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (dt <= 0 or not finite);
 *         AEROSERV_ERR_NONPHYSICAL (breakdown: node, coordinates and state in the
 *         message; state and grid of the step's start restored); a failure of @p motion.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_flow_step(aeroserv_flow *flow, double dt, aeroserv_flow_motion_fn motion,
                                                void *user);

/** @brief Where the inner iterations of a dual-time step start (docs/theory.md §7.4). @since 0.3 */
enum aeroserv_dual_start {
    /** From w^n, the state of the step's start (before 0.3). */
    AEROSERV_DUAL_START_PREVIOUS = 0,
    /** From w^n extrapolated to t_{n+1}: quadratically through w^n, w^{n-1}, w^{n-2} where the
     *  last two steps had this step's size, linearly through w^n, w^{n-1} where only the last
     *  one had, w^n otherwise, and w^n again where the extrapolation's density residual is
     *  not below that of w^n in RMS and in its largest value (a moving shock). The orders of convergence are still counted from the residual of w^n, so
     *  the tolerance means what it meant; the converged step differs by less than it. With
     *  the LU-SGS and Newton-Krylov schemes (RK5 starts from w^n). */
    AEROSERV_DUAL_START_EXTRAPOLATED = 1
};

/** @brief What a dual-time step that reaches max_inner unconverged does (docs/theory.md §7.7).
 *  @since 0.3 */
enum aeroserv_dual_on_cap {
    /** The step is taken, ending on its iterate of least residual, and reported unconverged. */
    AEROSERV_DUAL_CAP_KEEP = 0,
    /** The step is not taken: the flow (state, grid, time levels) is as before the call and
     *  aeroserv_flow_step_dual() returns AEROSERV_ERR_NOT_CONVERGED, for the caller to redo
     *  the interval in smaller steps (the coupled system's dual_halvings). */
    AEROSERV_DUAL_CAP_UNDO = 1
};

/** @brief Options of aeroserv_flow_step_dual(). Initialise with aeroserv_flow_dual_opts_init(). */
typedef struct aeroserv_flow_dual_opts {
    size_t struct_size;      /**< set by dual_opts_init */
    int max_inner;           /**< pseudo-time iterations per physical step, at most (default 100) */
    double orders;           /**< stop the inner iterations when the unsteady density residual fell
                                  this many orders below its value at the first one (default 2) */
    int scheme;              /**< inner scheme: AEROSERV_STEADY_LUSGS (default), AEROSERV_STEADY_RK5 or
                                  AEROSERV_STEADY_NEWTON */
    double cfl;              /**< pseudo-time CFL number (LU-SGS default 1000; RK5 uses the params' cfl) */
    double omega;            /**< LU-SGS relaxation (default 1) */
    int krylov_max;          /**< Newton-Krylov: GMRES iterations per inner iteration, at most, 1..200
                                  (default 30) @since 0.3 */
    double krylov_tol;       /**< Newton-Krylov: relative linear residual asked of GMRES, (0, 1)
                                  (default 0.05) @since 0.3 */
    int passes;              /**< moving grid: the grid at t_{n+1} is asked for this many times, 1..8
                                  (default 1): after the inner iterations of pass k converged (or stopped
                                  at max_inner) the motion callback is called again with stage k (k >= 1)
                                  and the flow state of that pass, and the iterations go on from it on
                                  the new grid; a coupled system corrects its structure there (strong
                                  coupling) @since 0.3 */
    int mg_levels;           /**< LU-SGS: coarse levels of agglomeration multigrid, 0..8 (default 0: single
                                  grid; docs/theory.md §7.2) @since 0.3 */
    int mg_cycle;            /**< LU-SGS multigrid: 1 V cycle (default), 2 W cycle @since 0.3 */
    int start;               /**< where the inner iterations start: enum aeroserv_dual_start (default
                                  AEROSERV_DUAL_START_EXTRAPOLATED) @since 0.3 */
    /** The round-off floor: the inner iterations have also converged when the unsteady
     *  density residual (RMS of R_rho/V) is at most floor * DBL_EPSILON * S, with S the
     *  RMS over the nodes of the sum of the magnitudes of the terms that make up R_rho/V
     *  (mass fluxes through the node's faces over V, and the BDF terms of rho over dt).
     *  No iteration gets the residual below 0.06-0.15 DBL_EPSILON S (measured on four
     *  meshes, seven flows and time steps, docs/theory.md §7.6): without the floor a step that starts
     *  within the orders asked of that level (a flow at rest, a converged steady state)
     *  cannot converge and stops at max_inner. 0 = off (orders alone), >= 0 (default 1).
     *  Such a step is reported converged, with the orders it reached. @since 0.3 */
    double floor;
    /** What a step that stops at max_inner without its orders does: enum
     *  aeroserv_dual_on_cap (default AEROSERV_DUAL_CAP_KEEP). @since 0.3 */
    int on_cap;
} aeroserv_flow_dual_opts;

/** @brief What one dual-time step did. */
typedef struct aeroserv_flow_dual_report {
    int inner;               /**< pseudo-time iterations done (with those of attempts restarted at a ten times smaller pseudo-time CFL number after a non-physical inner state, up to three restarts) */
    double orders;           /**< residual drop reached, orders of magnitude */
    int converged;           /**< 1 if the drop asked for was reached */
    int order;               /**< time order of the step: 1 (BDF1: the first step, or one more than
                                  1 + sqrt 2 times the previous) or 2 (BDF2, of variable step where
                                  the previous step had another size) */
} aeroserv_flow_dual_report;

/** @brief GMRES iterations of the Newton-Krylov scheme since the flow was created (steady
 *         and dual-time solves together; 0 if the scheme was never used). @since 0.3 */
AEROSERV_API long aeroserv_flow_get_krylov_total(const aeroserv_flow *flow);

/** @brief Dual-time steps since the flow was created whose Newton-Krylov inner solve failed
 *         (a non-physical inner state after the three pseudo-time CFL restarts, or a singular
 *         block ILU pivot) and that LU-SGS then did again from the step's start
 *         (docs/theory.md §7.1). 0 with LU-SGS or RK5. @since 0.3 */
AEROSERV_API long aeroserv_flow_get_fallback_total(const aeroserv_flow *flow);

/** @brief Dual-time steps since the flow was created whose converged state's least entropy
 *         p/rho^gamma fell below 0.8 of the freestream's and 0.9 of the least at the step's
 *         start (an expansion shock, which the held or extrapolated JST switch can let the
 *         inner iterations converge to) and that were done again from the step's start with
 *         the held switch raised to that state's own where larger; the redo is kept if it
 *         converges, the first state if not (docs/theory.md §7.3). 0 with jst_switch =
 *         current. @since 0.3 */
AEROSERV_API long aeroserv_flow_get_entropy_redo_total(const aeroserv_flow *flow);

/** @brief Defaults. @since 0.1 */
AEROSERV_API void aeroserv_flow_dual_opts_init(aeroserv_flow_dual_opts *o);

/**
 * @brief One implicit physical time step by dual time stepping: second-order backward
 *        differences (BDF2; the first step after create, reset or set_state is BDF1),
 *        solved by pseudo-time iterations of the inner scheme.
 *
 * If @p motion is not NULL it is called once, with stage 0 and t = t_n + dt, for the grid
 * at the new time level. The grid fluxes are the BDF2 combination of the areas swept over
 * this and the previous step, so uniform flow stays uniform on any moving grid.
 * @param[in,out] flow the flow.
 * @param[in] dt   physical time step, > 0; where it differs from the previous one the step
 *                 is variable-step BDF2 (docs/theory.md §7.7), BDF1 if it is more than
 *                 1 + sqrt 2 times the previous.
 * @param[in] motion, user  grid motion (may be NULL for a fixed grid).
 * @param[in] opts inner-iteration options (NULL = defaults).
 * @param[out] report what the step did (may be NULL).
 * @return AEROSERV_OK (also when the inner iterations stopped at max_inner without the
 *         asked drop: see report->converged); AEROSERV_ERR_NOT_CONVERGED (only with
 *         opts->on_cap = AEROSERV_DUAL_CAP_UNDO: the step stopped at max_inner and was not
 *         taken, the flow as before the call, report filled); AEROSERV_ERR_INVALID_ARG;
 *         AEROSERV_ERR_NONPHYSICAL or AEROSERV_ERR_BAD_MESH (state and grid of the step's
 *         start restored); a failure of @p motion.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_flow_step_dual(aeroserv_flow *flow, double dt, aeroserv_flow_motion_fn motion,
                                                     void *user, const aeroserv_flow_dual_opts *opts,
                                                     aeroserv_flow_dual_report *report);

/** @brief Simulated flow time. @since 0.1 */
AEROSERV_API double aeroserv_flow_get_time(const aeroserv_flow *flow);

/** @brief The parameter refused by the latest failure (a member name of
 *  aeroserv_flow_steady_opts or aeroserv_flow_dual_opts, a static string), or NULL when
 *  it refused none; map it to a case key with aeroserv_case_key_of(). @since 0.3 */
AEROSERV_API const char *aeroserv_flow_last_error_field(const aeroserv_flow *flow);

/** @brief The moment and hinge points given at create (the body frame at rest, chords),
 *  which aeroserv_flow_set_reference_points() moves with the airfoil (NULL outputs
 *  accepted). @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL flow). @since 0.3 */
AEROSERV_API aeroserv_status aeroserv_flow_get_body_points(const aeroserv_flow *flow, double *moment_x,
                                                           double *moment_y, double *hinge_x, double *hinge_y);

/** @brief Free-stream Mach number the flow was created with (0 for NULL). @since 0.3 */
AEROSERV_API double aeroserv_flow_get_mach(const aeroserv_flow *flow);

/** @brief Number of grid nodes (the length of every per-node array of the API; 0 for NULL).
 *  @since 0.3 */
AEROSERV_API size_t aeroserv_flow_get_n_nodes(const aeroserv_flow *flow);

/** @brief Loads of the current state on the current grid. @since 0.1 */
AEROSERV_API aeroserv_status aeroserv_flow_get_loads(const aeroserv_flow *flow, aeroserv_flow_loads *loads);

/**
 * @brief Move the moment point and the hinge (they follow the body in coupled runs).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_flow_set_reference_points(aeroserv_flow *flow, double moment_x,
                                                                double moment_y, double hinge_x, double hinge_y);

/**
 * @brief A node field into a caller array of n = n_nodes values.
 * @return AEROSERV_OK, AEROSERV_ERR_INVALID_ARG (unknown field), AEROSERV_ERR_SIZE_MISMATCH.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_flow_get_field(const aeroserv_flow *flow, aeroserv_field field,
                                                     double *out, size_t n);

/**
 * @brief Put the grid somewhere without a time step (e.g. at a run's starting position):
 *        coordinates copied, metrics recomputed, dual-time history reset (the next dual
 *        step is BDF1); the state is kept.
 * @param[in,out] flow the flow. @param[in] x,y n_nodes coordinates. @param[in] n their count.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG; AEROSERV_ERR_SIZE_MISMATCH;
 *         AEROSERV_ERR_BAD_MESH (a non-positive dual area: node named; the grid is left as it was).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_flow_set_grid(aeroserv_flow *flow, const double *x, const double *y, size_t n);

/** @brief Current grid coordinates (n = n_nodes). @since 0.1 */
AEROSERV_API aeroserv_status aeroserv_flow_get_grid(const aeroserv_flow *flow, double *x, double *y, size_t n);

/**
 * @brief Wall pressure coefficient in wall order (from the trailing edge counter-clockwise,
 *        aeroserv_mesh_get_wall_nodes), with the wall nodes' current coordinates.
 * @param[in]  flow the flow.
 * @param[out] x,y  wall node coordinates (may be NULL).
 * @param[out] cp   pressure coefficients (p - p_inf)/q_inf (may be NULL).
 * @param[in]  n    number of wall nodes.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_flow_get_wall_cp(const aeroserv_flow *flow, double *x, double *y,
                                                       double *cp, size_t n);

/**
 * @brief Shock positions on the upper and lower surfaces: where, going aft from the
 *        leading edge, the wall pressure coefficient rises through the critical value
 *        Cp* = 2/(gamma M^2) [((2 + (gamma-1) M^2)/(gamma+1))^(gamma/(gamma-1)) - 1]
 *        (the last such crossing of each surface, linearly interpolated).
 * @param[in]  flow    the flow.
 * @param[out] x_upper x of the upper-surface shock in the current grid, NAN if none.
 * @param[out] x_lower likewise on the lower surface.
 * @param[out] cp_star the critical pressure coefficient (may be NULL).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG; AEROSERV_ERR_BAD_MESH (wall not one loop).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_flow_get_shocks(const aeroserv_flow *flow, double *x_upper, double *x_lower,
                                                      double *cp_star);

/**
 * @brief Set the conservative state (rho, rho u, rho v, rho E per node, SoA, n each).
 * @return also AEROSERV_ERR_NONPHYSICAL for a non-positive density or pressure (node named).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_flow_set_state(aeroserv_flow *flow, const double *rho, const double *mx,
                                                     const double *my, const double *e, size_t n);

/** @brief Get the conservative state (SoA, n = n_nodes each). @since 0.1 */
AEROSERV_API aeroserv_status aeroserv_flow_get_state(const aeroserv_flow *flow, double *rho, double *mx,
                                                     double *my, double *e, size_t n);

/**
 * @brief The flow's own arrays, no copy: the conservative state (rho, rho u, rho v, rho E)
 *        and the current grid (x, y), SoA, *n values each.
 *
 * The arrays are allocated once at create and stepped in place, so the pointers stay valid
 * and show the current values for the life of the flow (what the Python package's
 * `Flow.state_view()` wraps as read-only NumPy arrays). Read them only while no call on
 * the flow runs; write them never (aeroserv_flow_set_state() and set_grid() check what they
 * take). Any output may be NULL.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p flow).
 * @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_flow_get_views(const aeroserv_flow *flow, const double **rho, const double **mx,
                                                     const double **my, const double **e, const double **x,
                                                     const double **y, size_t *n);

/**
 * @brief RMS of the density residual R/V of the current state and grid (a steady-state
 *        measure; zero for uniform flow on any grid with the far-field condition).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_flow_get_residual(aeroserv_flow *flow, double *rms);

/**
 * @brief Write the fields (rho, u, v, p, Mach, Cp, entropy deviation) on the current grid
 *        as VTU, atomically.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_flow_write_vtu(aeroserv_flow *flow, const char *path);

/** @brief A time series of flow fields for ParaView: VTU files and their `.pvd` collection. */
typedef struct aeroserv_vtu_series aeroserv_vtu_series;

/**
 * @brief Start a series DIR/NAME.pvd of snapshots DIR/NAME_000000.vtu, NAME_000001.vtu, ...
 *        Nothing is written until the first snapshot.
 * @param[in] dir an existing directory. @param[in] name the files' stem (no '/').
 * @param[out] out the series. @param[out] error_text optional message buffer.
 * @param[in] error_text_size its size.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, an empty name or one with '/');
 *         AEROSERV_ERR_NO_MEMORY. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_vtu_series_create(const char *dir, const char *name, aeroserv_vtu_series **out,
                                                        char *error_text, size_t error_text_size);

/**
 * @brief Write the flow's fields on its current (moving) grid as the next snapshot, at
 *        @p time, and rewrite the collection with it: each file atomically, so that an
 *        interrupted run leaves a valid series of the snapshots written so far.
 * @return AEROSERV_OK; AEROSERV_ERR_IO (naming the file); AEROSERV_ERR_INVALID_ARG (NULL, a
 *         time not finite or not after the previous one); AEROSERV_ERR_NO_MEMORY. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_vtu_series_add(aeroserv_vtu_series *s, aeroserv_flow *flow, double time);

/** @brief Snapshots written. @param[in] s series (NULL: 0). @since 0.3 */
AEROSERV_API long aeroserv_vtu_series_get_count(const aeroserv_vtu_series *s);

/** @brief Latest failure text. @param[in] s series. @since 0.3 */
AEROSERV_API const char *aeroserv_vtu_series_last_error(const aeroserv_vtu_series *s);

/** @brief Destroy (NULL accepted); the files stay. @param[in] s series. @since 0.3 */
AEROSERV_API void aeroserv_vtu_series_destroy(aeroserv_vtu_series *s);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_FLOW_H */
