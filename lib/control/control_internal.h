/* Internals of the estimator and LQ controller (lib/control/). Never installed. */
#ifndef AEROSERV_CONTROL_INTERNAL_H
#define AEROSERV_CONTROL_INTERNAL_H

#include <stddef.h>

/* Observable canonical realisation of the ARMA model theta = (a_1..a_na, b_1..b_nb) of order
 * n = max(na, nb): A (n x n, row-major) with first column a (zero-padded) and ones on the
 * superdiagonal, B = b (zero-padded). C = e_1 is implied. */
void aeroserv__arma_realise(int na, int nb, const double *theta, double *A, double *B);

/* One Riccati map Pout = Q + A^T P A - A^T P B (r + B^T P B)^{-1} B^T P A (symmetrised)
 * and the gain at P, K = (r + B^T P B)^{-1} B^T P A (K may be NULL). Row-major n x n.
 * work: n^2 + 2n doubles. Pout must not alias P. No allocation. */
void aeroserv__riccati_map(int n, const double *A, const double *B, const double *Q, double r,
                           const double *P, double *Pout, double *K, double *work);

/* The gain K = (r + B^T P B)^{-1} B^T P A alone. work: 2n doubles. */
void aeroserv__lq_gain(int n, const double *A, const double *B, double r, const double *P, double *K,
                       double *work);

#endif
