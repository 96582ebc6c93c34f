# Benchmarks: built with the library, run by bench/run.sh (never by the test suite).
file(GLOB _bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.c")
foreach(_src ${_bench_sources})
  get_filename_component(_name "${_src}" NAME_WE)
  add_executable(bench_${_name} ${_src})
  set_target_properties(bench_${_name} PROPERTIES OUTPUT_NAME ${_name}
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  target_compile_options(bench_${_name} PRIVATE ${AEROSERV_WARNINGS} -Wno-missing-prototypes)
  target_compile_definitions(bench_${_name} PRIVATE _POSIX_C_SOURCE=200809L)
  target_link_libraries(bench_${_name} PRIVATE aeroserv_static m)
endforeach()
