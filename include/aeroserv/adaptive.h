/**
 * @file adaptive.h
 * @brief The sampled-data adaptive flutter-suppression loop around a coupled system
 *        (docs/closed-loop.md).
 *
 * Chain: sensor -> antialiasing filter -> U-D estimator -> LQ controller -> actuator -> flap.
 * The loop borrows an aeroserv_coupled whose structure has two degrees of freedom (plunge
 * and pitch); the flap is moved kinematically (its inertia neglected, the paper's simple
 * actuator) by aeroserv_coupled_set_flap() at every flow step.
 *
 * One call of aeroserv_adaptive_step() is one flow step of length dt:
 * - at a sampling instant t_k = k T_e (every T_e / dt flow steps, the first at the first
 *   call): the filtered sensor output y_k and the previous command u_{k-1} update the
 *   estimator; the command u_k is then
 *   - samples 0 .. learning_samples - 1 (learning): uniform random in
 *     [-random_amplitude, random_amplitude] from a fixed linear congruential generator;
 *   - sample learning_samples: the controller engages (DARE) on the estimate and gives
 *     u_k = -K x_k, limited to +-beta_max;
 *   - later samples: one Riccati difference step with the latest estimate, then -K x_k;
 *   - open loop (open_loop set): u_k = 0 at every sample (the estimator still runs);
 *   and, at sample disturbance_sample, after u_k is computed, the disturbance (an impulse of
 *   a structural velocity, or a jump of a displacement) is applied to the coupled system;
 * - the actuator moves the flap toward the command over dt (rate limit, optional lag,
 *   amplitude limit); the flap angle at the end of the step goes to
 *   aeroserv_coupled_set_flap(), and the coupled system takes its step;
 * - the sensor, the vertical acceleration at chord station sensor_x
 *   (aeroserv_coupled_get_acceleration(), scaled by aeroserv_sensor_scale_acceleration()),
 *   goes through the antialiasing filter: the analog filter (default) takes one exact
 *   step over the flow step, the sensor linear across it; the digital filter takes the
 *   sensor, interpolated likewise, at each of its own instants j T_e / filter_rate inside
 *   the step. So the
 *   filter, like the sampler, the estimator, the controller, the actuator (exact
 *   integration) and the disturbance (at a sampling instant), depends on the flow step
 *   only through time accuracy.
 *
 * If the engagement fails (the model is not stabilisable), the learning excitation goes on
 * and the engagement is tried again at the next sample (a warning is logged); if a
 * Riccati difference step fails, the controller is engaged afresh at the next sample and
 * the command is 0 meanwhile.
 *
 * Checkpoint and restart: aeroserv_adaptive_checkpoint_write() stores the loop's whole state
 * with its coupled system; aeroserv_adaptive_checkpoint_read() restores both, so that the run
 * continues bit for bit (docs/checkpoint.md).
 *
 * Units (docs/theory.md): time is flow time c/a_inf, angles radians, plunge h/b.
 *
 * Thread note: one loop serves one thread at a time, and it drives its borrowed coupled
 * system (and that system's flow, structure and deformer): nothing else may use them
 * while the loop steps. Distinct loops on distinct coupled systems are independent.
 */
#ifndef AEROSERV_ADAPTIVE_H
#define AEROSERV_ADAPTIVE_H

#include "aeroserv/common.h"
#include "aeroserv/coupled.h"
#include "aeroserv/structure.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Opaque adaptive control loop. @since 0.1 */
typedef struct aeroserv_adaptive aeroserv_adaptive;

/**
 * @brief Version of the adaptive-loop state that aeroserv_adaptive_checkpoint_write()
 *        stores, and the newest aeroserv_adaptive_checkpoint_read() accepts
 *        (docs/checkpoint.md, "Adaptive-loop state").
 * @since 0.1
 */
#define AEROSERV_ADAPTIVE_CHECKPOINT_VERSION 4

/** @brief Largest number of ARMA coefficients a sample record's estimate can hold (4 M for M = 16). @since 0.1 */
#define AEROSERV_ADAPTIVE_MAX_THETA 64

