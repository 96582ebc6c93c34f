/**
 * @file common.h
 * @brief Status codes, error text, logging and export macros shared by every module.
 */
#ifndef AEROSERV_COMMON_H
#define AEROSERV_COMMON_H

#include <stddef.h>

/* ---- symbol visibility --------------------------------------------------- */
/**
 * @def AEROSERV_API
 * @brief Marks a function exported from the shared library.
 *
 * Default visibility on GCC and Clang (the library is built with hidden visibility);
 * on Windows dllexport when AEROSERV_BUILDING is defined (building the library),
 * dllimport when AEROSERV_USING_SHARED is defined (using the DLL), otherwise empty.
 * @since 0.1
 */
#if defined(_WIN32) || defined(__CYGWIN__)
#  if defined(AEROSERV_BUILDING)
#    define AEROSERV_API __declspec(dllexport)
#  elif defined(AEROSERV_USING_SHARED)
#    define AEROSERV_API __declspec(dllimport)
#  else
#    define AEROSERV_API
#  endif
#elif defined(__GNUC__) || defined(__clang__)
#  define AEROSERV_API __attribute__((visibility("default")))
#else
#  define AEROSERV_API
#endif

/**
 * @def AEROSERV_DEPRECATED(msg)
 * @brief Marks a declaration as deprecated; use of it warns with @p msg (e.g. "use X").
 *
 * Expands to the compiler's deprecated attribute on GCC and Clang, to nothing elsewhere.
 * Deprecated calls stay until the next major version.
 * @since 0.1
 */
#if defined(__GNUC__) || defined(__clang__)
#  define AEROSERV_DEPRECATED(msg) __attribute__((deprecated(msg)))
#else
#  define AEROSERV_DEPRECATED(msg)
#endif

#ifdef __cplusplus
extern "C" {
#endif

/**
 * @brief The one list of status codes: X(symbol, value, message).
 *
 * Values are frozen once released; new codes are appended, none is reused.
 */
#define AEROSERV_STATUS_LIST(X)                                                  \
    X(AEROSERV_OK, 0, "success")                                                 \
    X(AEROSERV_ERR_INVALID_ARG, -1, "invalid argument")                          \
    X(AEROSERV_ERR_OUT_OF_RANGE, -2, "value out of range")                       \
    X(AEROSERV_ERR_NO_MEMORY, -3, "out of memory")                               \
    X(AEROSERV_ERR_BAD_MESH, -4, "invalid mesh")                                 \
    X(AEROSERV_ERR_NOT_CONVERGED, -5, "iteration did not converge")              \
    X(AEROSERV_ERR_NONPHYSICAL, -6, "non-physical state")                        \
    X(AEROSERV_ERR_IO, -7, "input/output error")                                 \
    X(AEROSERV_ERR_SIZE_MISMATCH, -8, "array size does not match")               \
    X(AEROSERV_ERR_STATE, -9, "call not allowed in the current state")           \
    X(AEROSERV_ERR_LAPACK, -10, "LAPACK routine failed")                         \
    X(AEROSERV_ERR_PARSE, -11, "malformed input file")                           \
    X(AEROSERV_ERR_UNKNOWN_KEY, -12, "unknown section or key")                   \
    X(AEROSERV_ERR_NOT_FOUND, -13, "no such item")                               \
    X(AEROSERV_ERR_UNSUPPORTED, -14, "unsupported feature or format")

/** @brief Status returned by every fallible call. AEROSERV_OK is 0; failures are negative. @since 0.1 */
typedef enum aeroserv_status {
#define AEROSERV__STATUS_ENUM(sym, val, msg) sym = val,
    AEROSERV_STATUS_LIST(AEROSERV__STATUS_ENUM)
#undef AEROSERV__STATUS_ENUM
} aeroserv_status;

/**
 * @brief Human-readable text of a status code.
 * @param[in] status any value, known or not.
 * @return static text (never NULL, never to be freed); "unknown status" for unknown values.
 * @note Thread-safe; never allocates. @since 0.1
 */
AEROSERV_API const char *aeroserv_strerror(aeroserv_status status);

/**
 * @brief Symbolic name of a status code, e.g. "AEROSERV_ERR_PARSE".
 * @param[in] status any value, known or not.
 * @return static text; "AEROSERV_UNKNOWN_STATUS" for unknown values.
 * @note Thread-safe; never allocates. @since 0.1
 */
AEROSERV_API const char *aeroserv_status_name(aeroserv_status status);

/** @brief Severity of a log message. @since 0.1 */
typedef enum aeroserv_log_level {
    AEROSERV_LOG_ERROR = 0,
    AEROSERV_LOG_WARNING = 1,
    AEROSERV_LOG_INFO = 2,
    AEROSERV_LOG_DEBUG = 3
} aeroserv_log_level;

/**
 * @brief Optional per-handle log callback. The library never prints.
 *
 * Called synchronously, in the thread and during the library call that produced the
 * message; the text of each recorded failure is passed at AEROSERV_LOG_ERROR.
 * @param[in] user    the pointer given with the callback (the params' log_user).
 * @param[in] level   severity.
 * @param[in] message NUL-terminated text, valid only during the call (copy it to keep it).
 * @since 0.1
 */
typedef void (*aeroserv_log_fn)(void *user, aeroserv_log_level level, const char *message);

/** @brief Maximum length (with NUL) of a handle's last-error text. @since 0.1 */
#define AEROSERV_ERROR_TEXT_MAX 512

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_COMMON_H */
