/**
 * @file checkpoint.h
 * @brief Checkpoint and restart of a whole coupled system (flow, grid, deformer and
 *        structure), bit for bit, with an opaque user blob.
 *
 * A checkpoint holds everything that determines the future of a coupled run: the flow
 * state and its previous time level, the current grid and its metrics, the swept areas of
 * the previous step, the deformer's predictor and the structural state with its history.
 * Restarting from it into a freshly created system (same mesh, same parameters) gives the
 * same results, bit for bit, as the run that wrote it. The file format is described in
 * docs/checkpoint.md.
 */
#ifndef AEROSERV_CHECKPOINT_H
#define AEROSERV_CHECKPOINT_H

#include <stddef.h>
#include <stdint.h>

#include "aeroserv/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Opaque coupled system (coupled.h). */
typedef struct aeroserv_coupled aeroserv_coupled;

/** @brief The checkpoint format version this library writes, and the newest it reads (2 since
 *         0.3: adds the dual-time level two steps back, section FLM2; version 1 files are
 *         read, and their next step starts its inner iterations from the linear
 *         extrapolation; docs/checkpoint.md). @since 0.1 */
#define AEROSERV_CHECKPOINT_VERSION 2

/**
 * @brief What a checkpoint file holds, from aeroserv_checkpoint_get_info().
 *
 * Set @c struct_size to @c sizeof(aeroserv_checkpoint_info) before the call: the library
 * writes only the fields inside that size, so fields can be appended without an ABI break.
 * @since 0.1
 */
typedef struct aeroserv_checkpoint_info {
    size_t struct_size;        /**< set by the caller: sizeof(aeroserv_checkpoint_info) */
    unsigned version;          /**< format version of the file */
    long step;                 /**< coupled steps done when it was written */
    double time;               /**< flow time when it was written, c/a_inf */
    double dt;                 /**< time step of the run that wrote it, c/a_inf */
    int scheme;                /**< AEROSERV_COUPLED_EXPLICIT or AEROSERV_COUPLED_DUAL */
    int n_dof;                 /**< structural degrees of freedom (2 or 3) */
    size_t n_nodes;            /**< mesh nodes */
    size_t n_edges;            /**< mesh edges */
    size_t n_wall;             /**< wall boundary nodes */
    size_t n_far;              /**< far-field boundary nodes */
    uint64_t mesh_fingerprint; /**< FNV-1a 64 of the initial grid coordinates and edge list */
    size_t user_size;          /**< bytes of the user blob */
    size_t file_size;          /**< bytes of the whole file */
} aeroserv_checkpoint_info;

/**
 * @brief Write the whole state of a coupled system, and a user blob, to a checkpoint file.
 *
 * The file is written to a temporary next to @p path and renamed over it only once it is
 * complete, so that @p path always holds either the old or the new checkpoint, never a
 * partial one. Call it between steps.
 * @param[in]  c               coupled system (not modified).
 * @param[in]  path            file to write (replaced if it exists).
 * @param[in]  user_blob       opaque bytes stored with the state (e.g. a controller's or an
 *                             application's own state and counters); may be NULL when
 *                             @p user_size is 0.
 * @param[in]  user_size       bytes of @p user_blob.
 * @param[out] error_text      optional buffer for the failure message (NULL accepted).
 * @param[in]  error_text_size its size in bytes (0 with a NULL buffer).
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p c or @p path, NULL blob with a
 *         non-zero size); AEROSERV_ERR_NO_MEMORY; AEROSERV_ERR_IO (cannot create, write or
 *         rename the file: the message names the file and the system's reason).
 * @note Reads @p c only; may run concurrently with other const calls on it. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_checkpoint_write(const aeroserv_coupled *c, const char *path,
                                                       const void *user_blob, size_t user_size, char *error_text,
                                                       size_t error_text_size);

/**
 * @brief Restore the whole state of a coupled system, and the user blob, from a checkpoint.
 *
 * The system must have been created on the same mesh with the same number of degrees of
 * freedom; it should have the same parameters (flow, structure, deformer, scheme and time
 * step) as the run that wrote the file, for then the continued run is the same bit for bit.
 * The file is read whole and validated (magic, byte order, version, length, checksum, mesh
 * fingerprint, sizes, blob capacity) before anything is changed: on any failure @p c and
 * the borrowed flow and deformer keep their state (only the last-error text of @p c is set).
 * @param[in,out] c               coupled system to restore.
 * @param[in]     path            checkpoint file.
 * @param[out]    user_blob       receives the user blob (may be NULL when @p user_capacity is 0).
 * @param[in]     user_capacity   bytes available at @p user_blob.
 * @param[out]    user_size       bytes of the stored blob (may be NULL); set also when the
 *                                blob does not fit, so that the caller can retry.
 * @param[out]    error_text      optional buffer for the failure message (NULL accepted).
 * @param[in]     error_text_size its size in bytes.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL @p c or @p path, NULL blob with a
 *         non-zero capacity); AEROSERV_ERR_IO (cannot open or read the file);
 *         AEROSERV_ERR_NO_MEMORY; AEROSERV_ERR_PARSE ("<path>: <what>": not a checkpoint
 *         (bad magic), wrong byte order, newer format version, truncated or overlong file,
 *         checksum mismatch, malformed section, written for another mesh (fingerprint),
 *         sizes that do not match this system); AEROSERV_ERR_SIZE_MISMATCH (the stored
 *         blob is larger than @p user_capacity).
 * @note Modifies @p c and its borrowed flow and deformer: no other call on them may run
 *       at the same time. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_checkpoint_read(aeroserv_coupled *c, const char *path, void *user_blob,
                                                      size_t user_capacity, size_t *user_size, char *error_text,
                                                      size_t error_text_size);

/**
 * @brief Describe a checkpoint file without restoring it (the file is validated as by
 *        aeroserv_checkpoint_read(), except for the checks against a system).
 * @param[in]  path            checkpoint file.
 * @param[out] info            description; its @c struct_size must be set by the caller.
 * @param[out] error_text      optional buffer for the failure message (NULL accepted).
 * @param[in]  error_text_size its size in bytes.
 * @return AEROSERV_OK; AEROSERV_ERR_INVALID_ARG (NULL argument, @c struct_size too small);
 *         AEROSERV_ERR_IO; AEROSERV_ERR_NO_MEMORY; AEROSERV_ERR_PARSE (as for
 *         aeroserv_checkpoint_read()).
 * @note Thread-safe; touches no handle. @since 0.1
 */
AEROSERV_API aeroserv_status aeroserv_checkpoint_get_info(const char *path, aeroserv_checkpoint_info *info,
                                                          char *error_text, size_t error_text_size);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_CHECKPOINT_H */
