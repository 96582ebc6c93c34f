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
# bench/roundoff_floor reads the round-off scale of lib/flow (an internal function)
if(TARGET bench_roundoff_floor)
  target_include_directories(bench_roundoff_floor PRIVATE ${PROJECT_SOURCE_DIR}/lib)
endif()

# bench/closedloop times the library calls made inside the adaptive loop and the coupled
# system by wrapping them at link time (GNU ld --wrap; the static library's calls between
# its objects are redirected to the bench's timing wrappers).
if(TARGET bench_closedloop)
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    foreach(_fn aeroserv_filter_step aeroserv_estimator_step aeroserv_controller_engage aeroserv_controller_update
                aeroserv_controller_get_state aeroserv_controller_command aeroserv_actuator_step aeroserv_coupled_step
                aeroserv_deformer_step aeroserv_deformer_solve_springs)
      target_link_options(bench_closedloop PRIVATE "LINKER:--wrap=${_fn}")
    endforeach()
  else()
    set_target_properties(bench_closedloop PROPERTIES EXCLUDE_FROM_ALL TRUE)
  endif()
endif()