/** @brief The disturbance applied at the disturbance sample. @since 0.1 */
typedef enum aeroserv_adaptive_disturbance {
    AEROSERV_ADAPTIVE_DISTURB_NONE = 0,     ///< no disturbance
    AEROSERV_ADAPTIVE_DISTURB_HDOT = 1,     ///< plunge-velocity impulse: delta h' = size c omega_alpha (positive down)
    AEROSERV_ADAPTIVE_DISTURB_ALPHADOT = 2, ///< pitch-velocity impulse: delta alpha' = size omega_alpha (size in rad)
    AEROSERV_ADAPTIVE_DISTURB_H = 3,        ///< plunge jump: delta h/b = size
    AEROSERV_ADAPTIVE_DISTURB_ALPHA = 4     ///< pitch jump: delta alpha = size, rad
} aeroserv_adaptive_disturbance;

/**
 * @brief How the antialiasing filter is realised (docs/closed-loop.md §2). Neither depends
 *        on the flow solver's time step except through time accuracy.
 * @since 0.2
 */
typedef enum aeroserv_adaptive_filter_model {
    /** The paper's sine-Butterworth as a digital filter at a fixed rate of its own,
     *  filter_rate samples per T_e (an oversampling converter with a digital filter,
     *  decimated to T_e); its input at its instants is the sensor interpolated linearly
     *  between flow steps; its output is held between its instants. */
    AEROSERV_ADAPTIVE_FILTER_DIGITAL = 0,
    /** The continuous-time Butterworth (the limit of the digital one at an ever higher
     *  rate), integrated exactly over each flow step with the sensor linear across it. */
    AEROSERV_ADAPTIVE_FILTER_ANALOG = 1
} aeroserv_adaptive_filter_model;

/** @brief What the sensor measures at chord station sensor_x. @since 0.2 */
typedef enum aeroserv_adaptive_sensor {
    /** vertical acceleration, y = 100 acc with acc in a_inf^2/c (the paper's 100 c/a_inf^2;
     *  aeroserv_coupled_get_acceleration()) */
    AEROSERV_ADAPTIVE_SENSOR_ACCELERATION = 0,
    /** vertical displacement, y = 100 z with z in chords (aeroserv_coupled_get_displacement()) */
    AEROSERV_ADAPTIVE_SENSOR_DISPLACEMENT = 1
} aeroserv_adaptive_sensor;

/** @brief Phase of the loop at a sample. @since 0.1 */
typedef enum aeroserv_adaptive_phase {
    AEROSERV_ADAPTIVE_LEARNING = 0,  ///< random excitation (learning period, or engagement not yet possible)
    AEROSERV_ADAPTIVE_ENGAGED = 1,   ///< LQ command from the controller
    AEROSERV_ADAPTIVE_OPEN_LOOP = 2, ///< flap held at 0 (open-loop comparison run)
    AEROSERV_ADAPTIVE_HOLD = 3,      ///< command 0 for one sample after a failed Riccati step
    AEROSERV_ADAPTIVE_LAW = 4        ///< command from the caller's control law (control_law) @since 0.3
} aeroserv_adaptive_phase;

/** @brief What a control law sees at a sampling instant (aeroserv_control_law_fn). @since 0.3 */
typedef struct aeroserv_control_input {
    size_t struct_size;    ///< sizeof this struct as the library knows it
    long k;                ///< sample index
    double t;              ///< flow time since the loop's first step
    double t_e;            ///< sampling time, flow time
    double y;              ///< scaled sensor output at the instant (unfiltered)
    double y_filtered;     ///< the antialiasing filter's output (what the estimator takes)
    double u_prev;         ///< the previous sample's command, rad
    double beta_max;       ///< the command limit, rad: the law's command is clamped to it
    double q[3];           ///< h/b, alpha, beta at the instant (rad; beta 0 with 2 DOF)
    double qdot[3];        ///< their rates per flow time
    const double *theta;   ///< the estimator's ARMA coefficients after this sample's update (n_theta)
    int n_theta;           ///< their number, 4 M
} aeroserv_control_input;

