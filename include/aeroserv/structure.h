/**
 * @file structure.h
 * @brief The typical section: plunge, pitch and trailing-edge flap (docs/theory.md §8).
 *
 * Coordinates q = (xi = h/b, alpha, beta): plunge positive down in semichords, pitch
 * positive nose-up and flap positive trailing-edge down, in radians. Time is flow time
 * c/a_inf, so omega_alpha = 2 M / U with the reduced velocity U = U_inf / (b omega_alpha).
 * Equations of motion (the paper's Eq. 7 in flow time, with optional modal damping):
 *
 *   M q'' + C q' + omega_alpha^2 K q = (4 M^2 / (pi mu)) (-C_l, 2 C_m, 2 eta C_h)
 *
 * M = [[1, x_a, x_b], [x_a, r_a^2, r_b^2 + x_b (c_b - a)], [x_b, r_b^2 + x_b (c_b - a), r_b^2]],
 * K = diag((w_h/w_a)^2, r_a^2, (w_b/w_a)^2 r_b^2), C = 2 omega_alpha diag(zeta_h (w_h/w_a),
 * zeta_a r_a^2, zeta_b (w_b/w_a) r_b^2). In the 2-DOF model the flap is locked or moved
 * kinematically (its inertia neglected, as the paper's simple actuator does).
 */
#ifndef AEROSERV_STRUCTURE_H
#define AEROSERV_STRUCTURE_H

#include "aeroserv/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Opaque typical-section model. */
typedef struct aeroserv_structure aeroserv_structure;

/** @brief Parameters of aeroserv_structure_create(). Initialise with aeroserv_structure_params_init(). */
typedef struct aeroserv_structure_params {
    size_t struct_size;         /**< set by params_init; fields beyond it are not read */
    int n_dof;                  /**< 3 (elastic flap) or 2 (flap locked or prescribed); default 3 */
    double a;                   /**< elastic axis from midchord, semichords (default -0.2) */
    double x_alpha;             /**< static unbalance about the elastic axis, semichords (0.2) */
    double r_alpha2;            /**< squared radius of gyration about the elastic axis (0.29) */
    double omega_h_ratio;       /**< omega_h / omega_alpha (0.3434) */
    double mu;                  /**< mass ratio m / (pi rho b^2), > 0 (100) */
    double c_beta;              /**< hinge from midchord, semichords (0.5: hinge at 75 % chord) */
    double x_beta;              /**< flap static moment about the hinge, semichords (0.008) */
    double r_beta2;             /**< squared flap radius of gyration about the hinge (0.0036) */
    double omega_beta_ratio;    /**< omega_beta / omega_alpha (1.5) */
    double eta;                 /**< hinge-moment correction factor, 0 <= eta <= 1 (default 1) */
    double zeta_h;              /**< structural damping ratio of the plunge spring (0) */
    double zeta_alpha;          /**< of the pitch spring (0) */
    double zeta_beta;           /**< of the flap spring (0) */
    double mach;                /**< freestream Mach number, sets omega_alpha = 2 M / U (0.8) */
    double u_reduced;           /**< reduced velocity U = U_inf/(b omega_alpha), > 0 (2.0) */
    /** 2-DOF only: apply the inertial coupling of a prescribed flap motion, -M[0:2,2] beta''
     *  (default 0: flap inertia neglected, as in the paper). */
    int flap_inertia;
    aeroserv_log_fn log;        /**< optional log callback */
    void *log_user;             /**< its user pointer */
    char *error_text;           /**< optional buffer for a failed create's message */
    size_t error_text_size;     /**< its size */
    /** Optional: on a refusal of one parameter, receives the name of the refused member of
     *  this struct (a static string, spelt as here), else NULL; the case binding maps it to
     *  a case key (aeroserv_case_key_of). Default NULL. @since 0.3 */
    const char **error_field;
    /** 3-DOF only: the flap's spring and damper (omega_beta_ratio, zeta_beta) are a servo's,
     *  acting between the flap and the actuator output beta_a instead of the airfoil: the flap
     *  equation gains omega_alpha^2 K_beta beta_a + C_beta beta_a', beta_a and beta_a' passed
     *  as the @p beta argument of aeroserv_structure_get_derivative() (docs/closed-loop.md
     *  §4.2). Default 0 (a flap spring to the airfoil). @since 0.3 */
    int flap_servo;
    /** 3-DOF only: plunge and pitch held (the section clamped, the flap free: an actuator on a
     *  test stand); their rates and accelerations are zero, the flap row alone is solved.
     *  Default 0. @since 0.3 */
    int hold_section;
} aeroserv_structure_params;

/** @brief Aerodynamic coefficients acting on the section (docs/theory.md §1 signs). */
typedef struct aeroserv_structure_loads {
    double cl;  /**< lift coefficient, positive up */
    double cm;  /**< moment about the elastic axis, positive nose-up, on q c^2 */
    double ch;  /**< hinge moment, positive trailing-edge down, on q c^2 */
} aeroserv_structure_loads;

/** @brief Defaults (the paper's NACA 64A006 3-DOF section at mu = 100). @since 0.1 */
AEROSERV_API void aeroserv_structure_params_init(aeroserv_structure_params *p);

