/* Unit tests of lib/coupling/checkpoint.c: a run restarted from a checkpoint continues bit for
 * bit (explicit and dual time, 2 and 3 degrees of freedom); damaged, truncated, foreign
 * and newer files are refused with their status and message and leave the state alone. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <unistd.h>

#include "aeroserv/aeroserv.h"
#include "aeroserv/checkpoint.h"

#define PI 3.14159265358979323846
#include "coupled_rig.h"
#define N_STEPS 12
#define CKP_STEP 6


/* What the application keeps in the user blob. */
typedef struct app_blob {
    long counter;
    double last_flap;
    unsigned char tag[8];
} app_blob;

/* A coarse NACA 0012 system at M 0.5. dt <= 0: explicit dt from the stable step of the
 * (steady) flow, dual dt from period / 40. steady = 0 leaves the flow at free stream (the
 * restart side: everything is overwritten by the checkpoint, which this checks too). */
static void rig_make_cap(rig *r, int scheme, int ndof, int n_surface, int steady, double dt, int dual_scheme,
                         double dual_orders, int max_inner)
{
    rig_spec p;
    rig_spec_init(&p);
    p.n_surface = n_surface;
    p.n_layers = 12;
    p.steady_orders = steady ? 5 : 0;
    p.steady_max_iter = 2000;
    p.sp.n_dof = ndof;
    p.scheme = scheme;
    p.dt = dt;
    p.steps_per_period = scheme == AEROSERV_COUPLED_DUAL ? 40 : 0;
    p.dual_max_inner = max_inner;
    if (max_inner < 20) p.dual_halvings = 1; /* the capped steps of the halving restart: one level */
    p.dual_scheme = dual_scheme;
    if (dual_orders > 0) p.dual_orders = dual_orders;
    rig_make_spec(r, &p);
}

/* At most 20 inner iterations per step. */
static void rig_make_orders(rig *r, int scheme, int ndof, int n_surface, int steady, double dt, int dual_scheme,
                            double dual_orders)
{
    rig_make_cap(r, scheme, ndof, n_surface, steady, dt, dual_scheme, dual_orders, 20);
}

/* The same at the default inner tolerance. */
static void rig_make_inner(rig *r, int scheme, int ndof, int n_surface, int steady, double dt, int dual_scheme)
{
    rig_make_orders(r, scheme, ndof, n_surface, steady, dt, dual_scheme, 0.0);
}

static void rig_make(rig *r, int scheme, int ndof, int n_surface, int steady, double dt)
{
    rig_make_inner(r, scheme, ndof, n_surface, steady, dt, 0);
}


/* Plunge-velocity impulse (and a flap-velocity one with 3 DOF). */
static void kick(rig *r)
{
    double dq[3] = {-0.02 * r->wa / 0.5, 0, r->ndof == 3 ? 0.05 * r->wa : 0};
    assert_int_equal(aeroserv_coupled_add_velocity(r->c, dq), AEROSERV_OK);
}

/* Step k (1-based) of the application: a 2-DOF run also commands the flap. */
static void app_step(rig *r, app_blob *b)
{
    b->counter++;
    if (r->ndof == 2) {
        b->last_flap = 0.01 * sin(0.7 * (double)b->counter);
        assert_int_equal(aeroserv_coupled_set_flap(r->c, b->last_flap), AEROSERV_OK);
    }
    aeroserv_status st = aeroserv_coupled_step(r->c);
    if (st != AEROSERV_OK) print_error("step %ld: %s\n", b->counter, aeroserv_coupled_last_error(r->c));
    assert_int_equal(st, AEROSERV_OK);
}

/* Everything observable at the end of a run. */
typedef struct snapshot {
    double *w; /* 4 nn */
    double *x; /* 2 nn */
    double q[3], qd[3], flap;
    aeroserv_coupled_report rep;
    aeroserv_flow_loads loads;
} snapshot;

