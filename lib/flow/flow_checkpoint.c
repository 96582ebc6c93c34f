/* The flow solver's sections of a coupled checkpoint (docs/checkpoint.md). */
#include "flow_checkpoint.h"

#include <string.h>

#include "../common/bytes_internal.h"
#include "flow_internal.h"

static const char TAG[AEROSERV__FLOW_SECTIONS][5] = {"FLOS", "FLOW", "FLM1", "GRID", "EDGE", "WALL", "FARF", "FLM2"};

void aeroserv__flow_ckpt_sizes(const aeroserv_flow *f, aeroserv__flow_sizes *s)
{
    s->nn = f->nn;
    s->ne = f->ne;
    s->nwall = f->wall.n;
    s->nfar = f->far.n;
}

const char *aeroserv__flow_ckpt_tag(int k) { return TAG[k]; }

uint64_t aeroserv__flow_ckpt_len(int k, const aeroserv__flow_sizes *s)
{
    switch (k) {
    case 0: return 8 * 7;
    case 1: return 8 * (uint64_t)AEROSERV__NV * s->nn;
    case 2: return 8 * ((uint64_t)AEROSERV__NV + 1) * s->nn;
    case 3: return 8 * 3 * s->nn;
    case 4: return 8 * 5 * s->ne;
    case 5: return 8 * 5 * s->nwall;
    case 6: return 8 * 5 * s->nfar;
    default: return 8 * ((uint64_t)AEROSERV__NV * s->nn + 1);
    }
}

static void save_bnodes(aeroserv__wbuf *w, const aeroserv__bnodes *b, const double *prev, const double *now)
{
    aeroserv__w_arr(w, b->nx, b->n);
    aeroserv__w_arr(w, b->ny, b->n);
    aeroserv__w_arr(w, b->sw, b->n);
    aeroserv__w_arr(w, prev, b->n);
    aeroserv__w_arr(w, now, b->n);
}

void aeroserv__flow_ckpt_save(const aeroserv_flow *f, int k, unsigned char *p)
{
    aeroserv__wbuf w = {p};
    const size_t nn = f->nn, ne = f->ne;
    switch (k) {
    case 0:
        aeroserv__w_f64(&w, f->time);
        aeroserv__w_f64(&w, f->dt_prev);
        aeroserv__w_i64(&w, f->moving);
        aeroserv__w_f64(&w, f->ref_x);
        aeroserv__w_f64(&w, f->ref_y);
        aeroserv__w_f64(&w, f->hinge_x);
        aeroserv__w_f64(&w, f->hinge_y);
        break;
    case 1:
        for (int q = 0; q < AEROSERV__NV; q++) aeroserv__w_arr(&w, f->w[q], nn);
        break;
    case 2:
        for (int q = 0; q < AEROSERV__NV; q++) aeroserv__w_arr(&w, f->wm1[q], nn);
        aeroserv__w_arr(&w, f->volm1, nn);
        break;
    case 3:
        aeroserv__w_arr(&w, f->x, nn);
        aeroserv__w_arr(&w, f->y, nn);
        aeroserv__w_arr(&w, f->vol, nn);
        break;
    case 4:
        aeroserv__w_arr(&w, f->enx, ne);
        aeroserv__w_arr(&w, f->eny, ne);
        aeroserv__w_arr(&w, f->se, ne);
        aeroserv__w_arr(&w, f->se_prev, ne);
        aeroserv__w_arr(&w, f->se_now, ne);
        break;
    case 5: save_bnodes(&w, &f->wall, f->sw_prev_wall, f->sw_now_wall); break;
    case 6: save_bnodes(&w, &f->far, f->sw_prev_far, f->sw_now_far); break;
    default:
        for (int q = 0; q < AEROSERV__NV; q++) aeroserv__w_arr(&w, f->wm2[q], nn);
        aeroserv__w_f64(&w, f->dt_prev2);
        break;
    }
}

static void load_bnodes(aeroserv__rbuf *r, aeroserv__bnodes *b, double *prev, double *now)
{
    aeroserv__r_arr(r, b->nx, b->n);
    aeroserv__r_arr(r, b->ny, b->n);
    aeroserv__r_arr(r, b->sw, b->n);
    aeroserv__r_arr(r, prev, b->n);
    aeroserv__r_arr(r, now, b->n);
}

void aeroserv__flow_ckpt_load(aeroserv_flow *f, int k, const unsigned char *p)
{
    aeroserv__rbuf r = {p};
    const size_t nn = f->nn, ne = f->ne;
    switch (k) {
    case 0:
        f->time = aeroserv__r_f64(&r);
        f->dt_prev = aeroserv__r_f64(&r);
        f->moving = (int)aeroserv__r_i64(&r);
        f->ref_x = aeroserv__r_f64(&r);
        f->ref_y = aeroserv__r_f64(&r);
        f->hinge_x = aeroserv__r_f64(&r);
        f->hinge_y = aeroserv__r_f64(&r);
        break;
    case 1:
        for (int q = 0; q < AEROSERV__NV; q++) aeroserv__r_arr(&r, f->w[q], nn);
        break;
    case 2:
        for (int q = 0; q < AEROSERV__NV; q++) aeroserv__r_arr(&r, f->wm1[q], nn);
        aeroserv__r_arr(&r, f->volm1, nn);
        break;
    case 3:
        aeroserv__r_arr(&r, f->x, nn);
        aeroserv__r_arr(&r, f->y, nn);
        aeroserv__r_arr(&r, f->vol, nn);
        break;
    case 4:
        aeroserv__r_arr(&r, f->enx, ne);
        aeroserv__r_arr(&r, f->eny, ne);
        aeroserv__r_arr(&r, f->se, ne);
        aeroserv__r_arr(&r, f->se_prev, ne);
        aeroserv__r_arr(&r, f->se_now, ne);
        break;
    case 5: load_bnodes(&r, &f->wall, f->sw_prev_wall, f->sw_now_wall); break;
    case 6: load_bnodes(&r, &f->far, f->sw_prev_far, f->sw_now_far); break;
    default:
        if (!p) { /* a version-1 file */
            for (int q = 0; q < AEROSERV__NV; q++) memset(f->wm2[q], 0, nn * sizeof(double));
            f->dt_prev2 = 0;
            break;
        }
        for (int q = 0; q < AEROSERV__NV; q++) aeroserv__r_arr(&r, f->wm2[q], nn);
        f->dt_prev2 = aeroserv__r_f64(&r);
        break;
    }
}

uint64_t aeroserv__flow_ckpt_fingerprint(const aeroserv_flow *f)
{
    uint64_t h = AEROSERV__FNV_OFFSET;
    h = aeroserv__fnv1a_u64(h, (uint64_t)f->nn);
    h = aeroserv__fnv1a_u64(h, (uint64_t)f->ne);
    for (size_t i = 0; i < f->nn; i++) h = aeroserv__fnv1a_u64(h, bits_of(f->xi[i]));
    for (size_t i = 0; i < f->nn; i++) h = aeroserv__fnv1a_u64(h, bits_of(f->yi[i]));
    for (size_t k = 0; k < 2 * f->ne; k++) {
        unsigned char b[4];
        put_u32(b, (uint32_t)f->edge[k]);
        h = aeroserv__fnv1a(h, b, sizeof b);
    }
    return h;
}
