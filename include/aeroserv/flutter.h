/**
 * @file flutter.h
 * @brief The flutter-boundary search at one Mach number: fed one open-loop run at a time,
 *        it asks for the next reduced velocity U (docs/aeroelastic-runs.md, `aeroserv flutter`).
 *
 * First u_low (stable, or there is no flutter in range), then u_high (unstable, or none in
 * range); then, between two oscillatory responses (decaying, growing or neutral) of opposite
 * damping, the next U is where the damping ratio, interpolated linearly, is zero: false
 * position, Illinois variant (an end kept twice in a row has its damping halved, so that both
 * ends close in), kept at least 5 % of the bracket from its ends. When an end is not such an
 * oscillation (divergence, limit cycle, unknown) the bracket is bisected. The search ends when
 * the bracket is within the relative tolerance. Its sequence of runs does not depend on the
 * tolerance, so a finer tolerance continues an earlier search from the same runs; feeding the
 * runs of a record again resumes it. The runs themselves are the caller's (an
 * aeroserv_openloop each, or any other model), so that searches can be interleaved, spread
 * over processes or resumed from a file.
 *
 * Thread safety: a search serves one thread at a time; it holds no handle.
 */
#ifndef AEROSERV_FLUTTER_H
#define AEROSERV_FLUTTER_H

#include <stddef.h>

#include "aeroserv/common.h"
#include "aeroserv/identify.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Opaque flutter-boundary search. */
typedef struct aeroserv_flutter_search aeroserv_flutter_search;

/** @brief Parameters of aeroserv_flutter_search_create(). Initialise with aeroserv_flutter_search_params_init(). */
typedef struct aeroserv_flutter_search_params {
    size_t struct_size;     /**< set by params_init */
    double u_low;           /**< lower end of the range of U (default 1) */
    double u_high;          /**< upper end, > u_low (default 5) */
    double tolerance;       /**< relative width of the final bracket, (u_unstable - u_stable) / u_stable (default 0.01) */
    int max_refine;         /**< refinement runs at most after the two ends (default 60) */
    char *error_text;       /**< optional buffer for a failed create's message */
    size_t error_text_size; /**< its size */
} aeroserv_flutter_search_params;

/** @brief One run's result, as the search reads it. */
typedef struct aeroserv_flutter_run {
    double u;                   /**< the reduced velocity of the run (the one the search asked for) */
    int unstable;               /**< 1 unstable, 0 stable, -1 the run failed (ends the search) */
    aeroserv_response_kind kind; /**< the classification of the response (UNKNOWN when none applies) */
    double zeta;                /**< damping ratio of the dominant mode (< 0 growing) */
    double omega;               /**< its frequency, omega/omega_alpha (0 for a real pole) */
} aeroserv_flutter_run;

/** @brief Where a search stands. */
typedef enum aeroserv_flutter_status {
    AEROSERV_FLUTTER_SEARCHING = 0,     /**< it needs another run */
    AEROSERV_FLUTTER_BRACKETED = 1,     /**< done: a bracket [u_stable, u_unstable] within the tolerance */
    AEROSERV_FLUTTER_NONE_IN_RANGE = 2, /**< done: unstable at u_low, or stable at u_high */
    AEROSERV_FLUTTER_FAILED = 3         /**< done: a run failed */
} aeroserv_flutter_status;

/** @brief The state or outcome of a search. */
typedef struct aeroserv_flutter_result {
    size_t struct_size;         /**< set by the caller to sizeof; the library writes only fields inside it */
    int status;                 /**< aeroserv_flutter_status */
    double u_stable;            /**< stable end of the bracket, also while refining it (NONE_IN_RANGE: u_high when
                                     stable there; else NaN) */
    double u_unstable;          /**< unstable end, also while refining (NONE_IN_RANGE: u_low when unstable there;
                                     else NaN) */
    double u_flutter;           /**< BRACKETED: the middle of the bracket; else NaN */
    double omega;               /**< omega/omega_alpha of the run at the unstable end (NaN without one) */
    aeroserv_response_kind kind; /**< classification of the run at the unstable end */
    int static_divergence;      /**< BRACKETED: the unstable end is a real pole (zeta <= -0.999 or omega = 0): the
                                     boundary is divergence, not flutter */
    double u_failed;            /**< FAILED: the U of the failed run */
    int runs;                   /**< runs fed so far */
} aeroserv_flutter_result;

/** @brief Defaults. @param[out] p parameters. @since 0.3 */
AEROSERV_API void aeroserv_flutter_search_params_init(aeroserv_flutter_search_params *p);

/**
 * @brief Start a search.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL); AEROSERV_ERR_OUT_OF_RANGE (0 < u_low < u_high
 *         finite, tolerance > 0, max_refine >= 0), naming the values; AEROSERV_ERR_NO_MEMORY.
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_flutter_search_create(const aeroserv_flutter_search_params *p,
                                                            aeroserv_flutter_search **out);

/** @brief Destroy (NULL accepted). @since 0.3 */
AEROSERV_API void aeroserv_flutter_search_destroy(aeroserv_flutter_search *s);

/** @brief Latest failure text. @since 0.3 */
AEROSERV_API const char *aeroserv_flutter_search_last_error(const aeroserv_flutter_search *s);

/**
 * @brief The U of the run the search needs next.
 * @param[in] s search. @param[out] u that U (untouched when done).
 * @return 1 when it needs a run, 0 when the search is done (NULL @p s: 0).
 * @note Const getter. @since 0.3
 */
AEROSERV_API int aeroserv_flutter_search_next(const aeroserv_flutter_search *s, double *u);

/**
 * @brief Whether the search has already asked for a run at both ends of the range (it is
 *        refining the bracket): 0 while it waits for the u_low or the u_high run.
 * @note Const getter. @since 0.3
 */
AEROSERV_API int aeroserv_flutter_search_is_refining(const aeroserv_flutter_search *s);

/**
 * @brief Feed the result of the run at the U that aeroserv_flutter_search_next() gave.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, or a run at another U: the message names
 *         both); AEROSERV_ERR_STATE (the search is done).
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_flutter_search_feed(aeroserv_flutter_search *s, const aeroserv_flutter_run *r);

/**
 * @brief Where the search stands (status SEARCHING until done), or its outcome.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, struct_size too small).
 * @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_flutter_search_get_result(const aeroserv_flutter_search *s,
                                                                aeroserv_flutter_result *res);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_FLUTTER_H */
