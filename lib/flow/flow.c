/* Flow solver handle: creation, steady solve, time-accurate step, loads, fields. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "flow_internal.h"

#define PI 3.14159265358979323846

void aeroserv_flow_params_init(aeroserv_flow_params *p)
{
    if (!p) return;
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
    p->mach = 0.8;
    p->alpha_deg = 0.0;
    p->gamma = 1.4;
    p->k2 = 0.5;
    p->k4 = 1.0 / 64.0;
    p->cfl = 2.5;
    p->irs_eps = 0.0;
    p->irs_sweeps = 2;
    p->moment_x = 0.25;
    p->moment_y = 0.0;
    p->hinge_x = 0.75;
    p->hinge_y = 0.0;
    p->jst_switch = AEROSERV_JST_SWITCH_HELD; /* the default since 0.3 (docs/theory.md 7.3) */
}

/* The Newton-Krylov finish of a steady LU-SGS solve is given up where a window of this many
 * iterations lowered the least residual by less than this factor (docs/theory.md §7.5). */
#define AEROSERV__NK_FINISH_WINDOW 5
#define AEROSERV__NK_FINISH_GAIN 0.316227766016838 /* half an order */

/* The Newton-Krylov finish given up: back to its iterate of least residual, LU-SGS from
 * there at the CFL number it had. */
static void finish_to_lusgs(aeroserv_flow *f, int *newton, int *nk_done, double *cfl, double cfl_lusgs)
{
    aeroserv__flow_nk_restore(f);
    *newton = 0;
    *nk_done = 1;
    *cfl = cfl_lusgs;
}

void aeroserv_flow_steady_opts_init(aeroserv_flow_steady_opts *o)
{
    if (!o) return;
    memset(o, 0, sizeof *o);
    o->struct_size = sizeof *o;
    o->max_iter = 20000;
    o->orders = 10.0;
    o->load_tol = 0.0;
    o->load_window = 200;
    o->progress_every = 50;
    o->scheme = AEROSERV_STEADY_LUSGS;
    o->krylov_max = 30;
    o->krylov_tol = 0.05;
    o->newton_cfl_max = 1e6;
    o->cfl_start = 10.0;
    o->cfl_max = 1000.0;
    o->cfl_growth = 1.1;
    o->omega = 1.0;
    o->mg_levels = 0;
    o->mg_cycle = 1;
    o->newton_after = 0.0;
    o->newton_cfl_start = 100.0;
    o->newton_max_iter = 50;
    o->floor = 1.0;
}

void aeroserv_flow_destroy(aeroserv_flow *f)
{
    if (!f) return;
    for (int c = 0; c < AEROSERV__NV; c++) {
        free(f->w[c]);
        free(f->w0[c]);
        free(f->w_lost[c]);
        free(f->res[c]);
        free(f->dis[c]);
        free(f->lap[c]);
        free(f->tmp[c]);
    }
    free(f->u);
    free(f->v);
    free(f->p);
    free(f->a);
    free(f->snum);
    free(f->sden);
    free(f->lam);
    free(f->dtl);
    free(f->nu_held);
    free(f->nnb);
    free(f->bf_kind);
    free(f->bf_slot);
    free(f->xi);
    free(f->yi);
    free(f->x);
    free(f->y);
    free(f->x0);
    free(f->y0);
    free(f->xs);
    free(f->ys);
    free(f->enx);
    free(f->eny);
    free(f->se);
    free(f->vol);
    free(f->vol0);
    aeroserv__bnodes *b[2] = {&f->wall, &f->far};
    for (int s = 0; s < 2; s++) {
        free(b[s]->node);
        free(b[s]->nx);
        free(b[s]->ny);
        free(b[s]->sw);
    }
    free(f->flap_face);
    free(f->lame);
    for (int c = 0; c < AEROSERV__NV; c++) free(f->wm1[c]);
    for (int c = 0; c < AEROSERV__NV; c++) free(f->wm2[c]);
    free(f->volm1);
    free(f->se_prev);
    free(f->se_now);
    free(f->sw_prev_wall);
    free(f->sw_now_wall);
    free(f->sw_prev_far);
    free(f->sw_now_far);
    aeroserv__flow_lusgs_free(f);
    aeroserv__flow_nk_free(f);
    aeroserv__flow_mg_free(f);
    aeroserv__flow_partition_free(f);
    free(f);
}

const char *aeroserv_flow_last_error(const aeroserv_flow *f) { return f ? f->err.text : ""; }

static void set_freestream(aeroserv_flow *f)
{
    double M = f->mach, g = f->gamma;
    f->uinf = M * cos(f->alpha);
    f->vinf = M * sin(f->alpha);
    f->pinf = 1.0 / g;
    f->ainf = 1.0; /* a_inf is the velocity scale */
    f->winf[0] = 1.0;
    f->winf[1] = f->uinf;
    f->winf[2] = f->vinf;
    f->winf[3] = f->pinf / (g - 1.0) + 0.5 * (f->uinf * f->uinf + f->vinf * f->vinf);
    for (int c = 0; c < AEROSERV__NV; c++)
        for (size_t i = 0; i < f->nn; i++) f->w[c][i] = f->winf[c];
}

/* Static metrics of the current grid. */
static void static_metrics(aeroserv_flow *f)
{
    aeroserv__flow_metrics(f, NULL, NULL, f->x, f->y);
    f->moving = 0;
}

#define FAILP(st, ...)                                  \
    do {                                                \
        status = aeroserv__fail(&e, st, __VA_ARGS__);   \
        goto fail;                                      \
    } while (0)

/* A refusal of the parameter `fld`. */
#define FAILF(fld, st, ...)                                          \
    do {                                                             \
        status = aeroserv__fail_field(&e, st, fld, __VA_ARGS__);     \
        goto fail;                                                   \
    } while (0)