static void snap_take(const rig *r, snapshot *s)
{
    memset(s, 0, sizeof *s);
    s->w = calloc(4 * r->nn, sizeof(double));
    s->x = calloc(2 * r->nn, sizeof(double));
    assert_non_null(s->w);
    assert_non_null(s->x);
    size_t n = r->nn;
    assert_int_equal(aeroserv_flow_get_state(r->f, s->w, s->w + n, s->w + 2 * n, s->w + 3 * n, n), AEROSERV_OK);
    assert_int_equal(aeroserv_flow_get_grid(r->f, s->x, s->x + n, n), AEROSERV_OK);
    assert_int_equal(aeroserv_coupled_get_state(r->c, s->q, s->qd), AEROSERV_OK);
    assert_int_equal(aeroserv_coupled_get_flap(r->c, &s->flap), AEROSERV_OK);
    assert_int_equal(aeroserv_coupled_get_report(r->c, &s->rep), AEROSERV_OK);
    assert_int_equal(aeroserv_coupled_get_loads(r->c, &s->loads), AEROSERV_OK);
}

static void snap_free(snapshot *s)
{
    free(s->w);
    free(s->x);
}

static int snap_same(const snapshot *a, const snapshot *b, size_t nn)
{
    return memcmp(a->w, b->w, 4 * nn * sizeof(double)) == 0 && memcmp(a->x, b->x, 2 * nn * sizeof(double)) == 0 &&
           memcmp(a->q, b->q, sizeof a->q) == 0 && memcmp(a->qd, b->qd, sizeof a->qd) == 0 &&
           memcmp(&a->flap, &b->flap, sizeof a->flap) == 0 && a->rep.step == b->rep.step &&
           memcmp(&a->rep.time, &b->rep.time, sizeof(double)) == 0 && a->rep.inner == b->rep.inner &&
           memcmp(&a->loads, &b->loads, sizeof a->loads) == 0;
}

/* ---- files ---------------------------------------------------------------- */

typedef struct tmpdir {
    char path[64];
} tmpdir;

static void dir_make(tmpdir *d)
{
    snprintf(d->path, sizeof d->path, "/tmp/test_checkpoint.XXXXXX");
    assert_non_null(mkdtemp(d->path));
}

static void dir_file(const tmpdir *d, const char *name, char *out, size_t n)
{
    snprintf(out, n, "%s/%s", d->path, name);
}

/* Remove the directory and its files; return how many files it held. */
static int dir_remove(tmpdir *d)
{
    DIR *dp = opendir(d->path);
    assert_non_null(dp);
    struct dirent *de;
    int n = 0;
    char p[512];
    while ((de = readdir(dp)) != NULL) {
        if (strcmp(de->d_name, ".") == 0 || strcmp(de->d_name, "..") == 0) continue;
        snprintf(p, sizeof p, "%s/%s", d->path, de->d_name);
        remove(p);
        n++;
    }
    closedir(dp);
    rmdir(d->path);
    return n;
}

static unsigned char *slurp(const char *path, size_t *n)
{
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    fseek(fp, 0, SEEK_END);
    long len = ftell(fp);
    assert_true(len > 0);
    fseek(fp, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)len);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)len, fp), (size_t)len);
    fclose(fp);
    *n = (size_t)len;
    return b;
}

static void spit(const char *path, const unsigned char *b, size_t n)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    assert_int_equal(fwrite(b, 1, n, fp), n);
    assert_int_equal(fclose(fp), 0);
}

static uint64_t fnv1a(const unsigned char *p, size_t n)
{
    uint64_t h = UINT64_C(0xcbf29ce484222325);
    for (size_t k = 0; k < n; k++) {
        h ^= p[k];
        h *= UINT64_C(0x100000001b3);
    }
    return h;
}

static uint64_t le64(const unsigned char *p)
{
    uint64_t v = 0;
    for (int k = 7; k >= 0; k--) v = (v << 8) | p[k];
    return v;
}

static void put_le(unsigned char *p, uint64_t v, int bytes)
{
    for (int k = 0; k < bytes; k++) p[k] = (unsigned char)(v >> (8 * k));
}

