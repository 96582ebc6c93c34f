/**
 * @file controller.h
 * @brief Adaptive LQ control on the identified ARMA model (docs/control-estimator-lq.md).
 *
 * The ARMA model y_k = sum_{i=1..n_a} a_i y_{k-i} + sum_{i=1..n_b} b_i u_{k-i} of
 * aeroserv_estimator (theta = (a, b)) is realised in observable canonical form of order
 * n = max(n_a, n_b), with a_i = 0 for i > n_a and b_i = 0 for i > n_b:
 *
 *   x_{k+1} = A x_k + B u_k,  y_k = C x_k,
 *   A = [[a_1, 1, 0, .., 0], [a_2, 0, 1, .., 0], .., [a_{n-1}, 0, .., 0, 1], [a_n, 0, .., 0]],
 *   B = (b_1, .., b_n)^T,  C = (1, 0, .., 0),
 *
 * so x_k(1) = y_k and x_k(j) = sum_{i=j..n} (a_i y_{k+j-1-i} + b_i u_{k+j-1-i}) for j >= 2.
 *
 * Cost J = sum_k (x_{k+1}^T Q x_{k+1} + r_u u_k^2), Q = I and r_u = 0.01 rad^-2 by default.
 * Its optimal feedback is u_k = -K x_k with
 *
 *   K = (r_u + B^T P B)^{-1} B^T P A,
 *   P = Q + A^T P A - A^T P B (r_u + B^T P B)^{-1} B^T P A   (DARE),
 *
 * where P = Q + S and x^T S x is the optimal cost-to-go (docs/control-estimator-lq.md).
 * aeroserv_controller_engage() solves the DARE by the Schur method on the symplectic
 * pencil (LAPACKE_dgges, stable eigenvalues ordered first) and checks the residual;
 * afterwards aeroserv_controller_update() takes one Riccati difference step
 * P <- Q + A^T P A - A^T P B (r_u + B^T P B)^{-1} B^T P A with the latest model per sample.
 * The command is clipped to |u| <= beta_max.
 *
 * Threads: one handle serves one thread at a time; const getters may overlap while
 * nothing writes. Distinct handles are independent.
 */
#ifndef AEROSERV_CONTROLLER_H
#define AEROSERV_CONTROLLER_H

#include "aeroserv/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Largest n_a and largest n_b accepted by aeroserv_controller_create(). @since 0.1 */
#define AEROSERV_CONTROLLER_MAX_ORDER 64

/** @brief Opaque adaptive LQ controller. @since 0.1 */
typedef struct aeroserv_controller aeroserv_controller;

/**
 * @brief Parameters of aeroserv_controller_create(). Initialise with
 *        aeroserv_controller_params_init(); the library reads only the fields inside struct_size.
 * @since 0.1
 */
typedef struct aeroserv_controller_params {
    size_t struct_size;     ///< set by params_init; fields beyond it are not read
    int n_modes;            ///< number of structural modes M >= 1 (default 2): n_a = n_b = 2M
    int n_a;                ///< autoregressive order of theta; 0 (default) = 2 n_modes; else 1..AEROSERV_CONTROLLER_MAX_ORDER
    int n_b;                ///< moving-average order of theta; 0 (default) = 2 n_modes; else 1..AEROSERV_CONTROLLER_MAX_ORDER
    double r_u;             ///< input weight r_u > 0, rad^-2 (default 0.01, the paper's value)
    const double *Q;        ///< state weight, n x n row-major, symmetric positive semidefinite (copied); NULL (default) = I
    double beta_max;        ///< command limit beta_max > 0, rad (default 4 deg = 0.0698 rad; HUGE_VAL = no limit)
    aeroserv_log_fn log;    ///< optional log callback (default NULL)
    void *log_user;         ///< its user pointer
    char *error_text;       ///< optional buffer receiving a failed create's message (default NULL)
    size_t error_text_size; ///< its size in bytes (default 0)
} aeroserv_controller_params;

/**
 * @brief Fill @p p with the defaults (M = 2, n_a = n_b = 4, r_u = 0.01, Q = I,
 *        beta_max = 4 deg) and set its struct_size.
 * @param[out] p parameters to initialise (NULL ignored).
 * @since 0.1
 */