aeroserv_status aeroserv_flow_create(const aeroserv_flow_params *p, aeroserv_flow **out)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = NULL;
    if (!p || p->struct_size < offsetof(aeroserv_flow_params, error_text_size) + sizeof(size_t))
        return AEROSERV_ERR_INVALID_ARG;
    aeroserv__err_init(&e, p->log, p->log_user);
    aeroserv_status status = AEROSERV_OK;
    aeroserv_flow *f = NULL;
    if (!p->mesh) FAILP(AEROSERV_ERR_INVALID_ARG, "flow: no mesh given");
    aeroserv__mesh_view mview;
    aeroserv__mesh_get_view(p->mesh, &mview);
    const aeroserv__mesh_view *m = &mview;
    if (!(isfinite(p->mach) && p->mach > 0 && p->mach < 5))
        FAILF("mach", AEROSERV_ERR_OUT_OF_RANGE, "flow: mach = %g: out of range (0, 5)", p->mach);
    if (!(isfinite(p->alpha_deg) && fabs(p->alpha_deg) < 90))
        FAILF("alpha_deg", AEROSERV_ERR_OUT_OF_RANGE, "flow: alpha_deg = %g: out of range (-90, 90)", p->alpha_deg);
    if (!(isfinite(p->gamma) && p->gamma > 1 && p->gamma <= 3))
        FAILF("gamma", AEROSERV_ERR_OUT_OF_RANGE, "flow: gamma = %g: out of range (1, 3]", p->gamma);
    if (!(isfinite(p->cfl) && p->cfl > 0 && p->cfl <= 100))
        FAILF("cfl", AEROSERV_ERR_OUT_OF_RANGE, "flow: cfl = %g: out of range (0, 100]", p->cfl);
    if (!(isfinite(p->k2) && p->k2 >= 0 && p->k2 <= 10))
        FAILF("k2", AEROSERV_ERR_OUT_OF_RANGE, "flow: k2 = %g: out of range [0, 10]", p->k2);
    if (!(isfinite(p->k4) && p->k4 >= 0 && p->k4 <= 1))
        FAILF("k4", AEROSERV_ERR_OUT_OF_RANGE, "flow: k4 = %g: out of range [0, 1]", p->k4);
    if (!(isfinite(p->irs_eps) && p->irs_eps >= 0 && p->irs_eps <= 10))
        FAILF("irs_eps", AEROSERV_ERR_OUT_OF_RANGE, "flow: irs_eps = %g: out of range [0, 10]", p->irs_eps);
    if (p->irs_sweeps < 0 || p->irs_sweeps > 100)
        FAILF("irs_sweeps", AEROSERV_ERR_OUT_OF_RANGE, "flow: irs_sweeps = %d: out of range [0, 100]", p->irs_sweeps);
    if (!isfinite(p->moment_x) || !isfinite(p->moment_y) || !isfinite(p->hinge_x) || !isfinite(p->hinge_y))
        FAILF(!isfinite(p->moment_x)   ? "moment_x"
              : !isfinite(p->moment_y) ? "moment_y"
              : !isfinite(p->hinge_x)  ? "hinge_x"
                                       : "hinge_y",
              AEROSERV_ERR_OUT_OF_RANGE, "flow: moment or hinge point not finite");
    {
        size_t nwall = 0, nfar = 0;
        for (size_t k = 0; k < m->nmark; k++) {
            if (m->markers[k].bc == AEROSERV_BC_NONE)
                FAILP(AEROSERV_ERR_BAD_MESH,
                      "flow: marker '%s' is mapped to no boundary condition (map it with wall_markers or "
                      "farfield_markers)",
                      m->markers[k].name);
            if (m->markers[k].bc == AEROSERV_BC_WALL) nwall += m->markers[k].n_faces;
            if (m->markers[k].bc == AEROSERV_BC_FARFIELD) nfar += m->markers[k].n_faces;
        }
        if (nwall == 0) FAILP(AEROSERV_ERR_BAD_MESH, "flow: the mesh has no wall marker");
        if (nfar == 0) FAILP(AEROSERV_ERR_BAD_MESH, "flow: the mesh has no far-field marker");
    }
    f = calloc(1, sizeof *f);
    if (!f) FAILP(AEROSERV_ERR_NO_MEMORY, "flow: out of memory");
    f->err = e;
    f->mesh = p->mesh;
    f->mv = mview;
    f->nn = m->nn;
    f->ne = m->ne;
    f->nc = m->nc;
    f->nbf = m->nbf;
    f->mach = p->mach;
    f->alpha = p->alpha_deg * PI / 180.0;
    f->gamma = p->gamma;
    f->k2 = p->k2;
    f->k4 = p->k4;
    f->cfl = p->cfl;
    f->irs_eps = p->irs_eps;
    f->irs_sweeps = p->irs_sweeps;
    f->body_ref_x = p->moment_x;
    f->body_ref_y = p->moment_y;
    f->body_hinge_x = p->hinge_x;
    f->body_hinge_y = p->hinge_y;
    f->ref_x = p->moment_x;
    f->ref_y = p->moment_y;
    f->hinge_x = p->hinge_x;
    f->hinge_y = p->hinge_y;
    f->wall_as_farfield = p->wall_as_farfield;
    f->edge = m->edge;
    f->cell_nodes = m->cell_nodes;
    f->cell_type = m->cell_type;
    f->bf_nodes = m->bf_nodes;
    const size_t nn = f->nn, ne = f->ne;
    int ok = 1;
    for (int c = 0; c < AEROSERV__NV; c++) {
        ok &= (f->w[c] = aeroserv__malloc_array(nn, sizeof(double))) != NULL;
        ok &= (f->w0[c] = aeroserv__malloc_array(nn, sizeof(double))) != NULL;
        ok &= (f->w_lost[c] = aeroserv__malloc_array(nn, sizeof(double))) != NULL;
        ok &= (f->res[c] = aeroserv__malloc_array(nn, sizeof(double))) != NULL;
        ok &= (f->dis[c] = aeroserv__calloc_array(nn, sizeof(double))) != NULL;
        ok &= (f->lap[c] = aeroserv__malloc_array(nn, sizeof(double))) != NULL;
        ok &= (f->tmp[c] = aeroserv__calloc_array(nn, sizeof(double))) != NULL;
    }
    double **nodebufs[] = {&f->u, &f->v, &f->p, &f->a, &f->snum, &f->sden, &f->nu_held, &f->lam, &f->dtl, &f->xi, &f->yi,
                           &f->x, &f->y, &f->x0, &f->y0, &f->xs, &f->ys, &f->vol, &f->vol0};
    for (size_t k = 0; k < sizeof nodebufs / sizeof *nodebufs; k++)
        ok &= (*nodebufs[k] = aeroserv__calloc_array(nn, sizeof(double))) != NULL;
    ok &= (f->enx = aeroserv__calloc_array(ne, sizeof(double))) != NULL;
    ok &= (f->eny = aeroserv__calloc_array(ne, sizeof(double))) != NULL;
    ok &= (f->se = aeroserv__calloc_array(ne, sizeof(double))) != NULL;
    ok &= (f->lame = aeroserv__calloc_array(ne, sizeof(double))) != NULL;
    for (int c = 0; c < AEROSERV__NV; c++) ok &= (f->wm1[c] = aeroserv__calloc_array(nn, sizeof(double))) != NULL;
    for (int c = 0; c < AEROSERV__NV; c++) ok &= (f->wm2[c] = aeroserv__calloc_array(nn, sizeof(double))) != NULL;
    ok &= (f->volm1 = aeroserv__calloc_array(nn, sizeof(double))) != NULL;
    ok &= (f->se_prev = aeroserv__calloc_array(ne, sizeof(double))) != NULL;
    ok &= (f->se_now = aeroserv__calloc_array(ne, sizeof(double))) != NULL;
    ok &= (f->nnb = aeroserv__calloc_array(nn, sizeof(int))) != NULL;
    ok &= (f->bf_kind = aeroserv__malloc_array(f->nbf, sizeof(int))) != NULL;
    ok &= (f->bf_slot = aeroserv__malloc_array(2 * f->nbf, sizeof(int))) != NULL;
    ok &= (f->flap_face = aeroserv__calloc_array(f->nbf, 1)) != NULL;
    if (!ok) FAILP(AEROSERV_ERR_NO_MEMORY, "flow: out of memory");
    memcpy(f->xi, m->x, nn * sizeof(double));
    memcpy(f->yi, m->y, nn * sizeof(double));
    memcpy(f->x, m->x, nn * sizeof(double));
    memcpy(f->y, m->y, nn * sizeof(double));
    f->cell_edge = m->cell_edge;
    if (p->struct_size >= offsetof(aeroserv_flow_params, jst_smoothing) + sizeof(double)) {
        if (!(isfinite(p->jst_smoothing) && p->jst_smoothing >= 0 && p->jst_smoothing <= 1))
            FAILF("jst_smoothing", AEROSERV_ERR_OUT_OF_RANGE, "flow: jst_smoothing = %g: out of range [0, 1]", p->jst_smoothing);
        f->jst_smooth = p->jst_smoothing;
    }
    if (p->struct_size >= offsetof(aeroserv_flow_params, jst_switch) + sizeof(int)) {
        if (p->jst_switch < AEROSERV_JST_SWITCH_CURRENT || p->jst_switch > AEROSERV_JST_SWITCH_EXTRAPOLATED)
            FAILF("jst_switch", AEROSERV_ERR_OUT_OF_RANGE, "flow: jst_switch = %d: 0 (current), 1 (held) or 2 (extrapolated)", p->jst_switch);
        f->jst_switch = p->jst_switch;
    }
    if (p->struct_size >= offsetof(aeroserv_flow_params, threads) + sizeof(int)) {
        if (p->threads < 0) FAILF("threads", AEROSERV_ERR_OUT_OF_RANGE, "flow: threads = %d: out of range (>= 0)", p->threads);
        f->threads = p->threads;
    }
    /* edge and cell_edge now in the schedule's order */
    if (aeroserv__flow_partition(f, m) != AEROSERV_OK) FAILP(AEROSERV_ERR_NO_MEMORY, "flow: out of memory (thread partition)");
    for (size_t k = 0; k < ne; k++) {
        f->nnb[f->edge[2 * k]]++;
        f->nnb[f->edge[2 * k + 1]]++;
    }
    /* boundary node lists per kind */
    {
        int *slot_w = aeroserv__malloc_array(nn, sizeof(int)), *slot_f = aeroserv__malloc_array(nn, sizeof(int));
        if (!slot_w || !slot_f) {
            free(slot_w);
            free(slot_f);
            FAILP(AEROSERV_ERR_NO_MEMORY, "flow: out of memory");
        }
        for (size_t i = 0; i < nn; i++) slot_w[i] = slot_f[i] = -1;
        size_t nw = 0, nf = 0;
        for (size_t b = 0; b < f->nbf; b++) {
            int kind = (int)m->markers[m->bf_marker[b]].bc;
            if (kind == AEROSERV_BC_WALL && f->wall_as_farfield) kind = AEROSERV_BC_FARFIELD;
            f->bf_kind[b] = kind;
            int *slot = kind == AEROSERV_BC_WALL ? slot_w : slot_f;
            size_t *cnt = kind == AEROSERV_BC_WALL ? &nw : &nf;
            for (int s = 0; s < 2; s++) {
                int i = f->bf_nodes[2 * b + (size_t)s];
                if (slot[i] < 0) slot[i] = (int)(*cnt)++;
                f->bf_slot[2 * b + (size_t)s] = slot[i];
            }
            if (m->markers[m->bf_marker[b]].bc == AEROSERV_BC_WALL) {
                int a = f->bf_nodes[2 * b], c = f->bf_nodes[2 * b + 1];
                f->flap_face[b] = 0.5 * (m->x[a] + m->x[c]) > f->hinge_x ? 2 : 1; /* 1 wall, 2 flap */
            }
        }
        aeroserv__bnodes *bl[2] = {&f->wall, &f->far};
        size_t cnts[2] = {nw, nf};
        int *slots[2] = {slot_w, slot_f};
        for (int s = 0; s < 2; s++) {
            aeroserv__bnodes *b = bl[s];
            b->n = cnts[s];
            b->node = aeroserv__malloc_array(b->n, sizeof(int));
            b->nx = aeroserv__calloc_array(b->n, sizeof(double));
            b->ny = aeroserv__calloc_array(b->n, sizeof(double));
            b->sw = aeroserv__calloc_array(b->n, sizeof(double));
            if (!b->node || !b->nx || !b->ny || !b->sw) ok = 0;
            else
                for (size_t i = 0; i < nn; i++)
                    if (slots[s][i] >= 0) b->node[slots[s][i]] = (int)i;
        }
        free(slot_w);
        free(slot_f);
        f->sw_prev_wall = aeroserv__calloc_array(f->wall.n, sizeof(double));
        f->sw_now_wall = aeroserv__calloc_array(f->wall.n, sizeof(double));
        f->sw_prev_far = aeroserv__calloc_array(f->far.n, sizeof(double));
        f->sw_now_far = aeroserv__calloc_array(f->far.n, sizeof(double));
        if (!f->sw_prev_wall || !f->sw_now_wall || !f->sw_prev_far || !f->sw_now_far) ok = 0;
        if (!ok) FAILP(AEROSERV_ERR_NO_MEMORY, "flow: out of memory");
        if (aeroserv__flow_lusgs_alloc(f) != AEROSERV_OK) FAILP(AEROSERV_ERR_NO_MEMORY, "flow: out of memory");
    }
    static_metrics(f);
    set_freestream(f);
    *out = f;
    return AEROSERV_OK;
