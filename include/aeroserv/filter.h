/**
 * @file filter.h
 * @brief Low-pass Butterworth filters: digital (cascaded sections) and analog (exact
 *        stepping under a piecewise-linear input) (docs/control-filter-actuator.md).
 *
 * The antialiasing filter of the sampled-data controller: order n (1 to 20), input samples
 * every dt (flow time c/a_inf), cutoff omega_c (radians per flow time; for the digital
 * kinds 0 < omega_c < pi/dt). With theta = omega dt:
 *
 * - AEROSERV_FILTER_SINE_BUTTERWORTH, the paper's "sine-Butterworth":
 *   |H|^2 = 1 / (1 + (sin(theta/2) / sin(theta_c/2))^(2n)). All-pole:
 *   H(z) = prod_k (1 - p_k) / prod_k (1 - p_k z^-1), its n zeros at z = 0 only, no delay
 *   factor (the output depends on the current input), phase 0 at DC and at Nyquist.
 * - AEROSERV_FILTER_TANGENT_BUTTERWORTH, the bilinear-transform Butterworth (prewarped):
 *   |H|^2 = 1 / (1 + (tan(theta/2) / tan(theta_c/2))^(2n)), n zeros at z = -1.
 *
 * - AEROSERV_FILTER_ANALOG_BUTTERWORTH, the continuous-time Butterworth prototype
 *   |H(i omega)|^2 = 1 / (1 + (omega / omega_c)^(2n)), the limit of both digital forms as
 *   dt -> 0. Its state-space form (cascaded sections) is integrated exactly over each dt
 *   for an input that varies linearly between consecutive samples (first-order hold), so
 *   the output at the sample instants converges as O(dt^2) to the filter's response to the
 *   continuous input, and does not otherwise depend on dt. The first call after create or
 *   reset is instant 0: the filter at rest receives its first input value (a step from
 *   0 at that instant) and returns 0; each later call advances dt.
 *
 * The digital kinds have H(1) = 1, unit DC gain in every section: n/2 second-order sections
 * (plus one first-order section when n is odd), each run in transposed direct form II.
 * docs/control-filter-actuator.md derives the poles.
 *
 * Thread note: distinct filters may run in distinct threads; one filter serves one thread
 * at a time; the const getters may overlap while nothing steps or resets it.
 */
#ifndef AEROSERV_FILTER_H
#define AEROSERV_FILTER_H

#include "aeroserv/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Opaque low-pass filter. @since 0.1 */
typedef struct aeroserv_filter aeroserv_filter;

/** @brief Largest filter order accepted. @since 0.1 */
#define AEROSERV_FILTER_MAX_ORDER 20

/** @brief Number of doubles per row of aeroserv_filter_get_sections(): b0 b1 b2 a0 a1 a2. @since 0.1 */
#define AEROSERV_FILTER_SECTION_COEFFS 6

/** @brief Family of the filter. @since 0.1 */
typedef enum aeroserv_filter_kind {
    AEROSERV_FILTER_SINE_BUTTERWORTH = 0,   ///< all-pole, |H|^2 = 1/(1 + (sin(theta/2)/sin(theta_c/2))^(2n))
    AEROSERV_FILTER_TANGENT_BUTTERWORTH = 1, ///< bilinear, |H|^2 = 1/(1 + (tan(theta/2)/tan(theta_c/2))^(2n))
    AEROSERV_FILTER_ANALOG_BUTTERWORTH = 2   ///< continuous time, |H|^2 = 1/(1 + (omega/omega_c)^(2n)), exact steps (@since 0.2)
} aeroserv_filter_kind;

