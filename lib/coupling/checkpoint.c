/* Checkpoint and restart of a coupled system (docs/checkpoint.md).
 *
 * The file is built whole in memory, in an explicit little-endian encoding (independent
 * of the host's byte order), and written atomically. A read loads the whole file, checks
 * magic, byte order, version, length, checksum, sections, mesh fingerprint and sizes, and
 * only then copies the state into the handles. */
#include "aeroserv/checkpoint.h"

#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "../common/bytes_internal.h"
#include "../common/common_internal.h"
#include "../deform/deform_checkpoint.h"
#include "../flow/flow_checkpoint.h"
#include "coupled_checkpoint.h"
#include "coupled_internal.h"

#define CKP_MAGIC "AEROSERV-CKPT"
#define CKP_MAGIC_SIZE 16
#define CKP_HEADER_SIZE 128
#define CKP_SECTION_HEADER 16
#define CKP_TRAILER 8
#define CKP_BYTE_ORDER UINT64_C(0x0807060504030201) /* stored as the bytes 01 02 ... 08 */
#define CKP_STRC_VALUES 33 /* values of the structural section */

/* Header offsets. */
enum {
    H_VERSION = 16,
    H_HEADER_SIZE = 20,
    H_BYTE_ORDER = 24,
    H_FILE_SIZE = 32,
    H_NN = 40,
    H_NE = 48,
    H_NWALL = 56,
    H_NFAR = 64,
    H_NDOF = 72,
    H_SCHEME = 76,
    H_FINGERPRINT = 80,
    H_STEP = 88,
    H_TIME = 96,
    H_DT = 104,
    H_USER_SIZE = 112,
    H_NSECTIONS = 120,
    H_RESERVED = 124
};

/* Sections of format version 2, in file order: the flow's (FLOS FLOW FLM1 GRID EDGE WALL
 * FARF FLM2, written and read by lib/flow/flow_checkpoint.c), the deformer's (DEFM), the
 * coupled system's (STRC) and the caller's blob (USER). Version 1 had all but FLM2. */
enum { S_DEFM = AEROSERV__FLOW_SECTIONS, S_STRC, S_USER, S_COUNT };

static const char *section_tag(int s)
{
    if (s < AEROSERV__FLOW_SECTIONS) return aeroserv__flow_ckpt_tag(s);
    return s == S_DEFM ? "DEFM" : s == S_STRC ? "STRC" : "USER";
}

/* ---- layout -------------------------------------------------------------- */

typedef struct ckp_sizes {
    uint64_t nn, ne, nwall, nfar, ndof, user;
} ckp_sizes;

/* Expected byte length of each section for the given sizes. */
static void section_lengths(const ckp_sizes *s, uint64_t len[S_COUNT])
{
    const aeroserv__flow_sizes fs = {s->nn, s->ne, s->nwall, s->nfar};
    for (int k = 0; k < AEROSERV__FLOW_SECTIONS; k++) len[k] = aeroserv__flow_ckpt_len(k, &fs);
    len[S_DEFM] = aeroserv__deformer_ckpt_len(s->nn);
    len[S_STRC] = 8 * CKP_STRC_VALUES;
    len[S_USER] = s->user;
}

/* ---- write --------------------------------------------------------------- */

static void write_section(unsigned char **pp, int s, const aeroserv_coupled *c, const void *user_blob, uint64_t len)
{
    unsigned char *p = *pp;
    memcpy(p, section_tag(s), 4);
    put_u32(p + 4, 0);
    put_u64(p + 8, len);
    p += CKP_SECTION_HEADER;
    if (s < AEROSERV__FLOW_SECTIONS) {
        aeroserv__flow_ckpt_save(c->flow, s, p);
    } else if (s == S_DEFM) {
        aeroserv__deformer_ckpt_save(c->def, p);
    } else if (s == S_STRC) {
        aeroserv__wbuf w = {p};
        aeroserv__w_i64(&w, c->n);
        aeroserv__w_arr(&w, c->xs, 6);
        aeroserv__w_arr(&w, c->xs0, 6);
        aeroserv__w_arr(&w, c->xsk, 6);
        aeroserv__w_arr(&w, c->xsm1, 6);
        aeroserv__w_i64(&w, c->prev_level);
        aeroserv__w_f64(&w, c->beta0);
        aeroserv__w_f64(&w, c->beta1);
        aeroserv__w_i64(&w, c->nstep);
        aeroserv__w_i64(&w, c->rep.step);
        aeroserv__w_f64(&w, c->rep.time);
        aeroserv__w_i64(&w, c->rep.inner);
        aeroserv__w_f64(&w, c->rep.inner_orders);
    } else if (len) {
        memcpy(p, user_blob, (size_t)len);
    }
    *pp = p + len;
}