/**
 * @brief A control law of the caller's for the sampled-data loop: the flap command u_k from
 *        what the loop knows at sample k. Called once per sample, after the estimator's
 *        update; the command is clamped to ±beta_max (the sample's `saturated` flag) and goes
 *        through the actuator as the LQ command would. The law's own state is the caller's
 *        (and so is saving it with a checkpoint's application blob).
 * @param user the control_law_user pointer. @param in the instant. @param[out] command rad.
 * @return AEROSERV_OK, or a failure that stops the loop (sticky), with the status returned.
 * @since 0.3
 */
typedef aeroserv_status (*aeroserv_control_law_fn)(void *user, const aeroserv_control_input *in, double *command);

/**
 * @brief Parameters of aeroserv_adaptive_create(). Initialise with
 *        aeroserv_adaptive_params_init(); the library reads only the fields inside struct_size.
 * @since 0.1
 */
typedef struct aeroserv_adaptive_params {
    size_t struct_size;             ///< set by params_init; fields beyond it are not read
    aeroserv_coupled *coupled;      ///< coupled system (borrowed, must outlive the loop; required)
    const aeroserv_structure *structure; ///< its structure (borrowed; required; gives omega_alpha): 2 DOF for
                                         ///< the kinematic actuator (the flap prescribed), or 3 DOF with
                                         ///< flap_servo for the servo actuator (the actuator output drives
                                         ///< the servo, docs/closed-loop.md §4.2)
    double dt;                      ///< the coupled system's time step, flow time, > 0 (required; checked at the first step)
    double t_e;                     ///< sampling time, flow time; 0 (default) = 0.4 pi / omega_alpha; rounded to a multiple of dt
    double sensor_x;                ///< sensor chord station x/c (default 1: the trailing edge)
    int filter_order;               ///< antialiasing Butterworth order, 1..20 (default 10)
    double cutoff;                  ///< filter cutoff, rad per flow time; 0 (default) = 0.9 pi / T_e, 0.9 of the Nyquist frequency of T_e (docs/closed-loop.md); digital: below pi filter_rate / T_e
    int n_modes;                    ///< ARMA modes M >= 1 (default 2): 2M autoregressive and 2M moving-average coefficients
    double lambda;                  ///< forgetting factor in (0, 1] (default 1)
    double p0;                      ///< initial estimator covariance p0 I, > 0 (default 1e4)
    double r_u;                     ///< LQ input weight, rad^-2, > 0 (default 0.01)
    double beta_max;                ///< command and flap limit, rad, > 0 (default 4 deg)
    double rate_max;                ///< flap rate limit, rad per flow time, > 0 (default AEROSERV_ACTUATOR_PAPER_RATE)
    double tau;                     ///< actuator lag, flow time, >= 0 (default 0: none)
    int learning_samples;           ///< samples of random excitation before engagement, >= 1 (default 24)
    double random_amplitude;        ///< largest random command, rad, in [0, beta_max] (default 0.8 deg)
    unsigned long seed;             ///< seed of the random excitation (default 1); the same seed gives the same run
    long disturbance_sample;        ///< sample at which the disturbance is applied, >= 0 (default 72 = 24 + 48)
    aeroserv_adaptive_disturbance disturbance; ///< kind (default AEROSERV_ADAPTIVE_DISTURB_HDOT)
    double disturbance_size;        ///< size in the kind's unit (default -0.02: delta h' = -0.02 c omega_alpha)
    int open_loop;                  ///< 1 = flap held at 0 throughout, same disturbance (default 0)
    long max_samples;               ///< samples recorded at most (records are allocated at create), >= 1 (default 1000)
    aeroserv_log_fn log;            ///< optional log callback (default NULL)
    void *log_user;                 ///< its user pointer
    char *error_text;               ///< optional buffer receiving a failed create's message (default NULL)
    size_t error_text_size;         ///< its size in bytes (default 0)
    aeroserv_adaptive_filter_model filter_model; ///< filter realisation (default AEROSERV_ADAPTIVE_FILTER_ANALOG) @since 0.2
    int filter_rate;                ///< digital filter: its samples per T_e, 1..4096 (default 8) @since 0.2
    aeroserv_adaptive_sensor sensor; ///< what is sensed at sensor_x (default AEROSERV_ADAPTIVE_SENSOR_ACCELERATION, the paper's) @since 0.2
    /** Optional: on a refusal of one parameter, receives the name of the refused member of
     *  this struct (a static string, spelt as here), else NULL; the case binding maps it to
     *  a case key (aeroserv_case_key_of). Default NULL. @since 0.3 */
    const char **error_field;
    /** Optional: a control law in place of the adaptive LQ controller from sample
     *  learning_samples on (the random learning excitation before it; 0 learning samples
     *  for the law from the first sample); the estimator still runs and its model is passed
     *  to the law. Ignored with open_loop. Default NULL (the paper's LQ). @since 0.3 */
    aeroserv_control_law_fn control_law;
    void *control_law_user;   ///< its user pointer @since 0.3
} aeroserv_adaptive_params;

