/* Gmsh MSH reader, ASCII versions 2.2 and 4.1, 2-D meshes in the plane z = 0.
 *
 * Cells: 3-node triangles (type 2) and 4-node quadrangles (type 3). Boundary faces:
 * 2-node lines (type 1) with a physical tag, grouped into one marker per physical tag
 * (ascending tag order), named by $PhysicalNames or "physical_<tag>". Points (type 15)
 * are ignored; lines without a physical tag are dropped. Other sections are skipped. */
#include "mesh_internal.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define GM_LINE_MAX 65536
#define GM_TOK_MAX 64
#define GM_MARKERS_MAX 4096 /* named curve groups / distinct face tags; keeps checks cheap */

typedef struct gm_tag {
    long tag;
    size_t idx;
} gm_tag;

typedef struct gm_name {
    long tag;
    long line;
    char name[AEROSERV__MARKER_NAME_MAX];
} gm_name;

typedef struct gm_curve {
    long tag;
    long phys; /* first physical tag, 0 if none */
} gm_curve;

typedef struct gm_reader {
    aeroserv__err *e;
    aeroserv__lexer lx;
    const char *fname;
    char *line;
    char *tok[GM_TOK_MAX];
    int ntok;
    int version; /* 22 or 41 */
    aeroserv__rawmesh *r;
    size_t cap_nodes, cap_cells, cap_bf;
    long *node_tag;    /* file tag per node */
    gm_tag *tags;      /* sorted (tag, index) after $Nodes */
    long *bf_phys;     /* physical tag per boundary face */
    long *bf_line;
    gm_name *names;    /* dim-1 physical names */
    size_t nnames, cap_names;
    gm_curve *curves;  /* 4.1 curve entities, sorted by tag */
    size_t ncurves;
    long format_line, names_line, entities_line, nodes_line, elements_line;
} gm_reader;

/* ---- small helpers ------------------------------------------------------------- */

static aeroserv_status grow(gm_reader *s, void **p, size_t *cap, size_t need, size_t size)
{
    if (need <= *cap) return AEROSERV_OK;
    size_t nc = *cap ? *cap : 64;
    while (nc < need) {
        if (nc > SIZE_MAX / 2) return aeroserv__fail(s->e, AEROSERV_ERR_NO_MEMORY, "%s: out of memory", s->fname);
        nc *= 2;
    }
    void *q = aeroserv__realloc_array(*p, nc, size);
    if (!q) return aeroserv__fail(s->e, AEROSERV_ERR_NO_MEMORY, "%s:%ld: out of memory", s->fname, s->lx.line);
    *p = q;
    *cap = nc;
    return AEROSERV_OK;
}

static aeroserv_status grow_nodes(gm_reader *s, size_t need)
{
    aeroserv__rawmesh *r = s->r;
    if (need <= s->cap_nodes) return AEROSERV_OK;
    size_t c1 = s->cap_nodes, c2 = s->cap_nodes, c3 = s->cap_nodes;
    aeroserv_status st = grow(s, (void **)&r->x, &c1, need, sizeof *r->x);
    if (!st) st = grow(s, (void **)&r->y, &c2, need, sizeof *r->y);
    if (!st) st = grow(s, (void **)&s->node_tag, &c3, need, sizeof *s->node_tag);
    if (!st) s->cap_nodes = c1;
    return st;
}

static aeroserv_status grow_cells(gm_reader *s, size_t need)
{
    aeroserv__rawmesh *r = s->r;
    if (need <= s->cap_cells) return AEROSERV_OK;
    size_t c1 = s->cap_cells, c2 = s->cap_cells, c3 = s->cap_cells;
    aeroserv_status st = grow(s, (void **)&r->cell_type, &c1, need, sizeof *r->cell_type);
    if (!st) st = grow(s, (void **)&r->cell_nodes, &c2, need, 4 * sizeof *r->cell_nodes);
    if (!st) st = grow(s, (void **)&r->cell_line, &c3, need, sizeof *r->cell_line);
    if (!st) s->cap_cells = c1;
    return st;
}

static aeroserv_status grow_faces(gm_reader *s, size_t need)
{
    aeroserv__rawmesh *r = s->r;
    if (need <= s->cap_bf) return AEROSERV_OK;
    size_t c1 = s->cap_bf, c2 = s->cap_bf, c3 = s->cap_bf;
    aeroserv_status st = grow(s, (void **)&r->bf_nodes, &c1, need, 2 * sizeof *r->bf_nodes);
    if (!st) st = grow(s, (void **)&s->bf_phys, &c2, need, sizeof *s->bf_phys);
    if (!st) st = grow(s, (void **)&s->bf_line, &c3, need, sizeof *s->bf_line);
    if (!st) s->cap_bf = c1;
    return st;
}

