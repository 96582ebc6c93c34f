/* The case-file schema: every section and key, one line each.
 *
 * To add a key, append one line inside its section (keys are written and
 * documented in this order); to add a section, append a SECTION line followed by
 * its keys. Then regenerate docs/cases.md and cases/default.ini (test_io fails
 * until they match; see docs/cases.md). Units follow DESIGN.md §2: lengths in
 * chords ("c"), no unit for counts and ratios. */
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
    BOOL("output", "png", "true", "write PNG plots"),
    BOOL("output", "su2", "false", "write the mesh in SU2 format"),
    CHOICE("output", "progress", "auto", "auto|always|never", "progress display on standard error; auto = when it is a terminal"),

    SECTION("flow", "The flow solver: freestream, gas, dissipation, time step, reference points (steady and forced)."),
    REAL("flow", "mach", "0.8", X, 0, 5, X, "", "freestream Mach number M (the freestream speed is M in units of a_inf)"),
    REAL("flow", "alpha", "0", X, -90, 90, X, "deg", "freestream angle of attack (a forced run's body pitch is [motion] alpha0, alpha1)"),
    REAL("flow", "gamma", "1.4", X, 1, 3, I, "", "ratio of specific heats"),
    REAL("flow", "k2", "0.5", I, 0, 10, I, "", "JST second-difference (shock-capturing) dissipation coefficient"),
    REAL("flow", "k4", "0.015625", I, 0, 1, I, "", "JST fourth-difference (background) dissipation coefficient"),
    REAL("flow", "cfl", "2.5", X, 0, 100, I, "", "CFL number of explicit time steps and of the RK5 steady scheme"),
    REAL("flow", "moment_x", "0.25", N, 0, 0, N, "c", "moment reference point x (moves with the body in forced runs)"),
    REAL("flow", "moment_y", "0", N, 0, 0, N, "c", "moment reference point y"),
    REAL("flow", "hinge_x", "0.75", X, 0, 0, N, "c", "flap hinge x: the wall aft of it is the flap (C_h, [motion] beta); >= 1 = no flap"),
    REAL("flow", "hinge_y", "0", N, 0, 0, N, "c", "flap hinge y"),

    SECTION("steady", "Convergence of a steady flow (aeroserv steady, and the start of a forced run)."),
    CHOICE("steady", "scheme", "lusgs", "lusgs|rk5", "implicit LU-SGS with a CFL ramp, or the paper's explicit five-stage Runge-Kutta (CFL of [flow])"),
    INT("steady", "max_iter", "20000", I, 1, 100000000, I, "", "iteration limit"),
    REAL("steady", "orders", "10", X, 0, 20, X, "", "stop when the RMS density residual fell this many orders of magnitude"),
    REAL("steady", "cfl_start", "10", X, 0, 1e6, I, "", "LU-SGS: CFL number of the first iteration"),
    REAL("steady", "cfl_max", "1000", X, 0, 1e6, I, "", "LU-SGS: largest CFL number of the ramp (>= cfl_start)"),
    REAL("steady", "cfl_growth", "1.1", I, 1, 10, I, "", "LU-SGS: CFL factor per iteration"),
    REAL("steady", "omega", "1", I, 1, 4, I, "", "LU-SGS: relaxation factor of the implicit spectral radius"),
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
    INT("motion", "dual_max_inner", "100", I, 1, 100000, I, "", "dual time: pseudo-time iterations per step, at most"),
    REAL("motion", "dual_orders", "3", X, 0, 16, I, "", "dual time: inner iterations stop when the unsteady residual fell this many orders"),
    CHOICE("motion", "start", "steady", "steady|freestream", "initial flow: the steady flow converged at the starting position, or the uniform freestream"),
    STRING("motion", "snapshots", "0,90,180,270", "phases of the last cycle, degrees in [0, 360], at which VTU files and wall Cp are written; empty = none"),

    SECTION("deform", "Mesh deformation of a forced run (the paper's two-step scheme, docs/deformer.md)."),
    REAL("deform", "submesh_radius", "0.5", X, 0, 0, N, "c", "spring sub-mesh: nodes closer than this to the trailing edge"),
    INT("deform", "sor_sweeps", "1", I, 0, 1000, I, "", "SOR sweeps of the spring sub-mesh per deformer call (the paper: 1)"),
    REAL("deform", "sor_omega", "1.5", X, 0, 2, X, "", "SOR relaxation factor"),
};

const size_t aeroserv__case_schema_count = sizeof aeroserv__case_schema / sizeof aeroserv__case_schema[0];