/** @brief What the loop did at one sampling instant. @since 0.1 */
typedef struct aeroserv_adaptive_sample {
    long k;                   ///< sample index (0 at the first step)
    long step;                ///< flow steps done before this instant
    double t;                 ///< flow time since the loop's first step
    double y;                 ///< scaled sensor output (100 acc, or 100 z) at the instant (unfiltered)
    double y_filtered;        ///< the filtered output y_k given to the estimator
    double command;           ///< command u_k, rad (within +-beta_max)
    double beta;              ///< flap angle at the instant, rad
    double h;                 ///< plunge h/b at the instant
    double alpha;             ///< pitch at the instant, rad
    double prediction_error;  ///< a priori prediction error of the estimator step
    double gain_norm;         ///< Euclidean norm of the LQ gain K (0 when not engaged)
    int saturated;            ///< 1 if -K x was limited to +-beta_max
    int phase;                ///< an aeroserv_adaptive_phase
    int disturbed;            ///< 1 at the sample after which the disturbance was applied
    int n_theta;              ///< number of ARMA coefficients in theta (4 M)
    double theta[AEROSERV_ADAPTIVE_MAX_THETA]; ///< estimate after the update: a_1..a_2M, b_1..b_2M
    double ch;                ///< aerodynamic hinge-moment coefficient C_h at the instant (about the hinge,
                              ///< positive trailing edge down, per q_inf c^2) @since 0.3
    double beta_actuator;     ///< actuator output at the instant, rad: the flap angle with the kinematic
                              ///< actuator, the servo's reference with the servo @since 0.3
} aeroserv_adaptive_sample;

/** @brief The state at the end of one flow step. @since 0.1 */
typedef struct aeroserv_adaptive_step_record {
    long step;        ///< flow steps done (1 after the first call)
    double t;         ///< flow time since the loop's first step
    double h;         ///< plunge h/b
    double alpha;     ///< pitch, rad
    double beta;      ///< flap angle, rad
    double command;   ///< command the actuator followed over the step, rad
    double y;         ///< scaled sensor output (100 acc, or 100 z)
    double y_filtered; ///< filter output
    double ch;        ///< aerodynamic hinge-moment coefficient C_h at the end of the step @since 0.3
    double beta_rate; ///< mean flap rate over the step, (beta_end - beta_start)/dt, rad per flow time
                      ///< (exact for the rate-limited actuator without lag) @since 0.3
    double beta_actuator; ///< actuator output at the end of the step, rad (= beta when kinematic) @since 0.3
    double actuator_rate; ///< its mean rate over the step, rad per flow time (= beta_rate when kinematic)
                          ///< @since 0.3
    double torque;    ///< the actuator's torque on the flap at the end of the step as a hinge-moment
                      ///< coefficient C_T (per q_inf c^2, the sign of C_h): -eta C_h when kinematic,
                      ///< the servo's spring and damper force with the servo
                      ///< (aeroserv_structure_get_servo_torque) @since 0.3
} aeroserv_adaptive_step_record;

