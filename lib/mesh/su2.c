/* SU2 native mesh format, 2-D: reader (to a raw mesh) and writer (from a built mesh).
 *
 * Accepted: NDIME= 2; NELEM= n with triangles (5) and quadrilaterals (9); NPOIN= n
 * [n_domain] with "x y [index]" lines; NMARK= m and m blocks MARKER_TAG= / MARKER_ELEMS=
 * of 2-node lines (3). '%' starts a comment; blank lines, tabs and CRLF are tolerated;
 * the sections may come in any order. Unknown keywords are skipped together with the
 * data lines that follow them. */
#include "mesh_internal.h"

#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define SU2_LINE_MAX 4096
#define SU2_TOK_MAX 16
#define SU2_MARKERS_MAX 4096 /* more is surely not a 2-D airfoil mesh; keeps checks cheap */

enum { SU2_EOF = 0, SU2_KEY = 1, SU2_DATA = 2, SU2_ERROR = -1 };

typedef struct su2_reader {
    aeroserv__err *e;
    aeroserv__lexer lx;
    const char *fname;
    long total_lines;
    char line[SU2_LINE_MAX];
    char raw[SU2_LINE_MAX]; /* copy of the latest data line, for messages */
    /* keyword line */
    char *key, *val;
    /* data line */
    char *tok[SU2_TOK_MAX];
    int ntok;
    /* state */
    aeroserv__rawmesh *r;
    long ndime_line, nelem_line, npoin_line, nmark_line;
    long nmark_decl;
    size_t cap_bf, cap_mark;
    long *bf_line;
} su2_reader;

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t' || *s == '\r') s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r')) s[--n] = '\0';
    return s;
}

static long count_lines(const char *buf, size_t len)
{
    long n = 0;
    const char *p = buf, *end = buf + len;
    while (p < end) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        n++;
        if (!nl) break;
        p = nl + 1;
    }
    return n;
}

static size_t remaining_lines(const su2_reader *s)
{
    long rem = s->total_lines - s->lx.line;
    return rem > 0 ? (size_t)rem : 0;
}

/* Next line that is not blank or a comment: SU2_KEY (s->key, s->val), SU2_DATA
 * (s->tok, s->ntok), SU2_EOF, or SU2_ERROR (recorded). */
static int next_line(su2_reader *s)
{
    for (;;) {
        int r = aeroserv__lexer_next_line(&s->lx, s->line, sizeof s->line);
        if (r == 0) return SU2_EOF;
        if (r < 0) {
            aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                           "%s:%ld: line longer than %d characters or holding a NUL byte",
                           s->fname, s->lx.line, SU2_LINE_MAX - 1);
            return SU2_ERROR;
        }
        char *pc = strchr(s->line, '%');
        if (pc) *pc = '\0';
        char *t = trim(s->line);
        if (*t == '\0') continue;
        char *eq = strchr(t, '=');
        if (eq) {
            *eq = '\0';
            s->key = trim(t);
            s->val = trim(eq + 1);
            return SU2_KEY;
        }
        snprintf(s->raw, sizeof s->raw, "%s", t);
        s->ntok = aeroserv__split_tokens(t, s->tok, SU2_TOK_MAX);
        return SU2_DATA;
    }
}

/* A count such as "NELEM= 10216": one integer in [0, INT_MAX]. */
static aeroserv_status parse_count_token(su2_reader *s, const char *kw, const char *tok,
                                         long *out)
{
    *out = 0; /* defined on failure too */
    long v;
    if (aeroserv__parse_long(tok, &v) != 0 || v < 0 || v > INT_MAX)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: invalid %s= count '%.40s'",
                              s->fname, s->lx.line, kw, tok);
    *out = v;
    return AEROSERV_OK;
}

static aeroserv_status parse_count(su2_reader *s, const char *kw, long *out)
{
    *out = 0; /* defined on failure too */
    char copy[48], *tok[2];
    snprintf(copy, sizeof copy, "%s", s->val);
    int n = aeroserv__split_tokens(s->val, tok, 2);
    if (n != 1)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: invalid %s= count '%.40s'",
                              s->fname, s->lx.line, kw, copy);
    return parse_count_token(s, kw, tok[0], out);
}

