/* flutter_runs.csv of aeroserv flutter (every finished run, so that an interrupted sweep
 * resumes) and the shards of --shard i/n and --merge (apps/flutter_sweep.h). */
#include <dirent.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "flutter_sweep.h"

/* ---- flutter_runs.csv ------------------------------------------------------------------- */

static const char RUNS_HEADER[] = "signature,mach,u,outcome,unstable,zeta,omega_ratio,lco_amplitude_deg,steps,message";

int fl_done_add(fl_ctx *x, const fl_run *r)
{
    if (x->n_done == x->cap_done) {
        size_t cap = x->cap_done ? 2 * x->cap_done : 64;
        fl_run *p = realloc(x->done, cap * sizeof *p);
        if (!p) return -1;
        x->done = p;
        x->cap_done = cap;
    }
    x->done[x->n_done++] = *r;
    return 0;
}

/* Read the runs of this signature from a runs file (if it exists). */
int fl_runs_read(fl_ctx *x, const char *path, int *need_header, int *need_newline)
{
    FILE *f = fopen(path, "r");
    if (f) {
        char line[4096];
        while (fgets(line, sizeof line, f)) {
            size_t len = strlen(line);
            *need_header = 0;
            if (len == 0 || line[len - 1] != '\n') {
                *need_newline = 1; /* a line cut by a crash: ignored */
                continue;
            }
            line[len - 1] = '\0';
            if (strncmp(line, "signature,", 10) == 0) continue;
            char *field[10];
            int nf = 0;
            char *p = line;
            field[nf++] = p;
            while (nf < 10 && (p = strchr(p, ',')) != NULL) {
                *p++ = '\0';
                field[nf++] = p;
            }
            if (nf < 10 || strcmp(field[0], x->sig) != 0) continue;
            fl_run r;
            memset(&r, 0, sizeof r);
            snprintf(r.mach, sizeof r.mach, "%s", field[1]);
            snprintf(r.u, sizeof r.u, "%s", field[2]);
            snprintf(r.outcome, sizeof r.outcome, "%s", field[3]);
            r.unstable = atoi(field[4]);
            r.zeta = strtod(field[5], NULL);
            r.omega = strtod(field[6], NULL);
            r.lco = strtod(field[7], NULL);
            r.steps = strtol(field[8], NULL, 10);
            snprintf(r.msg, sizeof r.msg, "%s", field[9]);
            r.earlier = 1;
            if (r.unstable < -1 || r.unstable > 1) continue;
            if (fl_done_add(x, &r) != 0) {
                fclose(f);
                app_error("out of memory");
                return -1;
            }
        }
        fclose(f);
    }
    return 0;
}

/* Read the runs of this signature from dir/name; open it for appending. */
int fl_runs_open(fl_ctx *x, const char *dir, const char *name)
{
    app_path(x->runs_path, sizeof x->runs_path, dir, name);
    int need_header = 1, need_newline = 0;
    if (fl_runs_read(x, x->runs_path, &need_header, &need_newline) != 0) return -1;
    x->runs = fopen(x->runs_path, "a");
    if (!x->runs) {
        app_error("%s: cannot write: %s", x->runs_path, strerror(errno));
        return -1;
    }
    if (need_newline) fputc('\n', x->runs);
    if (need_header) fprintf(x->runs, "%s\n", RUNS_HEADER);
    if (fflush(x->runs) != 0 || fsync(fileno(x->runs)) != 0) {
        app_error("%s: cannot write: %s", x->runs_path, strerror(errno));
        return -1;
    }
    return 0;
}

