/**
 * @file actuator.h
 * @brief Kinematic flap actuator (rate limit, optional first-order lag, amplitude limit)
 *        and the acceleration sensor's scaling (docs/control-filter-actuator.md).
 *
 * The paper's "simple actuator dynamics": the flap angle beta (radians, positive
 * trailing-edge down) is prescribed kinematically, its inertia neglected. Over each call
 * the command c (held constant) is clamped to [-beta_max, beta_max]; the optional lag
 * tau f' = c - f filters it; the flap follows f at a rate of at most rate_max:
 * beta' = f' while beta = f and |f'| <= rate_max, otherwise beta' = rate_max sign(f - beta).
 * This motion is integrated exactly (the catch-up instants are found to rounding).
 * Because c, f and beta start within the limits, beta never leaves them.
 *
 * Units (docs/theory.md §1): time is flow time c/a_inf, rates are rad per flow time. The paper
 * gives its rate, 1 deg per c sqrt(gamma)/a_inf, in its own time unit c sqrt(gamma)/a_inf,
 * so the default rate_max is (pi/180)/sqrt(1.4) = 0.0147507 rad per flow time; with
 * c = 10 ft and a_inf = 1100 ft/s (c sqrt(gamma)/a_inf = 0.0107565 s) this is 92.97 deg/s,
 * the paper's "93 deg/s".
 *
 * Thread note: distinct actuators may run in distinct threads; one actuator serves one
 * thread at a time; the const getters may overlap while nothing steps or resets it.
 */
#ifndef AEROSERV_ACTUATOR_H
#define AEROSERV_ACTUATOR_H

#include "aeroserv/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Opaque flap actuator. @since 0.1 */
typedef struct aeroserv_actuator aeroserv_actuator;

/**
 * @brief The paper's flap rate, 1 deg per c sqrt(gamma)/a_inf, in rad per flow time c/a_inf:
 *        (pi/180)/sqrt(1.4).
 * @since 0.1
 */
#define AEROSERV_ACTUATOR_PAPER_RATE (0.017453292519943295 / 1.1832159566199232)

/** @brief Parameters of aeroserv_actuator_create(). Initialise with aeroserv_actuator_params_init(). @since 0.1 */
typedef struct aeroserv_actuator_params {
    size_t struct_size;         ///< set by params_init; fields beyond it are not read
    double rate_max;            ///< rate limit, rad per flow time, > 0, INFINITY = none (AEROSERV_ACTUATOR_PAPER_RATE)
    double tau;                 ///< first-order lag time constant, flow time, >= 0; 0 = no lag (default 0)
    double beta_max;            ///< amplitude limit, rad, > 0; INFINITY = none (default 4 deg, the paper's)
    double beta0;               ///< initial flap angle, rad, |beta0| <= beta_max (default 0)
    aeroserv_log_fn log;        ///< optional log callback (NULL: none)
    void *log_user;             ///< its user pointer
    char *error_text;           ///< optional buffer for a failed create's message (NULL: none)
    size_t error_text_size;     ///< its size in bytes
} aeroserv_actuator_params;

/**
 * @brief Fill @p p with the defaults: the paper's rate, no lag, beta_max = 4 deg, beta0 = 0.
 * @param[out] p parameters to initialise (NULL ignored); sets p->struct_size.
 * @since 0.1
 */
AEROSERV_API void aeroserv_actuator_params_init(aeroserv_actuator_params *p);

/**
 * @brief Create an actuator at rest at beta0 (lag state beta0, rate 0).
 * @param[in]  p   parameters (copied; only the first p->struct_size bytes are read).
 * @param[out] out new handle, NULL on failure.
 * @return AEROSERV_OK;
 *         AEROSERV_ERR_INVALID_ARG (@p p or @p out NULL, struct_size too small);
 *         AEROSERV_ERR_OUT_OF_RANGE (rate_max not > 0, tau < 0 or infinite, beta_max not > 0,
 *         |beta0| > beta_max, NaN; the message names the field and value, e.g.
 *         "actuator: beta_max = 0: must be > 0");
 *         AEROSERV_ERR_NO_MEMORY.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_actuator_create(const aeroserv_actuator_params *p,
                                                      aeroserv_actuator **out);

/**
 * @brief Destroy an actuator.
 * @param[in] a the actuator (NULL accepted).
 * @since 0.1
 */