/**
 * @brief Fill @p p with the defaults (the paper's: T_e = 0.4 pi/omega_alpha, trailing-edge
 *        sensor, 10th-order filter at pi/(2 T_e), M = 2, lambda = 1, r_u = 0.01,
 *        beta_max = 4 deg, 1 deg per c sqrt(gamma)/a_inf, 24 learning samples within
 *        +-0.8 deg, plunge-velocity impulse -0.02 c omega_alpha at sample 72) and set its
 *        struct_size. coupled, structure and dt must still be set.
 * @param[out] p parameters to initialise (NULL ignored).
 * @since 0.1
 */
AEROSERV_API void aeroserv_adaptive_params_init(aeroserv_adaptive_params *p);

/**
 * @brief Create the loop: filter, estimator, controller and actuator, and the record
 *        arrays for max_samples samples, so that aeroserv_adaptive_step() never allocates.
 *
 * T_e is rounded to the nearest whole number n >= 1 of flow steps; when n dt differs from
 * T_e by more than 1e-9 relative, a warning naming both values goes to the log callback,
 * and when it differs by more than 1 % the loop is refused.
 * @param[in]  p   parameters (copied; the coupled system and structure are borrowed).
 * @param[out] out new handle, NULL on failure.
 * @return AEROSERV_OK;
 *         AEROSERV_ERR_INVALID_ARG (@p p or @p out NULL, struct_size too small, coupled or
 *         structure NULL: "adaptive: coupled and structure are both required");
 *         AEROSERV_ERR_OUT_OF_RANGE (a value out of range; the message names the field and
 *         value, e.g. "adaptive: n_modes = 0: must be >= 1", "adaptive: r_u = 0: must be > 0
 *         and finite", "adaptive: beta_max = 0: must be > 0", "adaptive: t_e = 1.05: not
 *         within 1 % of a multiple of dt = 0.5 (nearest 1)"); AEROSERV_ERR_STATE (the
 *         structure has 3 degrees of freedom); AEROSERV_ERR_NO_MEMORY.
 *         The message of a failure goes to p->error_text when given.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_adaptive_create(const aeroserv_adaptive_params *p,
                                                      aeroserv_adaptive **out);

/**
 * @brief Destroy the loop and what it created (the borrowed coupled system is not touched).
 * @param[in] a the loop (NULL accepted).
 * @since 0.1
 */
AEROSERV_API void aeroserv_adaptive_destroy(aeroserv_adaptive *a);

/**
 * @brief Text of the latest failure on this handle.
 * @param[in] a the loop.
 * @return the message ("" if none, or if @p a is NULL); owned by the handle, valid until
 *         the next call on it.
 * @since 0.1
 */
AEROSERV_API const char *aeroserv_adaptive_last_error(const aeroserv_adaptive *a);

/**
 * @brief One flow step of the loop (with the sampling-instant work first when the step
 *        starts at one). Does not allocate.
 * @param[in] a the loop.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p a NULL); AEROSERV_ERR_STATE (the record
 *         capacity of max_samples samples is used up, or the coupled system's step is not
 *         dt); a failure of the coupled system (its message, prefixed "adaptive: step N: ")
 *         or of a control stage (e.g. a non-finite sensor value, AEROSERV_ERR_OUT_OF_RANGE).
 *         After a failure the loop refuses further steps with the same status.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_adaptive_step(aeroserv_adaptive *a);

/**
 * @brief Sampling interval actually used, n dt.
 * @param[in] a the loop.
 * @return T_e in flow time; 0 when @p a is NULL.
 * @since 0.1
 */
AEROSERV_API double aeroserv_adaptive_get_sampling_time(const aeroserv_adaptive *a);

/**
 * @brief Flow steps per sample, n = T_e / dt.
 * @param[in] a the loop.
 * @return n; 0 when @p a is NULL.
 * @since 0.1
 */