int fl_runs_append(fl_ctx *x, const fl_run *r)
{
    char msg[512];
    snprintf(msg, sizeof msg, "%s", r->msg);
    for (char *p = msg; *p; p++)
        if (*p == ',' || *p == '\n' || *p == '\r' || *p == '"') *p = ';';
    fprintf(x->runs, "%s,%s,%s,%s,%d,%.8g,%.8g,%.8g,%ld,%s\n", x->sig, r->mach, r->u, r->outcome, r->unstable, r->zeta,
            r->omega, r->lco, r->steps, msg);
    if (fflush(x->runs) != 0 || fsync(fileno(x->runs)) != 0) {
        app_error("%s: cannot write: %s", x->runs_path, strerror(errno));
        return -1;
    }
    return 0;
}


int fl_done_find(const fl_ctx *x, double mach, double u, fl_run *out)
{
    char ms[32], us[32];
    snprintf(ms, sizeof ms, "%.17g", mach);
    snprintf(us, sizeof us, "%.17g", u);
    for (size_t i = 0; i < x->n_done; i++) {
        if (strcmp(x->done[i].mach, ms) == 0 && strcmp(x->done[i].u, us) == 0) {
            if (out) *out = x->done[i];
            return 1;
        }
    }
    return 0;
}

/* One run at (machs[k], U), or its record from the done list. On rank 0 the run is
 * appended to flutter_runs.csv and the done list; a worker sends it to rank 0 instead.
 * Returns 0 (out filled) or -1 on an error that stops the whole sweep (writing
 * flutter_runs.csv, out of memory). */

/* ---- shards: every n-th Mach number, and their merge ------------------------------------- */

/* Keep the Mach numbers of shard i/n (indices k with k % n == i - 1). */
void fl_shard_machs(const app_options *o, double *machs, int *n)
{
    if (o->shard_n <= 0) return;
    int m = 0;
    for (int k = 0; k < *n; k++)
        if (k % o->shard_n == o->shard_i - 1) machs[m++] = machs[k];
    *n = m;
}

/* name.csv -> name.shard<i>of<n>.csv (name -> name.shard<i>of<n> without .csv). */
void fl_shard_name(char *buf, size_t size, const char *name, int i, int n)
{
    size_t len = strlen(name);
    int csv = len > 4 && strcmp(name + len - 4, ".csv") == 0;
    snprintf(buf, size, "%.*s.shard%dof%d%s", (int)(csv ? len - 4 : len), name, i, n, csv ? ".csv" : "");
}

typedef struct fl_keys {
    char **k;
    size_t n, cap;
} fl_keys;

static int keys_has(const fl_keys *ks, const char *key)
{
    for (size_t i = 0; i < ks->n; i++)
        if (strcmp(ks->k[i], key) == 0) return 1;
    return 0;
}

static int keys_add(fl_keys *ks, const char *key)
{
    if (ks->n == ks->cap) {
        size_t cap = ks->cap ? 2 * ks->cap : 256;
        char **p = realloc(ks->k, cap * sizeof *p);
        if (!p) return -1;
        ks->k = p;
        ks->cap = cap;
    }
    size_t len = strlen(key);
    char *s = malloc(len + 1);
    if (!s) return -1;
    memcpy(s, key, len + 1);
    ks->k[ks->n++] = s;
    return 0;
}

/* The resume key of a complete runs-file line: "signature,mach,u"; 0 when the line is none. */
static int line_key(const char *line, char *key, size_t size)
{
    size_t len = strlen(line);
    if (len == 0 || line[len - 1] != '\n' || strncmp(line, "signature,", 10) == 0) return 0;
    const char *p = line;
    for (int c = 0; c < 3; c++) {
        p = strchr(p, ',');
        if (!p) return 0;
        p++;
    }
    if ((size_t)(p - line) >= size) return 0;
    snprintf(key, size, "%.*s", (int)(p - line - 1), line);
    return 1;
}

typedef struct fl_shard_file {
    int i, n;
    char name[256];
} fl_shard_file;

static int shard_cmp(const void *a, const void *b)
{
    const fl_shard_file *p = a, *q = b;
    if (p->n != q->n) return p->n < q->n ? -1 : 1;
    return p->i < q->i ? -1 : p->i > q->i;
}

