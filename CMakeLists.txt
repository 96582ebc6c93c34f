cmake_minimum_required(VERSION 3.18)

# The version is written once, in include/aeroserv/version.h.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/include/aeroserv/version.h" _aeroserv_vh)
foreach(_part MAJOR MINOR PATCH)
  string(REGEX MATCH "#define AEROSERV_VERSION_${_part} ([0-9]+)" _m "${_aeroserv_vh}")
  set(AEROSERV_VERSION_${_part} "${CMAKE_MATCH_1}")
endforeach()
set(AEROSERV_VERSION "${AEROSERV_VERSION_MAJOR}.${AEROSERV_VERSION_MINOR}.${AEROSERV_VERSION_PATCH}")

project(aeroserv VERSION ${AEROSERV_VERSION} LANGUAGES C
        DESCRIPTION "Transonic aeroservoelastic simulation library")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(AEROSERV_BUILD_TESTS "Build the test suite" ON)
option(AEROSERV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AEROSERV_FUZZ "Build libFuzzer targets (clang only)" OFF)
option(AEROSERV_WITH_OPENMP "Use OpenMP inside a run when found" ON)
option(AEROSERV_WERROR "Treat warnings as errors" ON)
option(AEROSERV_PYTHON "Build and install the Python package aeroserv (cffi; needs no Python to build)" ON)
option(AEROSERV_WITH_MPI "aeroserv flutter over MPI ranks when MPI is found (the program only, never the library)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Before 1.0 the ABI may change with each minor version: SOVERSION 0.<minor> is the
# rule of STYLE_EXAMPLES §7; the issue asks for libaeroserv.so.0 during 0.x, so while
# MINOR is 1 we keep SOVERSION = MAJOR (0) and bump it with the first ABI break.
set(AEROSERV_SOVERSION ${AEROSERV_VERSION_MAJOR})

set(AEROSERV_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wstrict-prototypes
    -Wmissing-prototypes -Wno-sign-conversion)
if(AEROSERV_WERROR)
  list(APPEND AEROSERV_WARNINGS -Werror)
endif()

if(AEROSERV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(AEROSERV_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AEROSERV_FUZZ needs clang (CC=clang)")
  endif()
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(OPENBLAS REQUIRED IMPORTED_TARGET openblas)
pkg_check_modules(LAPACKE REQUIRED IMPORTED_TARGET lapacke)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
find_library(AEROSERV_LIBM m)

set(AEROSERV_OPENMP_FOUND OFF)
if(AEROSERV_WITH_OPENMP)
  find_package(OpenMP COMPONENTS C)
  if(OpenMP_C_FOUND)
    set(AEROSERV_OPENMP_FOUND ON)
  endif()
endif()

# MPI: only the aeroserv program links it (apps/flutter_mpi.c); libaeroserv never does.
set(AEROSERV_MPI_FOUND OFF)
if(AEROSERV_WITH_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    set(AEROSERV_MPI_FOUND ON)
  endif()
endif()
message(STATUS "aeroserv flutter over MPI: ${AEROSERV_MPI_FOUND}")

# ---- the library: one object library, shared and static from the same objects ----
file(GLOB AEROSERV_LIB_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/lib/*/*.c")
add_library(aeroserv_obj OBJECT ${AEROSERV_LIB_SOURCES})
target_include_directories(aeroserv_obj PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/lib ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_options(aeroserv_obj PRIVATE ${AEROSERV_WARNINGS})
target_compile_definitions(aeroserv_obj PRIVATE AEROSERV_BUILDING _POSIX_C_SOURCE=200809L)
set_target_properties(aeroserv_obj PROPERTIES C_VISIBILITY_PRESET hidden)
target_link_libraries(aeroserv_obj PUBLIC PkgConfig::OPENBLAS PkgConfig::LAPACKE PkgConfig::INIH)
if(AEROSERV_OPENMP_FOUND)
  target_link_libraries(aeroserv_obj PUBLIC OpenMP::OpenMP_C)
  target_compile_definitions(aeroserv_obj PRIVATE AEROSERV_HAVE_OPENMP=1)
endif()

# Airfoil tables compiled in from data/airfoils/*.csv (never read at run time).
file(GLOB AEROSERV_AIRFOIL_TABLES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/data/airfoils/*.csv")
set(AEROSERV_TABLES_C "${CMAKE_CURRENT_BINARY_DIR}/generated/airfoil_tables.c")
string(REPLACE ";" "|" _aeroserv_tables_arg "${AEROSERV_AIRFOIL_TABLES}")
add_custom_command(OUTPUT ${AEROSERV_TABLES_C}
  COMMAND ${CMAKE_COMMAND} -DOUT=${AEROSERV_TABLES_C} "-DTABLES=${_aeroserv_tables_arg}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_tables.cmake
  DEPENDS ${AEROSERV_AIRFOIL_TABLES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_tables.cmake
  COMMENT "Embedding airfoil tables" VERBATIM)
add_custom_target(aeroserv_tables DEPENDS ${AEROSERV_TABLES_C})
target_sources(aeroserv_obj PRIVATE ${AEROSERV_TABLES_C})

add_library(aeroserv SHARED $<TARGET_OBJECTS:aeroserv_obj>)
add_library(aeroserv_static STATIC $<TARGET_OBJECTS:aeroserv_obj>)
foreach(_t aeroserv aeroserv_static)
  target_include_directories(${_t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
target_link_libraries(aeroserv PRIVATE PkgConfig::OPENBLAS PkgConfig::LAPACKE PkgConfig::INIH ${AEROSERV_LIBM})
target_link_libraries(aeroserv_static PUBLIC
  $<BUILD_INTERFACE:PkgConfig::OPENBLAS> $<BUILD_INTERFACE:PkgConfig::LAPACKE>
  $<BUILD_INTERFACE:PkgConfig::INIH> ${AEROSERV_LIBM})
if(AEROSERV_OPENMP_FOUND)
  target_link_libraries(aeroserv PRIVATE OpenMP::OpenMP_C)
  target_link_libraries(aeroserv_static PUBLIC $<BUILD_INTERFACE:OpenMP::OpenMP_C>)
endif()
set_target_properties(aeroserv PROPERTIES
  VERSION ${AEROSERV_VERSION} SOVERSION ${AEROSERV_SOVERSION}
  C_VISIBILITY_PRESET hidden EXPORT_NAME aeroserv)
set_target_properties(aeroserv_static PROPERTIES OUTPUT_NAME aeroserv EXPORT_NAME aeroserv_static)
if(NOT AEROSERV_SANITIZE)
  # (sanitizer runtimes are linked into executables only, so not under ASan)
  target_link_options(aeroserv PRIVATE "LINKER:--no-undefined")
endif()
add_library(aeroserv::aeroserv ALIAS aeroserv)

# ---- the aeroserv program ----
file(GLOB AEROSERV_APP_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/apps/*.c")
add_executable(aeroserv_app ${AEROSERV_APP_SOURCES})
# installed, the program finds its library relative to itself: any prefix works
set_target_properties(aeroserv_app PROPERTIES OUTPUT_NAME aeroserv
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
target_compile_options(aeroserv_app PRIVATE ${AEROSERV_WARNINGS})
target_compile_definitions(aeroserv_app PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(aeroserv_app PRIVATE aeroserv ${AEROSERV_LIBM})
if(AEROSERV_MPI_FOUND)
  # (MPI::MPI_C's include directories are SYSTEM: the warnings stay ours)
  target_link_libraries(aeroserv_app PRIVATE MPI::MPI_C)
  target_compile_definitions(aeroserv_app PRIVATE AEROSERV_HAVE_MPI=1)
endif()

# ---- examples: short programs on the public API, built and run by the suite ----
file(GLOB AEROSERV_EXAMPLES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/examples/*.c")
foreach(_src ${AEROSERV_EXAMPLES})
  get_filename_component(_name "${_src}" NAME_WE)
  add_executable(example_${_name} ${_src})
  set_target_properties(example_${_name} PROPERTIES OUTPUT_NAME ${_name}
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/examples)
  target_compile_options(example_${_name} PRIVATE ${AEROSERV_WARNINGS})
  target_link_libraries(example_${_name} PRIVATE aeroserv ${AEROSERV_LIBM})
endforeach()

# ---- install: headers, both libraries, pkg-config, CMake package ----
install(DIRECTORY include/aeroserv DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(TARGETS aeroserv aeroserv_static EXPORT aeroservTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS aeroserv_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT aeroservTargets NAMESPACE aeroserv:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aeroserv)
configure_package_config_file(cmake/aeroservConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/aeroservConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aeroserv)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/aeroservConfigVersion.cmake
  VERSION ${AEROSERV_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/aeroservConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/aeroservConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aeroserv)
# Relocatable: the prefix is found from the .pc file's own place (pkg-config's pcfiledir),
# so `cmake --install --prefix P` anywhere gives a working aeroserv.pc.
file(RELATIVE_PATH AEROSERV_PC_TO_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
string(REGEX REPLACE "/$" "" AEROSERV_PC_TO_PREFIX "${AEROSERV_PC_TO_PREFIX}")
# a static link needs the OpenMP runtime when the library was built with it
set(AEROSERV_PC_OPENMP "")
if(AEROSERV_OPENMP_FOUND)
  set(AEROSERV_PC_OPENMP "${OpenMP_C_FLAGS}")
endif()
configure_file(pkgconfig/aeroserv.pc.in ${CMAKE_CURRENT_BINARY_DIR}/aeroserv.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/aeroserv.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# ---- API reference (Doxygen) ----
find_program(AEROSERV_DOXYGEN doxygen)
if(AEROSERV_DOXYGEN)
  set(AEROSERV_DOCS_OUT ${CMAKE_CURRENT_BINARY_DIR}/docs)
  configure_file(docs/Doxyfile.in ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile @ONLY)
  add_custom_target(docs COMMAND ${CMAKE_COMMAND} -E make_directory ${AEROSERV_DOCS_OUT}
    COMMAND ${AEROSERV_DOXYGEN} ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile
    COMMENT "API reference in ${AEROSERV_DOCS_OUT}/html" VERBATIM)
endif()

# the documentation beside the library: the Markdown pages and their figures always, the
# Doxygen API reference when it was built (cmake --build build --target docs) before
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md" PATTERN "*.png")
if(AEROSERV_DOXYGEN)
  install(DIRECTORY ${AEROSERV_DOCS_OUT}/html/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/api OPTIONAL)
endif()

if(AEROSERV_PYTHON)
  add_subdirectory(python)
endif()
add_subdirectory(bench)
add_subdirectory(validation)

if(AEROSERV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  # the MPI part of tests/app/test_flutter_mpi.sh (its glob-registered run does the shards)
  if(AEROSERV_MPI_FOUND)
    add_test(NAME app.test_flutter_mpi.mpirun COMMAND sh ${PROJECT_SOURCE_DIR}/tests/app/test_flutter_mpi.sh
             $<TARGET_FILE:aeroserv_app> ${CMAKE_BINARY_DIR}/tests/app_test_flutter_mpi_mpirun ${PROJECT_SOURCE_DIR}
             ${AEROSERV_SHARED_DATA} ${MPIEXEC_EXECUTABLE})
    set_tests_properties(app.test_flutter_mpi.mpirun PROPERTIES LABELS "app;mpi")
    add_test(NAME app.test_closedloop_seeds.mpirun COMMAND sh ${PROJECT_SOURCE_DIR}/tests/app/test_closedloop_seeds.sh
             $<TARGET_FILE:aeroserv_app> ${CMAKE_BINARY_DIR}/tests/app_test_closedloop_seeds_mpirun ${PROJECT_SOURCE_DIR}
             ${AEROSERV_SHARED_DATA} ${MPIEXEC_EXECUTABLE})
    set_tests_properties(app.test_closedloop_seeds.mpirun PROPERTIES LABELS "app;mpi")
  endif()
endif()
