/**
 * @file estimator.h
 * @brief On-line identification of the SISO ARMA model of the aeroservoelastic system by
 *        recursive least squares in Bierman's U-D factorised form (docs/control-estimator-lq.md).
 *
 * Model (deterministic ARMA, n_a autoregressive and n_b moving-average coefficients,
 * n_a = n_b = 2M for M modes by default):
 *
 *   y_k = sum_{i=1..n_a} a_i y_{k-i} + sum_{i=1..n_b} b_i u_{k-i} = phi_k^T theta
 *
 * with theta = (a_1 .. a_{n_a}, b_1 .. b_{n_b}) and the regressor
 * phi_k = (y_{k-1} .. y_{k-n_a}, u_{k-1} .. u_{k-n_b}). y is the (filtered, scaled) sensor
 * output and u the flap command in radians. The estimator keeps the covariance
 * P = U D U^T only through its factors (U unit upper triangular, D diagonal and
 * positive); P is never formed. With forgetting factor lambda the update is
 *
 *   e_k = y_k - phi_k^T theta_{k-1},  K_k = P phi_k / (lambda + phi_k^T P phi_k),
 *   theta_k = theta_{k-1} + K_k e_k,  P <- (P - K_k phi_k^T P) / lambda,
 *
 * carried out on U and D by Bierman's algorithm (docs/control-estimator-lq.md).
 *
 * Sampling: call aeroserv_estimator_step() once per sample k with the input u_{k-1}
 * applied at the previous sample and the new output y_k. Before the first call the
 * regressor is zero (system at rest). In the adaptive loop the order is: measure y_k,
 * estimator step(u_{k-1}, y_k), controller update and command u_k, apply u_k.
 *
 * Threads: one handle serves one thread at a time; const getters may overlap while
 * nothing writes. Distinct handles are independent.
 */
#ifndef AEROSERV_ESTIMATOR_H
#define AEROSERV_ESTIMATOR_H

#include "aeroserv/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Largest n_a and largest n_b accepted by aeroserv_estimator_create(). @since 0.1 */
#define AEROSERV_ESTIMATOR_MAX_ORDER 256

/** @brief Opaque U-D recursive least-squares estimator of an ARMA model. @since 0.1 */
typedef struct aeroserv_estimator aeroserv_estimator;

/**
 * @brief Parameters of aeroserv_estimator_create(). Initialise with
 *        aeroserv_estimator_params_init(); the library reads only the fields inside struct_size.
 * @since 0.1
 */
typedef struct aeroserv_estimator_params {
    size_t struct_size;     ///< set by params_init; fields beyond it are not read
    int n_modes;            ///< number of structural modes M >= 1 (default 2): n_a = n_b = 2M
    int n_a;                ///< autoregressive order; 0 (default) = 2 n_modes; else 1..AEROSERV_ESTIMATOR_MAX_ORDER
    int n_b;                ///< moving-average order; 0 (default) = 2 n_modes; else 1..AEROSERV_ESTIMATOR_MAX_ORDER
    double lambda;          ///< forgetting factor in (0, 1] (default 1: no forgetting)
    double p0;              ///< initial covariance P = p0 I, finite and > 0 (default 1e4)
    const double *theta0;   ///< initial estimate (n_a + n_b values, a then b; copied); NULL (default) = zeros
    aeroserv_log_fn log;    ///< optional log callback (default NULL)
    void *log_user;         ///< its user pointer
    char *error_text;       ///< optional buffer receiving a failed create's message (default NULL)
    size_t error_text_size; ///< its size in bytes (default 0)
} aeroserv_estimator_params;

/**
 * @brief Fill @p p with the defaults (M = 2, n_a = n_b = 4, lambda = 1, p0 = 1e4) and set
 *        its struct_size.
 * @param[out] p parameters to initialise (NULL ignored).
 * @since 0.1
 */
AEROSERV_API void aeroserv_estimator_params_init(aeroserv_estimator_params *p);

/**
 * @brief Create an estimator: allocates theta, the regressor and the U-D factors
 *        (U = I, D = p0), so that aeroserv_estimator_step() never allocates.
 * @param[in]  p   parameters (copied; theta0 copied).
 * @param[out] out new handle, NULL on failure.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer, struct_size too small);
 *         AEROSERV_ERR_OUT_OF_RANGE (n_modes < 1, n_a or n_b negative or above
 *         AEROSERV_ESTIMATOR_MAX_ORDER, lambda outside (0, 1], p0 <= 0 or not finite, a
 *         non-finite theta0 entry; the message names the field and its value, e.g.
 *         "estimator: lambda = 1.5: out of range (0, 1]"); AEROSERV_ERR_NO_MEMORY.
 *         The message of a failure goes to p->error_text when given.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_estimator_create(const aeroserv_estimator_params *p,
                                                       aeroserv_estimator **out);

/**
 * @brief Destroy the estimator and free what it allocated.
 * @param[in] e the estimator (NULL accepted).
 * @since 0.1
 */
AEROSERV_API void aeroserv_estimator_destroy(aeroserv_estimator *e);

/**
 * @brief Text of the latest failure on this handle.
 * @param[in] e the estimator.
 * @return the message ("" if none, or if @p e is NULL); owned by the handle, valid until the
 *         next call on it.
 * @since 0.1
 */
