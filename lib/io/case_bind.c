/* The case binding (docs/cases.md, "From a case to the modules"): each module's parameters
 * from a case's keys, and the table that names the case key of a refused parameter. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aeroserv/actuator.h"
#include "aeroserv/adaptive.h"
#include "aeroserv/case_bind.h"
#include "aeroserv/closedloop.h"
#include "aeroserv/deform.h"
#include "aeroserv/flow.h"
#include "aeroserv/forced.h"
#include "aeroserv/geometry.h"
#include "aeroserv/mesh.h"
#include "aeroserv/linflutter.h"
#include "aeroserv/openloop.h"
#include "aeroserv/structure.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

/* Every key read here is declared in the schema (tests/unit/test_io.c binds every binding
 * of the default case), so a getter cannot fail; a value that is absent reads as 0. */
static double R(const aeroserv_case *c, const char *s, const char *k)
{
    double v = 0;
    aeroserv_case_get_real(c, s, k, &v);
    return v;
}

static long I(const aeroserv_case *c, const char *s, const char *k)
{
    long v = 0;
    aeroserv_case_get_int(c, s, k, &v);
    return v;
}

static int is(const aeroserv_case *c, const char *s, const char *k, const char *choice)
{
    const char *v = "";
    aeroserv_case_get_string(c, s, k, &v);
    return strcmp(v, choice) == 0;
}

/* The time scheme and the dual-time inner settings of a run's section ([openloop],
 * [motion], [control]: the same keys in each). */
typedef struct inner_keys {
    int scheme, max_inner, dual_scheme, start, halvings;
    double orders, cfl;
} inner_keys;

static inner_keys read_inner(const aeroserv_case *c, const char *s)
{
    inner_keys k;
    k.scheme = is(c, s, "scheme", "dual") ? AEROSERV_COUPLED_DUAL : AEROSERV_COUPLED_EXPLICIT;
    k.max_inner = (int)I(c, s, "dual_max_inner");
    k.orders = R(c, s, "dual_orders");
    k.dual_scheme = is(c, s, "dual_scheme", "newton") ? AEROSERV_STEADY_NEWTON : AEROSERV_STEADY_LUSGS;
    k.cfl = R(c, s, "dual_cfl");
    k.start = is(c, s, "dual_start", "previous") ? AEROSERV_DUAL_START_PREVIOUS : AEROSERV_DUAL_START_EXTRAPOLATED;
    k.halvings = (int)I(c, s, "dual_halvings");
    return k;
}

/* The inner settings into a run's parameters (the forced, open- and closed-loop structs name
 * them alike). */
#define SET_INNER(p, k)                                                                               \
    ((p)->scheme = (k).scheme, (p)->dual_max_inner = (k).max_inner, (p)->dual_orders = (k).orders, \
     (p)->dual_scheme = (k).dual_scheme, (p)->dual_cfl = (k).cfl, (p)->dual_start = (k).start,      \
     (p)->dual_halvings = (k).halvings)

/* ---- the table: the case key each parameter comes from, per binding ------------------- */

typedef struct bind_row {
    aeroserv_case_binding b;
    const char *field, *section, *key;
} bind_row;

#define FLOW_COMMON(b)                                                                                 \
    {b, "mach", "flow", "mach"}, {b, "alpha_deg", "flow", "alpha"}, {b, "gamma", "flow", "gamma"},      \
        {b, "k2", "flow", "k2"}, {b, "k4", "flow", "k4"}, {b, "jst_smoothing", "flow", "jst_smoothing"}, \
        {b, "jst_switch", "flow", "jst_switch"},                                                      \
        {b, "cfl", "flow", "cfl"}, { b, "irs_eps", "steady", "irs_eps" }

#define DEFORM_COMMON(b)                                                                            \
    {b, "submesh_radius", "deform", "submesh_radius"}, {b, "sor_sweeps", "deform", "sor_sweeps"}, \
        { b, "sor_omega", "deform", "sor_omega" }

#define SECTION_COMMON(b, damp_h, damp_a, damp_b, wh, wb)                                                    \
    {b, "n_dof", "structure", "n_dof"}, {b, "a", "structure", "a"}, {b, "x_alpha", "structure", "x_alpha"},  \
        {b, "r_alpha2", "structure", "r_alpha2"}, {b, wh, "structure", "omega_h_ratio"},                     \
        {b, "mu", "structure", "mu"}, {b, "c_beta", "structure", "c_beta"}, {b, "x_beta", "structure", "x_beta"}, \
        {b, "r_beta2", "structure", "r_beta2"}, {b, wb, "structure", "omega_beta_ratio"},                    \
        {b, damp_h, "structure", "zeta_h"}, {b, damp_a, "structure", "zeta_alpha"},                           \
    {                                                                                                        \
        b, damp_b, "structure", "zeta_beta"                                                                  \
    }

