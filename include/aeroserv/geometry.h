/**
 * @file geometry.h
 * @brief Airfoil sections: NACA 4-digit, NACA 64A symmetric, Selig coordinate files.
 *
 * Lengths are in chords; the section runs from the leading edge (x = 0) to the
 * trailing edge (x = 1), y up (DESIGN.md §2).
 */
#ifndef AEROSERV_GEOMETRY_H
#define AEROSERV_GEOMETRY_H

#include "aeroserv/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Opaque airfoil section. */
typedef struct aeroserv_airfoil aeroserv_airfoil;

/** @brief Upper or lower surface selector. */
typedef enum aeroserv_surface {
    AEROSERV_SURFACE_UPPER = 1,
    AEROSERV_SURFACE_LOWER = -1
} aeroserv_surface;

/** @brief Parameters of aeroserv_airfoil_create(). Initialise with aeroserv_airfoil_params_init(). */
typedef struct aeroserv_airfoil_params {
    size_t struct_size;      /**< set by params_init; fields beyond it are not read */
    /** Designation: "NACA0012", "naca 2412", "0012", "NACA64A006", "64A010" (case and
     *  blanks ignored). NULL when @ref file is used. Default "NACA0012". */
    const char *name;
    /** Selig-format .dat coordinate file, read when name is NULL. Default NULL. */
    const char *file;
    /** NACA 4-digit only: 1 = the original open (blunt) trailing edge, coefficient
     *  -0.1015; 0 = closed (sharp) trailing edge, coefficient -0.1036. Default 0. */
    int open_te;
    /** If > 0, scale the thickness so that the maximum thickness is this fraction of
     *  the chord (any section; a 64A-series section of any thickness is obtained so).
     *  0 = as designated. Default 0. */
    double thickness;
    aeroserv_log_fn log;     /**< optional log callback (default NULL) */
    void *log_user;          /**< its user pointer */
    char *error_text;        /**< optional caller buffer for a failed create's message */
    size_t error_text_size;  /**< its size in bytes (0 = none) */
} aeroserv_airfoil_params;

/** @brief Summary of a section. */
typedef struct aeroserv_airfoil_info {
    char name[64];          /**< normalised designation ("NACA 0012") or file's title */
    double max_thickness;   /**< maximum thickness, chords */
    double max_camber;      /**< maximum camber-line ordinate, chords */
    double te_gap;          /**< trailing-edge thickness, chords (0 for a sharp edge) */
    int symmetric;          /**< 1 if the lower surface mirrors the upper one exactly */
} aeroserv_airfoil_info;

/** @brief Fill @p p with defaults. @since 0.1 */
AEROSERV_API void aeroserv_airfoil_params_init(aeroserv_airfoil_params *p);

/**
 * @brief Create a section from a designation or a Selig file.
 * @param[in]  p   parameters (copied).
 * @param[out] out new handle, NULL on failure.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL, unknown designation);
 *         AEROSERV_ERR_OUT_OF_RANGE (thickness); AEROSERV_ERR_IO, AEROSERV_ERR_PARSE
 *         (Selig file, message with file:line); AEROSERV_ERR_NO_MEMORY.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_airfoil_create(const aeroserv_airfoil_params *p,
                                                     aeroserv_airfoil **out);

/**
 * @brief Create a section from coordinates in Selig order (trailing edge, upper surface
 *        to the leading edge, lower surface back to the trailing edge).
 * @param[in] x,y  n points (copied), n >= 5; chord need not be unity (normalised).
 * @param[in] p    parameters (name, file and open_te ignored; may be NULL).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_airfoil_create_from_points(const double *x, const double *y,
                                                                 size_t n,
                                                                 const aeroserv_airfoil_params *p,
                                                                 aeroserv_airfoil **out);

/** @brief Destroy (NULL accepted). @since 0.1 */
AEROSERV_API void aeroserv_airfoil_destroy(aeroserv_airfoil *af);

/** @brief Message of the latest failure on @p af ("" if none). @since 0.1 */
AEROSERV_API const char *aeroserv_airfoil_last_error(const aeroserv_airfoil *af);

/** @brief Summary of the section. @since 0.1 */
AEROSERV_API aeroserv_status aeroserv_airfoil_get_info(const aeroserv_airfoil *af,
                                                       aeroserv_airfoil_info *info);

/**
 * @brief Point on one surface at parameter t.
 *
 * t runs from 0 (leading edge, the same point for both surfaces) to 1 (trailing edge of
 * that surface); the point is a smooth (C2) function of t, with points clustered at the
 * leading edge for uniform t (t is close to sqrt(x)). Upper and lower surfaces joined
 * as one curve in (-t_lower, t_upper) are C1 through the leading edge.
 * @return AEROSERV_OK, AEROSERV_ERR_INVALID_ARG, AEROSERV_ERR_OUT_OF_RANGE (t outside [0,1]).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_airfoil_get_surface_point(const aeroserv_airfoil *af,
                                                                aeroserv_surface surface,
                                                                double t, double *x, double *y);

/**
 * @brief Surface ordinates at chord station x (0 <= x <= 1).
 * @param[out] y_upper,y_lower ordinates (either may be NULL).
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_airfoil_get_y(const aeroserv_airfoil *af, double x,
                                                    double *y_upper, double *y_lower);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_GEOMETRY_H */
