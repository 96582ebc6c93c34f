/* bench/petsc_compare/petsc_solve: a block system written by dump_system solved by PETSc:
 * KSPGMRES (restart 30, at most 30 iterations: one cycle, as ours), right preconditioned,
 * relative tolerance 0.05 on the unpreconditioned residual from x = 0 (PETSc's default test
 * |r_k| <= max(rtol |b|, abstol), abstol 1e-50), PCILU levels 0 on a MATSEQBAIJ matrix of
 * block size 4; in the given (RCM) ordering and in PETSc's RCM and nested-dissection
 * orderings, with PETSc's default classical Gram-Schmidt and with modified Gram-Schmidt
 * (ours). Times, each a mean over REPS: the ILU numeric factorisation (MatLUFactorNumeric,
 * what PCSetUp redoes for a matrix of the same pattern; the symbolic factorisation once,
 * apart), KSPSolve with the factor in place, and one PCApply and one MatMult alone.
 *   petsc_solve FILE.sys CASE [REPS]
 * One line per variant:
 *   petsc <case> <ordering>/<cgs|mgs> nodes <n> blocks <nnz> symbolic_ms <> factor_ms <> solve_ms <>
 *   pcapply_ms <> matmult_ms <> iters <> drop <> relres <>   (drop: KSP's residual norm / |b|; relres: |b - A x| / |b|) */
#include <petscksp.h>

#include "sysfile.h"