static const bind_row ROWS[] = {
    FLOW_COMMON(AEROSERV_CASE_BIND_FLOW),
    {AEROSERV_CASE_BIND_FLOW, "moment_x", "flow", "moment_x"},
    {AEROSERV_CASE_BIND_FLOW, "moment_y", "flow", "moment_y"},
    {AEROSERV_CASE_BIND_FLOW, "hinge_x", "flow", "hinge_x"},
    {AEROSERV_CASE_BIND_FLOW, "hinge_y", "flow", "hinge_y"},
    FLOW_COMMON(AEROSERV_CASE_BIND_FLOW_AEROELASTIC),
    {AEROSERV_CASE_BIND_FLOW_AEROELASTIC, "moment_x", "structure", "a"},
    {AEROSERV_CASE_BIND_FLOW_AEROELASTIC, "hinge_x", "structure", "c_beta"},

    {AEROSERV_CASE_BIND_STEADY, "scheme", "steady", "scheme"},
    {AEROSERV_CASE_BIND_STEADY, "max_iter", "steady", "max_iter"},
    {AEROSERV_CASE_BIND_STEADY, "orders", "steady", "orders"},
    {AEROSERV_CASE_BIND_STEADY, "load_tol", "steady", "load_tol"},
    {AEROSERV_CASE_BIND_STEADY, "progress_every", "steady", "progress_every"},
    {AEROSERV_CASE_BIND_STEADY, "cfl_start", "steady", "cfl_start"},
    {AEROSERV_CASE_BIND_STEADY, "cfl_max", "steady", "cfl_max"},
    {AEROSERV_CASE_BIND_STEADY, "cfl_growth", "steady", "cfl_growth"},
    {AEROSERV_CASE_BIND_STEADY, "omega", "steady", "omega"},
    {AEROSERV_CASE_BIND_STEADY, "mg_levels", "steady", "multigrid"},
    {AEROSERV_CASE_BIND_STEADY, "mg_cycle", "steady", "multigrid"},
    /* Newton-Krylov's settings have no keys: their defaults; the nearest key is the scheme */
    {AEROSERV_CASE_BIND_STEADY, "krylov_max", "steady", "scheme"},
    {AEROSERV_CASE_BIND_STEADY, "krylov_tol", "steady", "scheme"},
    {AEROSERV_CASE_BIND_STEADY, "newton_cfl_max", "steady", "scheme"},

    DEFORM_COMMON(AEROSERV_CASE_BIND_DEFORMER),
    {AEROSERV_CASE_BIND_DEFORMER, "pivot_x", "motion", "pivot_x"},
    {AEROSERV_CASE_BIND_DEFORMER, "pivot_y", "motion", "pivot_y"},
    {AEROSERV_CASE_BIND_DEFORMER, "hinge_x", "flow", "hinge_x"},
    {AEROSERV_CASE_BIND_DEFORMER, "hinge_y", "flow", "hinge_y"},
    DEFORM_COMMON(AEROSERV_CASE_BIND_DEFORMER_AEROELASTIC),
    {AEROSERV_CASE_BIND_DEFORMER_AEROELASTIC, "pivot_x", "structure", "a"},
    {AEROSERV_CASE_BIND_DEFORMER_AEROELASTIC, "hinge_x", "structure", "c_beta"},

    SECTION_COMMON(AEROSERV_CASE_BIND_STRUCTURE, "zeta_h", "zeta_alpha", "zeta_beta", "omega_h_ratio",
                   "omega_beta_ratio"),
    {AEROSERV_CASE_BIND_STRUCTURE, "eta", "structure", "eta"},
    {AEROSERV_CASE_BIND_STRUCTURE, "u_reduced", "structure", "u_reduced"},
    {AEROSERV_CASE_BIND_STRUCTURE, "mach", "flow", "mach"},

    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "n_dof", "control", "actuator"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "flap_servo", "control", "actuator"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "hold_section", "control", "actuator"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "a", "structure", "a"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "x_alpha", "structure", "x_alpha"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "r_alpha2", "structure", "r_alpha2"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "omega_h_ratio", "structure", "omega_h_ratio"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "mu", "structure", "mu"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "c_beta", "structure", "c_beta"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "x_beta", "structure", "x_beta"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "r_beta2", "structure", "r_beta2"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "omega_beta_ratio", "control", "servo_omega_ratio"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "zeta_h", "structure", "zeta_h"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "zeta_alpha", "structure", "zeta_alpha"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "zeta_beta", "control", "servo_zeta"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "eta", "structure", "eta"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "u_reduced", "structure", "u_reduced"},
    {AEROSERV_CASE_BIND_STRUCTURE_SERVO, "mach", "flow", "mach"},

    SECTION_COMMON(AEROSERV_CASE_BIND_LINFLUTTER, "damping_h", "damping_alpha", "damping_beta", "omega_h_over_alpha",
                   "omega_beta_over_alpha"),

    {AEROSERV_CASE_BIND_ADAPTIVE, "t_e", "control", "t_e"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "cutoff", "control", "cutoff_fraction"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "sensor_x", "control", "sensor_x"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "sensor", "control", "sensor"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "filter_order", "control", "filter_order"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "filter_model", "control", "filter_model"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "filter_rate", "control", "filter_rate"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "n_modes", "control", "modes"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "lambda", "control", "lambda"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "r_u", "control", "r_u"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "beta_max", "control", "beta_max"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "rate_max", "control", "rate_deg"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "tau", "control", "tau"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "learning_samples", "control", "learning"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "random_amplitude", "control", "learning_amplitude"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "seed", "control", "seed"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "disturbance_sample", "control", "disturb_after"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "disturbance", "control", "disturbance"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "disturbance_size", "control", "disturbance_size"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "max_samples", "control", "samples"},
    {AEROSERV_CASE_BIND_ADAPTIVE, "structure", "structure", "u_reduced"},

    {AEROSERV_CASE_BIND_FORCED, "omega", "motion", "k"},
    {AEROSERV_CASE_BIND_FORCED, "alpha0", "motion", "alpha0"},
    {AEROSERV_CASE_BIND_FORCED, "alpha1", "motion", "alpha1"},
    {AEROSERV_CASE_BIND_FORCED, "h1", "motion", "h1"},
    {AEROSERV_CASE_BIND_FORCED, "phase_h", "motion", "phase_h"},
    {AEROSERV_CASE_BIND_FORCED, "beta0", "motion", "beta0"},
    {AEROSERV_CASE_BIND_FORCED, "beta1", "motion", "beta1"},
    {AEROSERV_CASE_BIND_FORCED, "phase_beta", "motion", "phase_beta"},
    {AEROSERV_CASE_BIND_FORCED, "scheme", "motion", "scheme"},
    {AEROSERV_CASE_BIND_FORCED, "steps_per_cycle", "motion", "steps_per_cycle"},
    {AEROSERV_CASE_BIND_FORCED, "cycles", "motion", "cycles"},
    {AEROSERV_CASE_BIND_FORCED, "dual_max_inner", "motion", "dual_max_inner"},
    {AEROSERV_CASE_BIND_FORCED, "dual_orders", "motion", "dual_orders"},
    {AEROSERV_CASE_BIND_FORCED, "dual_scheme", "motion", "dual_scheme"},
    {AEROSERV_CASE_BIND_FORCED, "dual_cfl", "motion", "dual_cfl"},
    {AEROSERV_CASE_BIND_FORCED, "dual_start", "motion", "dual_start"},
    {AEROSERV_CASE_BIND_FORCED, "dual_halvings", "motion", "dual_halvings"},

    {AEROSERV_CASE_BIND_OPENLOOP, "scheme", "openloop", "scheme"},
    {AEROSERV_CASE_BIND_OPENLOOP, "steps_per_period", "openloop", "steps_per_period"},
    {AEROSERV_CASE_BIND_OPENLOOP, "periods", "openloop", "periods"},
    {AEROSERV_CASE_BIND_OPENLOOP, "dual_max_inner", "openloop", "dual_max_inner"},
    {AEROSERV_CASE_BIND_OPENLOOP, "dual_orders", "openloop", "dual_orders"},
    {AEROSERV_CASE_BIND_OPENLOOP, "dual_scheme", "openloop", "dual_scheme"},
    {AEROSERV_CASE_BIND_OPENLOOP, "dual_cfl", "openloop", "dual_cfl"},
    {AEROSERV_CASE_BIND_OPENLOOP, "dual_start", "openloop", "dual_start"},
    {AEROSERV_CASE_BIND_OPENLOOP, "dual_halvings", "openloop", "dual_halvings"},
    {AEROSERV_CASE_BIND_OPENLOOP, "q0", "openloop", "alpha0"},
    {AEROSERV_CASE_BIND_OPENLOOP, "qdot0", "openloop", "alphadot0"},

    {AEROSERV_CASE_BIND_CLOSEDLOOP, "scheme", "control", "scheme"},
    {AEROSERV_CASE_BIND_CLOSEDLOOP, "steps_per_sample", "control", "steps_per_sample"},
    {AEROSERV_CASE_BIND_CLOSEDLOOP, "dual_max_inner", "control", "dual_max_inner"},
    {AEROSERV_CASE_BIND_CLOSEDLOOP, "dual_orders", "control", "dual_orders"},
    {AEROSERV_CASE_BIND_CLOSEDLOOP, "dual_scheme", "control", "dual_scheme"},
    {AEROSERV_CASE_BIND_CLOSEDLOOP, "dual_cfl", "control", "dual_cfl"},
    {AEROSERV_CASE_BIND_CLOSEDLOOP, "dual_start", "control", "dual_start"},
    {AEROSERV_CASE_BIND_CLOSEDLOOP, "dual_halvings", "control", "dual_halvings"},
    {AEROSERV_CASE_BIND_CLOSEDLOOP, "dual_passes", "control", "dual_passes"},
};