static const char *su2_type_name(long t)
{
    switch (t) {
    case 3: return "line";
    case 5: return "triangle";
    case 9: return "quadrilateral";
    case 10: return "tetrahedron";
    case 12: return "hexahedron";
    case 13: return "prism";
    case 14: return "pyramid";
    default: return "unknown";
    }
}

/* Node index token of element/face `what` number k: an integer in [0, INT_MAX], and in
 * [0, NPOIN) when NPOIN is already known (otherwise checked at the end). */
static aeroserv_status parse_node(su2_reader *s, const char *what, size_t k, const char *tok,
                                  int *out)
{
    *out = 0; /* defined on failure too */
    long v;
    if (aeroserv__parse_long(tok, &v) != 0)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: %s %zu: invalid node index '%.40s'",
                              s->fname, s->lx.line, what, k, tok);
    int known = s->npoin_line > 0;
    if (v < 0 || v > INT_MAX || (known && (size_t)v >= s->r->nn)) {
        if (known)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: %s %zu: node index %ld out of range [0, %zu)",
                                  s->fname, s->lx.line, what, k, v, s->r->nn);
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: %s %zu: node index %ld out of range",
                              s->fname, s->lx.line, what, k, v);
    }
    *out = (int)v;
    return AEROSERV_OK;
}

static aeroserv_status section_short(su2_reader *s, int r, const char *kw, long decl_line,
                                     long want, size_t found, const char *what)
{
    if (r == SU2_EOF)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: unexpected end of file: expected %ld %s, found %zu",
                              s->fname, s->lx.line, want, what, found);
    return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                          "%s:%ld: expected %ld %s after %s= at line %ld, found %zu before '%.40s='",
                          s->fname, s->lx.line, want, what, kw, decl_line, found, s->key);
}

static aeroserv_status read_elements(su2_reader *s)
{
    aeroserv__rawmesh *r = s->r;
    long want;
    aeroserv_status st = parse_count(s, "NELEM", &want);
    if (st) return st;
    if (s->nelem_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: second NELEM= (first at line %ld)",
                              s->fname, s->lx.line, s->nelem_line);
    s->nelem_line = s->lx.line;
    /* never trust the header beyond what the rest of the file can hold */
    size_t cap = (size_t)want, rem = remaining_lines(s);
    if (cap > rem) cap = rem;
    r->cell_type = aeroserv__malloc_array(cap, sizeof *r->cell_type);
    r->cell_nodes = aeroserv__malloc_array(cap, 4 * sizeof *r->cell_nodes);
    r->cell_line = aeroserv__malloc_array(cap, sizeof *r->cell_line);
    if (!r->cell_type || !r->cell_nodes || !r->cell_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_NO_MEMORY, "%s:%ld: out of memory for %ld elements",
                              s->fname, s->lx.line, want);
    for (size_t k = 0; k < (size_t)want; k++) {
        int t = next_line(s);
        if (t == SU2_ERROR) return s->e->status;
        if (t != SU2_DATA) return section_short(s, t, "NELEM", s->nelem_line, want, k, "elements");
        if (k >= cap) /* cannot happen: each element takes a line */
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: too many elements",
                                  s->fname, s->lx.line);
        long type;
        if (aeroserv__parse_long(s->tok[0], &type) != 0)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: element %zu: invalid element type '%.40s'", s->fname,
                                  s->lx.line, k, s->tok[0]);
        int nv;
        if (type == 5)
            nv = 3;
        else if (type == 9)
            nv = 4;
        else
            return aeroserv__fail(s->e, AEROSERV_ERR_UNSUPPORTED,
                                  "%s:%ld: element %zu: unsupported element type %ld (%s); only "
                                  "5 (triangle) and 9 (quadrilateral) are read",
                                  s->fname, s->lx.line, k, type, su2_type_name(type));
        if (s->ntok != nv + 1 && s->ntok != nv + 2)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: element %zu: %s needs %d node indices and an optional "
                                  "index, found %d values",
                                  s->fname, s->lx.line, k, su2_type_name(type), nv, s->ntok - 1);
        if (s->ntok == nv + 2) {
            long idx;
            if (aeroserv__parse_long(s->tok[nv + 1], &idx) != 0)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: element %zu: invalid element index '%.40s'",
                                      s->fname, s->lx.line, k, s->tok[nv + 1]);
        }
        int *cn = r->cell_nodes + 4 * k;
        cn[3] = -1;
        for (int i = 0; i < nv; i++) {
            st = parse_node(s, "element", k, s->tok[1 + i], &cn[i]);
            if (st) return st;
            for (int j = 0; j < i; j++)
                if (cn[j] == cn[i])
                    return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                          "%s:%ld: element %zu: degenerate element: node %d "
                                          "appears twice",
                                          s->fname, s->lx.line, k, cn[i]);
        }
        r->cell_type[k] = nv == 3 ? AEROSERV_CELL_TRIANGLE : AEROSERV_CELL_QUAD;
        r->cell_line[k] = s->lx.line;
        r->nc = k + 1;
    }
    return AEROSERV_OK;
}