aeroserv_status aeroserv_checkpoint_write(const aeroserv_coupled *c, const char *path, const void *user_blob,
                                          size_t user_size, char *error_text, size_t error_text_size)
{
    aeroserv__err e;
    aeroserv__err_init(&e, c ? c->err.log : NULL, c ? c->err.log_user : NULL);
    aeroserv_status st = AEROSERV_OK;
    unsigned char *buf = NULL;
    if (!c || !path) {
        st = aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "checkpoint: %s is NULL", !c ? "the coupled system" : "path");
        goto done;
    }
    if (!user_blob && user_size > 0) {
        st = aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "%s: user blob NULL with %zu bytes", path, user_size);
        goto done;
    }
    aeroserv__flow_sizes fs;
    aeroserv__flow_ckpt_sizes(c->flow, &fs);
    ckp_sizes sz = {fs.nn, fs.ne, fs.nwall, fs.nfar, (uint64_t)c->n, user_size};
    uint64_t len[S_COUNT];
    section_lengths(&sz, len);
    uint64_t total = CKP_HEADER_SIZE + CKP_TRAILER;
    for (int s = 0; s < S_COUNT; s++) {
        if (len[s] > SIZE_MAX - total - CKP_SECTION_HEADER) {
            st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "%s: checkpoint too large", path);
            goto done;
        }
        total += CKP_SECTION_HEADER + len[s];
    }
    buf = malloc((size_t)total);
    if (!buf) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "%s: out of memory (%llu bytes)", path,
                            (unsigned long long)total);
        goto done;
    }
    memset(buf, 0, CKP_HEADER_SIZE);
    memcpy(buf, CKP_MAGIC, sizeof CKP_MAGIC - 1);
    put_u32(buf + H_VERSION, AEROSERV_CHECKPOINT_VERSION);
    put_u32(buf + H_HEADER_SIZE, CKP_HEADER_SIZE);
    put_u64(buf + H_BYTE_ORDER, CKP_BYTE_ORDER);
    put_u64(buf + H_FILE_SIZE, total);
    put_u64(buf + H_NN, sz.nn);
    put_u64(buf + H_NE, sz.ne);
    put_u64(buf + H_NWALL, sz.nwall);
    put_u64(buf + H_NFAR, sz.nfar);
    put_u32(buf + H_NDOF, (uint32_t)c->n);
    put_u32(buf + H_SCHEME, (uint32_t)c->scheme);
    put_u64(buf + H_FINGERPRINT, aeroserv__flow_ckpt_fingerprint(c->flow));
    put_u64(buf + H_STEP, (uint64_t)(long long)c->nstep);
    put_u64(buf + H_TIME, bits_of(aeroserv_flow_get_time(c->flow)));
    put_u64(buf + H_DT, bits_of(c->dt));
    put_u64(buf + H_USER_SIZE, sz.user);
    put_u32(buf + H_NSECTIONS, S_COUNT);
    put_u32(buf + H_RESERVED, 0);
    unsigned char *w = buf + CKP_HEADER_SIZE;
    for (int s = 0; s < S_COUNT; s++) write_section(&w, s, c, user_blob, len[s]);
    size_t body = (size_t)(w - buf);
    if (body + CKP_TRAILER != total) { /* cannot happen: the lengths above are the layout */
        st = aeroserv__fail(&e, AEROSERV_ERR_STATE, "%s: internal layout error (%zu bytes written, %llu planned)",
                            path, body + CKP_TRAILER, (unsigned long long)total);
        goto done;
    }
    put_u64(w, aeroserv__fnv1a(AEROSERV__FNV_OFFSET, buf, body));
    aeroserv__outfile o;
    st = aeroserv__outfile_open(&e, &o, path);
    if (st != AEROSERV_OK) goto done;
    if (fwrite(buf, 1, (size_t)total, o.f) != (size_t)total) {
        st = aeroserv__fail(&e, AEROSERV_ERR_IO, "%s: write failed: %s", path, strerror(errno));
        aeroserv__outfile_abort(&o);
        goto done;
    }
    st = aeroserv__outfile_commit(&e, &o);