AEROSERV_API void aeroserv_controller_params_init(aeroserv_controller_params *p);

/**
 * @brief Create a controller (not engaged); allocates every work array, including the
 *        LAPACK workspace of the DARE solver, so that engage, update and command never allocate.
 * @param[in]  p   parameters (copied; Q copied).
 * @param[out] out new handle, NULL on failure.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer, struct_size too small);
 *         AEROSERV_ERR_OUT_OF_RANGE (n_modes < 1, n_a or n_b out of range, r_u <= 0 or not
 *         finite, beta_max <= 0 or NaN, Q not finite, not symmetric or not positive
 *         semidefinite; the message names the field and value, e.g.
 *         "controller: r_u = 0: must be > 0 and finite"); AEROSERV_ERR_LAPACK;
 *         AEROSERV_ERR_NO_MEMORY. The message of a failure goes to p->error_text when given.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_controller_create(const aeroserv_controller_params *p,
                                                        aeroserv_controller **out);

/**
 * @brief Destroy the controller and free what it allocated.
 * @param[in] c the controller (NULL accepted).
 * @since 0.1
 */
AEROSERV_API void aeroserv_controller_destroy(aeroserv_controller *c);

/**
 * @brief Text of the latest failure on this handle.
 * @param[in] c the controller.
 * @return the message ("" if none, or if @p c is NULL); owned by the handle, valid until
 *         the next call on it.
 * @since 0.1
 */
AEROSERV_API const char *aeroserv_controller_last_error(const aeroserv_controller *c);

/**
 * @brief Engage: realise the model theta, solve the DARE by the Schur method on the
 *        symplectic pencil and set P and K.
 *
 * The pencil [[A, 0], [-Q, I]] - z [[I, B B^T / r_u], [0, A^T]] is reduced by LAPACKE_dgges
 * with its eigenvalues |z| < 1 ordered first; P = Z21 Z11^{-1} from the n leading right
 * Schur vectors. Checks: exactly n eigenvalues inside the unit circle and none within
 * 1e-6 of it, Z11 well conditioned (reciprocal condition number >= 1e-12), relative
 * residual ||P - RHS(P)||_F / ||P||_F < 1e-10. On failure the controller stays (or
 * becomes) disengaged.
 * @param[in] c     the controller.
 * @param[in] theta n_a + n_b model coefficients, a then b (as aeroserv_estimator_get_theta()).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer); AEROSERV_ERR_OUT_OF_RANGE
 *         (a non-finite coefficient); AEROSERV_ERR_NOT_CONVERGED (model not stabilisable:
 *         an eigenvalue of the pencil on the unit circle, fewer than n stable eigenvalues,
 *         or a singular Z11 block, e.g. "controller: engage: model not stabilisable: the
 *         stable deflating subspace has a singular Z11 block (rcond < 1e-12)"; or the
 *         residual check failed); AEROSERV_ERR_LAPACK (dgges failed).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_controller_engage(aeroserv_controller *c, const double *theta);

/**
 * @brief One Riccati difference step with the latest model: realise theta, then
 *        P <- Q + A^T P A - A^T P B (r_u + B^T P B)^{-1} B^T P A and
 *        K = (r_u + B^T P B)^{-1} B^T P A with the new P. O(n^3) BLAS, no allocation.
 * @param[in] c     the controller (engaged).
 * @param[in] theta n_a + n_b model coefficients, a then b.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer); AEROSERV_ERR_STATE (not
 *         engaged); AEROSERV_ERR_OUT_OF_RANGE (a non-finite coefficient; nothing changed);
 *         AEROSERV_ERR_NONPHYSICAL (P became non-finite; the controller disengages).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_controller_update(aeroserv_controller *c, const double *theta);

/**
 * @brief The command u = -K x, clipped to [-beta_max, beta_max].
 * @param[in]  c         the controller (engaged).
 * @param[in]  state     the n values of the observable canonical state x_k
 *                       (aeroserv_controller_get_state()).
 * @param[out] u         the command, rad.
 * @param[out] saturated 1 if -K x was clipped, else 0 (may be NULL).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer); AEROSERV_ERR_STATE (not
 *         engaged); AEROSERV_ERR_OUT_OF_RANGE (a non-finite state entry; @p u untouched).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_controller_command(aeroserv_controller *c, const double *state, double *u,
                                                         int *saturated);

/**
 * @brief Observable canonical state x_k of the current model from the data:
 *        x(1) = y_k, x(j) = sum_{i=j..n} (a_i y_{k-(i-j+1)} + b_i u_{k-(i-j+1)}).
 * @param[in]  c   the controller (engaged: the model of the latest engage or update is used).
 * @param[in]  y   the output y_k.
 * @param[in]  phi the estimator's regressor (y_{k-1} .. y_{k-n_a}, u_{k-1} .. u_{k-n_b})
 *                 (aeroserv_estimator_get_regressor() after the step with y_k).
 * @param[out] x   n values.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer); AEROSERV_ERR_STATE (not engaged).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_controller_get_state(const aeroserv_controller *c, double y,
                                                           const double *phi, double *x);

/**
 * @brief Replace the Riccati matrix (e.g. a warm start or a saved state) and recompute K
 *        with the current model.
 * @param[in] c the controller (engaged).
 * @param[in] P n x n symmetric matrix (row-major; copied).
 * @param[in] n its order; must equal max(n_a, n_b).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer); AEROSERV_ERR_STATE (not
 *         engaged); AEROSERV_ERR_SIZE_MISMATCH; AEROSERV_ERR_OUT_OF_RANGE (non-finite or
 *         not symmetric to 1e-12 relative; nothing changed).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_controller_set_riccati(aeroserv_controller *c, const double *P, size_t n);

/**
 * @brief Disengage: forget P, K and the model (parameters kept). No allocation.
 * @param[in] c the controller.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p c NULL).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_controller_reset(aeroserv_controller *c);

/**
 * @brief Whether the controller is engaged.
 * @param[in] c the controller.
 * @return 1 if engaged, 0 if not or if @p c is NULL.
 * @since 0.1
 */