/* The image of a checkpoint without its section `tag`, stamped as format `version`, with
 * the header's file size, section count and the trailing checksum made consistent again. */
static unsigned char *strip_section(const unsigned char *img, size_t n, const char *tag, unsigned version, size_t *out_n)
{
    unsigned char *o = malloc(n);
    assert_non_null(o);
    memcpy(o, img, 128);
    size_t pos = 128, w = 128;
    unsigned nsec = 0, kept = 0;
    while (pos < n - 8) {
        size_t len = (size_t)le64(img + pos + 8);
        if (memcmp(img + pos, tag, 4) != 0) {
            memcpy(o + w, img + pos, 16 + len);
            w += 16 + len;
            kept++;
        }
        nsec++;
        pos += 16 + len;
    }
    assert_int_equal(pos, n - 8);
    assert_int_equal(kept + 1, nsec); /* the section was there once */
    put_le(o + 16, version, 4);
    put_le(o + 32, w + 8, 8);
    put_le(o + 120, kept, 4);
    put_le(o + w, fnv1a(o, w), 8);
    *out_n = w + 8;
    return o;
}

/* ---- bit-for-bit restart --------------------------------------------------- */

/* orders > 0: the inner tolerance; 12 with a cap of 2 inner iterations: every step stops at
 * its cap and is redone as two halves (docs/theory.md §7.7), the checkpoint then holds a
 * structural level half a step back */
static void restart_case_orders(int scheme, int ndof, int dual_scheme, double orders)
{
    tmpdir dir;
    dir_make(&dir);
    char path[128];
    dir_file(&dir, "checkpoint.bin", path, sizeof path);

    /* reference: 12 steps, checkpoint after step 6 */
    rig a;
    rig_make_cap(&a, scheme, ndof, 48, 1, 0, dual_scheme, orders, orders >= 12 ? 2 : 20);
    kick(&a);
    app_blob blob;
    memset(&blob, 0, sizeof blob);
    memcpy(blob.tag, "APPSTATE", 8);
    char err[AEROSERV_ERROR_TEXT_MAX];
    for (int k = 1; k <= N_STEPS; k++) {
        app_step(&a, &blob);
        if (k == CKP_STEP) {
            err[0] = '\0';
            aeroserv_status st = aeroserv_checkpoint_write(a.c, path, &blob, sizeof blob, err, sizeof err);
            if (st != AEROSERV_OK) print_error("%s\n", err);
            assert_int_equal(st, AEROSERV_OK);
        }
    }
    snapshot ref;
    snap_take(&a, &ref);

    aeroserv_checkpoint_info info;
    memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    assert_int_equal(aeroserv_checkpoint_get_info(path, &info, err, sizeof err), AEROSERV_OK);
    assert_int_equal(info.version, AEROSERV_CHECKPOINT_VERSION);
    assert_int_equal(info.step, CKP_STEP);
    assert_int_equal(info.scheme, scheme);
    assert_int_equal(info.n_dof, ndof);
    assert_int_equal(info.n_nodes, a.nn);
    assert_int_equal(info.user_size, sizeof blob);
    assert_true(info.dt == a.dt);
    assert_true(info.time > 0);
    rig_free(&a);

    /* restart: a fresh system (flow left at free stream) with the dt of the file */
    rig b;
    rig_make_cap(&b, scheme, ndof, 48, 0, info.dt, dual_scheme, orders, orders >= 12 ? 2 : 20);
    app_blob got;
    memset(&got, 0, sizeof got);
    size_t got_size = 0;
    aeroserv_status st = aeroserv_checkpoint_read(b.c, path, &got, sizeof got, &got_size, err, sizeof err);
    if (st != AEROSERV_OK) print_error("%s\n", err);
    assert_int_equal(st, AEROSERV_OK);
    assert_int_equal(got_size, sizeof got);
    assert_int_equal(got.counter, CKP_STEP);
    assert_memory_equal(got.tag, "APPSTATE", 8);
    aeroserv_coupled_report rep;
    aeroserv_coupled_get_report(b.c, &rep);
    assert_int_equal(rep.step, CKP_STEP);
    assert_true(rep.time == info.time);
    while (got.counter < N_STEPS) app_step(&b, &got);
    snapshot again;
    snap_take(&b, &again);
    print_message("%s%s %d-DOF: %zu nodes, dt %.6g, restart at step %d -> step %ld: h/b %.9g, alpha %.9g, "
                  "beta %.9g: %s\n",
                  scheme == AEROSERV_COUPLED_DUAL ? "dual" : "explicit",
                  dual_scheme == AEROSERV_STEADY_NEWTON ? " (Newton-Krylov)" : "", ndof, b.nn, b.dt, CKP_STEP, again.rep.step,
                  again.q[0], again.q[1], again.flap,
                  snap_same(&ref, &again, b.nn) ? "identical bit for bit" : "DIFFERENT");
    assert_true(ref.rep.step == N_STEPS && again.rep.step == N_STEPS);
    assert_memory_equal(ref.w, again.w, 4 * b.nn * sizeof(double));
    assert_memory_equal(ref.x, again.x, 2 * b.nn * sizeof(double));
    assert_memory_equal(ref.q, again.q, sizeof ref.q);
    assert_memory_equal(ref.qd, again.qd, sizeof ref.qd);
    assert_true(snap_same(&ref, &again, b.nn));
    /* the motion was not trivial */
    assert_true(fabs(ref.q[0]) > 1e-6);
    if (orders >= 12) {
        print_message("  %ld of the %d steps after the restart were redone as two halves\n",
                      aeroserv_coupled_get_halved(b.c), N_STEPS - CKP_STEP);
        assert_int_equal(aeroserv_coupled_get_halved(b.c), N_STEPS - CKP_STEP);
    }
    snap_free(&ref);
    snap_free(&again);
    rig_free(&b);
    assert_int_equal(dir_remove(&dir), 1); /* no temporary left behind */
}

