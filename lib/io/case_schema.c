/* The case-file schema: every section and key, one line each.
 *
 * To add a key, append one line inside its section (keys are written and
 * documented in this order); to add a section, append a SECTION line followed by
 * its keys. Then regenerate docs/cases.md and cases/default.ini (test_io fails
 * until they match; see docs/cases.md). Units follow docs/theory.md §1: lengths in
 * chords ("c"), no unit for counts and ratios. */
#include "../common/common_internal.h"
#include "aeroserv/version.h" /* AEROSERV__STR */
#include "io_internal.h"

#define N AEROSERV__CASE_NONE
#define I AEROSERV__CASE_INCL
#define X AEROSERV__CASE_EXCL

/* SECTION(section, description) */
#define SECTION(s, doc) {s, "", AEROSERV_CASE_STRING, "", 0, 0, N, N, "", "", doc}
/* REAL/INT(section, key, default, min kind, min, max, max kind, unit, meaning) */
#define REAL(s, k, d, lk, lo, hi, hk, u, doc) {s, k, AEROSERV_CASE_REAL, d, lo, hi, lk, hk, "", u, doc}
#define INT(s, k, d, lk, lo, hi, hk, u, doc) {s, k, AEROSERV_CASE_INT, d, lo, hi, lk, hk, "", u, doc}
/* BOOL/STRING(section, key, default, meaning) */
#define BOOL(s, k, d, doc) {s, k, AEROSERV_CASE_BOOL, d, 0, 0, N, N, "", "", doc}
#define STRING(s, k, d, doc) {s, k, AEROSERV_CASE_STRING, d, 0, 0, N, N, "", "", doc}
/* CHOICE(section, key, default, "a|b|c", meaning) */
#define CHOICE(s, k, d, ch, doc) {s, k, AEROSERV_CASE_CHOICE, d, 0, 0, N, N, ch, "", doc}

