/**
 * @file identify.h
 * @brief Response identification of time-domain aeroelastic runs: damping and frequency
 *        of a sampled response (log decrement, matrix pencil) and its classification
 *        (decaying, flutter, limit cycle, divergence, neutral).
 *
 * Signals are uniformly sampled, y[k] = y(k dt), k = 0 .. n-1, e.g. the pitch angle
 * alpha(t) of an open-loop run. Time is in the signal's own unit (flow time c/a_inf in
 * the library, docs/theory.md §1); frequencies come out in rad per that unit.
 *
 * A mode is written y(t) = A exp(-zeta omega t) cos(omega sqrt(1 - zeta^2) t + phi):
 * its discrete pole is z = exp((-zeta omega +/- i omega sqrt(1 - zeta^2)) dt). A real pole
 * z > 0 (non-oscillatory mode) has omega = |ln z| / dt and zeta = +1 (decaying) or -1
 * (growing); a constant (z = 1) has omega = 0 and zeta = 0.
 *
 * The thresholds of the classification are fields of aeroserv_identify_params; their
 * defaults and the reasons for them are listed there and in docs/identify.md.
 *
 * Threads: the calls keep no state between calls and share none; any number may run
 * concurrently on distinct (or the same, read-only) input arrays.
 */
#ifndef AEROSERV_IDENTIFY_H
#define AEROSERV_IDENTIFY_H

#include "aeroserv/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Kind of a response, from aeroserv_identify_classify(). @since 0.1 */
typedef enum aeroserv_response_kind {
    AEROSERV_RESPONSE_DECAYING = 0,     /**< oscillation (or real mode) dying out: zeta > zeta_tol */
    AEROSERV_RESPONSE_GROWING = 1,      /**< flutter: zeta < -zeta_tol and the amplitude still grows at the end */
    AEROSERV_RESPONSE_LIMIT_CYCLE = 2,  /**< the amplitude grew or decayed and has settled (limit-cycle oscillation) */
    AEROSERV_RESPONSE_DIVERGENCE = 3,   /**< non-oscillatory growth, including weak divergence (drifting mean) */
    AEROSERV_RESPONSE_NEUTRAL = 4,      /**< constant amplitude throughout, |zeta| <= zeta_tol (or no motion) */
    AEROSERV_RESPONSE_UNKNOWN = 5       /**< too few cycles, or a response that fits none of the above */
} aeroserv_response_kind;

/** @brief Damping, frequency and amplitude of one identified mode. @since 0.1 */
typedef struct aeroserv_damping_estimate {
    double zeta;       ///< damping ratio (fraction of critical); negative = growing
    double omega;      ///< natural circular frequency, rad per the signal's time unit (dt's unit)
    double amplitude;  ///< amplitude of the mode at t = 0 (the first sample), signal units
    double confidence; ///< fit quality in [0, 1]: 1 - relative residual energy of the fit
    int n_modes_used;  ///< number of modes in the fitted model (1 for the log decrement)
} aeroserv_damping_estimate;

/**
 * @brief Options of the identification calls. Initialise with aeroserv_identify_params_init().
 *
 * Every call takes a pointer to these (NULL = defaults). The library reads only the fields
 * inside struct_size, so fields can be appended without an ABI break.
 * @since 0.1
 */
typedef struct aeroserv_identify_params {
    size_t struct_size;      ///< set by params_init; fields beyond it are not read
    /** Neutral band of the damping ratio: |zeta| <= zeta_tol is neutral. Default 1e-3
     *  (0.1 % of critical): ten times below the 1-2 % structural damping of a typical
     *  section, and the damping at which the amplitude changes by 2 % in 3 cycles, i.e.
     *  the resolution of the limit-cycle test below. Must lie in [0, 0.5). */
    double zeta_tol;
    /** Limit-cycle settling: the peak amplitude (half peak-to-peak) of the last
     *  lco_cycles cycles varies by less than this relative amount. Default 0.02 (2 %),
     *  the scatter of a converged CFD limit cycle sampled at 30+ points per period.
     *  Must lie in (0, 1). */
    double lco_tol;
    /** Number of final cycles examined by the limit-cycle test. Default 3. Range 1..100. */
    int lco_cycles;
    /** Peak-detection hysteresis as a fraction of the signal's range (max - min): an
     *  extremum counts only once the signal has moved back by this much. Default 0.05,
     *  which rejects noise up to +/- 2.5 % of the range. Must lie in (0, 0.5). */
    double hysteresis;
    /** Matrix pencil: singular values below sv_tol times the largest are noise (rank
     *  cut-off). Default 1e-3, about the precision of CFD loads and responses (three
     *  significant digits); lower it for clean analytic data. Must lie in (0, 1). */
    double sv_tol;
    /** Matrix pencil parameter L (Hankel matrix of n - L rows and L + 1 columns);
     *  0 = automatic, min(n / 3, 400). Otherwise 2 <= L <= n - 2. Default 0. */
    int pencil_l;
    aeroserv_log_fn log;     ///< optional log callback (default NULL); receives each failure's message
    void *log_user;          ///< its user pointer (default NULL)
    char *error_text;        ///< optional caller buffer for a failure's message (default NULL)
    size_t error_text_size;  ///< its size in bytes (0 = none)
} aeroserv_identify_params;

