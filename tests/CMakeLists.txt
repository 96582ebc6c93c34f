pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

set(AEROSERV_SHARED_DATA "${PROJECT_SOURCE_DIR}/data/meshes" CACHE PATH
    "External meshes the tests read (data/meshes/README.md: source and licence)")
set(AEROSERV_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}/data")

# Unit tests: tests/unit/test_<module>.c, one executable each, linked statically so that
# aeroserv__ internals are reachable.
file(GLOB _unit_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.c")
foreach(_src ${_unit_tests})
  get_filename_component(_name "${_src}" NAME_WE)
  add_executable(${_name} ${_src})
  target_compile_options(${_name} PRIVATE ${AEROSERV_WARNINGS} -Wno-missing-prototypes)
  target_compile_definitions(${_name} PRIVATE _POSIX_C_SOURCE=200809L
    AEROSERV_TEST_DATA="${AEROSERV_TEST_DATA}" AEROSERV_SHARED_DATA="${AEROSERV_SHARED_DATA}")
  target_include_directories(${_name} PRIVATE ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(${_name} PRIVATE aeroserv_static PkgConfig::CMOCKA)
  add_test(NAME unit.${_name} COMMAND ${_name})
  set_tests_properties(unit.${_name} PROPERTIES LABELS unit
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout")
endforeach()
# The sanitizer build's test_openloop: at exit LeakSanitizer's tracer (clang 14, glibc 2.36)
# dies with signal 11 reading a dynamic-TLS block whose bounds it takes from glibc's internals
# ("DTLS 8 at 0x22a3-0x20000033a5"; reproducible since commit 5b2b3ea, which changed only a
# loop of lib/flow/dual.c; every test of the binary passes, ASan and UBSan report nothing).
# TLS is not scanned for this one test; glibc's dlerror buffer, reachable only from TLS, is
# then suppressed by name (tests/lsan_tls.supp). Leak checking of libaeroserv's memory stays.
if(AEROSERV_SANITIZE AND TARGET test_openloop)
  set_tests_properties(unit.test_openloop PROPERTIES ENVIRONMENT
    "CMOCKA_MESSAGE_OUTPUT=stdout;LSAN_OPTIONS=use_tls=0:suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_tls.supp")
endif()

# Every public header compiles alone.
file(GLOB _headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/include/aeroserv/*.h")
set(_hdr_srcs "")
foreach(_h ${_headers})
  get_filename_component(_hn "${_h}" NAME_WE)
  set(_hs "${CMAKE_CURRENT_BINARY_DIR}/header_alone_${_hn}.c")
  file(WRITE "${_hs}.tmp" "#include \"aeroserv/${_hn}.h\"\nint aeroserv_header_alone_${_hn}(void);\nint aeroserv_header_alone_${_hn}(void) { return 0; }\n")
  configure_file("${_hs}.tmp" "${_hs}" COPYONLY)
  list(APPEND _hdr_srcs "${_hs}")
endforeach()
add_library(header_alone OBJECT ${_hdr_srcs})
target_include_directories(header_alone PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_compile_options(header_alone PRIVATE ${AEROSERV_WARNINGS})

# Integration tests (real runs of the library and the program).
file(GLOB _int_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/integration/itest_*.c")
foreach(_src ${_int_tests})
  get_filename_component(_name "${_src}" NAME_WE)
  add_executable(${_name} ${_src})
  target_compile_options(${_name} PRIVATE ${AEROSERV_WARNINGS} -Wno-missing-prototypes)
  target_compile_definitions(${_name} PRIVATE _POSIX_C_SOURCE=200809L
    AEROSERV_TEST_DATA="${AEROSERV_TEST_DATA}" AEROSERV_SHARED_DATA="${AEROSERV_SHARED_DATA}")
  target_include_directories(${_name} PRIVATE ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(${_name} PRIVATE aeroserv_static PkgConfig::CMOCKA)
  add_test(NAME integration.${_name} COMMAND ${_name})
  set_tests_properties(integration.${_name} PROPERTIES LABELS integration
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout")
endforeach()

# Shell-driven tests: layering, symbols, install/consumer, valgrind, the program.
add_test(NAME abi.layering COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_layering.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(abi.layering PROPERTIES LABELS abi)
if(NOT AEROSERV_SANITIZE AND NOT AEROSERV_FUZZ)
  add_test(NAME abi.exported_symbols
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_symbols.sh $<TARGET_FILE:aeroserv> $<TARGET_FILE:aeroserv_static>)
  set_tests_properties(abi.exported_symbols PROPERTIES LABELS abi)
  add_test(NAME install.consumer
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_install.sh ${PROJECT_BINARY_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/install ${CMAKE_CURRENT_BINARY_DIR}/install_check)
  set_tests_properties(install.consumer PROPERTIES LABELS install RUN_SERIAL TRUE)
  if(AEROSERV_DOXYGEN)
    add_test(NAME docs.api COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target docs)
    set_tests_properties(docs.api PROPERTIES LABELS docs)
  endif()
  find_program(VALGRIND valgrind)
  if(VALGRIND)
    add_test(NAME valgrind.aeroserv_mesh
      COMMAND ${VALGRIND} --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite
              $<TARGET_FILE:aeroserv_app> mesh --quiet --no-png --output ${CMAKE_CURRENT_BINARY_DIR}/valgrind_out)
    set_tests_properties(valgrind.aeroserv_mesh PROPERTIES LABELS valgrind)
  endif()
  add_test(NAME example.mesh_report_generated COMMAND example_mesh_report NACA2412)
  add_test(NAME example.mesh_report_su2 COMMAND example_mesh_report ${AEROSERV_SHARED_DATA}/mesh_NACA0012_inv.su2)
  set_tests_properties(example.mesh_report_generated example.mesh_report_su2 PROPERTIES LABELS example)
  # the open-loop run of the library from a C program: Fig. 7's section flutters at U 1.9
  # and is stable at U 1.0 (4 periods of 24 steps on the example's small mesh)
  add_test(NAME example.open_loop_flutter COMMAND example_open_loop 1.9 4 24)
  set_tests_properties(example.open_loop_flutter PROPERTIES LABELS example
    PASS_REGULAR_EXPRESSION "U 1.9: flutter \\(growing\\), zeta -0\\.0[0-9]+, .*; unstable;")
  # the flutter speed at one Mach number from the library's search and open-loop runs, with
  # the library's default inner iterations (Newton-Krylov, held switch, 4 orders since 0.3;
  # LU-SGS to 2 orders gave 1.7498, bracket 1.7297 to 1.7700; before capped steps kept
  # their best iterate, 1.7505, bracket 1.7304 to 1.7705, and 1.7504, bracket 1.7304 to
  # 1.7704, with the best iterate and before the extrapolated start, 1.7505, bracket 1.7304
  # to 1.7705, before the dissipation and the fluxes were summed in one pass, 1.7506, bracket
  # 1.7304 to 1.7707, before the extrapolation had to lower the largest residual too: the
  # violent U 3 run has steps at the cap, which round-off and the start move, and the
  # search's next speeds follow its damping; 1.7503, bracket 1.7304 to 1.7701, before the
  # preconditioner's dissipation was scaled by 1.5; 1.7505, bracket 1.7304 to 1.7706, before
  # a step at the cap was redone as two halves, docs/theory.md 7.7: the U 3 run's damping
  # moved from its capped steps, and the search's path with it; 1.7515, bracket 1.7305 to
  # 1.7726, before a converged step that lost entropy was redone with the held switch raised,
  # docs/theory.md 7.3: the violent U 3 run's zeta -0.69618 became -0.69327, the next speed
  # 1.77256 became 1.77293, the other runs are the same to the printed digits)
  add_test(NAME example.flutter_boundary COMMAND example_flutter_boundary 0.8 0.05 3)
  set_tests_properties(example.flutter_boundary PROPERTIES LABELS example
    PASS_REGULAR_EXPRESSION "M 0.8: flutter at U = 1.7517 \\(bracket 1.7305 to 1.7729, 6 runs\\)")
  # the closed-loop run of the library from a C program: 90 samples of 4 steps reach a
  # verdict 18 samples after the disturbance, every step counted
  add_test(NAME example.closed_loop COMMAND example_closed_loop 90 4)
  set_tests_properties(example.closed_loop PROPERTIES LABELS example
    PASS_REGULAR_EXPRESSION "in the last: (not )?suppressed\n.*inner iterations: [0-9]+ over 360 steps, [0-9]+ steps stopped")
  # the same with a fixed-gain law of the example's own in place of the LQ controller
  add_test(NAME example.closed_loop_law COMMAND example_closed_loop 40 4 0.5)
  set_tests_properties(example.closed_loop_law PROPERTIES LABELS example
    PASS_REGULAR_EXPRESSION "sample  24  law ")
  add_test(NAME example.open_loop_stable COMMAND example_open_loop 1.0 4 24)
  set_tests_properties(example.open_loop_stable PROPERTIES LABELS example
    PASS_REGULAR_EXPRESSION "U 1: decaying, zeta \\+0\\.[0-9]+, .*; stable;")
  file(GLOB _app_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/app/test_*.sh")
  foreach(_src ${_app_tests})
    get_filename_component(_name "${_src}" NAME_WE)
    add_test(NAME app.${_name} COMMAND sh ${_src} $<TARGET_FILE:aeroserv_app>
             ${CMAKE_CURRENT_BINARY_DIR}/app_${_name} ${PROJECT_SOURCE_DIR} ${AEROSERV_SHARED_DATA})
    set_tests_properties(app.${_name} PROPERTIES LABELS app)
  endforeach()
  # The Python package (python/, docs/python.md) under Debian's interpreter, which has
  # python3-cffi, python3-numpy, python3-pytest and python3-matplotlib (scripts/install-deps)
  if(AEROSERV_PYTHON)
    set(AEROSERV_PYTHON3 /usr/bin/python3 CACHE FILEPATH "Python with cffi, NumPy and pytest for the tests")
    set(_py_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "AEROSERV_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
        "AEROSERV_BINARY_DIR=${PROJECT_BINARY_DIR}" "MPLBACKEND=Agg" "PYTHONDONTWRITEBYTECODE=1")
    add_test(NAME python.pytest COMMAND ${AEROSERV_PYTHON3} -m pytest -q -p no:cacheprovider
             ${CMAKE_CURRENT_SOURCE_DIR}/python)
    add_test(NAME example.python_compare_controllers
             COMMAND ${AEROSERV_PYTHON3} ${PROJECT_SOURCE_DIR}/examples/python/compare_controllers.py --quick
                     --out ${CMAKE_CURRENT_BINARY_DIR}/python_compare_controllers)
    set_tests_properties(python.pytest example.python_compare_controllers PROPERTIES LABELS python
      ENVIRONMENT "${_py_env}" WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(example.python_compare_controllers PROPERTIES
      PASS_REGULAR_EXPRESSION "adaptive LQ: .*\nfixed gain: .*\nplot: ")
  endif()
endif()

# Fuzz targets: tests/fuzz/fuzz_<parser>.c with a corpus in tests/fuzz/corpus/<parser>/.
if(AEROSERV_FUZZ)
  set(AEROSERV_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz target runs in the suite")
  # The library again, with coverage instrumentation for libFuzzer (the other targets
  # of this build use the plain sanitizer objects).
  set_source_files_properties(${AEROSERV_TABLES_C} PROPERTIES GENERATED TRUE)
  add_library(aeroserv_fuzzlib STATIC ${AEROSERV_LIB_SOURCES} ${AEROSERV_TABLES_C})
  add_dependencies(aeroserv_fuzzlib aeroserv_tables)
  target_include_directories(aeroserv_fuzzlib PUBLIC ${PROJECT_SOURCE_DIR}/include
    PRIVATE ${PROJECT_SOURCE_DIR}/lib)
  target_compile_definitions(aeroserv_fuzzlib PRIVATE AEROSERV_BUILDING _POSIX_C_SOURCE=200809L)
  target_compile_options(aeroserv_fuzzlib PRIVATE ${AEROSERV_WARNINGS} -fsanitize=fuzzer-no-link)
  target_link_libraries(aeroserv_fuzzlib PUBLIC PkgConfig::OPENBLAS PkgConfig::LAPACKE PkgConfig::INIH m)
  file(GLOB _fuzz CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.c")
  foreach(_src ${_fuzz})
    get_filename_component(_name "${_src}" NAME_WE)
    string(REPLACE "fuzz_" "" _parser "${_name}")
    add_executable(${_name} ${_src})
    target_include_directories(${_name} PRIVATE ${PROJECT_SOURCE_DIR}/lib)
    target_compile_definitions(${_name} PRIVATE _POSIX_C_SOURCE=200809L)
    target_compile_options(${_name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${_name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${_name} PRIVATE aeroserv_fuzzlib)
    add_test(NAME fuzz.${_parser}
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/scripts/run_fuzz.sh $<TARGET_FILE:${_name}>
              ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${_parser} ${CMAKE_CURRENT_BINARY_DIR}/fuzzwork_${_parser}
              ${AEROSERV_FUZZ_SECONDS})
    set_tests_properties(fuzz.${_parser} PROPERTIES LABELS fuzz TIMEOUT 600)
  endforeach()
endif()
