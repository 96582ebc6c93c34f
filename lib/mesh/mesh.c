/* Mesh builder: orientation, edges, median-dual metrics, boundary normals, markers,
 * wall ordering, quality, reverse Cuthill-McKee renumbering; public getters. */
#include "mesh_internal.h"

#include <ctype.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define MAX_REPORTED 8

static int cell_nv(int type) { return type == AEROSERV_CELL_QUAD ? 4 : 3; }

static double tri_area2(const double *x, const double *y, int a, int b, int c)
{
    return (x[b] - x[a]) * (y[c] - y[a]) - (x[c] - x[a]) * (y[b] - y[a]);
}

/* Twice the signed area of a cell; for quads also the smallest corner-triangle area
 * (non-positive means not strictly convex). */
static double cell_area2(const double *x, const double *y, const int *cn, int nv, double *min_corner)
{
    if (nv == 3) {
        double a = tri_area2(x, y, cn[0], cn[1], cn[2]);
        *min_corner = a;
        return a;
    }
    double s = 0.0;
    for (int k = 0; k < 4; k++) {
        int a = cn[k], b = cn[(k + 1) % 4];
        s += x[a] * y[b] - x[b] * y[a];
    }
    double m = INFINITY;
    for (int k = 0; k < 4; k++) {
        double t = tri_area2(x, y, cn[k], cn[(k + 1) % 4], cn[(k + 2) % 4]);
        if (t < m) m = t;
    }
    *min_corner = m;
    return s;
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

static uint64_t edge_key(int a, int b)
{
    uint32_t i = (uint32_t)(a < b ? a : b), j = (uint32_t)(a < b ? b : a);
    return ((uint64_t)i << 32) | j;
}

static long find_edge(const uint64_t *keys, size_t ne, uint64_t k)
{
    size_t lo = 0, hi = ne;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (keys[mid] < k)
            lo = mid + 1;
        else
            hi = mid;
    }
    return (lo < ne && keys[lo] == k) ? (long)lo : -1;
}

/* Sorted unique edge keys of the cells. */
static aeroserv_status collect_edges(aeroserv__err *e, const aeroserv__rawmesh *r, uint64_t **keys_out,
                                     size_t *ne_out)
{
    size_t cap = 0;
    for (size_t c = 0; c < r->nc; c++) cap += (size_t)cell_nv(r->cell_type[c]);
    uint64_t *k = aeroserv__malloc_array(cap, sizeof *k);
    if (!k) return aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "mesh: out of memory (edges)");
    size_t n = 0;
    for (size_t c = 0; c < r->nc; c++) {
        const int *cn = r->cell_nodes + 4 * c;
        int nv = cell_nv(r->cell_type[c]);
        for (int v = 0; v < nv; v++) k[n++] = edge_key(cn[v], cn[(v + 1) % nv]);
    }
    qsort(k, n, sizeof *k, cmp_u64);
    size_t m = 0;
    for (size_t i = 0; i < n; i++)
        if (m == 0 || k[i] != k[m - 1]) k[m++] = k[i];
    *keys_out = k;
    *ne_out = m;
    return AEROSERV_OK;
}

/* Reverse Cuthill-McKee: perm[new] = old. */
static aeroserv_status rcm_order(aeroserv__err *e, size_t nn, const uint64_t *keys, size_t ne, int *perm)
{
    int *deg = aeroserv__calloc_array(nn + 1, sizeof *deg);
    int *start = aeroserv__malloc_array(nn + 1, sizeof *start);
    int *adj = aeroserv__malloc_array(2 * ne, sizeof *adj);
    int *level = aeroserv__malloc_array(nn, sizeof *level);
    int *queue = aeroserv__malloc_array(nn, sizeof *queue);
    unsigned char *done = aeroserv__calloc_array(nn, 1);
    aeroserv_status st = AEROSERV_OK;
    if (!deg || !start || !adj || !level || !queue || !done) {
        st = aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "mesh: out of memory (renumbering)");
        goto out;
    }
    for (size_t k = 0; k < ne; k++) {
        deg[keys[k] >> 32]++;
        deg[keys[k] & 0xffffffffu]++;
    }
    start[0] = 0;
    for (size_t i = 0; i < nn; i++) start[i + 1] = start[i] + deg[i];
    for (size_t i = 0; i < nn; i++) deg[i] = 0;
    for (size_t k = 0; k < ne; k++) {
        int a = (int)(keys[k] >> 32), b = (int)(keys[k] & 0xffffffffu);
        adj[start[a] + deg[a]++] = b;
        adj[start[b] + deg[b]++] = a;
    }
    /* neighbours by increasing degree (insertion sort: degrees are small) */
    for (size_t i = 0; i < nn; i++) {
        int *l = adj + start[i];
        int n = deg[i];
        for (int p = 1; p < n; p++) {
            int v = l[p], q = p - 1;
            while (q >= 0 && (deg[l[q]] > deg[v] || (deg[l[q]] == deg[v] && l[q] > v))) {
                l[q + 1] = l[q];
                q--;
            }
            l[q + 1] = v;
        }
    }
    size_t filled = 0;
    for (size_t seed = 0; seed < nn; seed++) {
        if (done[seed]) continue;
        /* pseudo-peripheral start: repeat BFS from the farthest, lowest-degree node */
        int root = (int)seed;
        int best_depth = -1;
        for (int it = 0; it < 4; it++) {
            size_t qh = 0, qt = 0;
            queue[qt++] = root;
            level[root] = 0;
            done[root] = 2;
            int far = root, depth = 0;
            while (qh < qt) {
                int v = queue[qh++];
                if (level[v] > depth || (level[v] == depth && deg[v] < deg[far])) {
                    depth = level[v];
                    far = v;
                }
                for (int p = start[v]; p < start[v + 1]; p++) {
                    int w = adj[p];
                    if (done[w] != 2) {
                        done[w] = 2;
                        level[w] = level[v] + 1;
                        queue[qt++] = w;
                    }
                }
            }
            for (size_t q = 0; q < qt; q++) done[queue[q]] = 0;
            if (depth <= best_depth) break;
            best_depth = depth;
            root = far;
        }
        size_t qh = filled, qt = filled;
        perm[qt++] = root;
        done[root] = 1;
        while (qh < qt) {
            int v = perm[qh++];
            for (int p = start[v]; p < start[v + 1]; p++) {
                int w = adj[p];
                if (!done[w]) {
                    done[w] = 1;
                    perm[qt++] = w;
                }
            }
        }
        /* reverse this component */
        for (size_t a = filled, b = qt - 1; a < b; a++, b--) {
            int t = perm[a];
            perm[a] = perm[b];
            perm[b] = t;
        }
        filled = qt;
    }
