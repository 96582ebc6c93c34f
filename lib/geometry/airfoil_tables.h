/* Tabulated sections compiled in from data/airfoils (see cmake/embed_tables.cmake). */
#ifndef AEROSERV_AIRFOIL_TABLES_H
#define AEROSERV_AIRFOIL_TABLES_H

typedef struct aeroserv__airfoil_table {
    const char *name;         /* file stem, e.g. "naca64a006" */
    int n;                    /* number of stations */
    const double *x_percent;  /* chord stations, percent, ascending from 0 to 100 */
    const double *y_percent;  /* half-thickness, percent of chord */
    double le_radius_percent; /* leading-edge radius, percent of chord (0 if unknown) */
} aeroserv__airfoil_table;

/* Terminated by an entry with name == NULL. */
extern const aeroserv__airfoil_table aeroserv__airfoil_tables[];

#endif