AEROSERV_API const char *aeroserv_estimator_last_error(const aeroserv_estimator *e);

/**
 * @brief One recursive least-squares update with the sample pair (u_{k-1}, y_k).
 *
 * Shifts u_prev and the previous output into the regressor, forming
 * phi_k = (y_{k-1} .. y_{k-n_a}, u_{k-1} .. u_{k-n_b}); computes the a priori prediction
 * error e_k = y_k - phi_k^T theta; updates theta, U and D by Bierman's algorithm with the
 * forgetting factor; keeps y_k for the next regressor. O((n_a + n_b)^2), no allocation.
 * @param[in]  e      the estimator.
 * @param[in]  u_prev input u_{k-1} applied at the previous sample (flap angle, rad).
 * @param[in]  y      new output y_k.
 * @param[out] error  a priori prediction error e_k (may be NULL).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p e NULL); AEROSERV_ERR_OUT_OF_RANGE
 *         (u_prev or y not finite, e.g. "estimator: step: y = nan: sample must be finite";
 *         the estimator is left unchanged).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_estimator_step(aeroserv_estimator *e, double u_prev, double y,
                                                     double *error);

/**
 * @brief Restart: theta back to theta0 (or zeros), regressor and stored output zero,
 *        covariance p0 I with the p0 of the parameters, update count zero. No allocation.
 * @param[in] e the estimator.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p e NULL).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_estimator_reset(aeroserv_estimator *e);

/**
 * @brief Covariance reset on demand: U = I, D = p0 (P = p0 I); theta and the regressor are
 *        kept, so the estimator re-adapts quickly from its current estimate.
 * @param[in] e  the estimator.
 * @param[in] p0 new initial covariance, finite and > 0.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p e NULL); AEROSERV_ERR_OUT_OF_RANGE
 *         (p0 <= 0 or not finite: "estimator: p0 = 0: must be > 0 and finite"; nothing changed).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_estimator_reset_covariance(aeroserv_estimator *e, double p0);

/**
 * @brief Change the forgetting factor; used from the next step on.
 * @param[in] e      the estimator.
 * @param[in] lambda forgetting factor in (0, 1].
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p e NULL); AEROSERV_ERR_OUT_OF_RANGE
 *         (lambda outside (0, 1]; old value kept).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_estimator_set_lambda(aeroserv_estimator *e, double lambda);

/**
 * @brief Replace the estimate theta (the covariance factors are kept).
 * @param[in] e     the estimator.
 * @param[in] theta n_a + n_b values, a then b (copied).
 * @param[in] n     number of values in @p theta; must equal n_a + n_b.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer); AEROSERV_ERR_SIZE_MISMATCH
 *         (@p n wrong); AEROSERV_ERR_OUT_OF_RANGE (a non-finite value; nothing changed).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_estimator_set_theta(aeroserv_estimator *e, const double *theta,
                                                          size_t n);

/**
 * @brief Model orders.
 * @param[in]  e   the estimator.
 * @param[out] n_a autoregressive order (may be NULL).
 * @param[out] n_b moving-average order (may be NULL).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p e NULL).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_estimator_get_orders(const aeroserv_estimator *e, int *n_a, int *n_b);

/**
 * @brief Current estimate theta = (a_1 .. a_{n_a}, b_1 .. b_{n_b}).
 * @param[in]  e     the estimator.
 * @param[out] theta n_a + n_b values.
 * @param[in]  n     capacity of @p theta; must equal n_a + n_b.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer); AEROSERV_ERR_SIZE_MISMATCH.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_estimator_get_theta(const aeroserv_estimator *e, double *theta, size_t n);

/**
 * @brief The factors of the covariance P = U D U^T (P itself is never formed).
 * @param[in]  e the estimator.
 * @param[out] U n x n row-major unit upper triangular factor, n = n_a + n_b (may be NULL).
 * @param[out] D the n diagonal entries of D, all > 0 (may be NULL).
 * @param[in]  n number of parameters; must equal n_a + n_b.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p e NULL); AEROSERV_ERR_SIZE_MISMATCH.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_estimator_get_factors(const aeroserv_estimator *e, double *U, double *D,
                                                            size_t n);

/**
 * @brief The regressor of the latest update, phi_k = (y_{k-1} .. y_{k-n_a}, u_{k-1} .. u_{k-n_b})
 *        (zeros before the first step): with y_k it gives the controller's observable
 *        canonical state (aeroserv_controller_get_state()).
 * @param[in]  e   the estimator.
 * @param[out] phi n_a + n_b values.
 * @param[in]  n   capacity of @p phi; must equal n_a + n_b.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer); AEROSERV_ERR_SIZE_MISMATCH.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_estimator_get_regressor(const aeroserv_estimator *e, double *phi,
                                                              size_t n);

/**
 * @brief A priori prediction error e_k of the latest update.
 * @param[in] e the estimator.
 * @return e_k; 0 before the first step or when @p e is NULL.
 * @since 0.1
 */
AEROSERV_API double aeroserv_estimator_get_prediction_error(const aeroserv_estimator *e);

/**
 * @brief Number of updates since create or the latest aeroserv_estimator_reset().
 * @param[in] e the estimator.
 * @return the count; 0 when @p e is NULL.
 * @since 0.1
 */
AEROSERV_API long aeroserv_estimator_get_count(const aeroserv_estimator *e);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_ESTIMATOR_H */