static aeroserv_status read_points(su2_reader *s)
{
    aeroserv__rawmesh *r = s->r;
    char copy[48], *tok[3];
    snprintf(copy, sizeof copy, "%s", s->val);
    int n = aeroserv__split_tokens(s->val, tok, 3);
    if (n < 1 || n > 2)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: invalid NPOIN= value '%.40s'",
                              s->fname, s->lx.line, copy);
    long want, ndom;
    aeroserv_status st = parse_count_token(s, "NPOIN", tok[0], &want);
    if (st) return st;
    if (n == 2 && (aeroserv__parse_long(tok[1], &ndom) != 0 || ndom < 0 || ndom > want))
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: invalid NPOIN= domain point count '%.40s'", s->fname,
                              s->lx.line, tok[1]);
    if (s->npoin_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: second NPOIN= (first at line %ld)",
                              s->fname, s->lx.line, s->npoin_line);
    long decl = s->lx.line;
    size_t cap = (size_t)want, rem = remaining_lines(s);
    if (cap > rem) cap = rem;
    r->x = aeroserv__malloc_array(cap, sizeof *r->x);
    r->y = aeroserv__malloc_array(cap, sizeof *r->y);
    if (!r->x || !r->y)
        return aeroserv__fail(s->e, AEROSERV_ERR_NO_MEMORY, "%s:%ld: out of memory for %ld points",
                              s->fname, s->lx.line, want);
    for (size_t k = 0; k < (size_t)want; k++) {
        int t = next_line(s);
        if (t == SU2_ERROR) return s->e->status;
        if (t != SU2_DATA) return section_short(s, t, "NPOIN", decl, want, k, "points");
        if (k >= cap)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: too many points", s->fname,
                                  s->lx.line);
        if (s->ntok != 2 && s->ntok != 3)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: point %zu: expected \"x y [index]\", found %d values",
                                  s->fname, s->lx.line, k, s->ntok);
        if (aeroserv__parse_double(s->tok[0], &r->x[k]) != 0)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: point %zu: invalid x coordinate '%.40s'", s->fname,
                                  s->lx.line, k, s->tok[0]);
        if (aeroserv__parse_double(s->tok[1], &r->y[k]) != 0)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: point %zu: invalid y coordinate '%.40s'", s->fname,
                                  s->lx.line, k, s->tok[1]);
        long idx;
        if (s->ntok == 3 && aeroserv__parse_long(s->tok[2], &idx) != 0)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: point %zu: invalid point index '%.40s'", s->fname,
                                  s->lx.line, k, s->tok[2]);
    }
    r->nn = (size_t)want;
    s->npoin_line = decl; /* from now on node indices are checked as they are read */
    return AEROSERV_OK;
}

static int same_name(const char *a, const char *b)
{
    for (;; a++, b++) {
        char ca = *a, cb = *b;
        if (ca >= 'A' && ca <= 'Z') ca = (char)(ca - 'A' + 'a');
        if (cb >= 'A' && cb <= 'Z') cb = (char)(cb - 'A' + 'a');
        if (ca != cb) return 0;
        if (!ca) return 1;
    }
}

