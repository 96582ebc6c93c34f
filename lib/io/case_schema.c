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
};

const size_t aeroserv__case_schema_count = sizeof aeroserv__case_schema / sizeof aeroserv__case_schema[0];