/**
 * @brief Create the model: mass matrix checked positive definite and factorised (LAPACKE).
 * @param[in]  p   parameters (copied).
 * @param[out] out new handle, NULL on failure.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG; AEROSERV_ERR_OUT_OF_RANGE (mu <= 0,
 *         U <= 0, M out of (0, 5), a frequency ratio <= 0, eta outside [0, 1], a damping
 *         ratio < 0; the message names the field and value); AEROSERV_ERR_NONPHYSICAL
 *         (mass matrix not positive definite, e.g. r_alpha2 <= x_alpha^2);
 *         AEROSERV_ERR_LAPACK; AEROSERV_ERR_NO_MEMORY.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_structure_create(const aeroserv_structure_params *p,
                                                       aeroserv_structure **out);

/** @brief Destroy (NULL accepted). @since 0.1 */
AEROSERV_API void aeroserv_structure_destroy(aeroserv_structure *s);

/** @brief Latest failure text ("" if none). @param[in] s the model. @since 0.1 */
AEROSERV_API const char *aeroserv_structure_last_error(const aeroserv_structure *s);

/** @brief Number of degrees of freedom (2 or 3). @param[in] s the model. @since 0.1 */
AEROSERV_API int aeroserv_structure_get_ndof(const aeroserv_structure *s);

/** @brief omega_alpha in flow-time units, 2 M / U. @param[in] s the model. @since 0.1 */
AEROSERV_API double aeroserv_structure_get_omega_alpha(const aeroserv_structure *s);

/** @brief The freestream Mach number the model was created for (its omega_alpha = 2 M / U).
 *  @param[in] s the model. @return M; 0 for NULL. @since 0.3 */
AEROSERV_API double aeroserv_structure_get_mach(const aeroserv_structure *s);

/** @brief Whether the model's flap is driven by a servo (flap_servo set on a 3-DOF model).
 *  @param s the model (NULL: 0). @since 0.3 */
AEROSERV_API int aeroserv_structure_has_servo(const aeroserv_structure *s);

/**
 * @brief The torque a servo applies to the flap, as a hinge-moment coefficient (per q_inf
 *        c^2, positive trailing edge down, the sign of C_h): C_T = (omega_alpha^2 K_beta
 *        (beta_a - beta) + C_beta (beta_a' - beta')) / (8 M^2/(pi mu)). In a steady state it
 *        balances the aerodynamic load: C_T = -eta C_h.
 * @param[in] s the model (3-DOF with flap_servo). @param[in] x state (q, q').
 * @param[in] beta_a the actuator output (beta_a, beta_a'). @param[out] ct the torque.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer, or no servo).
 * @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_structure_get_servo_torque(const aeroserv_structure *s, const double *x,
                                                                 const double *beta_a, double *ct);

/** @brief The hinge-moment correction factor eta of the model (the aerodynamic hinge moment
 *  the flap feels is eta C_h). @param[in] s the model. @return eta; 0 for NULL. @since 0.3 */
AEROSERV_API double aeroserv_structure_get_eta(const aeroserv_structure *s);

/**
 * @brief Natural frequencies (in units of omega_alpha, ascending) and mass-normalised mode
 *        shapes of the undamped section in vacuum (LAPACKE_dsygv on K phi = lambda M phi).
 * @param[in]  s      the model.
 * @param[out] omega  n_dof frequencies omega/omega_alpha.
 * @param[out] modes  n_dof x n_dof, column j = mode j (may be NULL).
 * @return AEROSERV_OK, AEROSERV_ERR_INVALID_ARG, AEROSERV_ERR_LAPACK.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_structure_get_frequencies(const aeroserv_structure *s, double *omega,
                                                                double *modes);

/**
 * @brief Time derivative of the first-order state x = (q, q') (2 n_dof values).
 * @param[in]  s     the model.
 * @param[in]  x     state.
 * @param[in]  loads aerodynamic coefficients (NULL = none: free vibration in vacuum).
 * @param[in]  beta  2-DOF model: prescribed flap angle, velocity and acceleration
 *                   (beta, beta', beta''), used only for the flap's inertial coupling when
 *                   the model has n_dof = 2 and flap_inertia is set; 3-DOF model with
 *                   flap_servo: the actuator output (beta_a, beta_a'), the servo's reference
 *                   (NULL: beta_a = 0). May be NULL.
 * @param[out] xdot  derivative.
 * @return AEROSERV_OK, AEROSERV_ERR_INVALID_ARG.
 * @note Thread-safe for distinct outputs (reads the model only). @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_structure_get_derivative(const aeroserv_structure *s, const double *x,
                                                               const aeroserv_structure_loads *loads,
                                                               const double *beta, double *xdot);

/**
 * @brief Generalised aerodynamic force (4 M^2/(pi mu)) (-C_l, 2 C_m, 2 eta C_h) (n_dof values).
 * @param[in] s the model. @param[in] loads coefficients. @param[out] f forces.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_structure_get_force(const aeroserv_structure *s,
                                                          const aeroserv_structure_loads *loads, double *f);

/**
 * @brief Mechanical energy 1/2 q'^T M q' + 1/2 omega_alpha^2 q^T K q of a state, in units
 *        of m b^2 (a_inf/c)^2.
 * @param[in] s the model. @param[in] x state (2 n_dof). @param[out] energy the energy.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_structure_get_energy(const aeroserv_structure *s, const double *x,
                                                           double *energy);

/**
 * @brief One step of the five-stage Runge-Kutta scheme of the flow solver
 *        (alpha = 1/4, 1/6, 3/8, 1/2, 1) with constant loads: the scheme the coupled solver
 *        uses, for free-vibration checks of the structure alone.
 * @param[in] s the model. @param[in,out] x state. @param[in] dt time step (flow time).
 * @param[in] loads constant loads (NULL = none).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_structure_step(const aeroserv_structure *s, double *x, double dt,
                                                     const aeroserv_structure_loads *loads);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_STRUCTURE_H */