fail:
    aeroserv_flow_destroy(f);
    aeroserv__export_error(&e, p ? p->error_text : NULL, p ? p->error_text_size : 0);
    if (p && AEROSERV__PARAMS_HAVE(p, aeroserv_flow_params, error_field)) aeroserv__export_field(&e, p->error_field);
    return status;
}

aeroserv_status aeroserv_flow_reset(aeroserv_flow *f)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    memcpy(f->x, f->xi, f->nn * sizeof(double));
    memcpy(f->y, f->yi, f->nn * sizeof(double));
    static_metrics(f);
    set_freestream(f);
    f->time = 0;
    f->dt_prev = f->dt_prev2 = 0;
    aeroserv__err_clear(&f->err);
    return AEROSERV_OK;
}

/* Implicit residual smoothing: Jacobi sweeps of (1 + eps n_i) R~_i - eps sum_j R~_j = R_i. */
static void smooth_residual(aeroserv_flow *f)
{
    if (f->irs_eps <= 0 || f->irs_sweeps <= 0) return;
    const double eps = f->irs_eps;
    const size_t nn = f->nn;
    const aeroserv__sched *es = &f->esched;
    const int nt = aeroserv__flow_threads(f);
    (void)nt;
    double *acc = f->lap[0]; /* scratch: the Laplacians are not needed any more */
    for (int c = 0; c < AEROSERV__NV; c++) {
        double *r = f->res[c], *r0 = f->tmp[c]; /* tmp: the unsmoothed residual */
        memcpy(r0, r, nn * sizeof(double));
        for (int s = 0; s < f->irs_sweeps; s++) {
            memset(acc, 0, nn * sizeof(double));
            AEROSERV__OMP(omp parallel num_threads(nt))
            {
                for (int ph = 0; ph < es->nphase; ph++) {
                    AEROSERV__PHASE_FOR(es, ph, q, k) {
                        int i = f->edge[2 * k], j = f->edge[2 * k + 1];
                        acc[i] += r[j];
                        acc[j] += r[i];
                    }
                }
                AEROSERV__OMP(omp for schedule(static))
                for (size_t i = 0; i < nn; i++) r[i] = (r0[i] + eps * acc[i]) / (1.0 + eps * f->nnb[i]);
            }
        }
    }
}