done:
    free(buf);
    aeroserv__export_error(&e, error_text, error_text_size);
    return st;
}

/* ---- read and validate --------------------------------------------------- */

typedef struct ckp_file {
    unsigned version;
    ckp_sizes sz;
    int scheme;
    uint64_t fingerprint;
    long long step;
    double time, dt;
    uint64_t file_size;
    const unsigned char *sec[S_COUNT]; /* payload of each section */
} ckp_file;

static void tag_text(const unsigned char *p, char out[5])
{
    for (int k = 0; k < 4; k++) out[k] = p[k] >= 0x20 && p[k] < 0x7f ? (char)p[k] : '?';
    out[4] = '\0';
}

#define BAD(...)                                                  \
    do {                                                          \
        return aeroserv__fail(e, AEROSERV_ERR_PARSE, __VA_ARGS__); \
    } while (0)

/* Everything that can be checked without a system to restore into. */
static aeroserv_status parse_file(aeroserv__err *e, const char *path, const unsigned char *b, size_t n, ckp_file *cf)
{
    /* the 16-byte magic, or as much of it as a short file holds */
    if (memcmp(b, CKP_MAGIC "\0\0\0", n < CKP_MAGIC_SIZE ? n : CKP_MAGIC_SIZE) != 0)
        BAD("%s: not a libaeroserv checkpoint (bad magic)", path);
    if (n < CKP_HEADER_SIZE) BAD("%s: truncated: %zu bytes, a checkpoint header has %d", path, n, CKP_HEADER_SIZE);
    uint64_t order = get_u64(b + H_BYTE_ORDER);
    if (order != CKP_BYTE_ORDER)
        BAD("%s: byte-order tag 0x%016llx, 0x%016llx expected: not a little-endian checkpoint", path,
            (unsigned long long)order, (unsigned long long)CKP_BYTE_ORDER);
    cf->version = (unsigned)get_u32(b + H_VERSION);
    if (cf->version > AEROSERV_CHECKPOINT_VERSION)
        BAD("%s: format version %u is newer than this library's (%d)", path, cf->version,
            AEROSERV_CHECKPOINT_VERSION);
    if (cf->version < 1) BAD("%s: format version %u is invalid", path, cf->version);
    uint32_t hsize = get_u32(b + H_HEADER_SIZE);
    if (hsize != CKP_HEADER_SIZE) BAD("%s: header size %u, %d expected", path, (unsigned)hsize, CKP_HEADER_SIZE);
    cf->file_size = get_u64(b + H_FILE_SIZE);
    if (cf->file_size > n) BAD("%s: truncated: %zu bytes, the header says %llu", path, n, (unsigned long long)cf->file_size);
    if (cf->file_size < n)
        BAD("%s: %zu bytes, the header says %llu: trailing data", path, n, (unsigned long long)cf->file_size);
    if (n < CKP_HEADER_SIZE + CKP_TRAILER) BAD("%s: file size %zu in the header is too small", path, n);
    uint64_t stored = get_u64(b + n - CKP_TRAILER), computed = aeroserv__fnv1a(AEROSERV__FNV_OFFSET, b, n - CKP_TRAILER);
    if (stored != computed)
        BAD("%s: checksum mismatch (stored 0x%016llx, computed 0x%016llx): the file is damaged", path,
            (unsigned long long)stored, (unsigned long long)computed);
    cf->sz.nn = get_u64(b + H_NN);
    cf->sz.ne = get_u64(b + H_NE);
    cf->sz.nwall = get_u64(b + H_NWALL);
    cf->sz.nfar = get_u64(b + H_NFAR);
    cf->sz.ndof = get_u32(b + H_NDOF);
    cf->scheme = (int)get_u32(b + H_SCHEME);
    cf->fingerprint = get_u64(b + H_FINGERPRINT);
    cf->step = (long long)get_u64(b + H_STEP);
    cf->time = double_of(get_u64(b + H_TIME));
    cf->dt = double_of(get_u64(b + H_DT));
    cf->sz.user = get_u64(b + H_USER_SIZE);
    const ckp_sizes *s = &cf->sz;
    /* no count can exceed the bytes of the file: keeps the length arithmetic exact */
    if (s->nn > n || s->ne > n || s->nwall > n || s->nfar > n || s->user > n || (s->ndof != 2 && s->ndof != 3))
        BAD("%s: implausible sizes in the header (nodes %llu, edges %llu, wall %llu, far field %llu, n_dof %llu, "
            "user blob %llu)",
            path, (unsigned long long)s->nn, (unsigned long long)s->ne, (unsigned long long)s->nwall,
            (unsigned long long)s->nfar, (unsigned long long)s->ndof, (unsigned long long)s->user);
    uint64_t want[S_COUNT];
    section_lengths(s, want);
    uint32_t nsec = get_u32(b + H_NSECTIONS);
    for (int k = 0; k < S_COUNT; k++) cf->sec[k] = NULL;
    size_t pos = CKP_HEADER_SIZE, end = n - CKP_TRAILER;
    for (uint32_t q = 0; q < nsec; q++) {
        if (end - pos < CKP_SECTION_HEADER) BAD("%s: section %u of %u runs past the end", path, (unsigned)q, (unsigned)nsec);
        char tag[5];
        tag_text(b + pos, tag);
        uint64_t len = get_u64(b + pos + 8);
        int k = 0;
        while (k < S_COUNT && memcmp(b + pos, section_tag(k), 4) != 0) k++;
        if (k == S_COUNT) BAD("%s: unknown section '%s' at byte %zu", path, tag, pos);
        if (cf->sec[k]) BAD("%s: section '%s' appears twice", path, tag);
        if (len != want[k])
            BAD("%s: section '%s' has %llu bytes, %llu expected for the sizes in the header", path, tag,
                (unsigned long long)len, (unsigned long long)want[k]);
        pos += CKP_SECTION_HEADER;
        if (end - pos < len) BAD("%s: section '%s' runs past the end", path, tag);
        cf->sec[k] = b + pos;
        pos += (size_t)len;
    }
    if (pos != end) BAD("%s: %zu bytes after the last section", path, end - pos);
    for (int k = 0; k < S_COUNT; k++)
        if (!cf->sec[k] && !(k == AEROSERV__FLOW_SECTION_FLM2 && cf->version < 2))
            BAD("%s: section '%s' missing", path, section_tag(k));
    if (cf->version < 2 && cf->sec[AEROSERV__FLOW_SECTION_FLM2])
        BAD("%s: section 'FLM2' in a format version %u file (it came with version 2)", path, cf->version);
    if (get_u64(cf->sec[S_STRC]) != s->ndof)
        BAD("%s: section 'STRC' holds %llu degrees of freedom, the header %llu", path,
            (unsigned long long)get_u64(cf->sec[S_STRC]), (unsigned long long)s->ndof);
    {
        /* the previous structural level: 0 none, k >= 1 dt / 2^(k-1) back (docs/checkpoint.md) */
        const uint64_t lev = get_u64(cf->sec[S_STRC] + 8 * (1 + 4 * 6));
        if (lev > 1 + AEROSERV__MAX_HALVINGS)
            BAD("%s: section 'STRC': previous structural level %llu, at most %d", path, (unsigned long long)lev,
                1 + AEROSERV__MAX_HALVINGS);
    }
    return AEROSERV_OK;
}