out:
    free(deg);
    free(start);
    free(adj);
    free(level);
    free(queue);
    free(done);
    return st;
}

static aeroserv_status apply_permutation(aeroserv__err *e, aeroserv__rawmesh *r, const int *perm,
                                         int *orig_id)
{
    size_t nn = r->nn;
    int *inv = aeroserv__malloc_array(nn, sizeof *inv);
    double *x = aeroserv__malloc_array(nn, sizeof *x);
    double *y = aeroserv__malloc_array(nn, sizeof *y);
    int *oid = aeroserv__malloc_array(nn, sizeof *oid);
    if (!inv || !x || !y || !oid) {
        free(inv);
        free(x);
        free(y);
        free(oid);
        return aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "mesh: out of memory (renumbering)");
    }
    for (size_t i = 0; i < nn; i++) {
        inv[perm[i]] = (int)i;
        x[i] = r->x[perm[i]];
        y[i] = r->y[perm[i]];
        oid[i] = orig_id[perm[i]];
    }
    memcpy(orig_id, oid, nn * sizeof *oid);
    free(oid);
    free(r->x);
    free(r->y);
    r->x = x;
    r->y = y;
    for (size_t c = 0; c < 4 * r->nc; c++)
        if (r->cell_nodes[c] >= 0) r->cell_nodes[c] = inv[r->cell_nodes[c]];
    for (size_t f = 0; f < 2 * r->nbf; f++) r->bf_nodes[f] = inv[r->bf_nodes[f]];
    free(inv);
    return AEROSERV_OK;
}

/* Cells sorted by their smallest node id, for locality of the cell loops. */
typedef struct cell_sort { int key, idx; } cell_sort;
static int cmp_cell(const void *a, const void *b)
{
    const cell_sort *p = a, *q = b;
    if (p->key != q->key) return (p->key > q->key) - (p->key < q->key);
    return (p->idx > q->idx) - (p->idx < q->idx);
}

static aeroserv_status sort_cells(aeroserv__err *e, aeroserv__rawmesh *r)
{
    cell_sort *s = aeroserv__malloc_array(r->nc, sizeof *s);
    int *t = aeroserv__malloc_array(r->nc, sizeof *t);
    int *cn = aeroserv__malloc_array(4 * r->nc, sizeof *cn);
    long *ln = aeroserv__malloc_array(r->nc, sizeof *ln);
    if (!s || !t || !cn || !ln) {
        free(s);
        free(t);
        free(cn);
        free(ln);
        return aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "mesh: out of memory");
    }
    for (size_t c = 0; c < r->nc; c++) {
        const int *q = r->cell_nodes + 4 * c;
        int m = q[0];
        for (int v = 1; v < cell_nv(r->cell_type[c]); v++)
            if (q[v] < m) m = q[v];
        s[c].key = m;
        s[c].idx = (int)c;
    }
    qsort(s, r->nc, sizeof *s, cmp_cell);
    for (size_t c = 0; c < r->nc; c++) {
        size_t o = (size_t)s[c].idx;
        t[c] = r->cell_type[o];
        memcpy(cn + 4 * c, r->cell_nodes + 4 * o, 4 * sizeof *cn);
        ln[c] = r->cell_line ? r->cell_line[o] : 0;
    }
    free(s);
    free(r->cell_type);
    free(r->cell_nodes);
    free(r->cell_line);
    r->cell_type = t;
    r->cell_nodes = cn;
    r->cell_line = ln;
    return AEROSERV_OK;
}