const aeroserv__case_key aeroserv__case_schema[] = {
    SECTION("case", "Name and description of the case."),
    STRING("case", "name", "default", "name of the case, used in output file names and titles"),
    STRING("case", "description", "", "free text describing the case"),

    SECTION("airfoil", "The airfoil: a NACA designation or a coordinate file."),
    STRING("airfoil", "name", "NACA0012", "NACA 4-digit (NACA0012) or 64A-series (NACA64A010) designation"),
    STRING("airfoil", "file", "", "Selig-format .dat coordinate file, used instead of name when set"),
    BOOL("airfoil", "open_te", "false", "keep the open trailing edge of the NACA formula (false = closed)"),
    REAL("airfoil", "thickness", "0", I, 0, 0.5, I, "c", "maximum thickness; 0 = as designated"),

    SECTION("mesh", "The computational mesh: a generated O-mesh or a file."),
    CHOICE("mesh", "source", "generate", "generate|file", "generate an O-mesh around the airfoil or read the mesh file"),
    STRING("mesh", "file", "", "mesh file read when source = file"),
    CHOICE("mesh", "format", "auto", "auto|su2|gmsh", "mesh file format; auto = from the extension (.su2, .msh)"),
    STRING("mesh", "wall_markers", "", "comma-separated wall marker names; empty = the reader's defaults"),
    STRING("mesh", "farfield_markers", "", "comma-separated far-field marker names; empty = the reader's defaults"),
    INT("mesh", "n_surface", "128", I, 16, 1000000, I, "", "nodes on the airfoil surface"),
    INT("mesh", "n_layers", "32", I, 4, 1000000, I, "", "node rings from the wall to the far field"),
    REAL("mesh", "farfield_radius", "25", X, 1, 10000, I, "c", "radius of the far-field circle"),
    REAL("mesh", "first_height", "0.004", X, 0, 1, X, "c", "height of the first cell layer at the wall"),
    REAL("mesh", "le_density", "6", I, 0, 1000, I, "", "surface-node clustering at the leading edge; 0 = none"),
    REAL("mesh", "te_density", "3", I, 0, 1000, I, "", "surface-node clustering at the trailing edge; 0 = none"),
    REAL("mesh", "hinge_density", "2", I, 0, 1000, I, "", "surface-node clustering at the hinge; 0 = none"),
    REAL("mesh", "hinge_x", "0.75", I, -1, 1, I, "c", "chord station of the hinge clustering; <= 0 disables it"),
    REAL("mesh", "cluster_width", "0.06", X, 0, 1, I, "c", "width of each clustering region along the chord"),
    CHOICE("mesh", "cells", "tri", "tri|quad", "cell type: quadrilaterals split into triangles (tri) or kept (quad)"),
    BOOL("mesh", "renumber", "true", "renumber the nodes to reduce the matrix bandwidth"),

    SECTION("output", "What is written, and where."),
    STRING("output", "dir", "out", "directory of the result files (created if missing)"),
    BOOL("output", "vtu", "true", "write VTU snapshots for ParaView"),
    INT("output", "fields_every", "0", I, 0, 1000000000, I, "", "openloop, forced, closedloop: the flow fields every this many steps, a VTU series with a ParaView .pvd (0: none)"),
    INT("output", "fields_from", "0", I, 0, 1000000000, I, "", "the series' first step (fields_every)"),
    INT("output", "fields_to", "0", I, 0, 1000000000, I, "", "the series' last step (0: the end of the run)"),
    BOOL("output", "png", "true", "write PNG plots"),
    BOOL("output", "su2", "false", "write the mesh in SU2 format"),
    CHOICE("output", "progress", "auto", "auto|always|never", "progress display on standard error; auto = when it is a terminal"),

    SECTION("flow", "The flow solver: freestream, gas, dissipation, time step, reference points (steady and forced)."),
    REAL("flow", "mach", "0.8", X, 0, 5, X, "", "freestream Mach number M (the freestream speed is M in units of a_inf)"),
    REAL("flow", "alpha", "0", X, -90, 90, X, "deg", "freestream angle of attack (a forced run's body pitch is [motion] alpha0, alpha1)"),
    REAL("flow", "gamma", "1.4", X, 1, 3, I, "", "ratio of specific heats"),
    REAL("flow", "k2", "0.5", I, 0, 10, I, "", "JST second-difference (shock-capturing) dissipation coefficient"),
    REAL("flow", "k4", "0.015625", I, 0, 1, I, "", "JST fourth-difference (background) dissipation coefficient"),
    REAL("flow", "jst_smoothing", "0", I, 0, 1, I, "", "width of the smoothed JST switches (0 = exact JST; 0.1 lets Newton-Krylov converge at shocks; changes the scheme there)"),
    CHOICE("flow", "jst_switch", "held", "current|held|extrapolated", "dual time: JST switch of the iterate, or held over the step: max(t_n, t_n+1 extrapolated), or extrapolated (theory.md 7.3)"),
    REAL("flow", "cfl", "2.5", X, 0, 100, I, "", "CFL number of explicit time steps and of the RK5 steady scheme"),
    REAL("flow", "moment_x", "0.25", N, 0, 0, N, "c", "moment reference point x (moves with the body in forced runs)"),
    REAL("flow", "moment_y", "0", N, 0, 0, N, "c", "moment reference point y"),
    REAL("flow", "hinge_x", "0.75", X, 0, 0, N, "c", "flap hinge x: the wall aft of it is the flap (C_h, [motion] beta); >= 1 = no flap"),
    REAL("flow", "hinge_y", "0", N, 0, 0, N, "c", "flap hinge y"),

    SECTION("steady", "Convergence of a steady flow (aeroserv steady, and the start of a forced run)."),
    CHOICE("steady", "scheme", "lusgs", "lusgs|newton|rk5", "implicit LU-SGS with a CFL ramp, Newton-Krylov (GMRES, block ILU(0)), or the paper's explicit five-stage Runge-Kutta (CFL of [flow])"),
    INT("steady", "max_iter", "20000", I, 1, 100000000, I, "", "iteration limit"),
    REAL("steady", "orders", "10", X, 0, 20, X, "", "stop when the RMS density residual fell this many orders of magnitude"),
    REAL("steady", "cfl_start", "10", X, 0, 1e6, I, "", "LU-SGS: CFL number of the first iteration"),
    REAL("steady", "cfl_max", "1000", X, 0, 1e6, I, "", "LU-SGS: largest CFL number of the ramp (>= cfl_start)"),
    REAL("steady", "cfl_growth", "1.1", I, 1, 10, I, "", "LU-SGS: CFL factor per iteration"),
    REAL("steady", "omega", "1", I, 1, 4, I, "", "LU-SGS: relaxation factor of the implicit spectral radius"),
    INT("steady", "multigrid", "0", I, 0, 8, I, "", "LU-SGS: coarse levels of agglomeration multigrid (V cycles, docs/theory.md §7.2); 0 = single grid"),
    REAL("steady", "newton_after", "0", I, 0, 20, X, "", "LU-SGS: after this many orders of residual drop go on with Newton-Krylov, back to LU-SGS where it stalls (docs/theory.md §7.5); 0 = LU-SGS to the end"),
    REAL("steady", "irs_eps", "0", I, 0, 10, I, "", "RK5: implicit residual smoothing coefficient; 0 = off"),
    REAL("steady", "load_tol", "0", I, 0, 1, I, "", "also stop when Cl, Cd and Cm changed less than this over 200 iterations; 0 = off"),
    INT("steady", "progress_every", "50", I, 1, 1000000, I, "", "iterations between progress updates and rows of steady_history.csv"),

    SECTION("motion", "Prescribed motion of a forced run: pitch about the pivot, plunge, flap rotation about the hinge."),
    REAL("motion", "pivot_x", "0.25", N, 0, 0, N, "c", "pitch axis x"),
    REAL("motion", "pivot_y", "0", N, 0, 0, N, "c", "pitch axis y"),
    REAL("motion", "k", "0.1", X, 0, 10, I, "", "reduced frequency omega b / U_inf with b = c/2, so omega = 2 k M in units of a_inf/c"),
    REAL("motion", "alpha0", "0", X, -90, 90, X, "deg", "mean pitch angle, nose up: alpha(t) = alpha0 + alpha1 sin(omega t)"),
    REAL("motion", "alpha1", "0", I, -90, 90, I, "deg", "pitch amplitude"),
    REAL("motion", "h1", "0", I, -10, 10, I, "b", "plunge amplitude h/b (positive down): h(t)/b = h1 sin(omega t + phase_h)"),
    REAL("motion", "phase_h", "0", I, -360, 360, I, "deg", "phase of the plunge"),
    REAL("motion", "beta0", "0", X, -90, 90, X, "deg", "mean flap angle, trailing edge down: beta(t) = beta0 + beta1 sin(omega t + phase_beta)"),
    REAL("motion", "beta1", "0", I, -90, 90, I, "deg", "flap amplitude"),
    REAL("motion", "phase_beta", "0", I, -360, 360, I, "deg", "phase of the flap rotation"),
    INT("motion", "cycles", "3", I, 1, 1000, I, "", "periods of the motion to simulate"),
    CHOICE("motion", "scheme", "dual", "dual|explicit", "time scheme: dual time stepping (BDF2, implicit) or the paper's explicit five-stage Runge-Kutta"),
    INT("motion", "steps_per_cycle", "0", I, 0, 100000000, I, "", "time steps per period; 0 = 64 with scheme = dual, else from the CFL number of [flow], rounded to a whole number per period"),
    INT("motion", "dual_max_inner", AEROSERV__STR(AEROSERV__DUAL_MAX_INNER), I, 1, 100000, I, "", "dual time: pseudo-time iterations per step, at most"),
    REAL("motion", "dual_orders", AEROSERV__STR(AEROSERV__DUAL_ORDERS), X, 0, 16, I, "", "dual time: inner iterations stop when the unsteady residual fell this many orders"),
    CHOICE("motion", "dual_scheme", "newton", "lusgs|newton", "dual time: inner scheme, LU-SGS sweeps or Newton-Krylov (GMRES with a block ILU(0) of the first-order Jacobian)"),
    REAL("motion", "dual_cfl", "1000", X, 0, 1e12, I, "", "dual time: pseudo-time CFL number of the inner iterations"),
    CHOICE("motion", "dual_start", "extrapolated", "extrapolated|previous", "dual time: the inner iterations start from w^n extrapolated to the new time level (quadratic), or from w^n"),
    INT("motion", "dual_halvings", AEROSERV__STR(AEROSERV__DUAL_HALVINGS), I, 0, AEROSERV__MAX_HALVINGS, I, "", "dual time: a step whose inner iterations stop at dual_max_inner short of dual_orders is redone as two half steps, this deep at most (0: kept unconverged)"),
    CHOICE("motion", "start", "steady", "steady|freestream", "initial flow: the steady flow converged at the starting position, or the uniform freestream"),
    STRING("motion", "snapshots", "0,90,180,270", "phases of the last cycle, degrees in [0, 360], at which VTU files and wall Cp are written; empty = none"),

    SECTION("deform", "Mesh deformation of a forced run (the paper's two-step scheme, docs/deformer.md)."),
    REAL("deform", "submesh_radius", "0.5", X, 0, 0, N, "c", "spring sub-mesh: nodes closer than this to the trailing edge"),
    INT("deform", "sor_sweeps", "1", I, 0, 1000, I, "", "SOR sweeps of the spring sub-mesh per deformer call (the paper: 1)"),
    REAL("deform", "sor_omega", "1.5", X, 0, 2, X, "", "SOR relaxation factor"),

    SECTION("structure", "The typical section of aeroelastic runs (openloop, flutter, linflutter; docs/theory.md section 8): elastic axis at x = (1 + a)/2 c, hinge at (1 + c_beta)/2 c."),
    INT("structure", "n_dof", "3", I, 2, 3, I, "", "degrees of freedom: 3 = plunge, pitch and elastic flap; 2 = flap locked"),
    REAL("structure", "a", "-0.2", X, -10, 10, X, "b", "elastic axis aft of midchord (pitch axis, moment point of C_m)"),
    REAL("structure", "x_alpha", "0.2", X, -10, 10, X, "b", "static unbalance: centre of mass aft of the elastic axis"),
    REAL("structure", "r_alpha2", "0.29", X, 0, 0, N, "", "squared radius of gyration about the elastic axis, r_alpha^2 in semichords^2 (> x_alpha^2)"),
    REAL("structure", "omega_h_ratio", "0.3434", X, 0, 0, N, "", "uncoupled plunge to pitch frequency ratio omega_h/omega_alpha"),
    REAL("structure", "mu", "100", X, 0, 0, N, "", "mass ratio m/(pi rho_inf b^2)"),
    REAL("structure", "c_beta", "0.5", X, -1, 1, X, "b", "flap hinge aft of midchord (0.5 = hinge at 75 % chord)"),
    REAL("structure", "x_beta", "0.008", X, -10, 10, X, "b", "flap static unbalance: flap centre of mass aft of the hinge"),
    REAL("structure", "r_beta2", "0.0036", X, 0, 0, N, "", "squared flap radius of gyration about the hinge, semichords^2"),
    REAL("structure", "omega_beta_ratio", "1.5", X, 0, 0, N, "", "uncoupled flap to pitch frequency ratio omega_beta/omega_alpha"),
    REAL("structure", "eta", "1", I, 0, 1, I, "", "hinge-moment correction factor (flap effectiveness)"),
    REAL("structure", "zeta_h", "0", I, 0, 1, I, "", "structural damping ratio of the plunge spring"),
    REAL("structure", "zeta_alpha", "0", I, 0, 1, I, "", "structural damping ratio of the pitch spring"),
    REAL("structure", "zeta_beta", "0", I, 0, 1, I, "", "structural damping ratio of the flap spring"),
    REAL("structure", "u_reduced", "2", X, 0, 1000, I, "", "reduced velocity U = U_inf/(b omega_alpha), so omega_alpha = 2 M/U in units of a_inf/c ([flow] mach = M)"),

    SECTION("openloop", "Open-loop aeroelastic response (aeroserv openloop; each run of aeroserv flutter): initial conditions and time stepping."),
    CHOICE("openloop", "scheme", "dual", "dual|explicit", "time scheme: dual time stepping (BDF2 flow, staggered BDF2 structure) or the paper's monolithic explicit five-stage Runge-Kutta"),
    INT("openloop", "steps_per_period", "0", I, 0, 100000000, I, "", "time steps per pitch period 2 pi/omega_alpha; 0 = 64 with scheme = dual, else from the CFL number of [flow]"),
    REAL("openloop", "periods", "15", X, 0, 100000, I, "", "length of the run in pitch periods (omega_alpha t / 2 pi)"),
    INT("openloop", "dual_max_inner", AEROSERV__STR(AEROSERV__DUAL_MAX_INNER), I, 1, 100000, I, "", "dual time: pseudo-time iterations per step, at most"),
    REAL("openloop", "dual_orders", AEROSERV__STR(AEROSERV__DUAL_ORDERS), X, 0, 16, I, "", "dual time: inner iterations stop when the unsteady residual fell this many orders"),
    CHOICE("openloop", "dual_scheme", "newton", "lusgs|newton", "dual time: inner scheme, LU-SGS sweeps or Newton-Krylov (GMRES with a block ILU(0) of the first-order Jacobian)"),
    REAL("openloop", "dual_cfl", "1000", X, 0, 1e12, I, "", "dual time: pseudo-time CFL number of the inner iterations"),
    CHOICE("openloop", "dual_start", "extrapolated", "extrapolated|previous", "dual time: the inner iterations start from w^n extrapolated to the new time level (quadratic), or from w^n"),
    INT("openloop", "dual_halvings", AEROSERV__STR(AEROSERV__DUAL_HALVINGS), I, 0, AEROSERV__MAX_HALVINGS, I, "", "dual time: a step whose inner iterations stop at dual_max_inner short of dual_orders is redone as two half steps, this deep at most (0: kept unconverged)"),
    REAL("openloop", "h0", "0", I, -10, 10, I, "b", "initial plunge displacement h/b (positive down)"),
    REAL("openloop", "alpha0", "0", X, -90, 90, X, "deg", "initial pitch displacement (nose up)"),
    REAL("openloop", "beta0", "0", X, -90, 90, X, "deg", "initial flap displacement (trailing edge down; needs n_dof = 3)"),
    REAL("openloop", "hdot0", "-0.02", I, -10, 10, I, "c omega_alpha", "initial plunge velocity dh/dt as a fraction of c omega_alpha (the paper's -0.02 or -0.01)"),
    REAL("openloop", "alphadot0", "0", I, -1000, 1000, I, "deg", "initial pitch velocity, degrees per unit of omega_alpha t"),
    CHOICE("openloop", "start", "steady", "steady|freestream", "initial flow: the steady flow about the section at rest (undeformed), or the uniform freestream"),
    STRING("openloop", "snapshots", "", "comma-separated times in pitch periods (omega_alpha t/2 pi) at which VTU files are written; empty = none"),
    INT("openloop", "checkpoint_every", "0", I, 0, 1000000000, I, "", "write openloop.checkpoint (in the output directory) every this many steps and at the end; 0 = never"),
    STRING("openloop", "restart", "", "checkpoint file to continue a run from (same case); empty = start afresh"),

    SECTION("flutter", "Flutter boundary search in the time domain (aeroserv flutter): bracketing of the reduced velocity per Mach number, shrunk by false position or bisection."),
    STRING("flutter", "machs", "0.7,0.75,0.8,0.85,0.9", "comma-separated Mach numbers, each in (0, 5), at most 64 in one run (more: several runs into other directories)"),
    REAL("flutter", "u_low", "1", X, 0, 1000, I, "", "lower end of the reduced-velocity bracket U = U_inf/(b omega_alpha) (expected stable)"),
    REAL("flutter", "u_high", "6", X, 0, 1000, I, "", "upper end of the bracket (expected unstable; > u_low)"),
    REAL("flutter", "tolerance", "0.01", X, 0, 10, I, "", "stop when (U_unstable - U_stable)/U_stable is at most this (the paper's 1 %)"),
    REAL("flutter", "periods", "10", X, 0, 100000, I, "", "length of each run in pitch periods"),
    STRING("flutter", "results", "flutter_results.csv", "name of the results table in the output directory"),

    SECTION("control", "Adaptive flutter suppression (aeroserv closedloop, docs/closed-loop.md): the 2-DOF section of [structure], its flap driven by the actuator."),
    REAL("control", "t_e", "0.4", X, 0, 1000, I, "pi/omega_alpha", "sampling time T_e in units of pi/omega_alpha (the paper's 0.4 and 0.8)"),
    REAL("control", "beta_max", "4", X, 0, 90, X, "deg", "largest flap command and angle"),
    REAL("control", "rate_deg", "1", X, 0, 1e9, I, "", "flap rate limit in deg per c sqrt(gamma)/a_inf (the paper's 1 = 93 deg/s for c = 10 ft, a_inf = 1100 ft/s)"),
    REAL("control", "tau", "0", I, 0, 1e9, I, "c/a_inf", "first-order actuator lag time constant; 0 = none"),
    CHOICE("control", "actuator", "kinematic", "kinematic|servo", "flap drive: kinematic (the flap is the actuator's output, no inertia) or servo (the flap a DOF, docs/closed-loop.md 4.2)"),
    REAL("control", "servo_omega_ratio", "5", X, 0, 1e6, I, "omega_alpha", "servo bandwidth omega_s/omega_alpha: the flap's natural frequency on its servo, section held (actuator = servo)"),
    REAL("control", "servo_zeta", "0.7", I, 0, 100, I, "", "servo damping ratio zeta_s (actuator = servo)"),
    REAL("control", "r_u", "0.01", X, 0, 1e12, I, "rad^-2", "LQ weight of the flap command"),
    INT("control", "modes", "2", I, 1, 16, I, "", "structural modes M of the ARMA model (2M + 2M coefficients)"),
    REAL("control", "lambda", "1", X, 0, 1, I, "", "forgetting factor of the U-D estimator"),
    INT("control", "learning", "24", I, 1, 1000000, I, "", "samples of random flap excitation before the controller engages"),
    REAL("control", "learning_amplitude", "0.8", I, 0, 90, X, "deg", "largest random flap command of the learning period (<= beta_max)"),
    INT("control", "disturb_after", "48", I, 0, 1000000, I, "", "samples from the engagement to the disturbance"),
    CHOICE("control", "disturbance", "hdot", "hdot|alphadot|h|alpha|none", "disturbance: plunge-velocity or pitch-velocity impulse, plunge or pitch jump, or none"),
    REAL("control", "disturbance_size", "-0.02", I, -100, 100, I, "", "its size: hdot in c omega_alpha (positive down), alphadot in deg per unit omega_alpha t, h in b, alpha in deg"),
    REAL("control", "sensor_x", "1", I, -1, 2, I, "c", "chord station of the sensor (1 = trailing edge)"),
    CHOICE("control", "sensor", "acceleration", "acceleration|displacement", "what the sensor measures there: vertical acceleration (100 c/a_inf^2 acc) or displacement (100 z/c)"),
    INT("control", "filter_order", "10", I, 1, 20, I, "", "order of the Butterworth antialiasing filter"),
    CHOICE("control", "filter_model", "analog", "analog|digital", "antialiasing filter: the continuous-time Butterworth, or the sine-Butterworth, digital at filter_rate samples per T_e"),
    INT("control", "filter_rate", "8", I, 1, 4096, I, "", "digital filter: its samples per sampling time T_e, a rate of its own (the flow step need not divide it)"),
    REAL("control", "cutoff_fraction", "0.9", X, 0, 2, I, "", "filter cutoff as a fraction of the Nyquist frequency pi/T_e of the sampling (above 1: warned)"),
    INT("control", "seed", "1", I, 0, 2147483647, I, "", "seed of the random learning excitation (same seed, same run)"),
    INT("control", "samples", "400", I, 1, 10000000, I, "", "samples to run (the run lasts samples T_e)"),
    CHOICE("control", "scheme", "dual", "dual|explicit", "time scheme: dual time stepping or the paper's explicit five-stage Runge-Kutta"),
    INT("control", "steps_per_sample", "0", I, 0, 100000000, I, "", "flow steps per sampling time; 0 = 8 with scheme = dual, else from the CFL number of [flow]"),
    INT("control", "dual_max_inner", AEROSERV__STR(AEROSERV__DUAL_MAX_INNER), I, 1, 100000, I, "", "dual time: pseudo-time iterations per step, at most"),
    REAL("control", "dual_orders", AEROSERV__STR(AEROSERV__DUAL_ORDERS), X, 0, 16, I, "", "dual time: inner iterations stop when the unsteady residual fell this many orders"),
    CHOICE("control", "dual_scheme", "newton", "lusgs|newton", "dual time: inner scheme, LU-SGS sweeps or Newton-Krylov (GMRES with a block ILU(0) of the first-order Jacobian)"),
    REAL("control", "dual_cfl", "1000", X, 0, 1e12, I, "", "dual time: pseudo-time CFL number of the inner iterations"),
    CHOICE("control", "dual_start", "extrapolated", "extrapolated|previous", "dual time: the inner iterations start from w^n extrapolated to the new time level (quadratic), or from w^n"),
    INT("control", "dual_halvings", AEROSERV__STR(AEROSERV__DUAL_HALVINGS), I, 0, AEROSERV__MAX_HALVINGS, I, "", "dual time: a step whose inner iterations stop at dual_max_inner short of dual_orders is redone as two half steps, this deep at most (0: kept unconverged)"),
    INT("control", "dual_passes", "1", I, 1, 8, I, "", "dual time: coupling passes per step: 1 staggered (structure predicted, then corrected), 2 or more strong coupling"),
    BOOL("control", "compare_open_loop", "true", "also run the open loop (flap held at 0) with the same disturbance"),
    INT("control", "checkpoint_every", "0", I, 0, 1000000000, I, "", "write closedloop.checkpoint (and closedloop_open.checkpoint) in the output directory every this many flow steps and at the end; 0 = never"),
    STRING("control", "restart", "", "closedloop.checkpoint to continue a run from (same case; the open loop from closedloop_open.checkpoint beside it); empty = start afresh"),
    REAL("control", "chord_ft", "10", X, 0, 1e6, I, "ft", "chord for the actuator loads in physical units (the paper's 10 ft)"),
    REAL("control", "a_inf_ft_s", "1100", X, 0, 1e6, I, "ft/s", "freestream speed of sound for the physical units (the paper's 1100 ft/s)"),
    REAL("control", "rho_slug_ft3", "0.0020947", X, 0, 1, I, "slug/ft^3", "freestream density for the physical units; default: ISA at the altitude where a_inf = 1100 ft/s (1297 m; the paper states none)"),
};

const size_t aeroserv__case_schema_count = sizeof aeroserv__case_schema / sizeof aeroserv__case_schema[0];