aeroserv_status aeroserv_flow_get_residual(aeroserv_flow *f, double *rms)
{
    if (!f || !rms) return AEROSERV_ERR_INVALID_ARG;
    if (f->moving) static_metrics(f);
    aeroserv__flow_primitives(f, f->w);
    aeroserv__flow_dissipation(f, f->w, 0.0);
    aeroserv__flow_residual(f, f->w, 0.0);
    *rms = aeroserv__flow_rms_density(f);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_flow_get_stable_dt(aeroserv_flow *f, double *dt)
{
    if (!f || !dt) return AEROSERV_ERR_INVALID_ARG;
    if (f->moving) static_metrics(f);
    aeroserv__flow_primitives(f, f->w);
    aeroserv__flow_dissipation(f, f->w, 0.0);
    double m = INFINITY;
    for (size_t i = 0; i < f->nn; i++) {
        double d = f->vol[i] / f->lam[i];
        if (d < m) m = d;
    }
    *dt = f->cfl * m;
    return AEROSERV_OK;
}

long aeroserv_flow_get_krylov_total(const aeroserv_flow *f) { return f ? f->krylov_total : 0; }

long aeroserv_flow_get_fallback_total(const aeroserv_flow *f) { return f ? f->nk_fallbacks : 0; }
long aeroserv_flow_get_entropy_redo_total(const aeroserv_flow *f) { return f ? f->entropy_redos : 0; }

aeroserv_status aeroserv_flow_solve_steady(aeroserv_flow *f, const aeroserv_flow_steady_opts *opts,
                                           aeroserv_flow_steady_report *rep)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    aeroserv_flow_steady_opts o;
    aeroserv_flow_steady_opts_init(&o);
    if (opts) {
        size_t n = opts->struct_size < sizeof o ? opts->struct_size : sizeof o;
        memcpy(&o, opts, n);
        o.struct_size = sizeof o;
    }
    if (o.max_iter < 1) return aeroserv__fail_field(&f->err, AEROSERV_ERR_OUT_OF_RANGE, "max_iter", "steady: max_iter = %d < 1", o.max_iter);
    if (!(o.orders > 0 && o.orders < 20))
        return aeroserv__fail_field(&f->err, AEROSERV_ERR_OUT_OF_RANGE, "orders", "steady: orders = %g: out of range (0, 20)",
                                    o.orders);
    if (!(o.floor >= 0 && isfinite(o.floor)))
        return aeroserv__fail_field(&f->err, AEROSERV_ERR_OUT_OF_RANGE, "floor", "steady: floor = %g: must be >= 0",
                                    o.floor);
    if (o.progress_every < 1) o.progress_every = 50;
    if (o.load_window < 2) o.load_window = 2;
    if (f->moving) static_metrics(f);
    /* the round-off floor of the residual (docs/theory.md §7.6) */
    const double res_floor = aeroserv__flow_roundoff_floor(f, f->w, o.floor, 0.0);
    aeroserv_flow_steady_report r = {0, 0, 0, 0, 0};
    aeroserv_status st = AEROSERV_ERR_NOT_CONVERGED;
    aeroserv_flow_loads hist = {0, 0, 0, 0, 0, 0};
    int hist_iter = 0;
    int newton = o.scheme == AEROSERV_STEADY_NEWTON;
    const int implicit = o.scheme == AEROSERV_STEADY_LUSGS || newton;
    /* LU-SGS, then Newton-Krylov (docs/theory.md §7.5) */
    const int finish = o.scheme == AEROSERV_STEADY_LUSGS && o.newton_after > 0;
    if (!(isfinite(o.newton_after) && o.newton_after >= 0 && o.newton_after < 20))
        return aeroserv__fail_field(&f->err, AEROSERV_ERR_OUT_OF_RANGE, "newton_after",
                                    "steady: newton_after = %g: out of range [0, 20)", o.newton_after);
    if (finish && !(o.newton_cfl_start > 0 && o.newton_cfl_start <= o.newton_cfl_max && o.newton_max_iter >= 1))
        return aeroserv__fail_field(&f->err, AEROSERV_ERR_OUT_OF_RANGE,
                                    o.newton_max_iter < 1 ? "newton_max_iter" : "newton_cfl_start",
                                    "steady: LU-SGS then Newton-Krylov needs 0 < newton_cfl_start <= newton_cfl_max "
                                    "and newton_max_iter >= 1 (got %g, %g, %d)",
                                    o.newton_cfl_start, o.newton_cfl_max, o.newton_max_iter);
    if ((newton || finish) && !(o.krylov_max >= 1 && o.krylov_max <= 200 && o.krylov_tol > 0 && o.krylov_tol < 1 &&
                    o.newton_cfl_max >= o.cfl_start))
        return aeroserv__fail_field(&f->err, AEROSERV_ERR_OUT_OF_RANGE,
                              !(o.krylov_max >= 1 && o.krylov_max <= 200) ? "krylov_max"
                              : !(o.krylov_tol > 0 && o.krylov_tol < 1)   ? "krylov_tol"
                                                                          : "newton_cfl_max",
                              "steady: Newton-Krylov needs 1 <= krylov_max <= 200, 0 < krylov_tol < 1, newton_cfl_max >= "
                              "cfl_start (got %d, %g, %g)",
                              o.krylov_max, o.krylov_tol, o.newton_cfl_max);
    if (implicit) {
        if (!(o.cfl_start > 0 && o.cfl_max >= o.cfl_start && o.cfl_growth >= 1 && o.omega >= 1 && o.omega <= 4))
            return aeroserv__fail_field(&f->err, AEROSERV_ERR_OUT_OF_RANGE,
                                  !(o.cfl_start > 0)           ? "cfl_start"
                                  : !(o.cfl_max >= o.cfl_start) ? "cfl_max"
                                  : !(o.cfl_growth >= 1)        ? "cfl_growth"
                                                                : "omega",
                                  "steady: LU-SGS needs 0 < cfl_start <= cfl_max, cfl_growth >= 1, 1 <= omega <= 4 "
                                  "(got %g, %g, %g, %g)",
                                  o.cfl_start, o.cfl_max, o.cfl_growth, o.omega);
    } else if (o.scheme != AEROSERV_STEADY_RK5) {
        return aeroserv__fail_field(&f->err, AEROSERV_ERR_INVALID_ARG, "scheme", "steady: unknown scheme %d", o.scheme);
    }
    if (o.mg_levels < 0 || o.mg_levels > 8 || o.mg_cycle < 1 || o.mg_cycle > 2)
        return aeroserv__fail_field(&f->err, AEROSERV_ERR_OUT_OF_RANGE, o.mg_levels < 0 || o.mg_levels > 8 ? "mg_levels" : "mg_cycle",
                                    "steady: mg_levels = %d (0..8), mg_cycle = %d (1 V, 2 W)", o.mg_levels, o.mg_cycle);
    const int mg = o.scheme == AEROSERV_STEADY_LUSGS && o.mg_levels > 0;
    if (mg) {
        aeroserv_status ms = aeroserv__flow_mg_build(f, o.mg_levels);
        if (ms != AEROSERV_OK) return ms;
        aeroserv__flow_mg_geometry(f);
    }
    double cfl = o.cfl_start, nk_fac = 1.0;
    int retries = 0;
    /* the Newton-Krylov finish: its start (iteration, residual), its best residual, and
     * the LU-SGS CFL number to go on with if it is given up */
    int nk_from = 0, nk_done = 0, nk_mark = 0;
    double nk_res0 = 0, nk_best = 0, nk_mark_res = 0, cfl_lusgs = 0;
    const aeroserv__flow_sys steady_sys = {0, 0, 0, 0, 0, 0.0};
    for (int it = 1; it <= o.max_iter; it++) {
        aeroserv__flow_copy_state(f->w0, f->w, f->nn);
        if (implicit) {
            aeroserv__flow_eval(f, f->w, &steady_sys);
            double res = aeroserv__flow_rms_density(f);
            if (it == 1) r.residual0 = res > 0 ? res : 1e-300;
            double applied = 1.0;
            r.residual = res;
            if (finish && !newton && !nk_done && res > 0 && log10(r.residual0 / res) >= o.newton_after) {
                newton = 1; /* LU-SGS has done its share: Newton-Krylov from here */
                nk_from = nk_mark = it;
                nk_res0 = nk_best = nk_mark_res = res;
                cfl_lusgs = cfl;
                nk_fac = 1.0;
                aeroserv_status ks = aeroserv__flow_nk_keep(f, o.krylov_max);
                if (ks != AEROSERV_OK) return ks;
            } else if (finish && newton && res < nk_best) {
                nk_best = res;
                aeroserv__flow_nk_keep(f, o.krylov_max); /* allocated at the switch */
            }
            int stalled = 0;
            if (finish && newton && it - nk_mark >= AEROSERV__NK_FINISH_WINDOW) {
                /* a window of iterations that gained less than half an order (an iteration
                 * costs some 7 multigrid cycles, which gain about 0.2 orders) */
                stalled = !(nk_best < AEROSERV__NK_FINISH_GAIN * nk_mark_res);
                nk_mark = it;
                nk_mark_res = nk_best;
            }
            if (finish && newton && (stalled || it - nk_from >= o.newton_max_iter || !(res < 1e3 * nk_res0))) {
                /* not converging: LU-SGS goes on from the iterate of least residual */
                finish_to_lusgs(f, &newton, &nk_done, &cfl, cfl_lusgs);
                aeroserv__flow_eval(f, f->w, &steady_sys);
                res = r.residual = aeroserv__flow_rms_density(f);
                aeroserv__flow_copy_state(f->w0, f->w, f->nn);
            }
            if (newton) {
                /* switched evolution relaxation: the CFL number grows as the residual falls */
                const aeroserv__nk_opts nko = {o.krylov_max, o.krylov_tol};
                aeroserv__nk_stats ns;
                cfl = finish ? nk_fac * o.newton_cfl_start * nk_res0 / (res > 0 ? res : 1e-300)
                             : nk_fac * o.cfl_start * r.residual0 / (res > 0 ? res : 1e-300);
                if (cfl > o.newton_cfl_max) cfl = o.newton_cfl_max;
                aeroserv_status ks = aeroserv__flow_nk_iterate(f, &steady_sys, cfl, &nko, &ns);
                if (ks == AEROSERV_ERR_NOT_CONVERGED && finish) {
                    /* a singular ILU pivot: LU-SGS goes on from the iterate of least residual */
                    finish_to_lusgs(f, &newton, &nk_done, &cfl, cfl_lusgs);
                    it--;
                    continue;
                }
                if (ks != AEROSERV_OK) {
                    if (rep) *rep = r;
                    return ks;
                }
                f->krylov_total += ns.krylov;
                applied = ns.update_scale;
            } else {
                aeroserv__flow_lusgs_update(f, cfl, o.omega, 0.0);
                if (mg) aeroserv__flow_mg_correct(f, &steady_sys, cfl, o.omega, o.mg_cycle);
            }
            if ((aeroserv__flow_find_bad(f, f->w) >= 0 || applied < 0.1) && retries < 8) {
                /* back off: restore and retry with a smaller CFL number */
                aeroserv__flow_copy_state(f->w, f->w0, f->nn);
                cfl = cfl / 4 > 0.5 ? cfl / 4 : 0.5;
                nk_fac /= 4;
                retries++;
                it--;
                continue;
            }
            if (!newton) cfl = cfl * o.cfl_growth < o.cfl_max ? cfl * o.cfl_growth : o.cfl_max;
        }
        for (int k = 0; k < 5 && !implicit; k++) {
            aeroserv__flow_primitives(f, f->w);
            if (k < 2) aeroserv__flow_dissipation(f, f->w, 0.0);
            if (k == 0)
                for (size_t i = 0; i < f->nn; i++) f->dtl[i] = f->cfl * f->vol[i] / f->lam[i];
            aeroserv__flow_residual(f, f->w, 0.0);
            if (k == 0) {
                double res = aeroserv__flow_rms_density(f);
                if (it == 1) r.residual0 = res > 0 ? res : 1e-300;
                r.residual = res;
            }
            smooth_residual(f);
            const double ak = aeroserv__rk5_alpha[k];
            const int nt = aeroserv__flow_threads(f);
            (void)nt;
            for (int c = 0; c < AEROSERV__NV; c++) {
                double *w = f->w[c];
                const double *w0 = f->w0[c], *R = f->res[c];
                const size_t nn = f->nn;
                AEROSERV__OMP(omp parallel for num_threads(nt) schedule(static))
                for (size_t i = 0; i < nn; i++) w[i] = w0[i] - ak * f->dtl[i] / f->vol[i] * R[i];
            }
        }
        long bad = aeroserv__flow_find_bad(f, f->w);
        if (bad >= 0) {
            aeroserv_status bst = aeroserv__flow_breakdown(f, bad, f->w);
            aeroserv__flow_copy_state(f->w, f->w0, f->nn);
            r.iterations = it;
            if (rep) *rep = r;
            return bst;
        }
        r.iterations = it;
        r.orders = r.residual > 0 ? log10(r.residual0 / r.residual) : 20.0;
        int done = r.orders >= o.orders || r.residual <= res_floor;
        aeroserv_flow_loads L;
        int need_loads = o.load_tol > 0 || (o.progress && it % o.progress_every == 0);
        if (need_loads) aeroserv_flow_get_loads(f, &L);
        if (o.load_tol > 0 && it - hist_iter >= o.load_window) {
            if (hist_iter > 0 && fabs(L.cl - hist.cl) < o.load_tol && fabs(L.cd - hist.cd) < o.load_tol &&
                fabs(L.cm - hist.cm) < o.load_tol)
                done = 1;
            hist = L;
            hist_iter = it;
        }
        if (o.progress && it % o.progress_every == 0) {
            if (o.progress(o.progress_user, it, r.orders, &L)) {
                r.converged = 0;
                if (rep) *rep = r;
                return aeroserv__fail(&f->err, AEROSERV_ERR_STATE, "steady: stopped by the progress callback at %d", it);
            }
        }
        if (done) {
            st = AEROSERV_OK;
            r.converged = 1;
            break;
        }
        if (!isfinite(r.residual)) break;
    }
    if (rep) *rep = r;
    if (st != AEROSERV_OK)
        return aeroserv__fail(&f->err, st, "steady: %.2f orders of residual drop after %d iterations (%g asked)",
                              r.orders, r.iterations, o.orders);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_flow_step(aeroserv_flow *f, double dt, aeroserv_flow_motion_fn motion, void *user)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    if (!(isfinite(dt) && dt > 0)) return aeroserv__fail(&f->err, AEROSERV_ERR_INVALID_ARG, "step: dt = %g: must be > 0", dt);
    const size_t nn = f->nn;
    if (!motion && f->moving) static_metrics(f);
    aeroserv__flow_copy_state(f->w0, f->w, nn);
    memcpy(f->x0, f->x, nn * sizeof(double));
    memcpy(f->y0, f->y, nn * sizeof(double));
    memcpy(f->vol0, f->vol, nn * sizeof(double));
    aeroserv_status st = AEROSERV_OK;
    for (int k = 0; k < 5; k++) {
        const double ak = aeroserv__rk5_alpha[k], tau = ak * dt;
        double inv_tau = 0.0;
        if (motion) {
            memcpy(f->xs, f->x, nn * sizeof(double));
            memcpy(f->ys, f->y, nn * sizeof(double));
            st = motion(user, k + 1, f->time + tau, f, f->xs, f->ys);
            if (st != AEROSERV_OK) {
                if (f->err.text[0] == '\0' || f->err.status != st)
                    aeroserv__fail(&f->err, st, "step: the motion callback failed at stage %d: %s", k + 1,
                                   aeroserv_strerror(st));
                goto restore;
            }
            aeroserv__flow_metrics(f, f->x0, f->y0, f->xs, f->ys);
            memcpy(f->x, f->xs, nn * sizeof(double));
            memcpy(f->y, f->ys, nn * sizeof(double));
            f->moving = 1;
            inv_tau = 1.0 / tau;
            for (size_t i = 0; i < nn; i++) {
                if (!(f->vol[i] > 0)) {
                    st = aeroserv__fail(&f->err, AEROSERV_ERR_BAD_MESH,
                                        "step: moved grid folds at node %zu (%.6g, %.6g) at stage %d: dual area %.3g",
                                        i, f->x[i], f->y[i], k + 1, f->vol[i]);
                    goto restore;
                }
            }
        }
        aeroserv__flow_primitives(f, f->w);
        if (k < 2) aeroserv__flow_dissipation(f, f->w, inv_tau);
        aeroserv__flow_residual(f, f->w, inv_tau);
        const int nt = aeroserv__flow_threads(f);
        (void)nt;
        const int moved = motion != NULL;
        AEROSERV__OMP(omp parallel for num_threads(nt) schedule(static))
        for (size_t i = 0; i < nn; i++) {
            for (int c = 0; c < AEROSERV__NV; c++) {
                double *w = f->w[c];
                const double *w0 = f->w0[c], *R = f->res[c], *G = f->tmp[c];
                if (moved)
                    w[i] = (f->vol0[i] * w0[i] - tau * R[i] + G[i]) / f->vol[i];
                else
                    w[i] = w0[i] - tau * R[i] / f->vol[i];
            }
        }
    }
    {
        long bad = aeroserv__flow_find_bad(f, f->w);
        if (bad >= 0) {
            st = aeroserv__flow_breakdown(f, bad, f->w);
            goto restore;
        }
    }
    f->time += dt;
    f->dt_prev = f->dt_prev2 = 0; /* an explicit step breaks the BDF2 history */
    return AEROSERV_OK;
restore:
    aeroserv__flow_copy_state(f->w, f->w0, nn);
    memcpy(f->x, f->x0, nn * sizeof(double));
    memcpy(f->y, f->y0, nn * sizeof(double));
    memcpy(f->vol, f->vol0, nn * sizeof(double));
    if (motion) f->moving = 1;
    return st;
}