/* Next non-blank line, split into tokens. 1 = line, 0 = end of file, -1 = error. */
static int next_line(gm_reader *s)
{
    for (;;) {
        int r = aeroserv__lexer_next_line(&s->lx, s->line, GM_LINE_MAX);
        if (r == 0) return 0;
        if (r < 0) {
            aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                           "%s:%ld: line longer than %d characters or holding a NUL byte",
                           s->fname, s->lx.line, GM_LINE_MAX - 1);
            return -1;
        }
        s->ntok = aeroserv__split_tokens(s->line, s->tok, GM_TOK_MAX);
        if (s->ntok == 0) continue;
        if (s->ntok == GM_TOK_MAX) {
            aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: more than %d values on a line",
                           s->fname, s->lx.line, GM_TOK_MAX - 1);
            return -1;
        }
        return 1;
    }
}

/* Next line inside a section that still expects data ("expected N <what>, found K"). */
static aeroserv_status next_data(gm_reader *s, long want, size_t found, const char *what)
{
    int t = next_line(s);
    if (t < 0) return s->e->status;
    if (t == 0)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: unexpected end of file: expected %ld %s, found %zu",
                              s->fname, s->lx.line, want, what, found);
    if (s->tok[0][0] == '$')
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: expected %ld %s, found %zu before '%.40s'", s->fname,
                              s->lx.line, want, what, found, s->tok[0]);
    return AEROSERV_OK;
}

static aeroserv_status expect_end(gm_reader *s, const char *section, const char *after)
{
    int t = next_line(s);
    if (t < 0) return s->e->status;
    if (t == 0)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: unexpected end of file: expected $End%s", s->fname,
                              s->lx.line, section);
    if (strncmp(s->tok[0], "$End", 4) != 0 || strcmp(s->tok[0] + 4, section) != 0 ||
        s->ntok != 1)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: expected $End%s%s, found '%.40s'",
                              s->fname, s->lx.line, section, after, s->tok[0]);
    return AEROSERV_OK;
}

static aeroserv_status parse_int(gm_reader *s, const char *tok, const char *what, long lo,
                                 long *out)
{
    long v = 0;
    *out = 0; /* defined on failure too */
    if (aeroserv__parse_long(tok, &v) != 0 || v < lo)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: invalid %s '%.40s'", s->fname,
                              s->lx.line, what, tok);
    *out = v;
    return AEROSERV_OK;
}

static aeroserv_status need_tokens(gm_reader *s, int n, const char *what)
{
    if (s->ntok != n)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: %s: expected %d values, found %d",
                              s->fname, s->lx.line, what, n, s->ntok);
    return AEROSERV_OK;
}

static int cmp_tag(const void *a, const void *b)
{
    long x = ((const gm_tag *)a)->tag, y = ((const gm_tag *)b)->tag;
    return (x > y) - (x < y);
}

static int cmp_curve(const void *a, const void *b)
{
    long x = ((const gm_curve *)a)->tag, y = ((const gm_curve *)b)->tag;
    return (x > y) - (x < y);
}

static int cmp_long(const void *a, const void *b)
{
    long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

static const gm_tag *find_tag(const gm_reader *s, long tag)
{
    gm_tag key = {tag, 0};
    return bsearch(&key, s->tags, s->r->nn, sizeof *s->tags, cmp_tag);
}

/* ---- sections -------------------------------------------------------------------- */

static aeroserv_status read_format(gm_reader *s)
{
    if (s->format_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: second $MeshFormat (first at line %ld)", s->fname,
                              s->lx.line, s->format_line);
    s->format_line = s->lx.line;
    aeroserv_status st = next_data(s, 1, 0, "format line");
    if (st) return st;
    if (s->ntok != 3)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: $MeshFormat: expected \"version file-type data-size\", "
                              "found %d values",
                              s->fname, s->lx.line, s->ntok);
    double v;
    long ftype, dsize;
    if (aeroserv__parse_double(s->tok[0], &v) != 0)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: invalid MSH version '%.40s'",
                              s->fname, s->lx.line, s->tok[0]);
    if ((st = parse_int(s, s->tok[1], "MSH file type", 0, &ftype))) return st;
    if ((st = parse_int(s, s->tok[2], "MSH data size", 0, &dsize))) return st;
    if (ftype != 0)
        return aeroserv__fail(s->e, AEROSERV_ERR_UNSUPPORTED,
                              "%s:%ld: binary MSH file (file type %ld): only ASCII files are read",
                              s->fname, s->lx.line, ftype);
    if (strcmp(s->tok[0], "2.2") == 0)
        s->version = 22;
    else if (strcmp(s->tok[0], "4.1") == 0)
        s->version = 41;
    else
        return aeroserv__fail(s->e, AEROSERV_ERR_UNSUPPORTED,
                              "%s:%ld: MSH version %.40s: only versions 2.2 and 4.1 are read",
                              s->fname, s->lx.line, s->tok[0]);
    return expect_end(s, "MeshFormat", "");
}