/**
 * @brief Fill @p p with defaults and set p->struct_size.
 * @param[out] p options to initialise (NULL is ignored).
 * @note Thread-safe. @since 0.1
 */
AEROSERV_API void aeroserv_identify_params_init(aeroserv_identify_params *p);

/**
 * @brief Damping and frequency of a single-mode response from its successive peaks
 *        (logarithmic decrement).
 *
 * The mean is removed, extrema are located with hysteresis (see
 * aeroserv_identify_params::hysteresis) and refined by parabolic interpolation (a
 * least-squares parabola through the 2s + 1 samples around the extreme sample, s about a
 * 32nd of the period, so that sample noise is averaged; s = 1, the three-point parabola,
 * for coarse sampling); each peak's
 * amplitude is measured from the mean of its two neighbouring troughs (half peak-to-valley,
 * independent of the equilibrium offset). A least-squares line through ln(amplitude)
 * versus time gives the decay rate sigma = zeta omega, a line through the peak times
 * versus cycle number the damped period T_d; omega = sqrt((2 pi / T_d)^2 + sigma^2).
 * Meant for one dominant mode; a beating (multi-mode) signal gives a meaningless answer
 * with low confidence: use aeroserv_identify_matrix_pencil() for it.
 * @param[in]  y   n samples (not modified).
 * @param[in]  n   number of samples, n >= 8.
 * @param[in]  dt  sampling interval, > 0 and finite (sets the time unit of omega).
 * @param[out] out the estimate (n_modes_used = 1; confidence = 1 - relative residual energy
 *                 of the peak amplitudes about the fitted exponential); unchanged on failure.
 * @param[in]  p   options (NULL = defaults; hysteresis, log and error_text are used).
 * @return AEROSERV_OK;
 *         AEROSERV_ERR_INVALID_ARG (NULL @p y or @p out, non-finite sample, p->struct_size
 *         too small);
 *         AEROSERV_ERR_OUT_OF_RANGE (n < 8, dt not positive and finite, an option out of range);
 *         AEROSERV_ERR_NOT_CONVERGED (fewer than 3 peaks with a trough on each side, e.g. a
 *         record shorter than about 3.5 cycles or a non-oscillatory signal);
 *         AEROSERV_ERR_NO_MEMORY.
 * @note Thread-safe. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_identify_log_decrement(const double *y, size_t n, double dt,
                                                             aeroserv_damping_estimate *out,
                                                             const aeroserv_identify_params *p);

/**
 * @brief Modal damping and frequencies by the matrix pencil method (Hua and Sarkar).
 *
 * Builds the Hankel matrix Y (n - L rows, L + 1 columns) of the samples, takes its SVD
 * (a row-blocked QR followed by LAPACKE_dgesvd, memory O(L^2)), keeps the M singular
 * values above sv_tol times the largest (M <= 2 max_modes + 1, so that max_modes
 * oscillatory modes and a constant offset fit), forms the pencil of the shifted right
 * singular vectors and takes its eigenvalues (LAPACKE_dgeev) as the poles z. Amplitudes
 * follow from the Vandermonde least-squares problem (LAPACKE_zgels). A conjugate pair
 * is one mode (amplitude 2|b|), a real pole is one mode (amplitude |b|). Modes are sorted
 * by amplitude, dominant first; at most @p max_modes are written.
 * Poles must lie below the Nyquist frequency pi/dt. Cost O(n L^2).
 * @param[in]  y         n samples (not modified).
 * @param[in]  n         number of samples, n >= 8.
 * @param[in]  dt        sampling interval, > 0 and finite.
 * @param[in]  max_modes capacity of @p modes, 1 .. 64.
 * @param[out] modes     array of @p max_modes estimates; the first *n_modes are set, each with
 *                       confidence = 1 - ||y - fit||^2 / ||y||^2 of the whole model (all its
 *                       poles) and n_modes_used = number of modes in the model.
 * @param[out] n_modes   number of modes written (1 .. max_modes); 0 on failure.
 * @param[in]  p         options (NULL = defaults; sv_tol, pencil_l, log and error_text are used).
 * @return AEROSERV_OK;
 *         AEROSERV_ERR_INVALID_ARG (NULL @p y, @p modes or @p n_modes, non-finite sample,
 *         p->struct_size too small);
 *         AEROSERV_ERR_OUT_OF_RANGE (n < 8, dt not positive and finite, max_modes outside
 *         1..64, an option out of range);
 *         AEROSERV_ERR_NOT_CONVERGED (an identically zero signal: nothing to identify);
 *         AEROSERV_ERR_LAPACK (a LAPACK routine failed);
 *         AEROSERV_ERR_NO_MEMORY.
 * @note Thread-safe. Does not change OpenBLAS's thread count. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_identify_matrix_pencil(const double *y, size_t n, double dt,
                                                             int max_modes,
                                                             aeroserv_damping_estimate *modes,
                                                             int *n_modes,
                                                             const aeroserv_identify_params *p);

/**
 * @brief Classify a response: decaying, growing (flutter), limit cycle, divergence,
 *        neutral or unknown.
 *
 * Decision order (thresholds from @p p, defaults in brackets; docs/identify.md says why):
 * 1. no motion (max = min): NEUTRAL.
 * 2. divergence: no extremum in the last quarter of the record while |y - y[0]| grows
 *    there by more than the hysteresis without slowing down (the second half of the last
 *    quarter moves at least 0.9 times as far as the first): DIVERGENCE.
 * 3. fewer than 3 peaks, or extrema closer than 6 samples per period (noise): the matrix
 *    pencil decides when the record has at least 64 samples, the fit's confidence is at
 *    least 0.9 and the record spans one period of the mode that dominates its end (a
 *    factor e^0.5 for a real mode): growing real pole DIVERGENCE, otherwise by its zeta
 *    as in 6; else UNKNOWN (too short).
 * 4. weak divergence: the mean of the cycles (midpoint of peak and neighbouring troughs)
 *    drifts over the record by more than the final oscillation amplitude and still moves
 *    over the last lco_cycles cycles at no less than a quarter of its average rate:
 *    DIVERGENCE.
 * 5. settled: the peak amplitude (half peak-to-valley) of the last lco_cycles [3] cycles
 *    varies by less than lco_tol [2 %]. Then LIMIT_CYCLE if the first lco_cycles cycles
 *    grew or decayed at a rate differing by more than zeta_tol from the last ones (a
 *    linear mode keeps its rate), with @p lco_amplitude the mean half peak-to-peak of the
 *    last cycles; else NEUTRAL.
 * 6. otherwise by the whole-record log decrement zeta and the last cycles' trend:
 *    zeta < -zeta_tol [1e-3] and still growing: GROWING; zeta > zeta_tol and still
 *    decaying: DECAYING; |zeta| <= zeta_tol: NEUTRAL; else UNKNOWN.
 * @param[in]  y             n samples (not modified).
 * @param[in]  n             number of samples, n >= 8.
 * @param[in]  dt            sampling interval, > 0 and finite.
 * @param[out] kind          the class.
 * @param[out] dominant      optional (NULL accepted): the dominant mode (log decrement of the
 *                           whole record for oscillatory responses; for a limit cycle zeta of
 *                           the last cycles, their frequency and amplitude; the pencil's
 *                           end-dominant mode for divergence and short records; all zero
 *                           with confidence 0 when nothing could be fitted).
 * @param[out] lco_amplitude optional (NULL accepted): limit-cycle amplitude (half
 *                           peak-to-peak) for LIMIT_CYCLE, 0 otherwise.
 * @param[in]  p             options (NULL = defaults).
 * @return AEROSERV_OK (also for UNKNOWN);
 *         AEROSERV_ERR_INVALID_ARG (NULL @p y or @p kind, non-finite sample, p->struct_size
 *         too small);
 *         AEROSERV_ERR_OUT_OF_RANGE (n < 8, dt not positive and finite, an option out of range);
 *         AEROSERV_ERR_NO_MEMORY.
 *         A failure of the matrix pencil inside (LAPACK, or pencil_l too large for the
 *         record) is not an error: the pencil is then not used (UNKNOWN in step 3).
 * @note Thread-safe. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_identify_classify(const double *y, size_t n, double dt,
                                                        aeroserv_response_kind *kind,
                                                        aeroserv_damping_estimate *dominant,
                                                        double *lco_amplitude,
                                                        const aeroserv_identify_params *p);

/** @brief Most degrees of freedom aeroserv_identify_classify_modes() takes. @since 0.3 */
#define AEROSERV_IDENTIFY_MAX_DOF 8