AEROSERV_API long aeroserv_adaptive_get_steps_per_sample(const aeroserv_adaptive *a);

/**
 * @brief Filter cutoff actually used.
 * @param[in] a the loop.
 * @return omega_c in rad per flow time; 0 when @p a is NULL.
 * @since 0.1
 */
AEROSERV_API double aeroserv_adaptive_get_cutoff(const aeroserv_adaptive *a);

/**
 * @brief The seed of the learning excitation (aeroserv_adaptive_params.seed).
 * @param[in] a the loop.
 * @return the seed; 0 when @p a is NULL.
 * @since 0.3
 */
AEROSERV_API unsigned long aeroserv_adaptive_get_seed(const aeroserv_adaptive *a);

/**
 * @brief Interval between the filter's input samples: T_e / filter_rate for the digital
 *        filter, the flow step dt for the analog one (whose steps are exact).
 * @param[in] a the loop.
 * @return the interval in flow time; 0 when @p a is NULL.
 * @since 0.2
 */
AEROSERV_API double aeroserv_adaptive_get_filter_interval(const aeroserv_adaptive *a);

/**
 * @brief Number of sampling instants processed so far (records 0 .. count - 1).
 * @param[in] a the loop.
 * @return the count; 0 when @p a is NULL.
 * @since 0.1
 */
AEROSERV_API long aeroserv_adaptive_get_sample_count(const aeroserv_adaptive *a);

/**
 * @brief Number of flow steps done so far (step records 0 .. count - 1).
 * @param[in] a the loop.
 * @return the count; 0 when @p a is NULL.
 * @since 0.1
 */
AEROSERV_API long aeroserv_adaptive_get_step_count(const aeroserv_adaptive *a);

/**
 * @brief The record of sample @p k.
 * @param[in]  a   the loop.
 * @param[in]  k   sample index, 0 .. aeroserv_adaptive_get_sample_count() - 1.
 * @param[out] rec the record (copied).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer); AEROSERV_ERR_OUT_OF_RANGE
 *         (@p k not recorded yet).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_adaptive_get_sample(const aeroserv_adaptive *a, long k,
                                                          aeroserv_adaptive_sample *rec);

/**
 * @brief The record of flow step @p i (0 = the first step).
 * @param[in]  a   the loop.
 * @param[in]  i   step index, 0 .. aeroserv_adaptive_get_step_count() - 1.
 * @param[out] rec the record (copied).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer); AEROSERV_ERR_OUT_OF_RANGE
 *         (@p i not recorded yet).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_adaptive_get_step_record(const aeroserv_adaptive *a, long i,
                                                               aeroserv_adaptive_step_record *rec);

/**
 * @brief How the inner iterations of flow step @p i (0 = the first step) went: the record
 *        to find the steps that stopped at the cap (known = 0 for the steps restored from a
 *        checkpoint, which does not keep them).
 * @param[in]  a  the loop.
 * @param[in]  i  step index, 0 .. aeroserv_adaptive_get_step_count() - 1.
 * @param[out] sc the record (set sc->struct_size first).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer, struct_size too small);
 *         AEROSERV_ERR_OUT_OF_RANGE (@p i not recorded yet).
 * @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_adaptive_get_step_convergence(const aeroserv_adaptive *a, long i,
                                                                    aeroserv_step_convergence *sc);

/** @brief The verdict of a closed (or open) loop on its pitch envelope. */
typedef enum aeroserv_adaptive_verdict {
    AEROSERV_ADAPTIVE_SUPPRESSED = 0,     /**< the envelope halved after the disturbance and stays below half */
    AEROSERV_ADAPTIVE_NOT_SUPPRESSED = 1, /**< it did not */
    AEROSERV_ADAPTIVE_UNDECIDED_EARLY = 2, /**< the record ends before the disturbance (or there is none) */
    AEROSERV_ADAPTIVE_UNDECIDED_SHORT = 3  /**< it ends less than 2 pitch periods after the disturbance */
} aeroserv_adaptive_verdict;