static aeroserv_status read_names(gm_reader *s)
{
    if (s->names_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: second $PhysicalNames (first at line %ld)", s->fname,
                              s->lx.line, s->names_line);
    s->names_line = s->lx.line;
    aeroserv_status st = next_data(s, 1, 0, "physical name count");
    if (st) return st;
    long n;
    if ((st = need_tokens(s, 1, "$PhysicalNames count"))) return st;
    if ((st = parse_int(s, s->tok[0], "physical name count", 0, &n))) return st;
    for (size_t k = 0; k < (size_t)n; k++) {
        /* re-read the raw line: the name is quoted and may hold blanks */
        int t = aeroserv__lexer_next_line(&s->lx, s->line, GM_LINE_MAX);
        if (t < 0)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: line longer than %d characters or holding a NUL byte",
                                  s->fname, s->lx.line, GM_LINE_MAX - 1);
        if (t == 0)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: unexpected end of file: expected %ld physical names, "
                                  "found %zu",
                                  s->fname, s->lx.line, n, k);
        char *q1 = strchr(s->line, '"');
        char *q2 = q1 ? strrchr(q1 + 1, '"') : NULL;
        if (!q1 || !q2) {
            s->ntok = aeroserv__split_tokens(s->line, s->tok, GM_TOK_MAX);
            if (s->ntok == 0) {
                k--; /* blank line */
                continue;
            }
            if (s->tok[0][0] == '$')
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: expected %ld physical names, found %zu before "
                                      "'%.40s'",
                                      s->fname, s->lx.line, n, k, s->tok[0]);
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: physical name: expected 'dim tag \"name\"'", s->fname,
                                  s->lx.line);
        }
        *q1 = '\0';
        *q2 = '\0';
        const char *name = q1 + 1;
        for (const char *c = q2 + 1; *c; c++)
            if (*c != ' ' && *c != '\t')
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: physical name: text after the closing quote",
                                      s->fname, s->lx.line);
        s->ntok = aeroserv__split_tokens(s->line, s->tok, GM_TOK_MAX);
        if ((st = need_tokens(s, 2, "physical name: dim and tag before the name"))) return st;
        long dim, tag;
        if ((st = parse_int(s, s->tok[0], "physical dimension", 0, &dim))) return st;
        if ((st = parse_int(s, s->tok[1], "physical tag", 1, &tag))) return st;
        if (dim != 1) continue; /* only curve groups become markers */
        size_t len = strlen(name);
        if (len == 0)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: empty physical name (tag %ld)",
                                  s->fname, s->lx.line, tag);
        if (len >= AEROSERV__MARKER_NAME_MAX)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: marker name '%.40s...' longer than %d characters",
                                  s->fname, s->lx.line, name, AEROSERV__MARKER_NAME_MAX - 1);
        if (s->nnames >= GM_MARKERS_MAX)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: more than %d physical curve names",
                                  s->fname, s->lx.line, GM_MARKERS_MAX);
        for (size_t i = 0; i < s->nnames; i++)
            if (s->names[i].tag == tag)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: physical curve tag %ld named twice (also at line "
                                      "%ld)",
                                      s->fname, s->lx.line, tag, s->names[i].line);
        if ((st = grow(s, (void **)&s->names, &s->cap_names, s->nnames + 1, sizeof *s->names)))
            return st;
        gm_name *g = &s->names[s->nnames++];
        g->tag = tag;
        g->line = s->lx.line;
        memcpy(g->name, name, len + 1);
    }
    return expect_end(s, "PhysicalNames", "");
}