static int name_in_list(const char *name, const char *list)
{
    size_t n = strlen(name);
    const char *p = list;
    while (*p) {
        while (*p == ',' || *p == ' ' || *p == '\t') p++;
        const char *q = p;
        while (*q && *q != ',') q++;
        const char *end = q;
        while (end > p && (end[-1] == ' ' || end[-1] == '\t')) end--;
        if ((size_t)(end - p) == n) {
            size_t i = 0;
            while (i < n && tolower((unsigned char)p[i]) == tolower((unsigned char)name[i])) i++;
            if (i == n) return 1;
        }
        p = q;
    }
    return 0;
}

/* Every name of `list` must be a marker. */
static aeroserv_status check_list(aeroserv__err *e, const aeroserv__rawmesh *r, const char *list,
                                  const char *what)
{
    const char *p = list;
    while (*p) {
        while (*p == ',' || *p == ' ' || *p == '\t') p++;
        if (!*p) break;
        const char *q = p;
        while (*q && *q != ',') q++;
        const char *end = q;
        while (end > p && (end[-1] == ' ' || end[-1] == '\t')) end--;
        char name[AEROSERV__MARKER_NAME_MAX];
        size_t n = (size_t)(end - p);
        if (n >= sizeof name) n = sizeof name - 1;
        memcpy(name, p, n);
        name[n] = '\0';
        int found = 0;
        for (size_t m = 0; m < r->nmark; m++)
            if (name_in_list(r->marker_names[m], name)) found = 1;
        if (!found) {
            char have[256] = "";
            for (size_t m = 0; m < r->nmark; m++) {
                size_t l = strlen(have);
                snprintf(have + l, sizeof have - l, "%s%s", m ? ", " : "", r->marker_names[m]);
            }
            return aeroserv__fail(e, AEROSERV_ERR_BAD_MESH, "%s: unknown marker '%s' in %s (the mesh has: %s)",
                                  r->fname ? r->fname : "mesh", name, what, have);
        }
        p = q;
    }
    return AEROSERV_OK;
}

static aeroserv_status map_markers(aeroserv__err *e, const aeroserv__rawmesh *r,
                                   const aeroserv__build_opts *o, aeroserv__marker *mk)
{
    const char *wl = (o && o->wall_markers && *o->wall_markers) ? o->wall_markers : NULL;
    const char *fl = (o && o->farfield_markers && *o->farfield_markers) ? o->farfield_markers : NULL;
    aeroserv_status st;
    if (wl && (st = check_list(e, r, wl, "wall_markers")) != AEROSERV_OK) return st;
    if (fl && (st = check_list(e, r, fl, "farfield_markers")) != AEROSERV_OK) return st;
    for (size_t m = 0; m < r->nmark; m++) {
        const char *nm = r->marker_names[m];
        snprintf(mk[m].name, sizeof mk[m].name, "%s", nm);
        int w = name_in_list(nm, wl ? wl : "airfoil,wall,body");
        int f = name_in_list(nm, fl ? fl : "farfield,far_field,far,inlet_outlet");
        if (w && f)
            return aeroserv__fail(e, AEROSERV_ERR_BAD_MESH,
                                  "%s: marker '%s' is mapped both to the wall and to the far field",
                                  r->fname ? r->fname : "mesh", nm);
        mk[m].bc = w ? AEROSERV_BC_WALL : f ? AEROSERV_BC_FARFIELD : AEROSERV_BC_NONE;
        mk[m].n_faces = 0;
    }
    return AEROSERV_OK;
}

void aeroserv_mesh_destroy(aeroserv_mesh *m)
{
    if (!m) return;
    free(m->x);
    free(m->y);
    free(m->cell_type);
    free(m->cell_nodes);
    free(m->edge);
    free(m->cell_edge);
    free(m->enx);
    free(m->eny);
    free(m->vol);
    free(m->bf_nodes);
    free(m->bf_marker);
    free(m->bfnx);
    free(m->bfny);
    free(m->bnx);
    free(m->bny);
    free(m->markers);
    free(m->wall);
    free(m->far);
    free(m->orig_id);
    free(m);
}

/* Order wall nodes from the trailing edge counter-clockwise around the section. */
static void order_wall(aeroserv_mesh *m)
{
    size_t nn = m->nn;
    int *succ = aeroserv__malloc_array(nn, sizeof *succ);
    unsigned char *on = aeroserv__calloc_array(nn, 1);
    m->wall = NULL;
    m->nwall = 0;
    if (!succ || !on) goto out;
    for (size_t i = 0; i < nn; i++) succ[i] = -1;
    size_t nw = 0, bad = 0;
    for (size_t f = 0; f < m->nbf; f++) {
        if (m->markers[m->bf_marker[f]].bc != AEROSERV_BC_WALL) continue;
        int a = m->bf_nodes[2 * f], b = m->bf_nodes[2 * f + 1];
        /* domain on the left of a->b: the body is traversed clockwise; CCW is b->a */
        if (succ[b] != -1) bad = 1;
        succ[b] = a;
        if (!on[a]) { on[a] = 1; nw++; }
        if (!on[b]) { on[b] = 1; nw++; }
    }
    if (nw == 0 || bad) goto out;
    int te = -1;
    for (size_t i = 0; i < nn; i++) {
        if (!on[i]) continue;
        if (te < 0 || m->x[i] > m->x[te] ||
            (m->x[i] == m->x[te] && fabs(m->y[i]) < fabs(m->y[te])))
            te = (int)i;
    }
    int *w = aeroserv__malloc_array(nw, sizeof *w);
    if (!w) goto out;
    size_t k = 0;
    int v = te;
    do {
        if (k >= nw || v < 0) break;
        w[k++] = v;
        v = succ[v];
    } while (v != te);
    if (k == nw && v == te) {
        m->wall = w;
        m->nwall = nw;
    } else {
        free(w);
    }
out:
    free(succ);
    free(on);
}