/** @brief The pitch envelope of a loop's record around its disturbance. */
typedef struct aeroserv_adaptive_envelope {
    size_t struct_size;  /**< set by the caller to sizeof; the library writes only fields inside it */
    int verdict;         /**< aeroserv_adaptive_verdict */
    double period;       /**< the pitch period 2 pi / omega_alpha, flow time */
    double before;       /**< max |alpha| over the pitch period before the disturbance, rad */
    double first_after;  /**< max |alpha| over the first pitch period after it, rad */
    double last;         /**< max |alpha| over the last pitch period of the record, rad */
    double t_half;       /**< pitch periods from the disturbance until |alpha| stays below first_after / 2 for
                              at least one period to the end of the record; < 0: never */
    double beta_peak;    /**< max |beta| over the record, rad */
    long saturated;      /**< samples whose command was limited to +-beta_max */
    long at_limit;       /**< samples with the flap at +-beta_max */
} aeroserv_adaptive_envelope;

/**
 * @brief The pitch envelope of the record so far and its verdict (docs/closed-loop.md §4):
 *        **suppressed** when the envelope halved after the disturbance (t_half >= 0) and the
 *        last period is below half the first period after it; **not suppressed** otherwise;
 *        undecided when the record ends before the disturbance or less than two pitch periods
 *        after it. The same call judges the open loop (open_loop = 1).
 * @param[in]  a the loop.
 * @param[out] e the envelope (set e->struct_size first).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer, struct_size too small).
 * @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_adaptive_get_envelope(const aeroserv_adaptive *a,
                                                            aeroserv_adaptive_envelope *e);

/**
 * @brief The pitch envelope per pitch period of the record so far: @p env[p] = max |alpha|
 *        over the step records with t in (p P, (p + 1) P], P = 2 pi / omega_alpha (rad);
 *        a period without a record holds 0. The figure an ensemble's envelope table is
 *        made of (closedloop.h, aeroserv_closedloop_ensemble).
 * @param[in]  a the loop.
 * @param[out] env at most @p cap values (NULL accepted when @p cap is 0).
 * @param[in]  cap entries of @p env.
 * @param[out] n the periods the record reaches, ceil(t_end / P) (may exceed @p cap: call
 *             again with a larger buffer).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL a or n, cap < 0, env NULL with cap > 0).
 * @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_adaptive_get_period_envelope(const aeroserv_adaptive *a, double *env,
                                                                   long cap, long *n);

/** @brief What the actuator of the record must deliver, in coefficients (docs/closed-loop.md,
 *  "Actuator loads"). The flap is kinematic: the actuator balances the aerodynamic hinge
 *  moment the flap feels, eta C_h; the flap's own inertia is not part of it (it needs the
 *  servo model with the flap as a degree of freedom). */
typedef struct aeroserv_adaptive_loads {
    size_t struct_size;  /**< set by the caller to sizeof; the library writes only fields inside it */
    long steps;          /**< flow steps of the record the figures are over */
    double eta;          /**< the structure's hinge-moment correction factor */
    double ch_peak;      /**< max |C_h| (aerodynamic hinge moment per q_inf c^2, positive trailing edge down) */
    double ch_rms;       /**< its root mean square over the steps */
    double torque_peak;  /**< max |C_T| (the step records' torque: -eta C_h kinematic, the servo's force
                              with the servo): the actuator's torque on the flap per q_inf c^2 */
    double torque_rms;   /**< its root mean square */
    double rate_peak;    /**< max |dbeta/dt| over the steps, rad per flow time */
    double power_peak;   /**< max |C_P|, C_P = C_T dbeta_a/dt per q_inf c^2 a_inf/c: the actuator's output
                              power (beta_a its output: the flap itself when kinematic) */
    double power_rms;    /**< its root mean square */
    double power_mean;   /**< its mean: > 0 the actuator drives the flap against the air on average,
                              < 0 the air does work on the actuator (aerodynamic damping of the flap) */
} aeroserv_adaptive_loads;