/* --merge: append to dir/flutter_runs.csv every line of the shard run files
 * (flutter_runs.shard<i>of<n>.csv) whose signature, Mach number and U it lacks. 0 on success. */
int fl_merge_shards(const char *dir, int quiet)
{
    enum { MAX_SHARD_FILES = 4096 };
    fl_shard_file *sf = malloc(MAX_SHARD_FILES * sizeof *sf);
    fl_keys ks = {NULL, 0, 0};
    FILE *out = NULL;
    int rc = -1, n_files = 0;
    long added = 0;
    char path[4200], line[4096], key[512];
    DIR *d = opendir(dir);
    if (!sf || !d) {
        app_error("%s: %s", dir, sf ? strerror(errno) : "out of memory");
        goto done;
    }
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        int i = 0, n = 0, len = 0;
        if (sscanf(e->d_name, "flutter_runs.shard%dof%d.csv%n", &i, &n, &len) != 2 || len == 0 ||
            (size_t)len != strlen(e->d_name) || i < 1 || i > n || strlen(e->d_name) >= sizeof sf[0].name)
            continue;
        if (n_files == MAX_SHARD_FILES) {
            app_error("%s: more than %d shard run files", dir, MAX_SHARD_FILES);
            goto done;
        }
        sf[n_files].i = i;
        sf[n_files].n = n;
        snprintf(sf[n_files].name, sizeof sf[0].name, "%s", e->d_name);
        n_files++;
    }
    if (n_files == 0) {
        app_error("%s: no shard run files (flutter_runs.shard<i>of<n>.csv) to merge", dir);
        goto done;
    }
    qsort(sf, (size_t)n_files, sizeof *sf, shard_cmp);
    app_path(path, sizeof path, dir, RUNS_FILE);
    int need_header = 1, need_newline = 0;
    FILE *f = fopen(path, "r");
    if (f) {
        while (fgets(line, sizeof line, f)) {
            size_t len = strlen(line);
            need_header = 0;
            need_newline = len == 0 || line[len - 1] != '\n';
            if (line_key(line, key, sizeof key) && !keys_has(&ks, key) && keys_add(&ks, key) != 0) {
                fclose(f);
                app_error("out of memory");
                goto done;
            }
        }
        fclose(f);
    }
    out = fopen(path, "a");
    if (!out) {
        app_error("%s: cannot write: %s", path, strerror(errno));
        goto done;
    }
    if (need_newline) fputc('\n', out);
    if (need_header) fprintf(out, "%s\n", RUNS_HEADER);
    for (int s = 0; s < n_files; s++) {
        char sp[4200];
        app_path(sp, sizeof sp, dir, sf[s].name);
        f = fopen(sp, "r");
        if (!f) {
            app_error("%s: cannot read: %s", sp, strerror(errno));
            goto done;
        }
        while (fgets(line, sizeof line, f)) {
            if (!line_key(line, key, sizeof key) || keys_has(&ks, key)) continue;
            if (keys_add(&ks, key) != 0) {
                fclose(f);
                app_error("out of memory");
                goto done;
            }
            fputs(line, out);
            added++;
        }
        fclose(f);
    }
    if (fflush(out) != 0 || fsync(fileno(out)) != 0) {
        app_error("%s: cannot write: %s", path, strerror(errno));
        goto done;
    }
    if (!quiet)
        printf("aeroserv flutter: merged %ld new run(s) from %d shard run file(s) into %s\n", added, n_files, path);
    rc = 0;
done:
    if (out && fclose(out) != 0 && rc == 0) {
        app_error("%s: cannot write: %s", path, strerror(errno));
        rc = -1;
    }
    if (d) closedir(d);
    for (size_t i = 0; i < ks.n; i++) free(ks.k[i]);
    free(ks.k);
    free(sf);
    return rc;
}