static void restart_case_inner(int scheme, int ndof, int dual_scheme)
{
    restart_case_orders(scheme, ndof, dual_scheme, 0.0);
}

static void restart_case(int scheme, int ndof)
{
    restart_case_inner(scheme, ndof, 0);
}

static void test_restart_dual_newton_2dof(void **state)
{
    (void)state;
    restart_case_inner(AEROSERV_COUPLED_DUAL, 2, AEROSERV_STEADY_NEWTON);
}

static void test_restart_dual_halved_2dof(void **state)
{
    (void)state;
    restart_case_orders(AEROSERV_COUPLED_DUAL, 2, AEROSERV_STEADY_NEWTON, 12.0);
}

static void test_restart_explicit_2dof(void **state)
{
    (void)state;
    restart_case(AEROSERV_COUPLED_EXPLICIT, 2);
}

static void test_restart_dual_2dof(void **state)
{
    (void)state;
    restart_case(AEROSERV_COUPLED_DUAL, 2);
}

static void test_restart_dual_3dof(void **state)
{
    (void)state;
    restart_case(AEROSERV_COUPLED_DUAL, 3);
}

static void test_restart_explicit_3dof(void **state)
{
    (void)state;
    restart_case(AEROSERV_COUPLED_EXPLICIT, 3);
}

/* ---- refusals --------------------------------------------------------------- */

typedef struct refusal_ctx {
    rig *r;
    const char *snap_path;  /* a checkpoint of the state that must not change */
    const char *again_path; /* scratch for its comparison */
    app_blob blob;
} refusal_ctx;

/* The state written again equals the snapshot byte for byte. */
static void assert_unchanged(const refusal_ctx *x)
{
    assert_int_equal(aeroserv_checkpoint_write(x->r->c, x->again_path, &x->blob, sizeof x->blob, NULL, 0), AEROSERV_OK);
    size_t na, nb;
    unsigned char *a = slurp(x->snap_path, &na), *b = slurp(x->again_path, &nb);
    assert_int_equal(na, nb);
    assert_memory_equal(a, b, na);
    free(a);
    free(b);
}

