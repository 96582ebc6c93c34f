/**
 * @file version.h
 * @brief Version numbers of libaeroserv (the only place they are written).
 *
 * The top-level CMakeLists.txt reads the three numbers below before project().
 */
#ifndef AEROSERV_VERSION_H
#define AEROSERV_VERSION_H

#include "aeroserv/common.h"

/** @brief Major version of these headers; from 1.0 on, the same major means the same ABI. @since 0.1 */
#define AEROSERV_VERSION_MAJOR 0
/** @brief Minor version of these headers (before 1.0 each minor is a new ABI, SONAME 0.minor). @since 0.1 */
#define AEROSERV_VERSION_MINOR 3
/** @brief Patch version of these headers (fixes only, no interface change). @since 0.1 */
#define AEROSERV_VERSION_PATCH 0

/** @brief Version of these headers as one number: major*10000 + minor*100 + patch. @since 0.1 */
#define AEROSERV_VERSION_NUMBER \
    (AEROSERV_VERSION_MAJOR * 10000 + AEROSERV_VERSION_MINOR * 100 + AEROSERV_VERSION_PATCH)

#define AEROSERV__STR2(x) #x
#define AEROSERV__STR(x) AEROSERV__STR2(x)
/** @brief Version of these headers as a string literal, "major.minor.patch". @since 0.1 */
#define AEROSERV_VERSION_STRING                                                     \
    AEROSERV__STR(AEROSERV_VERSION_MAJOR) "." AEROSERV__STR(AEROSERV_VERSION_MINOR) \
    "." AEROSERV__STR(AEROSERV_VERSION_PATCH)

#ifdef __cplusplus
extern "C" {
#endif

/**
 * @brief Version of the library actually linked, as AEROSERV_VERSION_NUMBER.
 *
 * Compare with AEROSERV_VERSION_NUMBER to detect a header/library mismatch.
 * @return major*10000 + minor*100 + patch.
 * @note Thread-safe. @since 0.1
 */
AEROSERV_API unsigned aeroserv_version(void);

/**
 * @brief Version of the library actually linked, as a static string.
 * @return "major.minor.patch"; never NULL, never to be freed.
 * @note Thread-safe. @since 0.1
 */
AEROSERV_API const char *aeroserv_version_string(void);

#ifdef __cplusplus
}
#endif

#endif /* AEROSERV_VERSION_H */