aeroserv_status aeroserv_case_key_of(aeroserv_case_binding binding, const char *field, const char **section,
                                     const char **key)
{
    if (!field) return AEROSERV_ERR_INVALID_ARG;
    for (size_t k = 0; k < sizeof ROWS / sizeof ROWS[0]; k++) {
        if (ROWS[k].b == binding && strcmp(ROWS[k].field, field) == 0) {
            if (section) *section = ROWS[k].section;
            if (key) *key = ROWS[k].key;
            return AEROSERV_OK;
        }
    }
    return AEROSERV_ERR_UNKNOWN_KEY;
}

/* Shortest text that reads back as v. */
static void format_real(double v, char *buf, size_t size)
{
    snprintf(buf, size, "%.15g", v);
    if (strtod(buf, NULL) != v) snprintf(buf, size, "%.17g", v);
}

aeroserv_status aeroserv_case_describe_key(const aeroserv_case *c, const char *section, const char *key, char *buf,
                                           size_t size)
{
    if (!c || !section || !key || !buf || size == 0) return AEROSERV_ERR_INVALID_ARG;
    char val[512] = "";
    double r;
    long i;
    int b;
    const char *s;
    if (aeroserv_case_get_real(c, section, key, &r) == AEROSERV_OK)
        format_real(r, val, sizeof val);
    else if (aeroserv_case_get_int(c, section, key, &i) == AEROSERV_OK)
        snprintf(val, sizeof val, "%ld", i);
    else if (aeroserv_case_get_bool(c, section, key, &b) == AEROSERV_OK)
        snprintf(val, sizeof val, "%s", b ? "true" : "false");
    else if (aeroserv_case_get_string(c, section, key, &s) == AEROSERV_OK)
        snprintf(val, sizeof val, "%s", s);
    else
        return AEROSERV_ERR_UNKNOWN_KEY;
    const char *file = NULL;
    long line = 0;
    aeroserv_case_get_source(c, section, key, &file, &line);
    if (!file) file = "?";
    if (line > 0)
        snprintf(buf, size, "%s:%ld: [%s] %s = %s", file, line, section, key, val);
    else
        snprintf(buf, size, "%s: [%s] %s = %s", file, section, key, val);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_case_describe_refusal(const aeroserv_case *c, aeroserv_case_binding binding,
                                               const char *field, const char *message, char *buf, size_t size)
{
    if (!c || !message || !buf || size == 0) return AEROSERV_ERR_INVALID_ARG;
    const char *section = NULL, *key = NULL;
    char origin[1024];
    if (field && aeroserv_case_key_of(binding, field, &section, &key) == AEROSERV_OK &&
        aeroserv_case_describe_key(c, section, key, origin, sizeof origin) == AEROSERV_OK) {
        snprintf(buf, size, "%s: refused: %s", origin, message);
        return AEROSERV_OK;
    }
    snprintf(buf, size, "%s", message);
    return AEROSERV_ERR_UNKNOWN_KEY;
}

/* ---- the parameters ------------------------------------------------------------------- */

/* Elastic axis and hinge as chord fractions from the section's a and c_beta (semichords
 * aft of midchord): x = (1 + a)/2 (docs/theory.md). */
static double chord_x(double semichords) { return 0.5 * (1.0 + semichords); }

aeroserv_status aeroserv_case_get_flow_params(const aeroserv_case *c, aeroserv_case_binding binding,
                                              aeroserv_flow_params *p)
{
    if (!c || !p || (binding != AEROSERV_CASE_BIND_FLOW && binding != AEROSERV_CASE_BIND_FLOW_AEROELASTIC))
        return AEROSERV_ERR_INVALID_ARG;
    aeroserv_flow_params_init(p);
    p->mach = R(c, "flow", "mach");
    p->alpha_deg = R(c, "flow", "alpha");
    p->gamma = R(c, "flow", "gamma");
    p->k2 = R(c, "flow", "k2");
    p->k4 = R(c, "flow", "k4");
    p->jst_smoothing = R(c, "flow", "jst_smoothing");
    p->jst_switch = is(c, "flow", "jst_switch", "held")           ? AEROSERV_JST_SWITCH_HELD
                    : is(c, "flow", "jst_switch", "extrapolated") ? AEROSERV_JST_SWITCH_EXTRAPOLATED
                                                                  : AEROSERV_JST_SWITCH_CURRENT;
    p->cfl = R(c, "flow", "cfl");
    p->irs_eps = R(c, "steady", "irs_eps");
    if (binding == AEROSERV_CASE_BIND_FLOW) {
        p->moment_x = R(c, "flow", "moment_x");
        p->moment_y = R(c, "flow", "moment_y");
        p->hinge_x = R(c, "flow", "hinge_x");
        p->hinge_y = R(c, "flow", "hinge_y");
    } else {
        p->moment_x = chord_x(R(c, "structure", "a")); /* C_m about the elastic axis */
        p->moment_y = 0.0;
        p->hinge_x = chord_x(R(c, "structure", "c_beta")); /* C_h about the hinge */
        p->hinge_y = 0.0;
    }
    return AEROSERV_OK;
}

aeroserv_status aeroserv_case_get_steady_opts(const aeroserv_case *c, aeroserv_flow_steady_opts *o)
{
    if (!c || !o) return AEROSERV_ERR_INVALID_ARG;
    aeroserv_flow_steady_opts_init(o);
    o->max_iter = (int)I(c, "steady", "max_iter");
    o->orders = R(c, "steady", "orders");
    o->load_tol = R(c, "steady", "load_tol");
    o->progress_every = (int)I(c, "steady", "progress_every");
    o->scheme = is(c, "steady", "scheme", "rk5")      ? AEROSERV_STEADY_RK5
                : is(c, "steady", "scheme", "newton") ? AEROSERV_STEADY_NEWTON
                                                      : AEROSERV_STEADY_LUSGS;
    o->cfl_start = R(c, "steady", "cfl_start");
    o->cfl_max = R(c, "steady", "cfl_max");
    o->cfl_growth = R(c, "steady", "cfl_growth");
    o->omega = R(c, "steady", "omega");
    o->mg_levels = (int)I(c, "steady", "multigrid");
    o->newton_after = R(c, "steady", "newton_after");
    return AEROSERV_OK;
}

aeroserv_status aeroserv_case_get_deformer_params(const aeroserv_case *c, aeroserv_case_binding binding,
                                                  aeroserv_deformer_params *p)
{
    if (!c || !p ||
        (binding != AEROSERV_CASE_BIND_DEFORMER && binding != AEROSERV_CASE_BIND_DEFORMER_AEROELASTIC))
        return AEROSERV_ERR_INVALID_ARG;
    aeroserv_deformer_params_init(p);
    if (binding == AEROSERV_CASE_BIND_DEFORMER) {
        p->pivot_x = R(c, "motion", "pivot_x");
        p->pivot_y = R(c, "motion", "pivot_y");
        p->hinge_x = R(c, "flow", "hinge_x");
        p->hinge_y = R(c, "flow", "hinge_y");
    } else {
        p->pivot_x = chord_x(R(c, "structure", "a"));
        p->pivot_y = 0.0;
        p->hinge_x = chord_x(R(c, "structure", "c_beta"));
        p->hinge_y = 0.0;
    }
    p->submesh_radius = R(c, "deform", "submesh_radius");
    p->sor_sweeps = (int)I(c, "deform", "sor_sweeps");
    p->sor_omega = R(c, "deform", "sor_omega");
    return AEROSERV_OK;
}

/* The section's keys of [structure] and the members they set in the structure's params and
 * in the linear section (NONE: not a member of it). */
#define NONE ((size_t)-1)
#define SP(m) offsetof(aeroserv_structure_params, m)
#define LS(m) offsetof(aeroserv_linflutter_section, m)
static const struct section_key {
    const char *key;
    size_t sp, ls;
} SECTION_KEYS[] = {
    {"a", SP(a), LS(a)},
    {"x_alpha", SP(x_alpha), LS(x_alpha)},
    {"r_alpha2", SP(r_alpha2), LS(r_alpha2)},
    {"omega_h_ratio", SP(omega_h_ratio), LS(omega_h_over_alpha)},
    {"mu", SP(mu), LS(mu)},
    {"c_beta", SP(c_beta), LS(c_beta)},
    {"x_beta", SP(x_beta), LS(x_beta)},
    {"r_beta2", SP(r_beta2), LS(r_beta2)},
    {"omega_beta_ratio", SP(omega_beta_ratio), LS(omega_beta_over_alpha)},
    {"zeta_h", SP(zeta_h), LS(damping_h)},
    {"zeta_alpha", SP(zeta_alpha), LS(damping_alpha)},
    {"zeta_beta", SP(zeta_beta), LS(damping_beta)},
    {"eta", SP(eta), NONE},
    {"u_reduced", SP(u_reduced), NONE},
};
#undef SP
#undef LS

/* Set the double members of struct `base` at the offsets of column `which` (0: structure, 1: section). */
static void set_section(const aeroserv_case *c, void *base, int which)
{
    for (size_t k = 0; k < sizeof SECTION_KEYS / sizeof SECTION_KEYS[0]; k++) {
        const size_t off = which == 0 ? SECTION_KEYS[k].sp : SECTION_KEYS[k].ls;
        if (off == NONE) continue;
        const double v = R(c, "structure", SECTION_KEYS[k].key);
        memcpy((char *)base + off, &v, sizeof v);
    }
}

aeroserv_status aeroserv_case_get_structure_params(const aeroserv_case *c, aeroserv_structure_params *p)
{
    if (!c || !p) return AEROSERV_ERR_INVALID_ARG;
    aeroserv_structure_params_init(p);
    p->n_dof = (int)I(c, "structure", "n_dof");
    set_section(c, p, 0);
    p->mach = R(c, "flow", "mach");
    if (is(c, "control", "actuator", "servo")) {
        /* the flap a degree of freedom on the servo's spring and damper (docs/closed-loop.md §4.2) */
        p->n_dof = 3;
        p->flap_servo = 1;
        p->omega_beta_ratio = R(c, "control", "servo_omega_ratio");
        p->zeta_beta = R(c, "control", "servo_zeta");
    }
    return AEROSERV_OK;
}

aeroserv_status aeroserv_case_get_linflutter_section(const aeroserv_case *c, aeroserv_linflutter_section *s)
{
    if (!c || !s) return AEROSERV_ERR_INVALID_ARG;
    aeroserv_linflutter_section_init(s);
    s->n_dof = (int)I(c, "structure", "n_dof");
    set_section(c, s, 1);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_case_get_adaptive_params(const aeroserv_case *c, aeroserv_adaptive_params *p)
{
    if (!c || !p) return AEROSERV_ERR_INVALID_ARG;
    aeroserv_adaptive_params_init(p);
    /* T_e and the cutoff in flow time: omega_alpha = 2 M / U (docs/theory.md) */
    const double u = R(c, "structure", "u_reduced"), mach = R(c, "flow", "mach");
    const double wa = u > 0 ? 2.0 * mach / u : 0.0;
    p->t_e = wa > 0 ? R(c, "control", "t_e") * PI / wa : NAN;
    p->cutoff = R(c, "control", "cutoff_fraction") * PI / p->t_e;
    p->sensor_x = R(c, "control", "sensor_x");
    p->sensor = is(c, "control", "sensor", "displacement") ? AEROSERV_ADAPTIVE_SENSOR_DISPLACEMENT
                                                           : AEROSERV_ADAPTIVE_SENSOR_ACCELERATION;
    p->filter_order = (int)I(c, "control", "filter_order");
    p->filter_model = is(c, "control", "filter_model", "analog") ? AEROSERV_ADAPTIVE_FILTER_ANALOG
                                                                  : AEROSERV_ADAPTIVE_FILTER_DIGITAL;
    p->filter_rate = (int)I(c, "control", "filter_rate");
    p->n_modes = (int)I(c, "control", "modes");
    p->lambda = R(c, "control", "lambda");
    p->r_u = R(c, "control", "r_u");
    p->beta_max = R(c, "control", "beta_max") * DEG;
    p->rate_max = R(c, "control", "rate_deg") * AEROSERV_ACTUATOR_PAPER_RATE;
    p->tau = R(c, "control", "tau");
    p->learning_samples = (int)I(c, "control", "learning");
    p->random_amplitude = R(c, "control", "learning_amplitude") * DEG;
    p->seed = (unsigned long)I(c, "control", "seed");
    p->disturbance_sample = I(c, "control", "learning") + I(c, "control", "disturb_after");
    const double size = R(c, "control", "disturbance_size");
    p->disturbance_size = size;
    if (is(c, "control", "disturbance", "hdot")) {
        p->disturbance = AEROSERV_ADAPTIVE_DISTURB_HDOT;
    } else if (is(c, "control", "disturbance", "alphadot")) {
        p->disturbance = AEROSERV_ADAPTIVE_DISTURB_ALPHADOT;
        p->disturbance_size = size * DEG;
    } else if (is(c, "control", "disturbance", "h")) {
        p->disturbance = AEROSERV_ADAPTIVE_DISTURB_H;
    } else if (is(c, "control", "disturbance", "alpha")) {
        p->disturbance = AEROSERV_ADAPTIVE_DISTURB_ALPHA;
        p->disturbance_size = size * DEG;
    } else {
        p->disturbance = AEROSERV_ADAPTIVE_DISTURB_NONE;
    }
    p->max_samples = I(c, "control", "samples");
    return AEROSERV_OK;
}

static int B(const aeroserv_case *c, const char *s, const char *k)
{
    int v = 0;
    aeroserv_case_get_bool(c, s, k, &v);
    return v;
}

static const char *S(const aeroserv_case *c, const char *s, const char *k)
{
    const char *v = "";
    aeroserv_case_get_string(c, s, k, &v);
    return v;
}

aeroserv_status aeroserv_case_create_mesh(const aeroserv_case *c, aeroserv_mesh **out, char *error_text,
                                          size_t error_text_size)
{
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = NULL;
    if (!c) return AEROSERV_ERR_INVALID_ARG;
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    char where[2 * AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_status st;
    if (is(c, "mesh", "source", "file")) {
        char path[4096] = "";
        if (aeroserv_case_get_path(c, "mesh", "file", path, sizeof path) != AEROSERV_OK || !path[0]) {
            aeroserv_case_describe_key(c, "mesh", "source", where, sizeof where);
            if (error_text && error_text_size)
                snprintf(error_text, error_text_size, "%s but [mesh] file is empty", where);
            return AEROSERV_ERR_INVALID_ARG;
        }
        aeroserv_mesh_read_params rp;
        aeroserv_mesh_read_params_init(&rp);
        rp.path = path;
        rp.format = is(c, "mesh", "format", "su2")    ? AEROSERV_MESH_FORMAT_SU2
                    : is(c, "mesh", "format", "gmsh") ? AEROSERV_MESH_FORMAT_GMSH
                                                      : AEROSERV_MESH_FORMAT_AUTO;
        rp.wall_markers = S(c, "mesh", "wall_markers");
        rp.farfield_markers = S(c, "mesh", "farfield_markers");
        rp.renumber = B(c, "mesh", "renumber");
        rp.error_text = err;
        rp.error_text_size = sizeof err;
        st = aeroserv_mesh_create_from_file(&rp, out);
    } else {
        aeroserv_airfoil_params ap;
        aeroserv_airfoil_params_init(&ap);
        char file[4096] = "";
        aeroserv_case_get_path(c, "airfoil", "file", file, sizeof file);
        ap.name = file[0] ? NULL : S(c, "airfoil", "name");
        ap.file = file[0] ? file : NULL;
        ap.open_te = B(c, "airfoil", "open_te");
        ap.thickness = R(c, "airfoil", "thickness");
        ap.error_text = err;
        ap.error_text_size = sizeof err;
        aeroserv_airfoil *af = NULL;
        st = aeroserv_airfoil_create(&ap, &af);
        if (st != AEROSERV_OK) {
            aeroserv_case_describe_key(c, "airfoil", file[0] ? "file" : "name", where, sizeof where);
            if (error_text && error_text_size)
                snprintf(error_text, error_text_size, "%s: %s", where, err[0] ? err : aeroserv_strerror(st));
            return st;
        }
        aeroserv_mesh_gen_params gp;
        aeroserv_mesh_gen_params_init(&gp);
        gp.airfoil = af;
        gp.n_surface = (int)I(c, "mesh", "n_surface");
        gp.n_layers = (int)I(c, "mesh", "n_layers");
        gp.farfield_radius = R(c, "mesh", "farfield_radius");
        gp.first_height = R(c, "mesh", "first_height");
        gp.le_density = R(c, "mesh", "le_density");
        gp.te_density = R(c, "mesh", "te_density");
        gp.hinge_density = R(c, "mesh", "hinge_density");
        gp.hinge_x = R(c, "mesh", "hinge_x");
        gp.cluster_width = R(c, "mesh", "cluster_width");
        gp.cells = is(c, "mesh", "cells", "quad") ? AEROSERV_CELL_QUAD : AEROSERV_CELL_TRIANGLE;
        gp.renumber = B(c, "mesh", "renumber");
        gp.error_text = err;
        gp.error_text_size = sizeof err;
        st = aeroserv_mesh_create_generated(&gp, out);
        aeroserv_airfoil_destroy(af);
    }
    if (st != AEROSERV_OK && error_text && error_text_size)
        snprintf(error_text, error_text_size, "%s", err[0] ? err : aeroserv_strerror(st));
    return st;
}

aeroserv_status aeroserv_case_get_forced_params(const aeroserv_case *c, aeroserv_forced_params *p)
{
    if (!c || !p) return AEROSERV_ERR_INVALID_ARG;
    aeroserv_forced_params_init(p);
    p->omega = 2.0 * R(c, "motion", "k") * R(c, "flow", "mach"); /* k = omega b / U, b = 1/2, U = M */
    p->alpha0 = R(c, "motion", "alpha0") * DEG;
    p->alpha1 = R(c, "motion", "alpha1") * DEG;
    p->h1 = R(c, "motion", "h1");
    p->phase_h = R(c, "motion", "phase_h") * DEG;
    p->beta0 = R(c, "motion", "beta0") * DEG;
    p->beta1 = R(c, "motion", "beta1") * DEG;
    p->phase_beta = R(c, "motion", "phase_beta") * DEG;
    const inner_keys k = read_inner(c, "motion");
    SET_INNER(p, k);
    p->steps_per_cycle = I(c, "motion", "steps_per_cycle");
    p->cycles = I(c, "motion", "cycles");
    return AEROSERV_OK;
}

aeroserv_status aeroserv_case_get_openloop_params(const aeroserv_case *c, const aeroserv_structure *structure,
                                                  aeroserv_openloop_params *p)
{
    if (!c || !p) return AEROSERV_ERR_INVALID_ARG;
    aeroserv_openloop_params_init(p);
    const inner_keys k = read_inner(c, "openloop");
    SET_INNER(p, k);
    p->steps_per_period = I(c, "openloop", "steps_per_period");
    p->periods = R(c, "openloop", "periods");
    p->q0[0] = R(c, "openloop", "h0");
    p->q0[1] = R(c, "openloop", "alpha0") * DEG;
    p->q0[2] = R(c, "openloop", "beta0") * DEG;
    /* omega_alpha in flow time: the structure's, else 2 M / U* (docs/theory.md) */
    double wa = structure ? aeroserv_structure_get_omega_alpha(structure) : 0.0;
    if (!structure) {
        const double u = R(c, "structure", "u_reduced");
        wa = u > 0 ? 2.0 * R(c, "flow", "mach") / u : 0.0;
    }
    /* dh/dt = hdot0 c omega_alpha, so d(h/b)/dt = 2 hdot0 omega_alpha (b = c/2) */
    p->qdot0[0] = 2.0 * R(c, "openloop", "hdot0") * wa;
    p->qdot0[1] = R(c, "openloop", "alphadot0") * DEG * wa;
    p->qdot0[2] = 0.0;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_case_get_closedloop_params(const aeroserv_case *c, aeroserv_closedloop_params *p)
{
    if (!c || !p) return AEROSERV_ERR_INVALID_ARG;
    aeroserv_closedloop_params_init(p);
    const inner_keys k = read_inner(c, "control");
    SET_INNER(p, k);
    p->steps_per_sample = I(c, "control", "steps_per_sample");
    p->dual_passes = (int)I(c, "control", "dual_passes");
    return AEROSERV_OK;
}