#define CHK(call)                                                         \
    do {                                                                  \
        PetscErrorCode ierr_ = (call);                                    \
        if (ierr_) {                                                      \
            fprintf(stderr, "petsc_solve: %s failed (%d)\n", #call, (int)ierr_); \
            exit(1);                                                      \
        }                                                                 \
    } while (0)

static void run(Mat A, const sysfile *s, const char *name, MatOrderingType ord, int mgs, int reps)
{
    const PetscInt n4 = (PetscInt)(4 * s->n);
    /* the factorisation alone */
    Mat F;
    IS rp, cp;
    MatFactorInfo info;
    CHK(MatFactorInfoInitialize(&info));
    info.levels = 0;
    info.fill = 1.0;
    info.diagonal_fill = 0;
    CHK(MatGetFactor(A, MATSOLVERPETSC, MAT_FACTOR_ILU, &F));
    CHK(MatGetOrdering(A, ord, &rp, &cp));
    double t0 = sysfile_now();
    CHK(MatILUFactorSymbolic(F, A, rp, cp, &info));
    double t_sym = sysfile_now() - t0;
    CHK(MatLUFactorNumeric(F, A, &info)); /* warm-up */
    t0 = sysfile_now();
    for (int r = 0; r < reps; r++) CHK(MatLUFactorNumeric(F, A, &info));
    double t_fac = (sysfile_now() - t0) / reps;
    CHK(MatDestroy(&F));
    CHK(ISDestroy(&rp));
    CHK(ISDestroy(&cp));
    /* the solve */
    KSP ksp;
    PC pc;
    Vec b, x;
    CHK(VecCreateSeqWithArray(PETSC_COMM_SELF, 1, n4, s->b, &b));
    CHK(VecCreateSeq(PETSC_COMM_SELF, n4, &x));
    CHK(KSPCreate(PETSC_COMM_SELF, &ksp));
    CHK(KSPSetOperators(ksp, A, A));
    CHK(KSPSetType(ksp, KSPGMRES));
    CHK(KSPGMRESSetRestart(ksp, 30));
    if (mgs) CHK(KSPGMRESSetOrthogonalization(ksp, KSPGMRESModifiedGramSchmidtOrthogonalization));
    CHK(KSPSetPCSide(ksp, PC_RIGHT));
    CHK(KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED));
    CHK(KSPSetTolerances(ksp, 0.05, 1e-50, PETSC_DEFAULT, 30));
    CHK(KSPSetInitialGuessNonzero(ksp, PETSC_FALSE));
    CHK(KSPGetPC(ksp, &pc));
    CHK(PCSetType(pc, PCILU));
    CHK(PCFactorSetLevels(pc, 0));
    CHK(PCFactorSetMatOrderingType(pc, ord));
    CHK(KSPSetUp(ksp));
    CHK(KSPSolve(ksp, b, x)); /* warm-up: the Krylov vectors are allocated on first use */
    t0 = sysfile_now();
    for (int r = 0; r < reps; r++) CHK(KSPSolve(ksp, b, x));
    double t_sol = (sysfile_now() - t0) / reps;
    PetscInt its;
    PetscReal rn, bn;
    KSPConvergedReason why;
    /* the pieces of an iteration: one preconditioner application, one product */
    Vec y;
    CHK(VecDuplicate(x, &y));
    t0 = sysfile_now();
    for (int r = 0; r < reps; r++) CHK(PCApply(pc, b, y));
    double t_pc = (sysfile_now() - t0) / reps;
    t0 = sysfile_now();
    for (int r = 0; r < reps; r++) CHK(MatMult(A, b, y));
    double t_mv = (sysfile_now() - t0) / reps;
    CHK(VecDestroy(&y));
    CHK(KSPGetIterationNumber(ksp, &its));
    CHK(KSPGetResidualNorm(ksp, &rn));
    CHK(KSPGetConvergedReason(ksp, &why));
    CHK(VecNorm(b, NORM_2, &bn));
    const PetscScalar *xa;
    CHK(VecGetArrayRead(x, &xa));
    double relres = sysfile_relres(s, xa);
    CHK(VecRestoreArrayRead(x, &xa));
    printf("petsc %s %s/%s nodes %zu blocks %zu symbolic_ms %.4f factor_ms %.4f solve_ms %.4f pcapply_ms %.4f matmult_ms %.4f iters %d drop %.3e "
           "relres %.3e reason %d\n",
           name, ord, mgs ? "mgs" : "cgs", s->n, s->nnz, 1e3 * t_sym, 1e3 * t_fac, 1e3 * t_sol, 1e3 * t_pc, 1e3 * t_mv, (int)its,
           (double)(rn / bn), relres, (int)why);
    fflush(stdout);
    CHK(KSPDestroy(&ksp));
    CHK(VecDestroy(&b));
    CHK(VecDestroy(&x));
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: petsc_solve FILE.sys CASE [REPS]\n");
        return 2;
    }
    int reps = argc > 3 ? atoi(argv[3]) : 200;
    if (reps < 1) reps = 1;
    int pargc = 1;
    char **pargv = argv;
    CHK(PetscInitialize(&pargc, &pargv, NULL, NULL));
    sysfile s;
    if (sysfile_read(argv[1], &s)) {
        fprintf(stderr, "petsc_solve: cannot read %s\n", argv[1]);
        return 1;
    }
    Mat A;
    PetscInt *nzr = malloc(s.n * sizeof(PetscInt));
    for (size_t i = 0; i < s.n; i++) nzr[i] = s.rs[i + 1] - s.rs[i];
    CHK(MatCreateSeqBAIJ(PETSC_COMM_SELF, 4, (PetscInt)(4 * s.n), (PetscInt)(4 * s.n), 0, nzr, &A));
    CHK(MatSetOption(A, MAT_ROW_ORIENTED, PETSC_TRUE));
    for (size_t i = 0; i < s.n; i++) {
        PetscInt row = (PetscInt)i;
        for (int q = s.rs[i]; q < s.rs[i + 1]; q++) {
            PetscInt c = s.col[q];
            CHK(MatSetValuesBlocked(A, 1, &row, 1, &c, s.a + 16 * (size_t)q, INSERT_VALUES));
        }
    }
    CHK(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
    CHK(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
    const MatOrderingType ords[3] = {MATORDERINGNATURAL, MATORDERINGRCM, MATORDERINGND};
    for (int o = 0; o < 3; o++)
        for (int mgs = 0; mgs < 2; mgs++) run(A, &s, argv[2], ords[o], mgs, reps);
    CHK(MatDestroy(&A));
    free(nzr);
    sysfile_free(&s);
    CHK(PetscFinalize());
    return 0;
}
