/**
 * @file geometry.h
 * @brief Airfoil sections: NACA 4-digit, NACA 64A symmetric, Selig coordinate files.
 *
 * Lengths are in chords; the section runs from the leading edge (x = 0) to the
 * trailing edge (x = 1), y up (docs/theory.md §1).
 *
 * Threads: distinct sections may be used from distinct threads at once; a section is
 * not changed after create, so its const getters may run concurrently.
 */
#ifndef AEROSERV_GEOMETRY_H
#define AEROSERV_GEOMETRY_H

#include "aeroserv/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * @brief Opaque airfoil section handle.
 *
 * Its layout is private; create it with aeroserv_airfoil_create() or
 * aeroserv_airfoil_create_from_points() and free it with aeroserv_airfoil_destroy().
 * @since 0.1
 */
typedef struct aeroserv_airfoil aeroserv_airfoil;

/** @brief Upper or lower surface selector. @since 0.1 */
typedef enum aeroserv_surface {
    AEROSERV_SURFACE_UPPER = 1, /**< upper surface (larger y) */
    AEROSERV_SURFACE_LOWER = -1 /**< lower surface */
} aeroserv_surface;

/**
 * @brief Parameters of aeroserv_airfoil_create(). Initialise with aeroserv_airfoil_params_init().
 *
 * The strings are read during create only (borrowed for the call, not kept).
 * @since 0.1
 */
typedef struct aeroserv_airfoil_params {
    size_t struct_size;      /**< set by params_init; fields beyond it are not read */
    /** Designation: "NACA0012", "naca 2412", "0012", "NACA64A006", "64A010" (case and
     *  blanks ignored). Rules: a 4-digit MPXX needs thickness XX in 01..50 and camber
     *  M = 0 exactly when its position P = 0; a 64A name must be 64A0XX with XX in
     *  01..50 (cambered 64A names such as "64A210" are refused). Takes precedence over
     *  @ref file; NULL when @ref file is used. Default "NACA0012". */
    const char *name;
    /** Selig-format .dat coordinate file, read when name is NULL. Default NULL. */
    const char *file;
    /** NACA 4-digit only: 1 = the original open (blunt) trailing edge, coefficient
     *  -0.1015; 0 = closed (sharp) trailing edge, coefficient -0.1036. Default 0. */
    int open_te;
    /** If > 0, scale the thickness so that the maximum thickness is this fraction of
     *  the chord (any section; a 64A-series section of any thickness is obtained so).
     *  Must lie in (0, 0.5]. 0 = as designated. Default 0. */
    double thickness;
    aeroserv_log_fn log;     /**< optional log callback (default NULL); gets a failed create's message */
    void *log_user;          /**< its user pointer (default NULL) */
    char *error_text;        /**< optional caller buffer for a failed create's message (default NULL) */
    size_t error_text_size;  /**< its size in bytes (0 = none) */
} aeroserv_airfoil_params;

/** @brief Summary of a section, from aeroserv_airfoil_get_info(). @since 0.1 */
typedef struct aeroserv_airfoil_info {
    char name[64];          /**< normalised designation ("NACA 0012", "NACA 64A010"), the Selig
                                 file's title (else its base name), or "points" */
    double max_thickness;   /**< maximum thickness, chords: max of 2 y_t for NACA 4-digit and 64A
                                 sections (for a cambered NACA section, normal to the camber
                                 line), max over x of y_u - y_l for Selig files and point sets */
    double max_camber;      /**< maximum camber-line ordinate, chords (M/100 for NACA 4-digit,
                                 0 for symmetric sections) */
    double te_gap;          /**< trailing-edge thickness, chords (0 for a sharp edge) */
    int symmetric;          /**< 1 if the lower surface mirrors the upper one exactly */
} aeroserv_airfoil_info;

/**
 * @brief Fill @p p with defaults and set p->struct_size.
 * @param[out] p parameters to initialise (NULL is ignored).
 * @note Thread-safe. @since 0.1
 */
AEROSERV_API void aeroserv_airfoil_params_init(aeroserv_airfoil_params *p);