double aeroserv_flow_get_time(const aeroserv_flow *f) { return f ? f->time : 0.0; }

const char *aeroserv_flow_last_error_field(const aeroserv_flow *f) { return f ? f->err.field : NULL; }

aeroserv_status aeroserv_flow_get_body_points(const aeroserv_flow *f, double *moment_x, double *moment_y,
                                              double *hinge_x, double *hinge_y)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    if (moment_x) *moment_x = f->body_ref_x;
    if (moment_y) *moment_y = f->body_ref_y;
    if (hinge_x) *hinge_x = f->body_hinge_x;
    if (hinge_y) *hinge_y = f->body_hinge_y;
    return AEROSERV_OK;
}

double aeroserv_flow_get_mach(const aeroserv_flow *f) { return f ? f->mach : 0.0; }

size_t aeroserv_flow_get_n_nodes(const aeroserv_flow *f) { return f ? f->nn : 0; }

aeroserv_status aeroserv_flow_set_reference_points(aeroserv_flow *f, double mx, double my, double hx, double hy)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    if (!isfinite(mx) || !isfinite(my) || !isfinite(hx) || !isfinite(hy))
        return aeroserv__fail(&f->err, AEROSERV_ERR_OUT_OF_RANGE, "flow: reference point not finite");
    f->ref_x = mx;
    f->ref_y = my;
    f->hinge_x = hx;
    f->hinge_y = hy;
    return AEROSERV_OK;
}