/** @brief Parameters of aeroserv_filter_create(). Initialise with aeroserv_filter_params_init(). @since 0.1 */
typedef struct aeroserv_filter_params {
    size_t struct_size;         ///< set by params_init; fields beyond it are not read
    aeroserv_filter_kind kind;  ///< filter family (default AEROSERV_FILTER_SINE_BUTTERWORTH)
    int order;                  ///< order n, 1 to AEROSERV_FILTER_MAX_ORDER (default 10, the paper's)
    double dt;                  ///< interval between input samples, flow time c/a_inf, > 0 (default 0.05)
    double omega_c;             ///< cutoff, rad per flow time: digital kinds in (0, pi/dt), analog in (0, 1e6/dt] (default 1.0)
    aeroserv_log_fn log;        ///< optional log callback (NULL: none)
    void *log_user;             ///< its user pointer
    char *error_text;           ///< optional buffer for a failed create's message (NULL: none)
    size_t error_text_size;     ///< its size in bytes
} aeroserv_filter_params;

/**
 * @brief Fill @p p with the defaults (10th-order sine-Butterworth, dt = 0.05, omega_c = 1).
 * @param[out] p parameters to initialise (NULL ignored); sets p->struct_size.
 * @since 0.1
 */
AEROSERV_API void aeroserv_filter_params_init(aeroserv_filter_params *p);

/**
 * @brief Create a filter: poles and section coefficients are computed here; zero state.
 * @param[in]  p   parameters (copied; only the first p->struct_size bytes are read).
 * @param[out] out new handle, NULL on failure.
 * @return AEROSERV_OK;
 *         AEROSERV_ERR_INVALID_ARG (@p p or @p out NULL, struct_size too small);
 *         AEROSERV_ERR_OUT_OF_RANGE (unknown kind, order outside [1, 20], dt not > 0,
 *         omega_c outside (0, pi/dt) (digital) or (0, 1e6/dt] (analog), NaN or infinite
 *         values; the message names the field and value, e.g. "filter: omega_c = 3.2: out
 *         of range (0, pi/dt = 3.14159)");
 *         AEROSERV_ERR_NO_MEMORY.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_filter_create(const aeroserv_filter_params *p, aeroserv_filter **out);

/**
 * @brief Destroy a filter.
 * @param[in] f the filter (NULL accepted).
 * @since 0.1
 */
AEROSERV_API void aeroserv_filter_destroy(aeroserv_filter *f);

/**
 * @brief Latest failure text of a filter.
 * @param[in] f the filter.
 * @return text owned by the filter, valid until the next call on it; "" when none or @p f NULL.
 * @since 0.1
 */
AEROSERV_API const char *aeroserv_filter_last_error(const aeroserv_filter *f);

/**
 * @brief Filter one sample: y_k from x_k and the stored state. Does not allocate.
 *
 * Analog kind: y_k = y(k dt) for the input that is 0 before instant 0 and linear between
 * the samples x_0, x_1, ..., x_k (so y_0 = 0).
 * @param[in]  f the filter.
 * @param[in]  x input sample x_k (finite).
 * @param[out] y output sample y_k.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p f or @p y NULL, or @p x not finite:
 *         the state is left unchanged).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_filter_step(aeroserv_filter *f, double x, double *y);

/**
 * @brief Filter a continuous input given at instants of the caller's own clock (a flow
 *        solver's steps): advance the filter over an interval @p span in which the input
 *        went linearly from the previous call's @p x to this one. Does not allocate.
 *
 * - The first call after create or reset is instant 0: the filter takes @p x as its first
 *   sample (@p span is not read), as aeroserv_filter_step() would.
 * - Digital kinds keep their own instants, multiples of dt from instant 0, whatever the
 *   spans: each own instant inside (t, t + span] receives the input interpolated linearly
 *   across the interval, and @p y is the output of the latest own instant (held between
 *   them). An interval end within 1e-9 dt of an own instant is that instant, so a caller
 *   whose intervals add up to whole filter intervals meets them exactly; with span = dt
 *   this is aeroserv_filter_step().
 * - The analog kind steps exactly over the interval, which must then equal dt (1e-9
 *   relative): aeroserv_filter_step().
 *
 * The output therefore depends on the caller's intervals only through the linear
 * interpolation of its input (O(span^2)). Use either this or aeroserv_filter_step() on one
 * filter between resets.
 * @param[in]  f    the filter.
 * @param[in]  x    input at the end of the interval (finite).
 * @param[in]  span length of the interval, flow time, > 0 (at most 1e7 dt).
 * @param[out] y    output at the end of the interval (the latest own instant's).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p f or @p y NULL, @p x not finite);
 *         AEROSERV_ERR_OUT_OF_RANGE (@p span not > 0 or above 1e7 dt; the analog kind with
 *         @p span != dt). On failure the state is unchanged.
 * @since 0.2
 */