static aeroserv_status read_entities(gm_reader *s)
{
    if (s->entities_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: second $Entities (first at line %ld)", s->fname,
                              s->lx.line, s->entities_line);
    s->entities_line = s->lx.line;
    aeroserv_status st = next_data(s, 1, 0, "entity counts");
    if (st) return st;
    if ((st = need_tokens(s, 4, "$Entities counts"))) return st;
    long cnt[4];
    for (int i = 0; i < 4; i++)
        if ((st = parse_int(s, s->tok[i], "entity count", 0, &cnt[i]))) return st;
    long total = 0;
    for (int i = 0; i < 4; i++) {
        if (cnt[i] > LONG_MAX / 4 - total)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: entity count too large",
                                  s->fname, s->lx.line);
        total += cnt[i];
    }
    size_t cap = 0, done = 0;
    for (int dim = 0; dim < 4; dim++) {
        for (long k = 0; k < cnt[dim]; k++) {
            if ((st = next_data(s, total, done, "entities"))) return st;
            done++;
            int first_phys = dim == 0 ? 4 : 7; /* index of numPhysicalTags */
            if (s->ntok < first_phys + 1)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: entity of dimension %d: expected at least %d "
                                      "values, found %d",
                                      s->fname, s->lx.line, dim, first_phys + 1, s->ntok);
            long tag, nphys;
            if ((st = parse_int(s, s->tok[0], "entity tag", 1, &tag))) return st;
            for (int i = 1; i < first_phys; i++) {
                double d;
                if (aeroserv__parse_double(s->tok[i], &d) != 0)
                    return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                          "%s:%ld: entity %ld: invalid coordinate '%.40s'",
                                          s->fname, s->lx.line, tag, s->tok[i]);
            }
            if ((st = parse_int(s, s->tok[first_phys], "number of physical tags", 0, &nphys)))
                return st;
            if (nphys > s->ntok - first_phys - 1)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: entity %ld: %ld physical tags announced, %d values "
                                      "left",
                                      s->fname, s->lx.line, tag, nphys, s->ntok - first_phys - 1);
            long phys0 = 0;
            for (long i = 0; i < nphys; i++) {
                long p;
                const char *tk = s->tok[first_phys + 1 + i];
                if (aeroserv__parse_long(tk, &p) != 0)
                    return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                          "%s:%ld: entity %ld: invalid physical tag '%.40s'",
                                          s->fname, s->lx.line, tag, tk);
                if (i == 0) phys0 = p < 0 ? -p : p;
            }
            if (dim == 1) {
                if (nphys > 1)
                    aeroserv__log(s->e, AEROSERV_LOG_WARNING,
                                  "%s:%ld: curve %ld has %ld physical tags; its faces go to the "
                                  "first one (%ld)",
                                  s->fname, s->lx.line, tag, nphys, phys0);
                if ((st = grow(s, (void **)&s->curves, &cap, s->ncurves + 1, sizeof *s->curves)))
                    return st;
                s->curves[s->ncurves].tag = tag;
                s->curves[s->ncurves].phys = phys0;
                s->ncurves++;
            }
        }
    }
    if (s->ncurves > 1) qsort(s->curves, s->ncurves, sizeof *s->curves, cmp_curve);
    for (size_t i = 1; i < s->ncurves; i++)
        if (s->curves[i].tag == s->curves[i - 1].tag)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: curve entity %ld defined twice", s->fname,
                                  s->entities_line, s->curves[i].tag);
    return expect_end(s, "Entities", "");
}

/* One node: tag, and coordinates in tok[c0..c0+2]. */
static aeroserv_status add_node(gm_reader *s, long tag, int c0)
{
    aeroserv__rawmesh *r = s->r;
    aeroserv_status st = grow_nodes(s, r->nn + 1);
    if (st) return st;
    double c[3];
    static const char axis[3] = {'x', 'y', 'z'};
    for (int i = 0; i < 3; i++)
        if (aeroserv__parse_double(s->tok[c0 + i], &c[i]) != 0)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: node %ld: invalid %c coordinate '%.40s'", s->fname,
                                  s->lx.line, tag, axis[i], s->tok[c0 + i]);
    double scale = fmax(1.0, fmax(fabs(c[0]), fabs(c[1])));
    if (fabs(c[2]) > 1e-12 * scale)
        return aeroserv__fail(s->e, AEROSERV_ERR_UNSUPPORTED,
                              "%s:%ld: node %ld has z = %.17g: only planar meshes in z = 0 are "
                              "read",
                              s->fname, s->lx.line, tag, c[2]);
    r->x[r->nn] = c[0];
    r->y[r->nn] = c[1];
    s->node_tag[r->nn] = tag;
    r->nn++;
    return AEROSERV_OK;
}

static aeroserv_status finish_nodes(gm_reader *s)
{
    aeroserv__rawmesh *r = s->r;
    s->tags = aeroserv__malloc_array(r->nn, sizeof *s->tags);
    if (!s->tags) return aeroserv__fail(s->e, AEROSERV_ERR_NO_MEMORY, "%s: out of memory", s->fname);
    for (size_t i = 0; i < r->nn; i++) {
        s->tags[i].tag = s->node_tag[i];
        s->tags[i].idx = i;
    }
    if (r->nn > 1) qsort(s->tags, r->nn, sizeof *s->tags, cmp_tag);
    for (size_t i = 1; i < r->nn; i++)
        if (s->tags[i].tag == s->tags[i - 1].tag)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: node tag %ld defined twice",
                                  s->fname, s->nodes_line, s->tags[i].tag);
    return AEROSERV_OK;
}