/** @brief The response of one structural mode (aeroserv_identify_classify_modes()). @since 0.3 */
typedef struct aeroserv_mode_response {
    aeroserv_response_kind kind;       ///< aeroserv_identify_classify() of the modal coordinate, whole record
    aeroserv_response_kind transient;  ///< its first half: GROWING, DECAYING, NEUTRAL, or UNKNOWN (too few cycles)
    aeroserv_response_kind end_state;  ///< its end: LIMIT_CYCLE (the growth or decay has stopped), GROWING,
                                       ///< DECAYING, NEUTRAL, DIVERGENCE, or UNKNOWN
    double zeta_transient;             ///< damping ratio of the first half (log decrement; 0 when UNKNOWN)
    double zeta_end;                   ///< damping ratio of the last cycles (log decrement; 0 when UNKNOWN)
    double omega;                      ///< response frequency, rad per the signal's time unit (whole-record fit)
    double end_amplitude;              ///< half peak-to-peak of the modal coordinate over its last cycle
    double energy_share;               ///< its share of the structural energy at the end, (1/2) w_i^2 A_i^2 / sum
} aeroserv_mode_response;

/** @brief Most aeroelastic modes (poles) aeroserv_identify_classify_modes() reports. @since 0.3 */
#define AEROSERV_IDENTIFY_MAX_POLES 12