/* A read of `path` fails with `want` and exactly the message `msg`. */
static void assert_refused(const refusal_ctx *x, const char *path, aeroserv_status want, const char *msg)
{
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    app_blob got;
    memset(&got, 0x5a, sizeof got);
    app_blob untouched = got;
    aeroserv_status st = aeroserv_checkpoint_read(x->r->c, path, &got, sizeof got, NULL, err, sizeof err);
    print_message("refused (%s): %s\n", aeroserv_status_name(st), err);
    assert_int_equal(st, want);
    assert_string_equal(err, msg);
    assert_string_equal(aeroserv_coupled_last_error(x->r->c), msg);
    assert_memory_equal(&got, &untouched, sizeof got);
    assert_unchanged(x);
}

static void test_refusals(void **state)
{
    (void)state;
    tmpdir dir;
    dir_make(&dir);
    char good[128], snap[128], again[128], bad[128], other[128], three[128], missing[128];
    dir_file(&dir, "checkpoint.bin", good, sizeof good);
    dir_file(&dir, "snapshot.bin", snap, sizeof snap);
    dir_file(&dir, "again.bin", again, sizeof again);
    dir_file(&dir, "bad.bin", bad, sizeof bad);
    dir_file(&dir, "other.bin", other, sizeof other);
    dir_file(&dir, "three.bin", three, sizeof three);
    dir_file(&dir, "missing.bin", missing, sizeof missing);

    rig r;
    rig_make(&r, AEROSERV_COUPLED_EXPLICIT, 2, 48, 0, 0);
    kick(&r);
    refusal_ctx x = {&r, snap, again, {0, 0, {0}}};
    memcpy(x.blob.tag, "REFUSALS", 8);
    for (int k = 0; k < 3; k++) app_step(&r, &x.blob);
    char err[AEROSERV_ERROR_TEXT_MAX], msg[AEROSERV_ERROR_TEXT_MAX];
    assert_int_equal(aeroserv_checkpoint_write(r.c, good, &x.blob, sizeof x.blob, err, sizeof err), AEROSERV_OK);
    /* overwrite an existing file; then move on so that a restore would be visible */
    assert_int_equal(aeroserv_checkpoint_write(r.c, good, &x.blob, sizeof x.blob, err, sizeof err), AEROSERV_OK);
    for (int k = 0; k < 2; k++) app_step(&r, &x.blob);
    assert_int_equal(aeroserv_checkpoint_write(r.c, snap, &x.blob, sizeof x.blob, err, sizeof err), AEROSERV_OK);

    size_t n;
    unsigned char *img = slurp(good, &n);
    unsigned char *mod = malloc(n);
    assert_non_null(mod);

    /* missing file */
    snprintf(msg, sizeof msg, "%s: cannot open: No such file or directory", missing);
    assert_refused(&x, missing, AEROSERV_ERR_IO, msg);

    /* bad magic */
    memcpy(mod, img, n);
    mod[0] = 'X';
    spit(bad, mod, n);
    snprintf(msg, sizeof msg, "%s: not a libaeroserv checkpoint (bad magic)", bad);
    assert_refused(&x, bad, AEROSERV_ERR_PARSE, msg);

    /* newer version (little-endian 32 bit at byte 16) */
    memcpy(mod, img, n);
    mod[16] = AEROSERV_CHECKPOINT_VERSION + 1;
    spit(bad, mod, n);
    snprintf(msg, sizeof msg, "%s: format version %d is newer than this library's (%d)", bad,
             AEROSERV_CHECKPOINT_VERSION + 1, AEROSERV_CHECKPOINT_VERSION);
    assert_refused(&x, bad, AEROSERV_ERR_PARSE, msg);

    /* truncated inside the header, then inside the data */
    spit(bad, img, 50);
    snprintf(msg, sizeof msg, "%s: truncated: 50 bytes, a checkpoint header has 128", bad);
    assert_refused(&x, bad, AEROSERV_ERR_PARSE, msg);
    spit(bad, img, n - 1000);
    snprintf(msg, sizeof msg, "%s: truncated: %zu bytes, the header says %zu", bad, n - 1000, n);
    assert_refused(&x, bad, AEROSERV_ERR_PARSE, msg);

    /* one byte flipped in the flow state */
    memcpy(mod, img, n);
    mod[n / 2] ^= 0x10;
    spit(bad, mod, n);
    snprintf(msg, sizeof msg, "%s: checksum mismatch (stored 0x%016llx, computed 0x%016llx): the file is damaged", bad,
             (unsigned long long)le64(mod + n - 8), (unsigned long long)fnv1a(mod, n - 8));
    assert_refused(&x, bad, AEROSERV_ERR_PARSE, msg);

    /* a flipped byte in the stored checksum itself */
    memcpy(mod, img, n);
    mod[n - 3] ^= 0x01;
    spit(bad, mod, n);
    snprintf(msg, sizeof msg, "%s: checksum mismatch (stored 0x%016llx, computed 0x%016llx): the file is damaged", bad,
             (unsigned long long)le64(mod + n - 8), (unsigned long long)fnv1a(mod, n - 8));
    assert_refused(&x, bad, AEROSERV_ERR_PARSE, msg);

    /* a previous structural level deeper than any halving (docs/checkpoint.md, STRC prev_level),
     * the checksum made good */
    {
        memcpy(mod, img, n);
        size_t pos = 128;
        while (pos + 16 <= n - 8 && memcmp(mod + pos, "STRC", 4) != 0) pos += 16 + (size_t)le64(mod + pos + 8);
        assert_true(pos + 16 + 208 <= n - 8);
        put_le(mod + pos + 16 + 8 * (1 + 4 * 6), 9, 8);
        put_le(mod + n - 8, fnv1a(mod, n - 8), 8);
        spit(bad, mod, n);
        snprintf(msg, sizeof msg, "%s: section 'STRC': previous structural level 9, at most 5", bad);
        assert_refused(&x, bad, AEROSERV_ERR_PARSE, msg);
    }

    /* another mesh (n_surface 40) */
    aeroserv_checkpoint_info ia, ib;
    ia.struct_size = ib.struct_size = sizeof ia;
    {
        rig o;
        rig_make(&o, AEROSERV_COUPLED_EXPLICIT, 2, 40, 0, r.dt);
        assert_int_equal(aeroserv_checkpoint_write(o.c, other, &x.blob, sizeof x.blob, err, sizeof err), AEROSERV_OK);
        rig_free(&o);
    }
    assert_int_equal(aeroserv_checkpoint_get_info(good, &ia, err, sizeof err), AEROSERV_OK);
    assert_int_equal(aeroserv_checkpoint_get_info(other, &ib, err, sizeof err), AEROSERV_OK);
    assert_true(ia.mesh_fingerprint != ib.mesh_fingerprint);
    assert_true(ia.n_nodes != ib.n_nodes);
    snprintf(msg, sizeof msg, "%s: written for another mesh (fingerprint 0x%016llx, this mesh 0x%016llx)", other,
             (unsigned long long)ib.mesh_fingerprint, (unsigned long long)ia.mesh_fingerprint);
    assert_refused(&x, other, AEROSERV_ERR_PARSE, msg);

    /* the same mesh with 3 degrees of freedom */
    {
        rig t;
        rig_make(&t, AEROSERV_COUPLED_EXPLICIT, 3, 48, 0, r.dt);
        assert_int_equal(aeroserv_checkpoint_write(t.c, three, &x.blob, sizeof x.blob, err, sizeof err), AEROSERV_OK);
        rig_free(&t);
    }
    snprintf(msg, sizeof msg, "%s: sizes do not match this system: n_dof 3, this system 2", three);
    assert_refused(&x, three, AEROSERV_ERR_PARSE, msg);

    /* a user buffer too small: nothing restored, the size is told */
    {
        unsigned char small[4];
        size_t need = 0;
        assert_int_equal(aeroserv_checkpoint_read(r.c, good, small, sizeof small, &need, err, sizeof err),
                         AEROSERV_ERR_SIZE_MISMATCH);
        snprintf(msg, sizeof msg, "%s: the user blob has %zu bytes, the buffer 4", good, sizeof x.blob);
        assert_string_equal(err, msg);
        assert_int_equal(need, sizeof x.blob);
        assert_unchanged(&x);
    }

    /* get_info refuses the same files */
    spit(bad, img, n - 1000);
    assert_int_equal(aeroserv_checkpoint_get_info(bad, &ib, err, sizeof err), AEROSERV_ERR_PARSE);
    snprintf(msg, sizeof msg, "%s: truncated: %zu bytes, the header says %zu", bad, n - 1000, n);
    assert_string_equal(err, msg);

    /* arguments; a directory that does not exist */
    assert_int_equal(aeroserv_checkpoint_read(NULL, good, NULL, 0, NULL, NULL, 0), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_checkpoint_read(r.c, good, NULL, 8, NULL, NULL, 0), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_checkpoint_write(r.c, good, NULL, 8, NULL, 0), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_checkpoint_write(NULL, good, NULL, 0, NULL, 0), AEROSERV_ERR_INVALID_ARG);
    ib.struct_size = 8;
    assert_int_equal(aeroserv_checkpoint_get_info(good, &ib, NULL, 0), AEROSERV_ERR_INVALID_ARG);
    char nodir[160];
    dir_file(&dir, "no/such/dir/c.bin", nodir, sizeof nodir);
    assert_int_equal(aeroserv_checkpoint_write(r.c, nodir, NULL, 0, err, sizeof err), AEROSERV_ERR_IO);
    snprintf(msg, sizeof msg, "%s: cannot write: No such file or directory", nodir);
    assert_string_equal(err, msg);

    /* the good file still restores (and the state goes back to step 3) */
    app_blob got;
    size_t got_size = 0;
    assert_int_equal(aeroserv_checkpoint_read(r.c, good, &got, sizeof got, &got_size, err, sizeof err), AEROSERV_OK);
    assert_int_equal(got.counter, 3);
    aeroserv_coupled_report rep;
    aeroserv_coupled_get_report(r.c, &rep);
    assert_int_equal(rep.step, 3);

    free(img);
    free(mod);
    rig_free(&r);
    /* good, snapshot, again, bad, other, three: no temporaries */
    assert_int_equal(dir_remove(&dir), 6);
}