/**
 * @brief The actuator loads of the record so far: C_h, the torque C_T of every step record
 *        and the power C_T dbeta_a/dt, their peaks and RMS.
 * @param[in] a the loop. @param[out] l the loads (set l->struct_size first).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL pointer, struct_size too small).
 * @note Const getter. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_adaptive_get_loads(const aeroserv_adaptive *a, aeroserv_adaptive_loads *l);

/**
 * @brief Write a checkpoint of the loop and its coupled system: the coupled checkpoint of
 *        aeroserv_checkpoint_write() (flow, grid, deformer, structure) whose user blob is
 *        the loop's whole state, followed by an optional application blob.
 *
 * The loop's state is everything its future steps and its records depend on: the
 * configuration it was created with (to refuse a restart into another one), the sample
 * and step counters, the random generator, the sensor values of the current instant, the
 * commands, the filter's delay states, the estimator's theta, U, D and regressor, the
 * controller's Riccati matrix, gain, model and engagement, the actuator's state, and every
 * sample and step record so far. The encoding is little-endian and host independent
 * (docs/checkpoint.md); the file is written atomically (a temporary renamed over
 * @p path). Call it between steps.
 * @param[in,out] a         the loop (only its last-error text changes).
 * @param[in]     path      file to write (replaced if it exists).
 * @param[in]     user_blob optional application bytes stored after the loop's state
 *                          (e.g. a program's own counters); may be NULL when @p user_size is 0.
 * @param[in]     user_size bytes of @p user_blob.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p a or @p path NULL, NULL blob with a
 *         non-zero size); AEROSERV_ERR_NO_MEMORY; AEROSERV_ERR_IO (the file cannot be
 *         created, written or renamed: "adaptive: <path>: cannot write: <reason>").
 * @note Reads the borrowed coupled system: nothing may step it meanwhile. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_adaptive_checkpoint_write(aeroserv_adaptive *a, const char *path,
                                                                const void *user_blob, size_t user_size);

/**
 * @brief Restore the loop and its coupled system from a checkpoint of
 *        aeroserv_adaptive_checkpoint_write(), so that the following steps, and all records,
 *        are those of the run that wrote it, bit for bit.
 *
 * The loop must have been created like the one that wrote the file: its coupled system on
 * the same mesh with the same parameters, scheme and time step, and the same loop
 * parameters (all but max_samples, which must only be large enough for the records
 * stored). The file is read whole and validated (that of the coupled checkpoint, then the
 * loop's state: tag, version, sizes, configuration, record capacity, application-blob
 * capacity) before anything is changed; on a refusal the loop, its coupled system and
 * the application buffer keep their contents.
 * @param[in,out] a             the loop to restore (and, through it, its coupled system).
 * @param[in]     path          checkpoint file.
 * @param[out]    user_blob     receives the application blob (may be NULL when @p user_capacity is 0).
 * @param[in]     user_capacity bytes available at @p user_blob.
 * @param[out]    user_size     bytes of the stored application blob (may be NULL); set also
 *                              when the blob does not fit.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (@p a or @p path NULL, NULL blob with a
 *         non-zero capacity); AEROSERV_ERR_IO (cannot open or read the file);
 *         AEROSERV_ERR_NO_MEMORY; AEROSERV_ERR_PARSE ("adaptive: <path>: <what>": every
 *         refusal of aeroserv_checkpoint_read(), a coupled system of another scheme or time
 *         step, no adaptive-loop state in the file, a newer state version, a malformed
 *         state, or a loop of another configuration, e.g. "written by a loop of another
 *         configuration: r_u = 0.01 there, 0.02 in this loop");
 *         AEROSERV_ERR_SIZE_MISMATCH (more records than max_samples allows, or an
 *         application blob larger than @p user_capacity).
 * @note Modifies the loop and its borrowed coupled system, flow and deformer: nothing
 *       else may use them meanwhile. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_adaptive_checkpoint_read(aeroserv_adaptive *a, const char *path,
                                                               void *user_blob, size_t user_capacity,
                                                               size_t *user_size);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_ADAPTIVE_H */