/** @brief One aeroelastic mode of a record: a pole of all coordinates together (the
 *  multi-channel matrix pencil of the modal coordinates). @since 0.3 */
typedef struct aeroserv_aeroelastic_mode {
    double zeta;          ///< damping ratio (a real pole: +1 decaying, -1 growing)
    double omega;         ///< frequency, rad per the record's time unit (a real pole: its rate |s|)
    double energy_share;  ///< its share of the structural energy at the end of the record (modal energy
                          ///< (1/2) sum_j w_j^2 A_j^2 of its amplitudes A_j in the in-vacuo coordinates)
    int real;             ///< 1 for a real (non-oscillatory) pole
    int significant;      ///< 1: it takes part in the verdict: an oscillation with energy share >= 1e-3, at
                          ///< least one damped period in the record, a trusted fit (real poles never: a
                          ///< non-oscillatory departure is the divergence test's)
} aeroserv_aeroelastic_mode;

/** @brief The response of every structural mode and what it adds up to. @since 0.3 */
typedef struct aeroserv_modal_response {
    size_t struct_size;                ///< set by the caller to sizeof; the library writes only fields inside it
    int n_modes;                       ///< number of modes (= n_dof)
    int dominant;                      ///< the mode that decides: the most energetic at the end among the unstable
                                       ///< ones (end state or whole record growing, limit cycle, divergence) with at
                                       ///< least 1e-6 of the energy, else the most energetic
    aeroserv_response_kind kind;       ///< the dominant mode's kind, LIMIT_CYCLE when its end state is one
    aeroserv_response_kind transient;  ///< the dominant mode's transient
    aeroserv_response_kind end_state;  ///< the dominant mode's end state
    double end_amplitude[AEROSERV_IDENTIFY_MAX_DOF]; ///< per degree of freedom: half peak-to-peak of q_j over the
                                                     ///< dominant mode's last cycle
    aeroserv_mode_response modes[AEROSERV_IDENTIFY_MAX_DOF]; ///< per mode, in the order of @p omega_modes
    int n_poles;                       ///< aeroelastic modes of the whole record in @ref poles (0: the fit failed)
    double pole_confidence;            ///< their fit: 1 - residual energy / energy
    aeroserv_aeroelastic_mode poles[AEROSERV_IDENTIFY_MAX_POLES]; ///< by energy share at the end, largest first
    int first_half_fitted;             ///< 1: the first half's fit has a significant pole
    double first_half_zeta;            ///< the least stable significant pole of the first half's fit (largest
                                       ///< growth rate -zeta omega)
    double first_half_omega;           ///< its frequency
    int divergence;                    ///< 1: a coordinate of the record (h/b, alpha, beta as given) departs
                                       ///< without oscillating (aeroserv_identify_classify(): DIVERGENCE), and
                                       ///< the aeroelastic fit agrees (a growing real pole of at least 1e-3 of
                                       ///< the energy) or cannot explain the record (confidence < 0.9)
} aeroserv_modal_response;