AEROSERV_API aeroserv_status aeroserv_filter_feed(aeroserv_filter *f, double x, double span, double *y);

/**
 * @brief Zero the state (as just created): the next outputs repeat those of a new filter.
 * @param[in] f the filter.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p f NULL).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_filter_reset(aeroserv_filter *f);

/**
 * @brief Frequency response H(e^{i omega dt}) evaluated from the section coefficients;
 *        for the analog kind the continuous-time H(i omega) of the prototype.
 *
 * The phase is the sum of the sections' phases, each continuous in omega, so it is
 * unwrapped: the sine-Butterworth's phase is 0 at omega = 0 and at omega = pi/dt; the
 * tangent form tends to -n pi/2 at pi/dt (the value returned there, where the magnitude is 0).
 * @param[in]  f         the filter.
 * @param[in]  omega     angular frequency, rad per flow time, in [0, pi/dt] (analog: any finite omega >= 0).
 * @param[out] magnitude |H| (may be NULL).
 * @param[out] phase     arg H in radians, unwrapped (may be NULL).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p f NULL);
 *         AEROSERV_ERR_OUT_OF_RANGE (@p omega outside [0, pi/dt] or NaN).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_filter_get_response(const aeroserv_filter *f, double omega,
                                                          double *magnitude, double *phase);

/**
 * @brief Number of sections: (order + 1) / 2.
 * @param[in] f the filter.
 * @return the count; 0 when @p f is NULL.
 * @since 0.1
 */
AEROSERV_API int aeroserv_filter_get_section_count(const aeroserv_filter *f);

/**
 * @brief Section coefficients, one row of AEROSERV_FILTER_SECTION_COEFFS doubles per section:
 *        (b0, b1, b2, a0 = 1, a1, a2) of (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2),
 *        the layout of SciPy's "sos". A first-order section has b2 = a2 = 0; it is last.
 *        Every section has unit gain at z = 1.
 * @param[in]  f          the filter.
 * @param[out] sos        n_sections * AEROSERV_FILTER_SECTION_COEFFS values, row-major.
 * @param[in]  n_sections capacity in rows; must equal aeroserv_filter_get_section_count().
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p f or @p sos NULL);
 *         AEROSERV_ERR_SIZE_MISMATCH (@p n_sections differs from the section count);
 *         AEROSERV_ERR_UNSUPPORTED (the analog kind: it has no z-domain sections).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_filter_get_sections(const aeroserv_filter *f, double *sos,
                                                          size_t n_sections);

/**
 * @brief Poles of the filter, one per order: z-plane, inside the unit circle, for the
 *        digital kinds; s-plane (rad per flow time, omega_c e^{i(pi/2 + pi(2k+1)/(2n))}),
 *        in the left half-plane, for the analog kind.
 *
 * Section j (rows of aeroserv_filter_get_sections()) holds poles 2j and 2j+1 (a complex
 * pair, upper half-plane first); the first-order section holds the last, real, pole.
 * @param[in]  f       the filter.
 * @param[out] re      real parts, @p n values.
 * @param[out] im      imaginary parts, @p n values.
 * @param[in]  n       capacity; must equal the order.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (a NULL pointer);
 *         AEROSERV_ERR_SIZE_MISMATCH (@p n differs from the order).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_filter_get_poles(const aeroserv_filter *f, double *re, double *im,
                                                       size_t n);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_FILTER_H */