/* A version-1 file (no FLM2: no dual-time level two steps back) is still read; its next
 * step starts the inner iterations from the linear extrapolation, so the continued run
 * agrees with the uninterrupted one to the inner tolerance, not bit for bit. A version-2
 * file without FLM2, and a version-1 file with it, are refused. */
static void test_version1_file(void **state)
{
    (void)state;
    tmpdir dir;
    dir_make(&dir);
    char path[128], v1[128], bad[128];
    dir_file(&dir, "checkpoint.bin", path, sizeof path);
    dir_file(&dir, "v1.bin", v1, sizeof v1);
    dir_file(&dir, "bad.bin", bad, sizeof bad);
    rig a;
    /* 8 orders: the two starts' steps agree far below the bounds asserted */
    rig_make_orders(&a, AEROSERV_COUPLED_DUAL, 2, 48, 1, 0, AEROSERV_STEADY_NEWTON, 8.0);
    kick(&a);
    app_blob blob;
    memset(&blob, 0, sizeof blob);
    char err[AEROSERV_ERROR_TEXT_MAX], msg[AEROSERV_ERROR_TEXT_MAX];
    for (int k = 1; k <= N_STEPS; k++) {
        app_step(&a, &blob);
        if (k == CKP_STEP) assert_int_equal(aeroserv_checkpoint_write(a.c, path, &blob, sizeof blob, err, sizeof err), AEROSERV_OK);
    }
    snapshot ref;
    snap_take(&a, &ref);
    assert_int_equal(aeroserv_coupled_get_unconverged(a.c), 0);
    rig_free(&a);

    size_t n, n1;
    unsigned char *img = slurp(path, &n);
    unsigned char *old = strip_section(img, n, "FLM2", 1, &n1);
    spit(v1, old, n1);
    aeroserv_checkpoint_info info;
    memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    assert_int_equal(aeroserv_checkpoint_get_info(v1, &info, err, sizeof err), AEROSERV_OK);
    assert_int_equal(info.version, 1);

    rig b;
    rig_make_orders(&b, AEROSERV_COUPLED_DUAL, 2, 48, 0, info.dt, AEROSERV_STEADY_NEWTON, 8.0);
    app_blob got;
    aeroserv_status st = aeroserv_checkpoint_read(b.c, v1, &got, sizeof got, NULL, err, sizeof err);
    if (st != AEROSERV_OK) print_error("%s\n", err);
    assert_int_equal(st, AEROSERV_OK);
    while (got.counter < N_STEPS) app_step(&b, &got);
    snapshot again;
    snap_take(&b, &again);
    assert_int_equal(aeroserv_coupled_get_unconverged(b.c), 0);
    double dmax = 0, wmax = 0;
    for (size_t i = 0; i < 4 * b.nn; i++) {
        if (fabs(again.w[i] - ref.w[i]) > dmax) dmax = fabs(again.w[i] - ref.w[i]);
        if (fabs(ref.w[i]) > wmax) wmax = fabs(ref.w[i]);
    }
    print_message("version-1 file continued to step %d: alpha %.9g (uninterrupted %.9g), largest state difference "
                  "%.3g of %.3g\n",
                  N_STEPS, again.q[1], ref.q[1], dmax, wmax);
    assert_true(dmax > 0);          /* not the same start: not bit for bit */
    assert_true(dmax < 1e-5 * wmax); /* but the same steps to the inner tolerance */
    assert_true(fabs(again.q[1] - ref.q[1]) < 1e-6 * (fabs(ref.q[1]) + 1e-3));
    rig_free(&b);

    /* version 2 without FLM2; version 1 with it */
    rig c;
    rig_make_inner(&c, AEROSERV_COUPLED_DUAL, 2, 48, 0, info.dt, AEROSERV_STEADY_NEWTON);
    unsigned char *no2 = strip_section(img, n, "FLM2", 2, &n1);
    spit(bad, no2, n1);
    assert_int_equal(aeroserv_checkpoint_read(c.c, bad, &got, sizeof got, NULL, err, sizeof err), AEROSERV_ERR_PARSE);
    snprintf(msg, sizeof msg, "%s: section 'FLM2' missing", bad);
    assert_string_equal(err, msg);
    unsigned char *with = malloc(n);
    assert_non_null(with);
    memcpy(with, img, n);
    put_le(with + 16, 1, 4);
    put_le(with + n - 8, fnv1a(with, n - 8), 8);
    spit(bad, with, n);
    assert_int_equal(aeroserv_checkpoint_read(c.c, bad, &got, sizeof got, NULL, err, sizeof err), AEROSERV_ERR_PARSE);
    snprintf(msg, sizeof msg, "%s: section 'FLM2' in a format version 1 file (it came with version 2)", bad);
    assert_string_equal(err, msg);
    rig_free(&c);
    free(with);
    free(no2);
    free(old);
    free(img);
    snap_free(&ref);
    snap_free(&again);
    assert_int_equal(dir_remove(&dir), 3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_restart_explicit_2dof),
        cmocka_unit_test(test_restart_dual_2dof),
        cmocka_unit_test(test_restart_dual_3dof),
        cmocka_unit_test(test_restart_dual_newton_2dof),
        cmocka_unit_test(test_restart_dual_halved_2dof),
        cmocka_unit_test(test_restart_explicit_3dof),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_version1_file),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