static double node_pressure(const aeroserv_flow *f, size_t i)
{
    double r = f->w[0][i], mx = f->w[1][i], my = f->w[2][i];
    return (f->gamma - 1.0) * (f->w[3][i] - 0.5 * (mx * mx + my * my) / r);
}

aeroserv_status aeroserv_flow_get_loads(const aeroserv_flow *f, aeroserv_flow_loads *L)
{
    if (!f || !L) return AEROSERV_ERR_INVALID_ARG;
    const aeroserv__mesh_view *m = &f->mv;
    double fx = 0, fy = 0, mz = 0, mh = 0;
    for (size_t b = 0; b < f->nbf; b++) {
        if (!f->flap_face[b]) continue;
        int na = m->bf_nodes[2 * b], nb = m->bf_nodes[2 * b + 1];
        double hx = 0.5 * (f->y[nb] - f->y[na]), hy = -0.5 * (f->x[nb] - f->x[na]);
        double pa = node_pressure(f, (size_t)na) - f->pinf, pb = node_pressure(f, (size_t)nb) - f->pinf;
        double fax = pa * hx, fay = pa * hy, fbx = pb * hx, fby = pb * hy;
        fx += fax + fbx;
        fy += fay + fby;
        double ma = (f->x[na] - f->ref_x) * fay - (f->y[na] - f->ref_y) * fax;
        double mb = (f->x[nb] - f->ref_x) * fby - (f->y[nb] - f->ref_y) * fbx;
        mz += ma + mb;
        if (f->flap_face[b] == 2) {
            mh += (f->x[na] - f->hinge_x) * fay - (f->y[na] - f->hinge_y) * fax;
            mh += (f->x[nb] - f->hinge_x) * fby - (f->y[nb] - f->hinge_y) * fbx;
        }
    }
    double q = 0.5 * f->mach * f->mach;
    double ca = cos(f->alpha), sa = sin(f->alpha);
    L->cx = fx / q;
    L->cy = fy / q;
    L->cl = (-fx * sa + fy * ca) / q;
    L->cd = (fx * ca + fy * sa) / q;
    L->cm = -mz / q;
    L->ch = -mh / q;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_flow_get_field(const aeroserv_flow *f, aeroserv_field field, double *out, size_t n)
{
    if (!f || !out) return AEROSERV_ERR_INVALID_ARG;
    if (n != f->nn)
        return AEROSERV_ERR_SIZE_MISMATCH; /* a const call records no message: const calls may run concurrently */
    const double g = f->gamma, q = 0.5 * f->mach * f->mach;
    for (size_t i = 0; i < n; i++) {
        double r = f->w[0][i], u = f->w[1][i] / r, v = f->w[2][i] / r;
        double p = node_pressure(f, i);
        double val;
        switch (field) {
        case AEROSERV_FIELD_DENSITY: val = r; break;
        case AEROSERV_FIELD_VELOCITY_X: val = u; break;
        case AEROSERV_FIELD_VELOCITY_Y: val = v; break;
        case AEROSERV_FIELD_PRESSURE: val = p; break;
        case AEROSERV_FIELD_MACH: val = sqrt(u * u + v * v) / sqrt(g * p / r); break;
        case AEROSERV_FIELD_CP: val = (p - f->pinf) / q; break;
        case AEROSERV_FIELD_ENTROPY: val = (p / f->pinf) / pow(r, g) - 1.0; break;
        case AEROSERV_FIELD_MOMENTUM_X: val = f->w[1][i]; break;
        case AEROSERV_FIELD_MOMENTUM_Y: val = f->w[2][i]; break;
        case AEROSERV_FIELD_ENERGY: val = f->w[3][i]; break;
        default:
            return AEROSERV_ERR_INVALID_ARG; /* a const call records no message: const calls may run concurrently */
        }
        out[i] = val;
    }
    return AEROSERV_OK;
}

aeroserv_status aeroserv_flow_get_grid(const aeroserv_flow *f, double *x, double *y, size_t n)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    if (n != f->nn)
        return AEROSERV_ERR_SIZE_MISMATCH; /* a const call records no message: const calls may run concurrently */
    if (x) memcpy(x, f->x, n * sizeof *x);
    if (y) memcpy(y, f->y, n * sizeof *y);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_flow_get_wall_cp(const aeroserv_flow *f, double *x, double *y, double *cp, size_t n)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    const aeroserv__mesh_view *m = &f->mv;
    if (!m->wall)
        return AEROSERV_ERR_BAD_MESH; /* a const call records no message: const calls may run concurrently */
    if (n != m->nwall)
        return AEROSERV_ERR_SIZE_MISMATCH; /* a const call records no message: const calls may run concurrently */
    const double q = 0.5 * f->mach * f->mach;
    for (size_t k = 0; k < n; k++) {
        size_t i = (size_t)m->wall[k];
        if (x) x[k] = f->x[i];
        if (y) y[k] = f->y[i];
        if (cp) cp[k] = (node_pressure(f, i) - f->pinf) / q;
    }
    return AEROSERV_OK;
}

