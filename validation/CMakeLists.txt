# Validation programs: long runs, started by validation/run.sh, never by the test suite.
file(GLOB _val_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.c")
foreach(_src ${_val_sources})
  get_filename_component(_name "${_src}" NAME_WE)
  add_executable(validation_${_name} ${_src})
  set_target_properties(validation_${_name} PROPERTIES OUTPUT_NAME ${_name}
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/validation)
  target_compile_options(validation_${_name} PRIVATE ${AEROSERV_WARNINGS} -Wno-missing-prototypes)
  target_compile_definitions(validation_${_name} PRIVATE _POSIX_C_SOURCE=200809L)
  target_link_libraries(validation_${_name} PRIVATE aeroserv_static m)
endforeach()