static aeroserv_status read_marker(su2_reader *s)
{
    aeroserv__rawmesh *r = s->r;
    const char *name = s->val;
    size_t len = strlen(name);
    if (len == 0)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: empty MARKER_TAG= name", s->fname,
                              s->lx.line);
    if (len >= AEROSERV__MARKER_NAME_MAX)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: marker name '%.40s...' longer than %d characters", s->fname,
                              s->lx.line, name, AEROSERV__MARKER_NAME_MAX - 1);
    if (r->nmark >= SU2_MARKERS_MAX)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: more than %d markers", s->fname,
                              s->lx.line, SU2_MARKERS_MAX);
    for (size_t m = 0; m < r->nmark; m++)
        if (same_name(r->marker_names[m], name))
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: duplicate marker name '%s'",
                                  s->fname, s->lx.line, name);
    if (r->nmark == s->cap_mark) {
        size_t nc = s->cap_mark ? 2 * s->cap_mark : 4;
        void *p = aeroserv__realloc_array(r->marker_names, nc, sizeof *r->marker_names);
        if (!p)
            return aeroserv__fail(s->e, AEROSERV_ERR_NO_MEMORY, "%s:%ld: out of memory", s->fname,
                                  s->lx.line);
        r->marker_names = p;
        s->cap_mark = nc;
    }
    size_t mk = r->nmark;
    memcpy(r->marker_names[mk], name, len + 1);
    r->nmark++;
    long tag_line = s->lx.line;
    const char *mname = r->marker_names[mk];

    int t = next_line(s);
    if (t == SU2_ERROR) return s->e->status;
    if (t != SU2_KEY || strcmp(s->key, "MARKER_ELEMS") != 0)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: MARKER_TAG= %s at line %ld is not followed by MARKER_ELEMS=",
                              s->fname, s->lx.line, mname, tag_line);
    long want;
    aeroserv_status st = parse_count(s, "MARKER_ELEMS", &want);
    if (st) return st;
    long decl = s->lx.line;
    size_t rem = remaining_lines(s), add = (size_t)want < rem ? (size_t)want : rem;
    if (r->nbf + add > s->cap_bf) {
        size_t nc = s->cap_bf ? s->cap_bf : 16;
        while (nc < r->nbf + add) nc *= 2;
        int *bn = aeroserv__realloc_array(r->bf_nodes, nc, 2 * sizeof *bn);
        if (bn) r->bf_nodes = bn;
        int *bm = aeroserv__realloc_array(r->bf_marker, nc, sizeof *bm);
        if (bm) r->bf_marker = bm;
        long *bl = aeroserv__realloc_array(s->bf_line, nc, sizeof *bl);
        if (bl) s->bf_line = bl;
        if (!bn || !bm || !bl)
            return aeroserv__fail(s->e, AEROSERV_ERR_NO_MEMORY, "%s:%ld: out of memory", s->fname,
                                  s->lx.line);
        s->cap_bf = nc;
    }
    for (size_t k = 0; k < (size_t)want; k++) {
        t = next_line(s);
        if (t == SU2_ERROR) return s->e->status;
        if (t != SU2_DATA) {
            char what[AEROSERV__MARKER_NAME_MAX + 32];
            snprintf(what, sizeof what, "faces of marker '%s'", mname);
            return section_short(s, t, "MARKER_ELEMS", decl, want, k, what);
        }
        if (r->nbf >= s->cap_bf)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: too many faces", s->fname,
                                  s->lx.line);
        long type;
        if (aeroserv__parse_long(s->tok[0], &type) != 0)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: marker '%s' face %zu: invalid element type '%.40s'",
                                  s->fname, s->lx.line, mname, k, s->tok[0]);
        if (type != 3)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: marker '%s' face %zu: element type %ld (%s) is not a "
                                  "2-node line (3)",
                                  s->fname, s->lx.line, mname, k, type, su2_type_name(type));
        if (s->ntok != 3)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: marker '%s' face %zu has %d nodes, expected 2", s->fname,
                                  s->lx.line, mname, k, s->ntok - 1);
        int *bn = r->bf_nodes + 2 * r->nbf;
        char what[AEROSERV__MARKER_NAME_MAX + 16];
        snprintf(what, sizeof what, "marker '%s' face", mname);
        for (int i = 0; i < 2; i++) {
            st = parse_node(s, what, k, s->tok[1 + i], &bn[i]);
            if (st) return st;
        }
        if (bn[0] == bn[1])
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: marker '%s' face %zu: degenerate face: node %d appears "
                                  "twice",
                                  s->fname, s->lx.line, mname, k, bn[0]);
        r->bf_marker[r->nbf] = (int)mk;
        s->bf_line[r->nbf] = s->lx.line;
        r->nbf++;
    }
    return AEROSERV_OK;
}

