/* Internals of lib/flutter/. Never installed.
 * Each source file of the module keeps its declarations in its own marked section. */
#ifndef AEROSERV_FLUTTER_INTERNAL_H
#define AEROSERV_FLUTTER_INTERNAL_H

#include "aeroserv/common.h"
#include "aeroserv/linflutter.h"

/* ==== linflutter (theodorsen.c): Theodorsen's incompressible theory ================ */

/* Theodorsen's flap functions (NACA Report 496) for hinge c and elastic axis a
 * (semichords from midchord): T[1] .. T[14]; T[0] is unused (set to 0). |c| < 1. */
void aeroserv__theodorsen_tfuncs(double c, double a, double T[15]);

/* C(k) = F + iG, exact (Bessel) or Jones' two-lag approximation; k >= 0 (inf gives 1/2). */
void aeroserv__theodorsen_exact(double k, double *F, double *G);
void aeroserv__theodorsen_jones(double k, double *F, double *G);

/* Aerodynamic operator of the section, nondimensional (b = 1, omega_alpha = 1), without
 * the density factor rho = 1/(pi mu). For harmonic motion q = q0 exp(i omega tau) at speed
 * U and k = omega/U the generalised forces (P, M_alpha, M_beta) are
 *   Q = rho U^2 [k^2 Ma - i k Ba - Ka + 2 pi C(k) s (dk + i k dc)^T] q0,
 * i.e. in the time domain Q = -rho (Ma q'' + U Ba q' + U^2 Ka q) + 2 pi rho C s (U^2 dk.q + U dc.q').
 * Matrices are n x n row-major in arrays of 3 x 3 (leading dimension n). */
typedef struct aeroserv__linflutter_aero {
    int n;
    double Ma[9], Ba[9], Ka[9]; /* non-circulatory (apparent mass, damping, stiffness) */
    double s[3];                /* circulatory force distribution (-1, a + 1/2, -T12/(2 pi)) */
    double dk[3], dc[3];        /* 3/4-chord downwash: U dk.q + dc.q' */
} aeroserv__linflutter_aero;

void aeroserv__linflutter_aero_build(int n, double a, double c, aeroserv__linflutter_aero *A);

/* ==== end linflutter ================================================================ */

#endif
