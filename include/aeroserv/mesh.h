/**
 * @file mesh.h
 * @brief Unstructured 2-D meshes: O-mesh generation, SU2/Gmsh input, median-dual
 *        metrics for the edge-based scheme, quality report, VTU/SU2 output.
 *
 * Lengths in chords (docs/theory.md §1). Node, cell and edge indices are 0-based.
 */
#ifndef AEROSERV_MESH_H
#define AEROSERV_MESH_H

#include "aeroserv/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * @brief Opaque mesh handle: nodes, cells, edges with median-dual metrics, markers.
 *
 * Its layout is private; create it with aeroserv_mesh_create_generated() or
 * aeroserv_mesh_create_from_file() and free it with aeroserv_mesh_destroy().
 * @since 0.1
 */
typedef struct aeroserv_mesh aeroserv_mesh;
/** @brief Opaque airfoil section handle (declared in geometry.h; forward-declared here). @since 0.1 */
typedef struct aeroserv_airfoil aeroserv_airfoil;

/** @brief Boundary condition kind a marker maps to. @since 0.1 */
typedef enum aeroserv_bc {
    AEROSERV_BC_NONE = 0,     /**< not mapped (refused by the flow solver) */
    AEROSERV_BC_WALL = 1,     /**< airfoil surface: flow tangency */
    AEROSERV_BC_FARFIELD = 2  /**< characteristic far field */
} aeroserv_bc;

/** @brief Cell shapes. @since 0.1 */
typedef enum aeroserv_cell_type {
    AEROSERV_CELL_TRIANGLE = 0, /**< 3-node triangle */
    AEROSERV_CELL_QUAD = 1      /**< 4-node quadrilateral */
} aeroserv_cell_type;

/** @brief Mesh file formats. @since 0.1 */
typedef enum aeroserv_mesh_format {
    AEROSERV_MESH_FORMAT_AUTO = 0, /**< from the extension: .su2, .msh */
    AEROSERV_MESH_FORMAT_SU2 = 1,  /**< SU2 native, 2-D */
    AEROSERV_MESH_FORMAT_GMSH = 2  /**< Gmsh ASCII 2.2 or 4.1 */
} aeroserv_mesh_format;

/** @brief Parameters of the O-mesh generator. Initialise with aeroserv_mesh_gen_params_init(). @since 0.1 */
typedef struct aeroserv_mesh_gen_params {
    size_t struct_size;     /**< set by params_init; fields beyond it are not read */
    const aeroserv_airfoil *airfoil; /**< section (borrowed during create only); required */
    int n_surface;          /**< nodes on the airfoil surface, even, >= 16 (default 128) */
    int n_layers;           /**< node rings from the wall to the far field, wall ring
                                 included, >= 4 (default 32: 128 x 32 = 4096 nodes) */
    double farfield_radius; /**< far-field circle radius about mid-chord, chords (25) */
    double first_height;    /**< height of the first cell layer at the wall, chords (0.004) */
    double le_density;      /**< extra node density at the leading edge (6; 0 = none) */
    double te_density;      /**< extra node density at the trailing edge (3) */
    double hinge_density;   /**< extra node density at the hinge, both surfaces (2) */
    double hinge_x;         /**< hinge station x/c for the clustering (0.75; <= 0 none) */
    double cluster_width;   /**< width of the density bumps along the surface, chords (0.06) */
    aeroserv_cell_type cells; /**< triangles (default; quads split) or quadrilaterals */
    int renumber;           /**< 1 = reverse Cuthill-McKee renumbering (default 1) */
    aeroserv_log_fn log;    /**< optional log callback (default NULL) */
    void *log_user;         /**< its user pointer (default NULL) */
    char *error_text;       /**< optional caller buffer for a failed create's message (default NULL) */
    size_t error_text_size; /**< its size in bytes (0 = none) */
} aeroserv_mesh_gen_params;

/** @brief Parameters of the mesh readers. Initialise with aeroserv_mesh_read_params_init(). @since 0.1 */
typedef struct aeroserv_mesh_read_params {
    size_t struct_size;            /**< set by params_init; fields beyond it are not read */
    const char *path;              /**< file to read (required) */
    aeroserv_mesh_format format;   /**< default AUTO */
    /** Comma-separated marker names mapped to walls. NULL (default): markers named
     *  "airfoil", "wall" or "body" (any case). Naming an absent marker is an error. */
    const char *wall_markers;
    /** Comma-separated far-field markers. NULL (default): "farfield", "far_field",
     *  "far", "inlet_outlet" (any case). */
    const char *farfield_markers;
    int renumber;                  /**< 1 = reverse Cuthill-McKee (default 1) */
    aeroserv_log_fn log;           /**< optional log callback (default NULL) */
    void *log_user;                /**< its user pointer (default NULL) */
    char *error_text;              /**< optional caller buffer for a failed create's message (default NULL) */
    size_t error_text_size;        /**< its size in bytes (0 = none) */
} aeroserv_mesh_read_params;

