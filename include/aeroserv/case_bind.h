/**
 * @file case_bind.h
 * @brief The case binding: every module's parameters from a case file's keys, and the case
 *        key of a parameter a module refuses (docs/cases.md, "From a case to the modules").
 *
 * What PETSc's `*SetFromOptions` does for its objects: `aeroserv_case_get_X_params(case,
 * &params)` initialises @p params with its defaults, then sets every member that a case key
 * gives, converted from the case file's units (degrees, c ω_α, π/ω_α) to the library's
 * (docs/theory.md §1). Handles (mesh, flow, structure, coupled system) and run-dependent
 * values (time step) are left for the caller. A member may come from different keys in
 * different studies (the moment point is [flow] moment_x in a steady run, the elastic axis
 * of [structure] in an aeroelastic one): the binding says which.
 *
 * When a create refuses a parameter, it names the refused member through the params'
 * `error_field`; aeroserv_case_key_of() gives the key it came from, and
 * aeroserv_case_describe_refusal() writes "file:line: [section] key = value: refused:
 * message". The mapping is a table in the library, not a reading of the message.
 *
 * Thread safety: the functions only read the case; they may run concurrently on one case.
 */
#ifndef AEROSERV_CASE_BIND_H
#define AEROSERV_CASE_BIND_H

#include <stddef.h>

#include "aeroserv/adaptive.h"
#include "aeroserv/case.h"
#include "aeroserv/closedloop.h"
#include "aeroserv/common.h"
#include "aeroserv/deform.h"
#include "aeroserv/flow.h"
#include "aeroserv/forced.h"
#include "aeroserv/linflutter.h"
#include "aeroserv/mesh.h"
#include "aeroserv/openloop.h"
#include "aeroserv/structure.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Which parameters, bound from which keys. @since 0.3 */
typedef enum aeroserv_case_binding {
    /** aeroserv_flow_params from [flow] (and irs_eps of [steady]); the moment and hinge
     *  points are [flow] moment_x, moment_y, hinge_x, hinge_y (steady and forced runs). */
    AEROSERV_CASE_BIND_FLOW = 0,
    /** The same, with the moment point at the elastic axis, x = (1 + a)/2, and the hinge at
     *  x = (1 + c_beta)/2 of [structure], both on the chord line (open and closed loop). */
    AEROSERV_CASE_BIND_FLOW_AEROELASTIC = 1,
    /** aeroserv_flow_steady_opts from [steady]. */
    AEROSERV_CASE_BIND_STEADY = 2,
    /** aeroserv_deformer_params from [deform]; pivot [motion] pivot_x, pivot_y, hinge [flow]
     *  hinge_x, hinge_y (a prescribed motion). */
    AEROSERV_CASE_BIND_DEFORMER = 3,
    /** The same, pivot at the elastic axis and hinge at c_beta of [structure]. */
    AEROSERV_CASE_BIND_DEFORMER_AEROELASTIC = 4,
    /** aeroserv_structure_params from [structure]; mach of [flow]. */
    AEROSERV_CASE_BIND_STRUCTURE = 5,
    /** aeroserv_adaptive_params from [control]; T_e and the cutoff in flow time through
     *  ω_α = 2 M / U of [flow] mach and [structure] u_reduced. */
    AEROSERV_CASE_BIND_ADAPTIVE = 6,
    /** aeroserv_linflutter_section from [structure]. */
    AEROSERV_CASE_BIND_LINFLUTTER = 7,
    /** aeroserv_forced_params from [motion]: omega = 2 k M of [flow] mach, the angles in
     *  radians. */
    AEROSERV_CASE_BIND_FORCED = 8,
    /** aeroserv_structure_params of a case with [control] actuator = servo: as
     *  AEROSERV_CASE_BIND_STRUCTURE, with 3 DOF, flap_servo set and the flap's spring and
     *  damper the servo's ([control] servo_omega_ratio, servo_zeta). @since 0.3 */
    AEROSERV_CASE_BIND_STRUCTURE_SERVO = 9,
    /** aeroserv_openloop_params of [openloop] (scheme, steps, periods, inner settings,
     *  initial state). @since 0.3 */
    AEROSERV_CASE_BIND_OPENLOOP = 10,
    /** aeroserv_closedloop_params of [control] (scheme, steps per sample, inner settings).
     *  @since 0.3 */
    AEROSERV_CASE_BIND_CLOSEDLOOP = 11
} aeroserv_case_binding;

/**
 * @brief Flow parameters of a case (@p binding AEROSERV_CASE_BIND_FLOW or
 *        AEROSERV_CASE_BIND_FLOW_AEROELASTIC); p->mesh is left NULL.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL argument, other binding). @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_case_get_flow_params(const aeroserv_case *c, aeroserv_case_binding binding,
                                                           aeroserv_flow_params *p);

/** @brief Steady-solve options of [steady]. @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG. @since 0.3 */
AEROSERV_API aeroserv_status aeroserv_case_get_steady_opts(const aeroserv_case *c, aeroserv_flow_steady_opts *o);