aeroserv_status aeroserv_flow_set_state(aeroserv_flow *f, const double *rho, const double *mx, const double *my,
                                        const double *e, size_t n)
{
    if (!f || !rho || !mx || !my || !e) return AEROSERV_ERR_INVALID_ARG;
    if (n != f->nn)
        return aeroserv__fail(&f->err, AEROSERV_ERR_SIZE_MISMATCH, "flow: state arrays of %zu entries given, %zu needed",
                              n, f->nn);
    const double *src[AEROSERV__NV] = {rho, mx, my, e};
    double *const tmp[AEROSERV__NV] = {(double *)rho, (double *)mx, (double *)my, (double *)e};
    long bad = aeroserv__flow_find_bad(f, tmp);
    if (bad >= 0) {
        double r = rho[bad];
        return aeroserv__fail(&f->err, AEROSERV_ERR_NONPHYSICAL,
                              "flow: state refused: node %ld at (%.6g, %.6g) has rho = %.6g, p = %.6g", bad,
                              f->x[bad], f->y[bad], r,
                              (f->gamma - 1.0) * (e[bad] - 0.5 * (mx[bad] * mx[bad] + my[bad] * my[bad]) / r));
    }
    for (int c = 0; c < AEROSERV__NV; c++) memcpy(f->w[c], src[c], n * sizeof(double));
    f->dt_prev = f->dt_prev2 = 0; /* the next dual-time step starts again with BDF1 */
    return AEROSERV_OK;
}

