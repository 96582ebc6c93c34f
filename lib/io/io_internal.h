/* Internals of lib/io shared between its files. Never installed. */
#ifndef AEROSERV_IO_INTERNAL_H
#define AEROSERV_IO_INTERNAL_H

#include <stddef.h>

#include "aeroserv/case.h"

/* ---- case-file schema (lib/io/case_schema.c) ------------------------------
 * One const table lists every section and key. The entries hold their text in
 * fixed arrays, not pointers, so that the table lands in read-only data even in
 * position-independent code (a table of pointers would go to .data.rel.ro, which
 * the symbol check counts as writable data). A literal that does not fit its array
 * is a compile error; test_io also checks that every field is NUL-terminated. */

/* Kind of a numeric bound. */
enum {
    AEROSERV__CASE_NONE = 0, /* no bound on this side */
    AEROSERV__CASE_INCL = 1, /* inclusive: [min or max] */
    AEROSERV__CASE_EXCL = 2  /* exclusive: (min or max) */
};

typedef struct aeroserv__case_key {
    char section[16];        /* section name, e.g. "mesh" */
    char key[24];            /* key name; "" marks the section's own entry */
    aeroserv_case_type type;
    char def[40];            /* default, as it would be written in a file */
    double min, max;         /* REAL and INT only */
    unsigned char min_kind;  /* AEROSERV__CASE_NONE / _INCL / _EXCL */
    unsigned char max_kind;
    char choices[64];        /* CHOICE only: "a|b|c" */
    char unit[16];           /* docs/theory.md §1 conventions; "" = none */
    char doc[160];           /* one line; for a section entry, its description */
} aeroserv__case_key;

/* Every section entry comes before that section's keys; a section's keys are
 * contiguous. */
extern const aeroserv__case_key aeroserv__case_schema[];
extern const size_t aeroserv__case_schema_count;

#endif