AEROSERV_API int aeroserv_controller_is_engaged(const aeroserv_controller *c);

/**
 * @brief State dimension n = max(n_a, n_b).
 * @param[in] c the controller.
 * @return n; 0 when @p c is NULL.
 * @since 0.1
 */
AEROSERV_API int aeroserv_controller_get_order(const aeroserv_controller *c);

/**
 * @brief The Riccati matrix P (the DARE solution after engage, then the latest
 *        difference step).
 * @param[in]  c the controller (engaged).
 * @param[out] P n x n row-major, symmetric.
 * @param[in]  n its order; must equal max(n_a, n_b).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG; AEROSERV_ERR_STATE (not engaged);
 *         AEROSERV_ERR_SIZE_MISMATCH.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_controller_get_riccati(const aeroserv_controller *c, double *P, size_t n);

/**
 * @brief The feedback gain K (u = -K x before clipping).
 * @param[in]  c the controller (engaged).
 * @param[out] K n values.
 * @param[in]  n must equal max(n_a, n_b).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG; AEROSERV_ERR_STATE (not engaged);
 *         AEROSERV_ERR_SIZE_MISMATCH.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_controller_get_gain(const aeroserv_controller *c, double *K, size_t n);

/**
 * @brief The realisation (A, B, C) of the current model.
 * @param[in]  c the controller (engaged).
 * @param[out] A n x n row-major (may be NULL).
 * @param[out] B n values (may be NULL).
 * @param[out] C n values, (1, 0, .., 0) (may be NULL).
 * @param[in]  n must equal max(n_a, n_b).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG; AEROSERV_ERR_STATE (not engaged);
 *         AEROSERV_ERR_SIZE_MISMATCH.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_controller_get_model(const aeroserv_controller *c, double *A, double *B,
                                                           double *C, size_t n);

/**
 * @brief Relative residual ||P - RHS(P)||_F / ||P||_F of the DARE solution found by the
 *        latest successful engage.
 * @param[in] c the controller.
 * @return the residual; 0 if never engaged or @p c is NULL.
 * @since 0.1
 */
AEROSERV_API double aeroserv_controller_get_dare_residual(const aeroserv_controller *c);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_CONTROLLER_H */