aeroserv_status aeroserv__mesh_build(aeroserv__err *e, aeroserv__rawmesh *r,
                                     const aeroserv__build_opts *o, aeroserv_mesh **out)
{
    aeroserv_status st = AEROSERV_OK;
    *out = NULL;
    const char *fn = r->fname ? r->fname : "mesh";
    uint64_t *keys = NULL;
    int *perm = NULL, *ecount = NULL, *cell_of_edge = NULL;
    aeroserv_mesh *m = calloc(1, sizeof *m);
    if (!m) {
        st = aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "mesh: out of memory");
        goto fail;
    }
    m->err = *e;
    aeroserv__err_clear(&m->err);
    if (r->nn < 3 || r->nc < 1) {
        st = aeroserv__fail(e, AEROSERV_ERR_BAD_MESH, "%s: mesh has %zu nodes and %zu cells", fn,
                            r->nn, r->nc);
        goto fail;
    }
    if (r->nn > (size_t)INT32_MAX / 2 || r->nc > (size_t)INT32_MAX / 4) {
        st = aeroserv__fail(e, AEROSERV_ERR_OUT_OF_RANGE, "%s: mesh too large", fn);
        goto fail;
    }
    for (size_t c = 0; c < r->nc; c++) {
        int nv = cell_nv(r->cell_type[c]);
        for (int v = 0; v < nv; v++) {
            int id = r->cell_nodes[4 * c + (size_t)v];
            if (id < 0 || (size_t)id >= r->nn) {
                st = aeroserv__fail(e, AEROSERV_ERR_BAD_MESH, "%s: cell %zu: node %d out of range", fn, c, id);
                goto fail;
            }
        }
    }
    for (size_t i = 0; i < r->nn; i++) {
        if (!isfinite(r->x[i]) || !isfinite(r->y[i])) {
            st = aeroserv__fail(e, AEROSERV_ERR_BAD_MESH, "%s: node %zu: non-finite coordinate", fn, i);
            goto fail;
        }
    }
    /* ---- orientation: all clockwise is a convention and is flipped; a minority of
     *      clockwise, zero-area or non-convex cells is refused ---- */
    {
        size_t npos = 0, nneg = 0;
        for (size_t c = 0; c < r->nc; c++) {
            double mc;
            double a = cell_area2(r->x, r->y, r->cell_nodes + 4 * c, cell_nv(r->cell_type[c]), &mc);
            if (a > 0) npos++;
            else if (a < 0) nneg++;
        }
        if (nneg == r->nc) {
            for (size_t c = 0; c < r->nc; c++) {
                int *q = r->cell_nodes + 4 * c;
                int nv = cell_nv(r->cell_type[c]);
                for (int a = 0, b = nv - 1; a < b; a++, b--) {
                    int t = q[a];
                    q[a] = q[b];
                    q[b] = t;
                }
            }
            aeroserv__log(e, AEROSERV_LOG_INFO, "%s: all cells clockwise; reoriented", fn);
        }
        char list[320] = "";
        size_t nbad = 0;
        for (size_t c = 0; c < r->nc; c++) {
            double mc;
            double a = cell_area2(r->x, r->y, r->cell_nodes + 4 * c, cell_nv(r->cell_type[c]), &mc);
            if (!(a > 0) || !(mc > 0)) {
                if (nbad < MAX_REPORTED) {
                    size_t l = strlen(list);
                    if (r->cell_line && r->cell_line[c] > 0)
                        snprintf(list + l, sizeof list - l, "%s%zu (line %ld, area %.3g)", nbad ? ", " : "",
                                 c, r->cell_line[c], 0.5 * a);
                    else
                        snprintf(list + l, sizeof list - l, "%s%zu (area %.3g)", nbad ? ", " : "", c, 0.5 * a);
                }
                nbad++;
            }
        }
        if (nbad) {
            st = aeroserv__fail(e, AEROSERV_ERR_BAD_MESH, "%s: %zu inverted or degenerate cell%s: %s%s", fn, nbad,
                                nbad > 1 ? "s" : "", list, nbad > MAX_REPORTED ? ", ..." : "");
            goto fail;
        }
    }
    /* ---- renumbering ---- */
    m->orig_id = aeroserv__malloc_array(r->nn, sizeof *m->orig_id);
    if (!m->orig_id) {
        st = aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "mesh: out of memory");
        goto fail;
    }
    for (size_t i = 0; i < r->nn; i++) m->orig_id[i] = (int)i;
    size_t ne = 0;
    if ((st = collect_edges(e, r, &keys, &ne)) != AEROSERV_OK) goto fail;
    if (!o || o->renumber) {
        perm = aeroserv__malloc_array(r->nn, sizeof *perm);
        if (!perm) {
            st = aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "mesh: out of memory");
            goto fail;
        }
        if ((st = rcm_order(e, r->nn, keys, ne, perm)) != AEROSERV_OK) goto fail;
        if ((st = apply_permutation(e, r, perm, m->orig_id)) != AEROSERV_OK) goto fail;
        free(keys);
        keys = NULL;
        if ((st = collect_edges(e, r, &keys, &ne)) != AEROSERV_OK) goto fail;
    }
    if ((st = sort_cells(e, r)) != AEROSERV_OK) goto fail;

    /* ---- take ownership of the arrays ---- */
    m->nn = r->nn;
    m->nc = r->nc;
    m->ne = ne;
    m->x = r->x;
    m->y = r->y;
    m->cell_type = r->cell_type;
    m->cell_nodes = r->cell_nodes;
    r->x = r->y = NULL;
    r->cell_type = r->cell_nodes = NULL;
    for (size_t c = 0; c < m->nc; c++) {
        if (m->cell_type[c] == AEROSERV_CELL_QUAD) m->nquad++;
        else m->ntri++;
    }
    m->edge = aeroserv__malloc_array(2 * ne, sizeof *m->edge);
    m->cell_edge = aeroserv__malloc_array(4 * m->nc, sizeof *m->cell_edge);
    m->enx = aeroserv__calloc_array(ne, sizeof *m->enx);
    m->eny = aeroserv__calloc_array(ne, sizeof *m->eny);
    m->vol = aeroserv__calloc_array(m->nn, sizeof *m->vol);
    ecount = aeroserv__calloc_array(ne, sizeof *ecount);
    cell_of_edge = aeroserv__malloc_array(ne, sizeof *cell_of_edge);
    if (!m->edge || !m->cell_edge || !m->enx || !m->eny || !m->vol || !ecount || !cell_of_edge) {
        st = aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "mesh: out of memory");
        goto fail;
    }
    for (size_t k = 0; k < ne; k++) {
        m->edge[2 * k] = (int)(keys[k] >> 32);
        m->edge[2 * k + 1] = (int)(keys[k] & 0xffffffffu);
    }
    /* ---- median-dual metrics, in coordinates local to each cell's first node so that
     *      round-off scales with the cell, not with the distance from the origin ---- */
    for (size_t c = 0; c < m->nc; c++) {
        const int *cn = m->cell_nodes + 4 * c;
        int nv = cell_nv(m->cell_type[c]);
        double lx[4], ly[4], gx = 0, gy = 0;
        m->cell_edge[4 * c + 3] = -1;
        for (int v = 0; v < nv; v++) {
            lx[v] = m->x[cn[v]] - m->x[cn[0]];
            ly[v] = m->y[cn[v]] - m->y[cn[0]];
            gx += lx[v];
            gy += ly[v];
        }
        gx /= nv;
        gy /= nv;
        for (int v = 0; v < nv; v++) {
            int vb = (v + 1) % nv, vp = (v + nv - 1) % nv;
            int a = cn[v], b = cn[vb];
            double mx = 0.5 * (lx[v] + lx[vb]), my = 0.5 * (ly[v] + ly[vb]);
            double tx = gx - mx, ty = gy - my;
            long k = find_edge(keys, ne, edge_key(a, b));
            m->cell_edge[4 * c + (size_t)v] = (int)k;
            double sgn = a < b ? 1.0 : -1.0;
            m->enx[k] += sgn * ty;
            m->eny[k] -= sgn * tx;
            ecount[k]++;
            cell_of_edge[k] = (int)c;
            /* dual sub-area of corner a: polygon a, mid(a,b), G, mid(p,a), relative to a */
            double ax = lx[v], ay = ly[v];
            double qx[3] = {mx - ax, gx - ax, 0.5 * (lx[vp] - lx[v])};
            double qy[3] = {my - ay, gy - ay, 0.5 * (ly[vp] - ly[v])};
            m->vol[a] += 0.5 * ((qx[0] * qy[1] - qx[1] * qy[0]) + (qx[1] * qy[2] - qx[2] * qy[1]));
        }
    }
    for (size_t k = 0; k < ne; k++) {
        if (ecount[k] > 2) {
            st = aeroserv__fail(e, AEROSERV_ERR_BAD_MESH, "%s: edge (%d, %d) is shared by %d cells", fn,
                                m->orig_id[m->edge[2 * k]], m->orig_id[m->edge[2 * k + 1]], ecount[k]);
            goto fail;
        }
    }
    /* ---- boundary faces ---- */
    m->nbf = r->nbf;
    m->nmark = r->nmark;
    m->bf_nodes = r->bf_nodes;
    m->bf_marker = r->bf_marker;
    r->bf_nodes = r->bf_marker = NULL;
    m->markers = aeroserv__calloc_array(m->nmark, sizeof *m->markers);
    m->bfnx = aeroserv__malloc_array(m->nbf, sizeof *m->bfnx);
    m->bfny = aeroserv__malloc_array(m->nbf, sizeof *m->bfny);
    m->bnx = aeroserv__calloc_array(m->nn, sizeof *m->bnx);
    m->bny = aeroserv__calloc_array(m->nn, sizeof *m->bny);
    if (!m->markers || !m->bfnx || !m->bfny || !m->bnx || !m->bny) {
        st = aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "mesh: out of memory");
        goto fail;
    }
    if ((st = map_markers(e, r, o, m->markers)) != AEROSERV_OK) goto fail;
    for (size_t f = 0; f < m->nbf; f++) {
        int a = m->bf_nodes[2 * f], b = m->bf_nodes[2 * f + 1];
        if (m->bf_marker[f] < 0 || (size_t)m->bf_marker[f] >= m->nmark || a < 0 || b < 0 ||
            (size_t)a >= m->nn || (size_t)b >= m->nn) {
            st = aeroserv__fail(e, AEROSERV_ERR_BAD_MESH, "%s: boundary face %zu is malformed", fn, f);
            goto fail;
        }
        long k = find_edge(keys, ne, edge_key(a, b));
        if (k >= 0 && ecount[k] == 3) {
            st = aeroserv__fail(e, AEROSERV_ERR_BAD_MESH, "%s: boundary face (%d, %d) appears twice", fn,
                                m->orig_id[a], m->orig_id[b]);
            goto fail;
        }
        if (k < 0 || ecount[k] != 1) {
            st = aeroserv__fail(e, AEROSERV_ERR_BAD_MESH,
                                "%s: boundary face (%d, %d) of marker '%s' is %s", fn, m->orig_id[a],
                                m->orig_id[b], m->markers[m->bf_marker[f]].name,
                                k < 0 ? "not an edge of any cell" : "an interior edge");
            goto fail;
        }
        ecount[k] = 3; /* marked: covered by a face */
        /* orient as in the cell (CCW): domain on the left */
        const int *cn = m->cell_nodes + 4 * (size_t)cell_of_edge[k];
        int nv = cell_nv(m->cell_type[cell_of_edge[k]]);
        int fwd = 0;
        for (int v = 0; v < nv; v++)
            if (cn[v] == a && cn[(v + 1) % nv] == b) fwd = 1;
        if (!fwd) {
            m->bf_nodes[2 * f] = b;
            m->bf_nodes[2 * f + 1] = a;
            int t = a;
            a = b;
            b = t;
        }
        double dx = m->x[b] - m->x[a], dy = m->y[b] - m->y[a];
        m->bfnx[f] = dy;
        m->bfny[f] = -dx;
        m->bnx[a] += 0.5 * dy;
        m->bny[a] -= 0.5 * dx;
        m->bnx[b] += 0.5 * dy;
        m->bny[b] -= 0.5 * dx;
        m->markers[m->bf_marker[f]].n_faces++;
    }
    for (size_t k = 0; k < ne; k++) {
        if (ecount[k] == 1) {
            int oa = m->orig_id[m->edge[2 * k]], ob = m->orig_id[m->edge[2 * k + 1]];
            st = aeroserv__fail(e, AEROSERV_ERR_BAD_MESH, "%s: boundary edge (%d, %d) belongs to no marker", fn,
                                oa < ob ? oa : ob, oa < ob ? ob : oa);
            goto fail;
        }
    }
    /* ---- wall ordering and far-field nodes ---- */
    order_wall(m);
    {
        unsigned char *on = aeroserv__calloc_array(m->nn, 1);
        if (!on) {
            st = aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "mesh: out of memory");
            goto fail;
        }
        for (size_t f = 0; f < m->nbf; f++)
            if (m->markers[m->bf_marker[f]].bc == AEROSERV_BC_FARFIELD)
                on[m->bf_nodes[2 * f]] = on[m->bf_nodes[2 * f + 1]] = 1;
        for (size_t i = 0; i < m->nn; i++) m->nfar += on[i];
        m->far = aeroserv__malloc_array(m->nfar, sizeof *m->far);
        if (!m->far) {
            free(on);
            st = aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "mesh: out of memory");
            goto fail;
        }
        size_t k = 0;
        for (size_t i = 0; i < m->nn; i++)
            if (on[i]) m->far[k++] = (int)i;
        /* wall nodes count even if not a single loop */
        memset(on, 0, m->nn);
        size_t nw = 0;
        for (size_t f = 0; f < m->nbf; f++)
            if (m->markers[m->bf_marker[f]].bc == AEROSERV_BC_WALL) {
                for (int s = 0; s < 2; s++) {
                    int v = m->bf_nodes[2 * f + (size_t)s];
                    if (!on[v]) { on[v] = 1; nw++; }
                }
            }
        if (!m->wall) m->nwall = nw;
        /* ---- quality ---- */
        aeroserv_mesh_quality *q = &m->q;
        q->min_area = INFINITY;
        q->max_area = 0;
        q->min_edge = INFINITY;
        q->max_edge = 0;
        q->max_aspect = 0;
        q->min_angle_deg = 180;
        q->domain_area = 0;
        q->wall_min_height = INFINITY;
        for (size_t c = 0; c < m->nc; c++) {
            const int *cn = m->cell_nodes + 4 * c;
            int nv = cell_nv(m->cell_type[c]);
            double mc;
            double a = 0.5 * cell_area2(m->x, m->y, cn, nv, &mc);
            if (a < q->min_area) q->min_area = a;
            if (a > q->max_area) q->max_area = a;
            q->domain_area += a;
            double lmax = 0;
            for (int v = 0; v < nv; v++) {
                int i0 = cn[(v + nv - 1) % nv], i1 = cn[v], i2 = cn[(v + 1) % nv];
                double ax = m->x[i0] - m->x[i1], ay = m->y[i0] - m->y[i1];
                double bx = m->x[i2] - m->x[i1], by = m->y[i2] - m->y[i1];
                double l2 = bx * bx + by * by;
                if (l2 > lmax) lmax = l2;
                double ang = atan2(fabs(ax * by - ay * bx), ax * bx + ay * by) * (180.0 / 3.14159265358979323846);
                if (ang < q->min_angle_deg) q->min_angle_deg = ang;
            }
            double asp = lmax / (2.0 * a);
            if (nv == 4) asp = lmax / a; /* square: 1 */
            if (asp > q->max_aspect) q->max_aspect = asp;
        }
        for (size_t k2 = 0; k2 < ne; k2++) {
            int a = m->edge[2 * k2], b = m->edge[2 * k2 + 1];
            double l = hypot(m->x[b] - m->x[a], m->y[b] - m->y[a]);
            if (l < q->min_edge) q->min_edge = l;
            if (l > q->max_edge) q->max_edge = l;
            if (on[a] != on[b] && l < q->wall_min_height) q->wall_min_height = l;
        }
        if (!isfinite(q->wall_min_height)) q->wall_min_height = 0;
        q->n_inverted = 0;
        free(on);
    }
    free(keys);
    free(perm);
    free(ecount);
    free(cell_of_edge);
    aeroserv__rawmesh_free(r);
    *out = m;
    return AEROSERV_OK;