static aeroserv_status read_nodes(gm_reader *s)
{
    if (s->nodes_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: second $Nodes (first at line %ld)",
                              s->fname, s->lx.line, s->nodes_line);
    s->nodes_line = s->lx.line;
    aeroserv_status st = next_data(s, 1, 0, "node count");
    if (st) return st;
    aeroserv__rawmesh *r = s->r;
    if (s->version == 22) {
        long n;
        if ((st = need_tokens(s, 1, "$Nodes count"))) return st;
        if ((st = parse_int(s, s->tok[0], "node count", 0, &n))) return st;
        for (size_t k = 0; k < (size_t)n; k++) {
            if ((st = next_data(s, n, k, "nodes"))) return st;
            if ((st = need_tokens(s, 4, "node: \"tag x y z\""))) return st;
            long tag;
            if ((st = parse_int(s, s->tok[0], "node tag", 1, &tag))) return st;
            if ((st = add_node(s, tag, 1))) return st;
        }
    } else {
        if ((st = need_tokens(s, 4, "$Nodes header"))) return st;
        long nblk, n, lo, hi;
        if ((st = parse_int(s, s->tok[0], "number of node blocks", 0, &nblk))) return st;
        if ((st = parse_int(s, s->tok[1], "node count", 0, &n))) return st;
        if ((st = parse_int(s, s->tok[2], "minimum node tag", 0, &lo))) return st;
        if ((st = parse_int(s, s->tok[3], "maximum node tag", 0, &hi))) return st;
        long head_line = s->lx.line;
        for (long b = 0; b < nblk; b++) {
            if ((st = next_data(s, n, r->nn, "nodes"))) return st;
            if ((st = need_tokens(s, 4, "node block header"))) return st;
            long dim, etag, param, m;
            if ((st = parse_int(s, s->tok[0], "entity dimension", 0, &dim))) return st;
            if ((st = parse_int(s, s->tok[1], "entity tag", 1, &etag))) return st;
            if ((st = parse_int(s, s->tok[2], "parametric flag", 0, &param))) return st;
            if ((st = parse_int(s, s->tok[3], "node block size", 0, &m))) return st;
            if (dim > 3 || param > 1)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: invalid node block header (dimension %ld, "
                                      "parametric %ld)",
                                      s->fname, s->lx.line, dim, param);
            if (m > n - (long)r->nn)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: node block of %ld nodes exceeds the %ld nodes "
                                      "declared (%zu already read)",
                                      s->fname, s->lx.line, m, n, r->nn);
            size_t first = r->nn;
            /* tags first, then coordinates */
            for (long k = 0; k < m; k++) {
                if ((st = next_data(s, n, first + (size_t)k, "node tags"))) return st;
                if ((st = need_tokens(s, 1, "node tag"))) return st;
                long tag;
                if ((st = parse_int(s, s->tok[0], "node tag", 1, &tag))) return st;
                if ((st = grow_nodes(s, first + (size_t)k + 1))) return st;
                s->node_tag[first + (size_t)k] = tag;
            }
            int ncoord = 3 + (param ? (int)dim : 0);
            for (long k = 0; k < m; k++) {
                if ((st = next_data(s, n, r->nn, "nodes"))) return st;
                if (s->ntok != ncoord)
                    return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                          "%s:%ld: node %ld: expected %d coordinates, found %d",
                                          s->fname, s->lx.line, s->node_tag[r->nn], ncoord,
                                          s->ntok);
                if ((st = add_node(s, s->node_tag[r->nn], 0))) return st;
            }
        }
        if ((long)r->nn != n)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: node blocks hold %zu nodes, the header declares %ld",
                                  s->fname, head_line, r->nn, n);
    }
    if ((st = finish_nodes(s))) return st;
    return expect_end(s, "Nodes", " after the declared nodes");
}

/* Element types: number of nodes, or 0 if unsupported (message in *why). */
static int gm_type_nodes(long type, int *dim, const char **what, aeroserv_status *why)
{
    *what = "";
    *why = AEROSERV_ERR_UNSUPPORTED;
    switch (type) {
    case 1: *dim = 1; return 2;
    case 2: *dim = 2; return 3;
    case 3: *dim = 2; return 4;
    case 15: *dim = 0; return 1;
    case 4: *what = " (4-node tetrahedron): only 2-D meshes are read"; return 0;
    case 5: *what = " (8-node hexahedron): only 2-D meshes are read"; return 0;
    case 6: *what = " (6-node prism): only 2-D meshes are read"; return 0;
    case 7: *what = " (5-node pyramid): only 2-D meshes are read"; return 0;
    case 8: *what = " (3-node line): only first-order elements are read"; return 0;
    case 9: *what = " (6-node triangle): only first-order elements are read"; return 0;
    case 10: *what = " (9-node quadrangle): only first-order elements are read"; return 0;
    case 16: *what = " (8-node quadrangle): only first-order elements are read"; return 0;
    case 20: case 21: case 22: case 23: case 24: case 25:
        *what = " (high-order triangle): only first-order elements are read"; return 0;
    case 26: case 27: case 28:
        *what = " (high-order line): only first-order elements are read"; return 0;
    default:
        if (type >= 11 && type <= 140)
            *what = " (3-D or high-order element): only first-order 2-D elements are read";
        return 0;
    }
}

/* Store one element of `type` with file id `id`, node tags in tok[n0..], physical
 * tag `phys` (for lines). */