/** @brief Sizes of a mesh. @since 0.1 */
typedef struct aeroserv_mesh_counts {
    /** @var aeroserv_mesh_counts::n_nodes
     *  @brief Number of nodes. */
    /** @var aeroserv_mesh_counts::n_cells
     *  @brief Number of cells, triangles and quadrilaterals. */
    /** @var aeroserv_mesh_counts::n_triangles
     *  @brief Number of triangular cells. */
    /** @var aeroserv_mesh_counts::n_quads
     *  @brief Number of quadrilateral cells. */
    /** @var aeroserv_mesh_counts::n_edges
     *  @brief Number of edges, each with one dual face. */
    size_t n_nodes, n_cells, n_triangles, n_quads, n_edges;
    size_t n_boundary_faces;  /**< boundary edges, all markers */
    /** @var aeroserv_mesh_counts::n_wall_nodes
     *  @brief Number of nodes on wall markers. */
    /** @var aeroserv_mesh_counts::n_farfield_nodes
     *  @brief Number of nodes on far-field markers. */
    size_t n_wall_nodes, n_farfield_nodes;
    size_t n_markers;         /**< number of boundary markers */
} aeroserv_mesh_counts;

/** @brief Quality report. @since 0.1 */
typedef struct aeroserv_mesh_quality {
    /** @var aeroserv_mesh_quality::min_area
     *  @brief Smallest cell area, chords^2. */
    double min_area, max_area;  /**< largest cell area, chords^2 */
    /** @var aeroserv_mesh_quality::min_edge
     *  @brief Shortest edge length, chords. */
    double min_edge, max_edge;  /**< longest edge, chords */
    double max_aspect;          /**< max over cells of longest edge^2 / (2 area) (1.15 equilateral) */
    double min_angle_deg;       /**< smallest interior cell angle, degrees */
    double domain_area;         /**< sum of cell areas, chords^2 */
    double wall_min_height;     /**< smallest distance from a wall node to its off-wall neighbour, chords */
    size_t n_inverted;          /**< cells of non-positive area (a created mesh has 0) */
} aeroserv_mesh_quality;

/** @brief A node field for aeroserv_mesh_write_vtu(). @since 0.1 */
typedef struct aeroserv_mesh_field {
    const char *name;      /**< field name shown in ParaView */
    const double *values;  /**< n_nodes * n_components values, node-major */
    int n_components;      /**< 1 (scalar) or 2/3 (vector) */
} aeroserv_mesh_field;

/**
 * @brief Fill the generator parameters with defaults and set p->struct_size.
 * @param[out] p parameters to initialise (NULL is ignored).
 * @note Thread-safe. @since 0.1
 */
AEROSERV_API void aeroserv_mesh_gen_params_init(aeroserv_mesh_gen_params *p);
/**
 * @brief Fill the reader parameters with defaults and set p->struct_size.
 * @param[out] p parameters to initialise (NULL is ignored).
 * @note Thread-safe. @since 0.1
 */
AEROSERV_API void aeroserv_mesh_read_params_init(aeroserv_mesh_read_params *p);

/**
 * @brief Generate an O-mesh around a section.
 *
 * Wall marker "airfoil" (AEROSERV_BC_WALL), outer marker "farfield"
 * (AEROSERV_BC_FARFIELD). Symmetric sections give meshes symmetric about y = 0 to the
 * last bit. On failure the message goes to p->error_text and the log callback.
 * @param[in]  p   parameters (copied; p->airfoil is borrowed during the call only).
 * @param[out] out new mesh, owned by the caller (free with aeroserv_mesh_destroy());
 *                 NULL on failure.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p p, @p out or airfoil,
 *         p->struct_size too small); AEROSERV_ERR_OUT_OF_RANGE (a parameter,
 *         named in the message); AEROSERV_ERR_BAD_MESH (the result would have inverted
 *         cells); AEROSERV_ERR_NO_MEMORY.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_create_generated(const aeroserv_mesh_gen_params *p,
                                                            aeroserv_mesh **out);

/**
 * @brief Read a mesh file (SU2 or Gmsh), build metrics, check quality.
 *
 * On failure the message goes to p->error_text and the log callback.
 * @param[in]  p   parameters (copied; strings read during the call only).
 * @param[out] out new mesh, owned by the caller (free with aeroserv_mesh_destroy());
 *                 NULL on failure.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p p, @p out or path,
 *         p->struct_size too small, unknown format value); AEROSERV_ERR_IO;
 *         AEROSERV_ERR_PARSE (message "file:line: ...");
 *         AEROSERV_ERR_UNSUPPORTED (3-D, unknown element type or version, AUTO format
 *         with an extension other than .su2 or .msh);
 *         AEROSERV_ERR_BAD_MESH (inverted or degenerate cell, with ids; boundary face not
 *         on a cell; unknown marker in a mapping); AEROSERV_ERR_NO_MEMORY.
 * @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_create_from_file(const aeroserv_mesh_read_params *p,
                                                            aeroserv_mesh **out);

/**
 * @brief Destroy a mesh and free what it allocated.
 * @param[in] mesh mesh (NULL accepted); destroy the flow solvers that borrow it first.
 * @since 0.1
 */