aeroserv_status aeroserv_flow_get_state(const aeroserv_flow *f, double *rho, double *mx, double *my, double *e,
                                        size_t n)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    if (n != f->nn)
        return AEROSERV_ERR_SIZE_MISMATCH; /* a const call records no message: const calls may run concurrently */
    double *dst[AEROSERV__NV] = {rho, mx, my, e};
    for (int c = 0; c < AEROSERV__NV; c++)
        if (dst[c]) memcpy(dst[c], f->w[c], n * sizeof(double));
    return AEROSERV_OK;
}

aeroserv_status aeroserv_flow_get_views(const aeroserv_flow *f, const double **rho, const double **mx,
                                        const double **my, const double **e, const double **x, const double **y,
                                        size_t *n)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    const double **dst[AEROSERV__NV] = {rho, mx, my, e};
    for (int c = 0; c < AEROSERV__NV; c++)
        if (dst[c]) *dst[c] = f->w[c];
    if (x) *x = f->x;
    if (y) *y = f->y;
    if (n) *n = f->nn;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_flow_write_vtu(aeroserv_flow *f, const char *path)
{
    if (!f || !path) return AEROSERV_ERR_INVALID_ARG;
    static const struct {
        const char *name;
        aeroserv_field field;
    } list[] = {{"density", AEROSERV_FIELD_DENSITY},   {"pressure", AEROSERV_FIELD_PRESSURE},
                {"mach", AEROSERV_FIELD_MACH},         {"cp", AEROSERV_FIELD_CP},
                {"entropy_deviation", AEROSERV_FIELD_ENTROPY}};
    enum { NF = sizeof list / sizeof *list };
    double *buf = aeroserv__malloc_array((NF + 2) * f->nn, sizeof(double));
    if (!buf) return aeroserv__fail(&f->err, AEROSERV_ERR_NO_MEMORY, "flow: out of memory");
    aeroserv_mesh_field fields[NF + 1];
    for (size_t k = 0; k < NF; k++) {
        aeroserv_flow_get_field(f, list[k].field, buf + k * f->nn, f->nn);
        fields[k].name = list[k].name;
        fields[k].values = buf + k * f->nn;
        fields[k].n_components = 1;
    }
    double *vel = buf + NF * f->nn;
    for (size_t i = 0; i < f->nn; i++) {
        vel[2 * i] = f->w[1][i] / f->w[0][i];
        vel[2 * i + 1] = f->w[2][i] / f->w[0][i];
    }
    fields[NF].name = "velocity";
    fields[NF].values = vel;
    fields[NF].n_components = 2;
    aeroserv_status st = aeroserv__mesh_write_vtu_coords(f->mesh, &f->err, path, f->x, f->y, fields, NF + 1);
    free(buf);
    return st;
}

aeroserv_status aeroserv_flow_get_shocks(const aeroserv_flow *f, double *xu, double *xl, double *cps)
{
    if (!f || !xu || !xl) return AEROSERV_ERR_INVALID_ARG;
    const aeroserv__mesh_view *m = &f->mv;
    if (!m->wall || m->nwall < 4)
        return AEROSERV_ERR_BAD_MESH; /* a const call records no message: const calls may run concurrently */
    const double g = f->gamma, M2 = f->mach * f->mach, q = 0.5 * M2;
    const double cpstar = 2.0 / (g * M2) * (pow((2.0 + (g - 1.0) * M2) / (g + 1.0), g / (g - 1.0)) - 1.0);
    if (cps) *cps = cpstar;
    size_t n = m->nwall, le = 0;
    for (size_t k = 1; k < n; k++)
        if (f->x[m->wall[k]] < f->x[m->wall[le]]) le = k;
    /* upper: wall order le, le-1, ..., 0 (LE to TE); lower: le, le+1, ..., n (TE) */
    for (int s = 0; s < 2; s++) {
        double found = NAN;
        size_t len = s == 0 ? le + 1 : n - le + 1;
        for (size_t t = 0; t + 1 < len; t++) {
            size_t ka = s == 0 ? le - t : (le + t) % n, kb = s == 0 ? le - t - 1 : (le + t + 1) % n;
            size_t ia = (size_t)m->wall[ka], ib = (size_t)m->wall[kb];
            double ca = (node_pressure(f, ia) - f->pinf) / q, cb = (node_pressure(f, ib) - f->pinf) / q;
            if (ca < cpstar && cb >= cpstar) {
                double w = (cpstar - ca) / (cb - ca);
                found = f->x[ia] + w * (f->x[ib] - f->x[ia]);
            }
        }
        if (s == 0) *xu = found;
        else *xl = found;
    }
    return AEROSERV_OK;
}

aeroserv_status aeroserv_flow_set_grid(aeroserv_flow *f, const double *x, const double *y, size_t n)
{
    if (!f || !x || !y) return AEROSERV_ERR_INVALID_ARG;
    if (n != f->nn)
        return aeroserv__fail(&f->err, AEROSERV_ERR_SIZE_MISMATCH, "flow: grid arrays of %zu entries given, %zu needed", n,
                              f->nn);
    memcpy(f->x0, f->x, n * sizeof(double));
    memcpy(f->y0, f->y, n * sizeof(double));
    memcpy(f->x, x, n * sizeof(double));
    memcpy(f->y, y, n * sizeof(double));
    static_metrics(f);
    for (size_t i = 0; i < n; i++) {
        if (!(f->vol[i] > 0) || !isfinite(x[i]) || !isfinite(y[i])) {
            aeroserv_status st = aeroserv__fail(&f->err, AEROSERV_ERR_BAD_MESH,
                                                "flow: grid refused: node %zu at (%.6g, %.6g) has dual area %.3g", i,
                                                x[i], y[i], f->vol[i]);
            memcpy(f->x, f->x0, n * sizeof(double));
            memcpy(f->y, f->y0, n * sizeof(double));
            static_metrics(f);
            return st;
        }
    }
    f->dt_prev = f->dt_prev2 = 0;
    return AEROSERV_OK;
}