static aeroserv_status load_file(aeroserv__err *e, const char *path, unsigned char **buf, ckp_file *cf)
{
    char *raw = NULL;
    size_t n = 0;
    aeroserv_status st = aeroserv__read_file(e, path, &raw, &n);
    if (st != AEROSERV_OK) return st;
    st = parse_file(e, path, (const unsigned char *)raw, n, cf);
    if (st != AEROSERV_OK) {
        free(raw);
        return st;
    }
    *buf = (unsigned char *)raw;
    return AEROSERV_OK;
}

/* Copy the validated sections into the handles; cannot fail. */
static void restore(aeroserv_coupled *c, const ckp_file *cf, void *user_blob)
{
    for (int k = 0; k < AEROSERV__FLOW_SECTIONS; k++) aeroserv__flow_ckpt_load(c->flow, k, cf->sec[k]);
    aeroserv__deformer_ckpt_load(c->def, cf->sec[S_DEFM]);
    aeroserv__rbuf r = {cf->sec[S_STRC]};
    (void)aeroserv__r_i64(&r); /* n, checked */
    aeroserv__r_arr(&r, c->xs, 6);
    aeroserv__r_arr(&r, c->xs0, 6);
    aeroserv__r_arr(&r, c->xsk, 6);
    aeroserv__r_arr(&r, c->xsm1, 6);
    c->prev_level = (int)aeroserv__r_i64(&r);
    c->broken = 0;
    c->beta0 = aeroserv__r_f64(&r);
    c->beta1 = aeroserv__r_f64(&r);
    c->nstep = (long)aeroserv__r_i64(&r);
    c->rep.step = (long)aeroserv__r_i64(&r);
    c->rep.time = aeroserv__r_f64(&r);
    c->rep.inner = (int)aeroserv__r_i64(&r);
    c->rep.inner_orders = aeroserv__r_f64(&r);
    if (cf->sz.user && user_blob) memcpy(user_blob, cf->sec[S_USER], (size_t)cf->sz.user);
}