static aeroserv_status add_element(gm_reader *s, long id, long type, int nv, int n0, long phys)
{
    aeroserv__rawmesh *r = s->r;
    int idx[4];
    for (int i = 0; i < nv; i++) {
        long tag;
        const char *tk = s->tok[n0 + i];
        if (aeroserv__parse_long(tk, &tag) != 0)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: element %ld: invalid node tag '%.40s'", s->fname,
                                  s->lx.line, id, tk);
        const gm_tag *g = find_tag(s, tag);
        if (!g)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: element %ld: node tag %ld is not defined in $Nodes",
                                  s->fname, s->lx.line, id, tag);
        idx[i] = (int)g->idx;
        for (int j = 0; j < i; j++)
            if (idx[j] == idx[i])
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: element %ld: degenerate element: node %ld appears "
                                      "twice",
                                      s->fname, s->lx.line, id, tag);
    }
    aeroserv_status st;
    if (type == 2 || type == 3) {
        if ((st = grow_cells(s, r->nc + 1))) return st;
        int *cn = r->cell_nodes + 4 * r->nc;
        cn[3] = -1;
        for (int i = 0; i < nv; i++) cn[i] = idx[i];
        r->cell_type[r->nc] = type == 2 ? AEROSERV_CELL_TRIANGLE : AEROSERV_CELL_QUAD;
        r->cell_line[r->nc] = s->lx.line;
        r->nc++;
    } else if (type == 1 && phys != 0) {
        if ((st = grow_faces(s, r->nbf + 1))) return st;
        r->bf_nodes[2 * r->nbf] = idx[0];
        r->bf_nodes[2 * r->nbf + 1] = idx[1];
        s->bf_phys[r->nbf] = phys;
        s->bf_line[r->nbf] = s->lx.line;
        r->nbf++;
    }
    return AEROSERV_OK;
}

static aeroserv_status unsupported_type(gm_reader *s, long id, long type)
{
    int dim;
    const char *what;
    aeroserv_status why;
    gm_type_nodes(type, &dim, &what, &why);
    return aeroserv__fail(s->e, why, "%s:%ld: element %ld: unsupported element type %ld%s",
                          s->fname, s->lx.line, id, type, what);
}