static aeroserv_status su2_parse(su2_reader *s)
{
    aeroserv__rawmesh *r = s->r;
    aeroserv_status st = AEROSERV_OK;
    int skipping = 0;
    for (;;) {
        int t = next_line(s);
        if (t == SU2_ERROR) return s->e->status;
        if (t == SU2_EOF) break;
        if (t == SU2_DATA) {
            if (skipping) continue;
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: unexpected data line '%.60s' outside any section "
                                  "(more entries than the preceding count?)",
                                  s->fname, s->lx.line, s->raw);
        }
        skipping = 0;
        const char *k = s->key;
        if (strcmp(k, "NDIME") == 0) {
            long d;
            if (s->ndime_line)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: second NDIME= (first at line %ld)", s->fname,
                                      s->lx.line, s->ndime_line);
            if (aeroserv__parse_long(s->val, &d) != 0)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: invalid NDIME= '%.40s'",
                                      s->fname, s->lx.line, s->val);
            if (d == 3)
                return aeroserv__fail(s->e, AEROSERV_ERR_UNSUPPORTED,
                                      "%s:%ld: 3-D mesh (NDIME= 3): only 2-D meshes are read",
                                      s->fname, s->lx.line);
            if (d != 2)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: invalid NDIME= %ld (expected 2)", s->fname,
                                      s->lx.line, d);
            s->ndime_line = s->lx.line;
        } else if (strcmp(k, "NELEM") == 0) {
            st = read_elements(s);
        } else if (strcmp(k, "NPOIN") == 0) {
            st = read_points(s);
        } else if (strcmp(k, "NMARK") == 0) {
            if (s->nmark_line)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: second NMARK= (first at line %ld)", s->fname,
                                      s->lx.line, s->nmark_line);
            st = parse_count(s, "NMARK", &s->nmark_decl);
            s->nmark_line = s->lx.line;
        } else if (strcmp(k, "MARKER_TAG") == 0) {
            st = read_marker(s);
        } else if (strcmp(k, "MARKER_ELEMS") == 0) {
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: MARKER_ELEMS= without a preceding MARKER_TAG=",
                                  s->fname, s->lx.line);
        } else if (strcmp(k, "NZONE") == 0) {
            long z;
            if (aeroserv__parse_long(s->val, &z) != 0 || z != 1)
                return aeroserv__fail(s->e, AEROSERV_ERR_UNSUPPORTED,
                                      "%s:%ld: multi-zone mesh (NZONE= %.40s): only one zone is read",
                                      s->fname, s->lx.line, s->val);
        } else if (strcmp(k, "IZONE") == 0) {
            /* single zone: nothing to do */
        } else {
            /* unknown keyword (e.g. FFD data): skip it and its data lines */
            skipping = 1;
        }
        if (st) return st;
    }
    long last = s->lx.line;
    if (!s->ndime_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: missing NDIME= 2", s->fname, last);
    if (!s->nelem_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: missing NELEM= section", s->fname,
                              last);
    if (!s->npoin_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: missing NPOIN= section", s->fname,
                              last);
    if (r->nn == 0)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: mesh has no points (NPOIN= 0)",
                              s->fname, s->npoin_line);
    if (r->nc == 0)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: mesh has no elements (NELEM= 0)",
                              s->fname, s->nelem_line);
    if (s->nmark_line && (size_t)s->nmark_decl != r->nmark)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: NMARK= %ld but %zu markers (MARKER_TAG=) found", s->fname,
                              s->nmark_line, s->nmark_decl, r->nmark);
    if (!s->nmark_line && r->nmark > 0)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: %zu markers but no NMARK=",
                              s->fname, last, r->nmark);
    /* node indices read before NPOIN= */
    for (size_t c = 0; c < r->nc; c++)
        for (int i = 0; i < 4; i++) {
            int v = r->cell_nodes[4 * c + (size_t)i];
            if (v >= 0 && (size_t)v >= r->nn)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: element %zu: node index %d out of range [0, %zu)",
                                      s->fname, r->cell_line[c], c, v, r->nn);
        }
    for (size_t f = 0; f < r->nbf; f++)
        for (int i = 0; i < 2; i++) {
            int v = r->bf_nodes[2 * f + (size_t)i];
            if ((size_t)v >= r->nn)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: marker '%s' face: node index %d out of range [0, %zu)",
                                      s->fname, s->bf_line[f], r->marker_names[r->bf_marker[f]], v,
                                      r->nn);
        }
    return AEROSERV_OK;
}