/* The read of aeroserv_checkpoint_read() and aeroserv__checkpoint_read_checked(): with
 * `check` set, the coupled system's scheme and time step must match the file's and the
 * blob must pass `check`; then the system is restored and `apply` gets the blob. Without
 * it, the blob goes to the caller's buffer. Nothing is changed on a refusal. */
static aeroserv_status read_into(aeroserv_coupled *c, const char *path, aeroserv__ckp_check_fn check,
                                 aeroserv__ckp_apply_fn apply, void *cb_user, void *user_blob, size_t user_capacity,
                                 size_t *user_size, aeroserv__err *e)
{
    aeroserv_status st = AEROSERV_OK;
    unsigned char *buf = NULL;
    ckp_file cf;
    if (!c || !path) {
        st = aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "checkpoint: %s is NULL", !c ? "the coupled system" : "path");
        goto done;
    }
    if (!check && !user_blob && user_capacity > 0) {
        st = aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "%s: user blob NULL with a capacity of %zu bytes", path,
                            user_capacity);
        goto done;
    }
    st = load_file(e, path, &buf, &cf);
    if (st != AEROSERV_OK) goto done;
    uint64_t fp = aeroserv__flow_ckpt_fingerprint(c->flow);
    aeroserv__flow_sizes fs;
    aeroserv__flow_ckpt_sizes(c->flow, &fs);
    if (cf.fingerprint != fp) {
        st = aeroserv__fail(e, AEROSERV_ERR_PARSE, "%s: written for another mesh (fingerprint 0x%016llx, this mesh 0x%016llx)",
                            path, (unsigned long long)cf.fingerprint, (unsigned long long)fp);
        goto done;
    }
    {
        static const char what[5][16] = {"nodes", "edges", "wall nodes", "far-field nodes", "n_dof"};
        const uint64_t have[5] = {cf.sz.nn, cf.sz.ne, cf.sz.nwall, cf.sz.nfar, cf.sz.ndof};
        const uint64_t mine[5] = {fs.nn, fs.ne, fs.nwall, fs.nfar, (uint64_t)c->n};
        for (int k = 0; k < 5; k++) {
            if (have[k] != mine[k]) {
                st = aeroserv__fail(e, AEROSERV_ERR_PARSE, "%s: sizes do not match this system: %s %llu, this system %llu",
                                    path, what[k], (unsigned long long)have[k], (unsigned long long)mine[k]);
                goto done;
            }
        }
    }
    const unsigned char *blob = cf.sec[S_USER];
    const size_t blob_size = (size_t)cf.sz.user;
    if (check) {
        if (cf.scheme != c->scheme || bits_of(cf.dt) != bits_of(c->dt)) {
            st = aeroserv__fail(e, AEROSERV_ERR_PARSE,
                                "%s: written with the %s scheme and time step %.17g, this system has the %s scheme "
                                "and %.17g",
                                path, cf.scheme == AEROSERV_COUPLED_DUAL ? "dual" : "explicit", cf.dt,
                                c->scheme == AEROSERV_COUPLED_DUAL ? "dual" : "explicit", c->dt);
            goto done;
        }
        st = check(cb_user, blob, blob_size, e);
        if (st != AEROSERV_OK) goto done;
        restore(c, &cf, NULL);
        if (apply) apply(cb_user, blob, blob_size);
        goto done;
    }
    if (user_size) *user_size = blob_size;
    if (cf.sz.user > user_capacity) {
        st = aeroserv__fail(e, AEROSERV_ERR_SIZE_MISMATCH, "%s: the user blob has %llu bytes, the buffer %zu", path,
                            (unsigned long long)cf.sz.user, user_capacity);
        goto done;
    }
    restore(c, &cf, user_blob);