/**
 * @brief Deformer parameters (@p binding AEROSERV_CASE_BIND_DEFORMER or
 *        AEROSERV_CASE_BIND_DEFORMER_AEROELASTIC); p->mesh is left NULL.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_case_get_deformer_params(const aeroserv_case *c,
                                                               aeroserv_case_binding binding,
                                                               aeroserv_deformer_params *p);

/** @brief Typical-section parameters of [structure] at the Mach number of [flow]; with
 *  [control] actuator = servo, 3 DOF with flap_servo and the servo's spring and damper
 *  (their refusals map through AEROSERV_CASE_BIND_STRUCTURE_SERVO).
 *  @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG. @since 0.3 */
AEROSERV_API aeroserv_status aeroserv_case_get_structure_params(const aeroserv_case *c,
                                                                aeroserv_structure_params *p);

/** @brief The section of [structure] for the linear (Theodorsen) flutter solution.
 *  @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG. @since 0.3 */
AEROSERV_API aeroserv_status aeroserv_case_get_linflutter_section(const aeroserv_case *c,
                                                                  aeroserv_linflutter_section *s);

/**
 * @brief Adaptive-loop parameters of [control]: filter, estimator, controller, actuator,
 *        learning and disturbance (β in radians, the rate in rad per flow time, T_e and the
 *        cutoff in flow time). coupled, structure and dt are left for the caller.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_case_get_adaptive_params(const aeroserv_case *c, aeroserv_adaptive_params *p);

/**
 * @brief Forced-motion parameters of [motion] (binding AEROSERV_CASE_BIND_FORCED); flow and
 *        deformer are left for the caller.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_case_get_forced_params(const aeroserv_case *c, aeroserv_forced_params *p);

/**
 * @brief Open-loop run parameters of [openloop] (binding AEROSERV_CASE_BIND_OPENLOOP):
 *        scheme, steps_per_period, periods, the inner settings and the initial state
 *        (h0 in h/b, angles in radians, the velocities converted from the case's units,
 *        c ω_α for hdot0 and degrees per ω_α t for alphadot0, to flow time).
 * @param[in] structure the section the run will carry: its ω_α converts the initial
 *        velocities; NULL takes ω_α = 2 M / U* of [flow] mach and [structure] u_reduced
 *        (give the structure when the run is at another speed, as a flutter search's is).
 * @param[in]  c the case.
 * @param[out] p the parameters; flow, structure and deformer are left NULL for the caller.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (c or p NULL). @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_case_get_openloop_params(const aeroserv_case *c,
                                                               const aeroserv_structure *structure,
                                                               aeroserv_openloop_params *p);

/**
 * @brief Closed-loop run parameters of [control] (binding AEROSERV_CASE_BIND_CLOSEDLOOP):
 *        scheme, steps_per_sample and the inner settings. flow, structure, deformer,
 *        adaptive and the checkpoint are left for the caller (the loop's own parameters:
 *        aeroserv_case_get_adaptive_params).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (c or p NULL). @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_case_get_closedloop_params(const aeroserv_case *c,
                                                                 aeroserv_closedloop_params *p);

/**
 * @brief The mesh of a case: read from [mesh] file (source = file), or generated by [mesh]
 *        around the airfoil of [airfoil].
 * @param[in]  c               case.
 * @param[out] out             the mesh (NULL on failure); destroy with aeroserv_mesh_destroy().
 * @param[out] error_text      optional buffer for the failure message, naming the key.
 * @param[in]  error_text_size its size.
 * @return AEROSERV_OK; the status of the failed airfoil, reader or generator;
 *         AEROSERV_ERR_INVALID_ARG (NULL argument, source = file without a file). @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_case_create_mesh(const aeroserv_case *c, aeroserv_mesh **out, char *error_text,
                                                       size_t error_text_size);

/**
 * @brief The case key a bound parameter comes from.
 * @param[in]  binding the binding the parameter was filled by.
 * @param[in]  field   the member's name, as a create's error_field gives it.
 * @param[out] section its section (static; NULL accepted).
 * @param[out] key     its key (static; NULL accepted).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p field); AEROSERV_ERR_UNKNOWN_KEY
 *         (no key gives that member in that binding: set by the caller, or derived).
 * @note Thread-safe. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_case_key_of(aeroserv_case_binding binding, const char *field,
                                                  const char **section, const char **key);

/**
 * @brief "file:line: [section] key = value" of a key: where its value came from (the line
 *        is left out for the command line and defaults).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG; AEROSERV_ERR_UNKNOWN_KEY. @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_case_describe_key(const aeroserv_case *c, const char *section,
                                                        const char *key, char *buf, size_t size);

/**
 * @brief The message of a refusal, with the case key of the refused parameter in front:
 *        "file:line: [section] key = value: refused: message", or the message alone when
 *        @p field is NULL or no key gives it.
 * @return AEROSERV_OK (a key named); AEROSERV_ERR_UNKNOWN_KEY (the message alone);
 *         AEROSERV_ERR_INVALID_ARG (NULL @p c, @p message or @p buf, or @p size 0). @since 0.3
 */
AEROSERV_API aeroserv_status aeroserv_case_describe_refusal(const aeroserv_case *c, aeroserv_case_binding binding,
                                                            const char *field, const char *message, char *buf,
                                                            size_t size);

#ifdef __cplusplus
}
#endif

#endif