/**
 * @brief Classify a multi-degree-of-freedom response mode by mode, with the transient and
 *        its end state told apart (docs/identify.md, "Every mode").
 *
 * The record q (n samples of n_dof coordinates) is projected on the structural modes:
 * eta = Phi^-1 q with Phi the mode shapes (column j = mode j, e.g. the mass-normalised ones
 * of aeroserv_structure_get_frequencies()), so that a mode small in one coordinate (a flap
 * mode hardly seen in pitch) is seen in its own coordinate. Each modal coordinate is
 * classified as aeroserv_identify_classify() does, its first half and its last
 * lco_cycles + 1 cycles are fitted by the log decrement, and the end state is
 * LIMIT_CYCLE when the first half grew or decayed and the last cycles' rate is below a tenth
 * of it (and below zeta_tol or not), so that "growing, then settled at amplitude A" is
 * reported as such instead of by a fit of the whole record.
 * @param[in]  q           n x n_dof samples, row-major (sample k, coordinate j at q[k n_dof + j]).
 * @param[in]  n           number of samples, n >= 8.
 * @param[in]  n_dof       coordinates, 1 .. AEROSERV_IDENTIFY_MAX_DOF.
 * @param[in]  dt          sampling interval, > 0 and finite.
 * @param[in]  omega_modes n_dof natural frequencies of the modes, in 1/(dt's unit) (for the energy shares).
 * @param[in]  shapes      n_dof x n_dof mode shapes, row-major, column j = mode j; non-singular.
 * @param[out] out         the result (set out->struct_size first).
 * @param[in]  p           options (NULL = defaults).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL argument, non-finite sample,
 *         struct_size too small); AEROSERV_ERR_OUT_OF_RANGE (n < 8, n_dof, dt, an option);
 *         AEROSERV_ERR_NONPHYSICAL (singular mode shapes); AEROSERV_ERR_NO_MEMORY.
 * @note Thread-safe. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_identify_classify_modes(const double *q, size_t n, int n_dof, double dt,
                                                              const double *omega_modes, const double *shapes,
                                                              aeroserv_modal_response *out,
                                                              const aeroserv_identify_params *p);

/**
 * @brief The stability verdict of a modal classification: what a flutter search is told.
 *
 * A record with a coordinate that diverges (@ref aeroserv_modal_response::divergence) is
 * unstable: at the least stable growing aeroelastic mode when there is one (a flutter that
 * departs), else with zeta = -1 and omega = 0 (a static divergence, as a flutter search
 * takes it). Otherwise, with aeroelastic modes
 * (significant oscillatory poles): the least stable of the whole record's (the largest
 * growth rate -zeta omega) decides, unstable when its damping ratio is negative (the sign,
 * so that a search brackets zeta = 0); when the whole record shows no growth but its first
 * half does (a limit cycle reached by growth), the first half's decides. This is the verdict that tells a flap mode small in pitch, and
 * that a record's mixture of modes does not fool (docs/identify.md, "The verdict").
 * Without them, the dominant in-vacuo mode decides (aeroserv_modal_response::dominant):
 * unstable when it grows (GROWING, DIVERGENCE) or has grown into a limit cycle (transient
 * GROWING, end state LIMIT_CYCLE); stable when it decays, also into a small steady amplitude;
 * NEUTRAL and UNKNOWN follow the sign of its damping (the first half's rate, else the last
 * cycles').
 * @param[in]  m        a result of aeroserv_identify_classify_modes().
 * @param[out] unstable 1 unstable, 0 stable.
 * @param[out] zeta     the deciding damping ratio, what a flutter search interpolates (may be NULL).
 * @param[out] omega    its frequency, in the record's 1/time unit (may be NULL).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, or no valid dominant mode).
 * @note Thread-safe. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_identify_modal_verdict(const aeroserv_modal_response *m, int *unstable,
                                                             double *zeta, double *omega);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_IDENTIFY_H */