fail:
    free(keys);
    free(perm);
    free(ecount);
    free(cell_of_edge);
    aeroserv__rawmesh_free(r);
    aeroserv_mesh_destroy(m);
    return st;
}

/* ---------------------------------------------------------------- public API */

void aeroserv_mesh_read_params_init(aeroserv_mesh_read_params *p)
{
    if (!p) return;
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
    p->format = AEROSERV_MESH_FORMAT_AUTO;
    p->renumber = 1;
}

static int ends_with(const char *s, const char *suf)
{
    size_t n = strlen(s), k = strlen(suf);
    if (k > n) return 0;
    for (size_t i = 0; i < k; i++)
        if (tolower((unsigned char)s[n - k + i]) != tolower((unsigned char)suf[i])) return 0;
    return 1;
}

aeroserv_status aeroserv_mesh_create_from_file(const aeroserv_mesh_read_params *p, aeroserv_mesh **out)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = NULL;
    if (!p || p->struct_size < offsetof(aeroserv_mesh_read_params, error_text_size) + sizeof(size_t)) {
        return AEROSERV_ERR_INVALID_ARG;
    }
    aeroserv__err_init(&e, p->log, p->log_user);
    aeroserv_status st;
    if (!p->path) {
        st = aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "mesh: no path given");
        aeroserv__export_error(&e, p->error_text, p->error_text_size);
        return st;
    }
    aeroserv_mesh_format fmt = p->format;
    if (fmt == AEROSERV_MESH_FORMAT_AUTO) {
        if (ends_with(p->path, ".su2")) fmt = AEROSERV_MESH_FORMAT_SU2;
        else if (ends_with(p->path, ".msh")) fmt = AEROSERV_MESH_FORMAT_GMSH;
        else {
            st = aeroserv__fail(&e, AEROSERV_ERR_UNSUPPORTED,
                                "%s: unknown mesh format (extension not .su2 or .msh; set the format)", p->path);
            aeroserv__export_error(&e, p->error_text, p->error_text_size);
            return st;
        }
    }
    if (fmt != AEROSERV_MESH_FORMAT_SU2 && fmt != AEROSERV_MESH_FORMAT_GMSH) {
        st = aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "mesh: format %d unknown", (int)fmt);
        aeroserv__export_error(&e, p->error_text, p->error_text_size);
        return st;
    }
    char *buf = NULL;
    size_t len = 0;
    st = aeroserv__read_file(&e, p->path, &buf, &len);
    if (st == AEROSERV_OK) {
        aeroserv__rawmesh raw;
        memset(&raw, 0, sizeof raw);
        st = fmt == AEROSERV_MESH_FORMAT_SU2 ? aeroserv__su2_parse(&e, buf, len, p->path, &raw)
                                             : aeroserv__gmsh_parse(&e, buf, len, p->path, &raw);
        free(buf);
        if (st == AEROSERV_OK) {
            raw.fname = p->path;
            aeroserv__build_opts o = {p->wall_markers, p->farfield_markers, p->renumber};
            st = aeroserv__mesh_build(&e, &raw, &o, out);
        }
    }
    if (st != AEROSERV_OK) aeroserv__export_error(&e, p->error_text, p->error_text_size);
    return st;
}