/**
 * @brief Create a section from a designation or a Selig file.
 *
 * On failure the message (e.g. "name: unknown airfoil designation 'NACA 12'") goes to
 * p->error_text and to the log callback (when @p p is usable); there is no handle to ask.
 * @param[in]  p   parameters (copied; strings read during the call only).
 * @param[out] out new handle, owned by the caller (free with aeroserv_airfoil_destroy());
 *                 NULL on failure.
 * @return AEROSERV_OK;
 *         AEROSERV_ERR_INVALID_ARG (NULL @p p or @p out, p->struct_size too small, name and
 *         file both NULL, unknown or refused designation, unusable points in a Selig file);
 *         AEROSERV_ERR_OUT_OF_RANGE (thickness outside (0, 0.5], or a Selig section with no
 *         positive thickness to scale);
 *         AEROSERV_ERR_NOT_FOUND (no NACA 64A table compiled in);
 *         AEROSERV_ERR_IO (Selig file cannot be read);
 *         AEROSERV_ERR_PARSE (Selig file syntax, message "file:line: ...");
 *         AEROSERV_ERR_BAD_MESH (a compiled-in 64A table is invalid; not expected);
 *         AEROSERV_ERR_NO_MEMORY.
 * @note Thread-safe (distinct calls share no state). @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_airfoil_create(const aeroserv_airfoil_params *p,
                                                     aeroserv_airfoil **out);

/**
 * @brief Create a section from coordinates in Selig order (trailing edge, upper surface
 *        to the leading edge, lower surface back to the trailing edge).
 *
 * A clockwise list is reversed. Unless already in unit-chord form, the points are
 * translated, scaled and derotated so that the leading edge is at (0, 0) and the
 * trailing edge at (1, 0). The section's name is "points".
 * @param[in]  x,y  n point coordinates (copied), any length unit (normalised to the chord).
 * @param[in]  n    number of points, n >= 5.
 * @param[in]  p    parameters (name, file and open_te ignored; may be NULL for defaults).
 * @param[out] out  new handle, owned by the caller (free with aeroserv_airfoil_destroy());
 *                  NULL on failure.
 * @return AEROSERV_OK;
 *         AEROSERV_ERR_INVALID_ARG (NULL @p x, @p y or @p out, p->struct_size too small, or
 *         unusable points, with a message starting "points: ...": fewer than 5 points,
 *         NaN or infinite, larger than 1e100, duplicate or too close to the previous
 *         point, no leading edge, degenerate coordinates);
 *         AEROSERV_ERR_OUT_OF_RANGE (thickness outside (0, 0.5], or no positive thickness
 *         to scale);
 *         AEROSERV_ERR_NO_MEMORY.
 *         Messages go to p->error_text and the log callback.
 * @note Thread-safe (distinct calls share no state). @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_airfoil_create_from_points(const double *x, const double *y,
                                                                 size_t n,
                                                                 const aeroserv_airfoil_params *p,
                                                                 aeroserv_airfoil **out);

/**
 * @brief Destroy a section and free what it allocated.
 * @param[in] af section (NULL accepted). A mesh generated from it does not keep it.
 * @since 0.1
 */
AEROSERV_API void aeroserv_airfoil_destroy(aeroserv_airfoil *af);

/**
 * @brief Message of the latest failure on @p af ("" if none).
 *
 * On a created handle this stays "": the getters take a const handle and report argument
 * errors by status only. Create failures have no handle; their text goes to
 * aeroserv_airfoil_params::error_text and the log callback.
 * @param[in] af section (NULL gives "").
 * @return text owned by the handle, valid while it lives; never NULL.
 * @since 0.1
 */
AEROSERV_API const char *aeroserv_airfoil_last_error(const aeroserv_airfoil *af);

/**
 * @brief Summary of the section.
 * @param[in]  af   section.
 * @param[out] info summary (name, thickness, camber, trailing-edge gap; lengths in chords).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p af or @p info).
 * @note Const getter: may run concurrently on one handle. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_airfoil_get_info(const aeroserv_airfoil *af,
                                                       aeroserv_airfoil_info *info);

/**
 * @brief Point on one surface at parameter t.
 *
 * t runs from 0 (leading edge, the same point for both surfaces) to 1 (trailing edge of
 * that surface); the point is a smooth (C2) function of t, with points clustered at the
 * leading edge for uniform t (t is close to sqrt(x)). Upper and lower surfaces joined
 * as one curve in (-t_lower, t_upper) are C1 through the leading edge.
 * @param[in]  af      section.
 * @param[in]  surface AEROSERV_SURFACE_UPPER or AEROSERV_SURFACE_LOWER.
 * @param[in]  t       surface parameter in [0, 1] (dimensionless).
 * @param[out] x,y     coordinates of the point, chords (neither may be NULL).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p af, @p x or @p y, or another
 *         @p surface value); AEROSERV_ERR_OUT_OF_RANGE (t outside [0,1] or NaN).
 * @note Const getter: may run concurrently on one handle. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_airfoil_get_surface_point(const aeroserv_airfoil *af,
                                                                aeroserv_surface surface,
                                                                double t, double *x, double *y);

/**
 * @brief Surface ordinates at chord station x (0 <= x <= 1).
 *
 * Where x(t) = x has several solutions on a surface, the one reached from the trailing
 * edge is taken. Beyond a surface's trailing-edge abscissa (a blunt cambered trailing
 * edge ends short of x = 1 on one surface) the trailing-edge ordinate of that surface is
 * returned.
 * @param[in]  af              section.
 * @param[in]  x               chord station, chords, in [0, 1].
 * @param[out] y_upper,y_lower ordinates, chords (either may be NULL).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p af);
 *         AEROSERV_ERR_OUT_OF_RANGE (x outside [0, 1] or NaN).
 * @note Const getter: may run concurrently on one handle. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_airfoil_get_y(const aeroserv_airfoil *af, double x,
                                                    double *y_upper, double *y_lower);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_GEOMETRY_H */