static aeroserv_status read_elements(gm_reader *s)
{
    if (s->elements_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: second $Elements (first at line %ld)", s->fname,
                              s->lx.line, s->elements_line);
    if (!s->nodes_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: $Elements before $Nodes",
                              s->fname, s->lx.line);
    s->elements_line = s->lx.line;
    aeroserv_status st = next_data(s, 1, 0, "element count");
    if (st) return st;
    if (s->version == 22) {
        long n;
        if ((st = need_tokens(s, 1, "$Elements count"))) return st;
        if ((st = parse_int(s, s->tok[0], "element count", 0, &n))) return st;
        for (size_t k = 0; k < (size_t)n; k++) {
            if ((st = next_data(s, n, k, "elements"))) return st;
            if (s->ntok < 3)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: element: expected \"id type ntags tags... "
                                      "nodes...\", found %d values",
                                      s->fname, s->lx.line, s->ntok);
            long id, type, ntags;
            if ((st = parse_int(s, s->tok[0], "element id", 0, &id))) return st;
            if ((st = parse_int(s, s->tok[1], "element type", 0, &type))) return st;
            if ((st = parse_int(s, s->tok[2], "number of element tags", 0, &ntags))) return st;
            int dim;
            const char *what;
            aeroserv_status why;
            int nv = gm_type_nodes(type, &dim, &what, &why);
            if (nv == 0) return unsupported_type(s, id, type);
            if (ntags > GM_TOK_MAX || s->ntok != 3 + (int)ntags + nv)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: element %ld: type %ld with %ld tags needs %ld "
                                      "values, found %d",
                                      s->fname, s->lx.line, id, type, ntags, 3 + ntags + nv,
                                      s->ntok);
            long phys = 0;
            for (int i = 0; i < (int)ntags; i++) {
                long tg;
                if (aeroserv__parse_long(s->tok[3 + i], &tg) != 0)
                    return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                          "%s:%ld: element %ld: invalid tag '%.40s'", s->fname,
                                          s->lx.line, id, s->tok[3 + i]);
                if (i == 0) phys = tg;
            }
            if (phys < 0)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: element %ld: invalid physical tag %ld", s->fname,
                                      s->lx.line, id, phys);
            if ((st = add_element(s, id, type, nv, 3 + (int)ntags, phys))) return st;
        }
        return expect_end(s, "Elements", " after the declared elements");
    }
    if ((st = need_tokens(s, 4, "$Elements header"))) return st;
    long nblk, n, lo, hi;
    if ((st = parse_int(s, s->tok[0], "number of element blocks", 0, &nblk))) return st;
    if ((st = parse_int(s, s->tok[1], "element count", 0, &n))) return st;
    if ((st = parse_int(s, s->tok[2], "minimum element tag", 0, &lo))) return st;
    if ((st = parse_int(s, s->tok[3], "maximum element tag", 0, &hi))) return st;
    long done = 0, head_line = s->lx.line;
    for (long b = 0; b < nblk; b++) {
        if ((st = next_data(s, n, (size_t)done, "elements"))) return st;
        if ((st = need_tokens(s, 4, "element block header"))) return st;
        long dim, etag, type, m;
        if ((st = parse_int(s, s->tok[0], "entity dimension", 0, &dim))) return st;
        if ((st = parse_int(s, s->tok[1], "entity tag", 1, &etag))) return st;
        if ((st = parse_int(s, s->tok[2], "element type", 0, &type))) return st;
        if ((st = parse_int(s, s->tok[3], "element block size", 0, &m))) return st;
        long blk_line = s->lx.line;
        if (m > n - done)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: element block of %ld elements exceeds the %ld elements "
                                  "declared (%ld already read)",
                                  s->fname, s->lx.line, m, n, done);
        int tdim;
        const char *what;
        aeroserv_status why;
        int nv = gm_type_nodes(type, &tdim, &what, &why);
        if (nv == 0) {
            /* name the first element of the block if there is one */
            long id = -1;
            if (m > 0) {
                if ((st = next_data(s, n, (size_t)done, "elements"))) return st;
                if (aeroserv__parse_long(s->tok[0], &id) != 0) id = -1;
            }
            if (id >= 0) return unsupported_type(s, id, type);
            return aeroserv__fail(s->e, why, "%s:%ld: element block: unsupported element type %ld%s",
                                  s->fname, blk_line, type, what);
        }
        if (tdim != dim)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: element type %ld in a block of entity dimension %ld",
                                  s->fname, s->lx.line, type, dim);
        long phys = 0;
        if (type == 1) {
            gm_curve key = {etag, 0};
            const gm_curve *c =
                s->ncurves ? bsearch(&key, s->curves, s->ncurves, sizeof *s->curves, cmp_curve)
                           : NULL;
            if (!c)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: element block on curve %ld, which $Entities does "
                                      "not define",
                                      s->fname, s->lx.line, etag);
            phys = c->phys;
        }
        for (long k = 0; k < m; k++) {
            if ((st = next_data(s, n, (size_t)done, "elements"))) return st;
            long id;
            if ((st = parse_int(s, s->tok[0], "element tag", 0, &id))) return st;
            if (s->ntok != 1 + nv)
                return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                      "%s:%ld: element %ld: type %ld needs %d node tags, found %d",
                                      s->fname, s->lx.line, id, type, nv, s->ntok - 1);
            if ((st = add_element(s, id, type, nv, 1, phys))) return st;
            done++;
        }
    }
    if (done != n)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: element blocks hold %ld elements, the header declares %ld",
                              s->fname, head_line, done, n);
    return expect_end(s, "Elements", " after the declared elements");
}

static aeroserv_status skip_section(gm_reader *s, const char *name)
{
    long start = s->lx.line;
    for (;;) {
        int t = aeroserv__lexer_next_line(&s->lx, s->line, GM_LINE_MAX);
        if (t == 0)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: unexpected end of file: section $%.40s at line %ld has "
                                  "no $End%.40s",
                                  s->fname, s->lx.line, name, start, name);
        if (t < 0) continue; /* skipped content may be anything */
        char *tok[2];
        int n = aeroserv__split_tokens(s->line, tok, 2);
        if (n >= 1 && strncmp(tok[0], "$End", 4) == 0 && strcmp(tok[0] + 4, name) == 0)
            return AEROSERV_OK;
    }
}