done:
    free(buf);
    if (st != AEROSERV_OK && c) {
        c->err.status = e->status;
        memcpy(c->err.text, e->text, sizeof c->err.text);
    }
    return st;
}

aeroserv_status aeroserv_checkpoint_read(aeroserv_coupled *c, const char *path, void *user_blob, size_t user_capacity,
                                         size_t *user_size, char *error_text, size_t error_text_size)
{
    aeroserv__err e;
    aeroserv__err_init(&e, c ? c->err.log : NULL, c ? c->err.log_user : NULL);
    aeroserv_status st = read_into(c, path, NULL, NULL, NULL, user_blob, user_capacity, user_size, &e);
    aeroserv__export_error(&e, error_text, error_text_size);
    return st;
}

aeroserv_status aeroserv__checkpoint_read_checked(aeroserv_coupled *c, const char *path, aeroserv__ckp_check_fn check,
                                                  aeroserv__ckp_apply_fn apply, void *user, aeroserv__err *e)
{
    if (!check) return aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "checkpoint: no check of the user blob");
    return read_into(c, path, check, apply, user, NULL, 0, NULL, e);
}

aeroserv_status aeroserv_checkpoint_get_info(const char *path, aeroserv_checkpoint_info *info, char *error_text,
                                             size_t error_text_size)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv_status st;
    unsigned char *buf = NULL;
    ckp_file cf;
    const size_t min_size = offsetof(aeroserv_checkpoint_info, file_size) + sizeof(size_t);
    if (!path || !info) {
        st = aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "checkpoint: %s is NULL", !path ? "path" : "info");
        goto done;
    }
    if (info->struct_size < min_size) {
        st = aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "%s: info.struct_size = %zu: at least %zu needed", path,
                            info->struct_size, min_size);
        goto done;
    }
    st = load_file(&e, path, &buf, &cf);
    if (st != AEROSERV_OK) goto done;
    aeroserv_checkpoint_info out;
    memset(&out, 0, sizeof out);
    out.version = cf.version;
    out.step = (long)cf.step;
    out.time = cf.time;
    out.dt = cf.dt;
    out.scheme = cf.scheme;
    out.n_dof = (int)cf.sz.ndof;
    out.n_nodes = (size_t)cf.sz.nn;
    out.n_edges = (size_t)cf.sz.ne;
    out.n_wall = (size_t)cf.sz.nwall;
    out.n_far = (size_t)cf.sz.nfar;
    out.mesh_fingerprint = cf.fingerprint;
    out.user_size = (size_t)cf.sz.user;
    out.file_size = (size_t)cf.file_size;
    size_t keep = info->struct_size < sizeof out ? info->struct_size : sizeof out;
    out.struct_size = info->struct_size;
    memcpy(info, &out, keep);
done:
    free(buf);
    aeroserv__export_error(&e, error_text, error_text_size);
    return st;
}