AEROSERV_API void aeroserv_actuator_destroy(aeroserv_actuator *a);

/**
 * @brief Latest failure text of an actuator.
 * @param[in] a the actuator.
 * @return text owned by the actuator, valid until the next call on it; "" when none or @p a NULL.
 * @since 0.1
 */
AEROSERV_API const char *aeroserv_actuator_last_error(const aeroserv_actuator *a);

/**
 * @brief Advance the flap over @p dt toward a command held constant over the interval.
 *
 * Exact for the rate-limited ramp and, with a lag, for the exponential approach of the
 * lagged command f(t) = c + (f(0) - c) exp(-t/tau) followed at a limited rate. A command
 * beyond +-beta_max is clamped to it (saturation, not an error). Does not allocate.
 * @param[in]  a        the actuator.
 * @param[in]  command  commanded flap angle, rad (finite).
 * @param[in]  dt       interval, flow time, > 0 (finite).
 * @param[out] beta     flap angle at the end of the interval, rad (may be NULL).
 * @param[out] beta_dot flap rate at the end of the interval (the rate it leaves with),
 *                      rad per flow time: +-rate_max while chasing, f' while following
 *                      the lagged command, 0 at rest on the command (may be NULL).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p a NULL);
 *         AEROSERV_ERR_OUT_OF_RANGE (dt not > 0, command not finite; the state is unchanged
 *         and the message names the value, e.g. "actuator: dt = 0: must be > 0").
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_actuator_step(aeroserv_actuator *a, double command, double dt,
                                                    double *beta, double *beta_dot);

/**
 * @brief Put the flap at rest at @p beta0 (lag state beta0, rate 0), keeping the parameters.
 * @param[in] a     the actuator.
 * @param[in] beta0 flap angle, rad, |beta0| <= beta_max.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p a NULL);
 *         AEROSERV_ERR_OUT_OF_RANGE (|beta0| > beta_max or NaN; state unchanged).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_actuator_reset(aeroserv_actuator *a, double beta0);

/**
 * @brief Current flap state.
 * @param[in]  a        the actuator.
 * @param[out] beta     flap angle, rad (may be NULL).
 * @param[out] beta_dot flap rate, rad per flow time (may be NULL).
 * @param[out] lagged   lag state f, rad (equal to the last clamped command without lag; may be NULL).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p a NULL).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_actuator_get_state(const aeroserv_actuator *a, double *beta,
                                                         double *beta_dot, double *lagged);

/**
 * @brief Largest change of flap angle the actuator can make over an interval, for a
 *        command step of 2 beta_max from rest: min(2 beta_max, rate_max dt) without lag.
 *        With a lag the value is found by stepping a copy of the actuator's parameters,
 *        from rest at -beta_max, toward +beta_max.
 * @param[in]  a     the actuator.
 * @param[in]  dt    interval, flow time, > 0 (e.g. the sampling time T_e).
 * @param[out] delta the change, rad.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p a or @p delta NULL);
 *         AEROSERV_ERR_OUT_OF_RANGE (dt not > 0).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_actuator_get_max_change(const aeroserv_actuator *a, double dt,
                                                              double *delta);

/**
 * @brief The paper's sensor scaling: y = 100 acc.
 *
 * The paper multiplies the measured vertical acceleration by 100 c/a_inf^2. Our
 * accelerations are already in units of a_inf^2/c (docs/theory.md §1), so the scaled output is
 * 100 times the nondimensional acceleration; the sign is passed through unchanged.
 * @param[in]  acc vertical acceleration at the sensor, a_inf^2/c (finite).
 * @param[out] y   scaled sensor output.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p y NULL, @p acc not finite).
 * @note Thread-safe; no state. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_sensor_scale_acceleration(double acc, double *y);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_ACTUATOR_H */