AEROSERV_API void aeroserv_mesh_destroy(aeroserv_mesh *mesh);

/**
 * @brief Message of the latest failure on @p mesh ("" if none).
 * @param[in] mesh mesh (NULL gives "").
 * @return text owned by the mesh, valid until the next failing call on it; never NULL.
 * @since 0.1
 */
AEROSERV_API const char *aeroserv_mesh_last_error(const aeroserv_mesh *mesh);

/**
 * @brief Sizes of the mesh; use them as the @p n of the array getters.
 * @param[in]  mesh   mesh.
 * @param[out] counts sizes.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL argument).
 * @note Const getter: may run concurrently on one mesh. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_get_counts(const aeroserv_mesh *mesh,
                                                      aeroserv_mesh_counts *counts);

/**
 * @brief Quality report, computed at create.
 * @param[in]  mesh mesh.
 * @param[out] q    report (lengths in chords, areas in chords^2).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL argument).
 * @note Const getter: may run concurrently on one mesh. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_get_quality(const aeroserv_mesh *mesh,
                                                       aeroserv_mesh_quality *q);

/**
 * @brief Node coordinates into caller arrays of n = n_nodes entries.
 * @param[in]  mesh mesh.
 * @param[out] x,y  node coordinates, chords (either may be NULL).
 * @param[in]  n    entries in each array; must equal n_nodes.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p mesh);
 *         AEROSERV_ERR_SIZE_MISMATCH (@p n differs from n_nodes).
 * @note Const getter: may run concurrently on one mesh while nothing writes (a failure
 *       records its text in the mesh). @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_get_coords(const aeroserv_mesh *mesh, double *x,
                                                      double *y, size_t n);

/**
 * @brief Median-dual areas of the nodes (n = n_nodes).
 * @param[in]  mesh mesh.
 * @param[out] area control-volume area of each node, chords^2 (not NULL).
 * @param[in]  n    entries in @p area; must equal n_nodes.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p mesh or @p area);
 *         AEROSERV_ERR_SIZE_MISMATCH (@p n differs from n_nodes).
 * @note Const getter: may run concurrently on one mesh while nothing writes (a failure
 *       records its text in the mesh). @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_get_dual_areas(const aeroserv_mesh *mesh, double *area,
                                                          size_t n);

/**
 * @brief Edges and their dual-face normals (n = n_edges). Any output may be NULL.
 * @param[in]  mesh  mesh.
 * @param[out] nodes 2n node ids, (i, j) per edge with i < j.
 * @param[out] nx,ny the integrated normal of the dual face between i and j, pointing
 *                   from i to j (length = face length, chords).
 * @param[in]  n     number of edges the arrays hold; must equal n_edges.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p mesh);
 *         AEROSERV_ERR_SIZE_MISMATCH (@p n differs from n_edges).
 * @note Const getter: may run concurrently on one mesh while nothing writes (a failure
 *       records its text in the mesh). @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_get_edges(const aeroserv_mesh *mesh, int *nodes,
                                                     double *nx, double *ny, size_t n);

/**
 * @brief Cells (n = n_cells): type per cell and 4 node ids per cell (counter-clockwise;
 *        the 4th is -1 for a triangle). Either output may be NULL.
 * @param[in]  mesh  mesh.
 * @param[out] type  n aeroserv_cell_type values.
 * @param[out] nodes 4n node ids.
 * @param[in]  n     number of cells the arrays hold; must equal n_cells.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p mesh);
 *         AEROSERV_ERR_SIZE_MISMATCH (@p n differs from n_cells).
 * @note Const getter: may run concurrently on one mesh while nothing writes (a failure
 *       records its text in the mesh). @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_get_cells(const aeroserv_mesh *mesh, int *type,
                                                     int *nodes, size_t n);

/**
 * @brief Boundary faces (n = n_boundary_faces): 2 node ids each (domain on the left),
 *        marker index, and the outward face normal (length = face length).
 *        Any output may be NULL.
 * @param[in]  mesh   mesh.
 * @param[out] nodes  2n node ids.
 * @param[out] marker n marker indices (see aeroserv_mesh_get_marker()).
 * @param[out] nx,ny  outward face normals, length = face length, chords.
 * @param[in]  n      number of faces the arrays hold; must equal n_boundary_faces.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p mesh);
 *         AEROSERV_ERR_SIZE_MISMATCH (@p n differs from n_boundary_faces).
 * @note Const getter: may run concurrently on one mesh while nothing writes (a failure
 *       records its text in the mesh). @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_get_boundary_faces(const aeroserv_mesh *mesh,
                                                              int *nodes, int *marker, double *nx,
                                                              double *ny, size_t n);

/**
 * @brief Boundary normals per node (n = n_nodes): sum over the node's boundary faces of
 *        half the outward face normal; zero at interior nodes. With the dual normals
 *        they close every control volume. Either output may be NULL.
 * @param[in]  mesh  mesh.
 * @param[out] nx,ny node boundary normals, chords.
 * @param[in]  n     entries in each array; must equal n_nodes.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p mesh);
 *         AEROSERV_ERR_SIZE_MISMATCH (@p n differs from n_nodes).
 * @note Const getter: may run concurrently on one mesh while nothing writes (a failure
 *       records its text in the mesh). @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_get_node_boundary_normals(const aeroserv_mesh *mesh,
                                                                     double *nx, double *ny,
                                                                     size_t n);

/**
 * @brief Wall nodes in order (n = n_wall_nodes): from the trailing edge (the wall node of
 *        largest x) counter-clockwise around the section, i.e. along the upper surface to
 *        the leading edge and back along the lower surface.
 * @param[in]  mesh mesh.
 * @param[out] ids  n node ids (may be NULL).
 * @param[in]  n    entries in @p ids; must equal n_wall_nodes.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p mesh);
 *         AEROSERV_ERR_SIZE_MISMATCH (@p n differs from n_wall_nodes);
 *         AEROSERV_ERR_BAD_MESH (the wall is not a single closed loop).
 * @note Const getter: may run concurrently on one mesh while nothing writes (a failure
 *       records its text in the mesh). @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_get_wall_nodes(const aeroserv_mesh *mesh, int *ids,
                                                          size_t n);

/**
 * @brief Marker @p index (0 <= index < n_markers): its name (valid while the mesh lives),
 *        boundary condition and number of faces. Any output may be NULL.
 * @param[in]  mesh    mesh.
 * @param[in]  index   marker index, 0 <= index < n_markers.
 * @param[out] name    marker name, owned by the mesh (valid while it lives).
 * @param[out] bc      boundary condition the marker maps to.
 * @param[out] n_faces number of boundary faces on the marker.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p mesh);
 *         AEROSERV_ERR_OUT_OF_RANGE (@p index >= n_markers).
 * @note Const getter: may run concurrently on one mesh while nothing writes (a failure
 *       records its text in the mesh). @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_get_marker(const aeroserv_mesh *mesh, size_t index,
                                                      const char **name, aeroserv_bc *bc,
                                                      size_t *n_faces);

/**
 * @brief Node id in the source (file order, or generator order) of each node (n = n_nodes);
 *        differs from the identity after renumbering.
 * @param[in]  mesh mesh.
 * @param[out] ids  n source node ids (not NULL).
 * @param[in]  n    entries in @p ids; must equal n_nodes.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p mesh or @p ids);
 *         AEROSERV_ERR_SIZE_MISMATCH (@p n differs from n_nodes).
 * @note Const getter: may run concurrently on one mesh while nothing writes (a failure
 *       records its text in the mesh). @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_get_original_ids(const aeroserv_mesh *mesh, int *ids,
                                                            size_t n);

/**
 * @brief Write the mesh and optional node fields as VTK XML unstructured grid (.vtu),
 *        atomically (a temporary file renamed on success).
 * @param[in] mesh     mesh (failure text is recorded in it).
 * @param[in] path     output file.
 * @param[in] fields   @p n_fields node fields (read during the call only; may be NULL
 *                     when @p n_fields is 0).
 * @param[in] n_fields number of fields.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p mesh or @p path, bad field);
 *         AEROSERV_ERR_IO; AEROSERV_ERR_NO_MEMORY.
 * @note Writes the mesh's error text: one thread per mesh. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_write_vtu(aeroserv_mesh *mesh, const char *path,
                                                     const aeroserv_mesh_field *fields,
                                                     size_t n_fields);

/**
 * @brief Write the mesh in SU2 native format, atomically (a temporary file renamed on success).
 * @param[in] mesh mesh (failure text is recorded in it).
 * @param[in] path output file.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL argument); AEROSERV_ERR_IO;
 *         AEROSERV_ERR_NO_MEMORY.
 * @note Writes the mesh's error text: one thread per mesh. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_mesh_write_su2(aeroserv_mesh *mesh, const char *path);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_MESH_H */