aeroserv_status aeroserv__su2_parse(aeroserv__err *e, const char *buf, size_t len,
                                    const char *fname, aeroserv__rawmesh *out)
{
    memset(out, 0, sizeof *out);
    if (!fname) fname = "<memory>";
    out->fname = fname;
    if (!buf && len > 0)
        return aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "%s: NULL buffer", fname);
    su2_reader *s = calloc(1, sizeof *s);
    if (!s) return aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "%s: out of memory", fname);
    s->e = e;
    s->fname = fname;
    s->r = out;
    aeroserv__lexer_init(&s->lx, buf ? buf : "", buf ? len : 0, fname);
    s->total_lines = count_lines(buf ? buf : "", buf ? len : 0);
    aeroserv_status st = su2_parse(s);
    free(s->bf_line);
    free(s);
    if (st != AEROSERV_OK) {
        aeroserv__rawmesh_free(out);
        out->fname = fname;
    }
    return st;
}

/* ---- writer ---------------------------------------------------------------------- */

aeroserv_status aeroserv__su2_write(aeroserv__err *e, const aeroserv_mesh *m, const char *path)
{
    if (!m || !path) return aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "NULL mesh or path");
    aeroserv__outfile o;
    aeroserv_status st = aeroserv__outfile_open(e, &o, path);
    if (st) return st;
    FILE *f = o.f;
    fprintf(f, "%% SU2 mesh written by libaeroserv\nNDIME= 2\nNELEM= %zu\n", m->nc);
    for (size_t c = 0; c < m->nc; c++) {
        const int *cn = m->cell_nodes + 4 * c;
        if (m->cell_type[c] == AEROSERV_CELL_QUAD)
            fprintf(f, "9\t%d\t%d\t%d\t%d\t%zu\n", cn[0], cn[1], cn[2], cn[3], c);
        else
            fprintf(f, "5\t%d\t%d\t%d\t%zu\n", cn[0], cn[1], cn[2], c);
    }
    fprintf(f, "NPOIN= %zu\n", m->nn);
    for (size_t i = 0; i < m->nn; i++) fprintf(f, "%.17g\t%.17g\t%zu\n", m->x[i], m->y[i], i);
    fprintf(f, "NMARK= %zu\n", m->nmark);
    for (size_t k = 0; k < m->nmark; k++) {
        size_t n = 0;
        for (size_t b = 0; b < m->nbf; b++)
            if (m->bf_marker[b] == (int)k) n++;
        fprintf(f, "MARKER_TAG= %s\nMARKER_ELEMS= %zu\n", m->markers[k].name, n);
        for (size_t b = 0; b < m->nbf; b++)
            if (m->bf_marker[b] == (int)k)
                fprintf(f, "3\t%d\t%d\n", m->bf_nodes[2 * b], m->bf_nodes[2 * b + 1]);
    }
    return aeroserv__outfile_commit(e, &o);
}