const char *aeroserv_mesh_last_error(const aeroserv_mesh *m) { return m ? m->err.text : ""; }

#define CHECK_OUT(m, cnt, n)                                                                          \
    do {                                                                                              \
        if (!(m)) return AEROSERV_ERR_INVALID_ARG;                                                    \
        if ((n) != (cnt))                                                                             \
            return aeroserv__fail(&((aeroserv_mesh *)(m))->err, AEROSERV_ERR_SIZE_MISMATCH,           \
                                  "%s: array of %zu entries given, %zu needed", __func__, (size_t)(n), \
                                  (size_t)(cnt));                                                     \
    } while (0)

aeroserv_status aeroserv_mesh_get_counts(const aeroserv_mesh *m, aeroserv_mesh_counts *c)
{
    if (!m || !c) return AEROSERV_ERR_INVALID_ARG;
    c->n_nodes = m->nn;
    c->n_cells = m->nc;
    c->n_triangles = m->ntri;
    c->n_quads = m->nquad;
    c->n_edges = m->ne;
    c->n_boundary_faces = m->nbf;
    c->n_wall_nodes = m->nwall;
    c->n_farfield_nodes = m->nfar;
    c->n_markers = m->nmark;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_mesh_get_quality(const aeroserv_mesh *m, aeroserv_mesh_quality *q)
{
    if (!m || !q) return AEROSERV_ERR_INVALID_ARG;
    *q = m->q;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_mesh_get_coords(const aeroserv_mesh *m, double *x, double *y, size_t n)
{
    CHECK_OUT(m, m->nn, n);
    if (x) memcpy(x, m->x, n * sizeof *x);
    if (y) memcpy(y, m->y, n * sizeof *y);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_mesh_get_dual_areas(const aeroserv_mesh *m, double *a, size_t n)
{
    CHECK_OUT(m, m->nn, n);
    if (!a) return AEROSERV_ERR_INVALID_ARG;
    memcpy(a, m->vol, n * sizeof *a);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_mesh_get_edges(const aeroserv_mesh *m, int *nodes, double *nx, double *ny, size_t n)
{
    CHECK_OUT(m, m->ne, n);
    if (nodes) memcpy(nodes, m->edge, 2 * n * sizeof *nodes);
    if (nx) memcpy(nx, m->enx, n * sizeof *nx);
    if (ny) memcpy(ny, m->eny, n * sizeof *ny);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_mesh_get_cells(const aeroserv_mesh *m, int *type, int *nodes, size_t n)
{
    CHECK_OUT(m, m->nc, n);
    if (type) memcpy(type, m->cell_type, n * sizeof *type);
    if (nodes) memcpy(nodes, m->cell_nodes, 4 * n * sizeof *nodes);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_mesh_get_boundary_faces(const aeroserv_mesh *m, int *nodes, int *marker, double *nx,
                                                 double *ny, size_t n)
{
    CHECK_OUT(m, m->nbf, n);
    if (nodes) memcpy(nodes, m->bf_nodes, 2 * n * sizeof *nodes);
    if (marker) memcpy(marker, m->bf_marker, n * sizeof *marker);
    if (nx) memcpy(nx, m->bfnx, n * sizeof *nx);
    if (ny) memcpy(ny, m->bfny, n * sizeof *ny);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_mesh_get_node_boundary_normals(const aeroserv_mesh *m, double *nx, double *ny, size_t n)
{
    CHECK_OUT(m, m->nn, n);
    if (nx) memcpy(nx, m->bnx, n * sizeof *nx);
    if (ny) memcpy(ny, m->bny, n * sizeof *ny);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_mesh_get_wall_nodes(const aeroserv_mesh *m, int *ids, size_t n)
{
    CHECK_OUT(m, m->nwall, n);
    if (!m->wall)
        return AEROSERV_ERR_BAD_MESH; /* a const call records no message: const calls may run concurrently */
    if (ids) memcpy(ids, m->wall, n * sizeof *ids);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_mesh_get_marker(const aeroserv_mesh *m, size_t index, const char **name,
                                         aeroserv_bc *bc, size_t *n_faces)
{
    if (!m) return AEROSERV_ERR_INVALID_ARG;
    if (index >= m->nmark)
        return AEROSERV_ERR_OUT_OF_RANGE; /* a const call records no message: const calls may run concurrently */
    if (name) *name = m->markers[index].name;
    if (bc) *bc = m->markers[index].bc;
    if (n_faces) *n_faces = m->markers[index].n_faces;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_mesh_get_original_ids(const aeroserv_mesh *m, int *ids, size_t n)
{
    CHECK_OUT(m, m->nn, n);
    if (!ids) return AEROSERV_ERR_INVALID_ARG;
    memcpy(ids, m->orig_id, n * sizeof *ids);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_mesh_write_su2(aeroserv_mesh *m, const char *path)
{
    if (!m || !path) return AEROSERV_ERR_INVALID_ARG;
    return aeroserv__su2_write(&m->err, m, path);
}