/* Markers: one per distinct physical tag of the boundary faces, ascending. */
static aeroserv_status make_markers(gm_reader *s)
{
    aeroserv__rawmesh *r = s->r;
    if (r->nbf == 0) return AEROSERV_OK;
    long *ph = aeroserv__malloc_array(r->nbf, sizeof *ph);
    if (!ph) return aeroserv__fail(s->e, AEROSERV_ERR_NO_MEMORY, "%s: out of memory", s->fname);
    memcpy(ph, s->bf_phys, r->nbf * sizeof *ph);
    qsort(ph, r->nbf, sizeof *ph, cmp_long);
    size_t nm = 0;
    for (size_t i = 0; i < r->nbf; i++)
        if (i == 0 || ph[i] != ph[nm - 1]) ph[nm++] = ph[i];
    if (nm > GM_MARKERS_MAX) {
        free(ph);
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: boundary lines carry %zu distinct physical tags (more than %d)",
                              s->fname, s->elements_line, nm, GM_MARKERS_MAX);
    }
    r->marker_names = aeroserv__calloc_array(nm, sizeof *r->marker_names);
    r->bf_marker = aeroserv__malloc_array(r->nbf, sizeof *r->bf_marker);
    if (!r->marker_names || !r->bf_marker) {
        free(ph);
        return aeroserv__fail(s->e, AEROSERV_ERR_NO_MEMORY, "%s: out of memory", s->fname);
    }
    r->nmark = nm;
    for (size_t m = 0; m < nm; m++) {
        const char *name = NULL;
        for (size_t i = 0; i < s->nnames; i++)
            if (s->names[i].tag == ph[m]) name = s->names[i].name;
        if (name)
            snprintf(r->marker_names[m], AEROSERV__MARKER_NAME_MAX, "%s", name);
        else
            snprintf(r->marker_names[m], AEROSERV__MARKER_NAME_MAX, "physical_%ld", ph[m]);
        for (size_t j = 0; j < m; j++)
            if (strcmp(r->marker_names[j], r->marker_names[m]) == 0) {
                aeroserv_status st = aeroserv__fail(
                    s->e, AEROSERV_ERR_PARSE,
                    "%s:%ld: duplicate marker name '%s' (physical curve tags %ld and %ld)",
                    s->fname, s->names_line, r->marker_names[m], ph[j], ph[m]);
                free(ph);
                return st;
            }
    }
    for (size_t f = 0; f < r->nbf; f++) {
        const long *p = bsearch(&s->bf_phys[f], ph, nm, sizeof *ph, cmp_long);
        r->bf_marker[f] = (int)(p - ph);
    }
    free(ph);
    return AEROSERV_OK;
}

static aeroserv_status gmsh_parse(gm_reader *s)
{
    aeroserv_status st = AEROSERV_OK;
    for (;;) {
        int t = next_line(s);
        if (t < 0) return s->e->status;
        if (t == 0) break;
        const char *tk = s->tok[0];
        if (tk[0] != '$')
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: unexpected line '%.40s' outside any section", s->fname,
                                  s->lx.line, tk);
        const char *name = tk + 1;
        if (strcmp(name, "MeshFormat") == 0) {
            st = read_format(s);
            if (st) return st;
            continue;
        }
        if (!s->format_line)
            return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                                  "%s:%ld: '%.40s' before $MeshFormat: not a Gmsh MSH file?",
                                  s->fname, s->lx.line, tk);
        if (strcmp(name, "PhysicalNames") == 0)
            st = read_names(s);
        else if (strcmp(name, "Entities") == 0 && s->version == 41)
            st = read_entities(s);
        else if (strcmp(name, "PartitionedEntities") == 0)
            st = aeroserv__fail(s->e, AEROSERV_ERR_UNSUPPORTED,
                                "%s:%ld: partitioned mesh: only unpartitioned meshes are read",
                                s->fname, s->lx.line);
        else if (strcmp(name, "Nodes") == 0)
            st = read_nodes(s);
        else if (strcmp(name, "Elements") == 0)
            st = read_elements(s);
        else if (strncmp(name, "End", 3) == 0)
            st = aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: '%.40s' without its section",
                                s->fname, s->lx.line, tk);
        else {
            char sect[64];
            snprintf(sect, sizeof sect, "%s", name);
            st = skip_section(s, sect);
        }
        if (st) return st;
    }
    long last = s->lx.line;
    if (!s->format_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: missing $MeshFormat", s->fname,
                              last);
    if (!s->nodes_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: missing $Nodes section", s->fname,
                              last);
    if (!s->elements_line)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE, "%s:%ld: missing $Elements section",
                              s->fname, last);
    if (s->r->nc == 0)
        return aeroserv__fail(s->e, AEROSERV_ERR_PARSE,
                              "%s:%ld: no triangles or quadrangles in $Elements", s->fname,
                              s->elements_line);
    return make_markers(s);
}

aeroserv_status aeroserv__gmsh_parse(aeroserv__err *e, const char *buf, size_t len,
                                     const char *fname, aeroserv__rawmesh *out)
{
    memset(out, 0, sizeof *out);
    if (!fname) fname = "<memory>";
    out->fname = fname;
    if (!buf && len > 0)
        return aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "%s: NULL buffer", fname);
    gm_reader *s = calloc(1, sizeof *s);
    char *line = malloc(GM_LINE_MAX);
    if (!s || !line) {
        free(s);
        free(line);
        return aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "%s: out of memory", fname);
    }
    s->e = e;
    s->fname = fname;
    s->line = line;
    s->r = out;
    aeroserv__lexer_init(&s->lx, buf ? buf : "", buf ? len : 0, fname);
    aeroserv_status st = gmsh_parse(s);
    free(s->node_tag);
    free(s->tags);
    free(s->bf_phys);
    free(s->bf_line);
    free(s->names);
    free(s->curves);
    free(s->line);
    free(s);
    if (st != AEROSERV_OK) {
        aeroserv__rawmesh_free(out);
        out->fname = fname;
    }
    return st;
}
