# The Python package `aeroserv` (cffi ABI mode over libaeroserv; docs/python.md).
#
# _cdef.h: the public headers run through the C preprocessor with no predefined macros and
# empty <stddef.h>/<stdint.h> (cffi knows size_t and uint64_t), so AEROSERV_API expands to
# nothing and every struct is declared exactly as C sees it.
# _config.py: the library's path, the build tree's here and, installed, relative to the
# package (so an installed prefix can move).
set(_py_src ${CMAKE_CURRENT_SOURCE_DIR}/aeroserv)
set(_py_out ${CMAKE_CURRENT_BINARY_DIR}/aeroserv)
file(GLOB _py_files CONFIGURE_DEPENDS ${_py_src}/*.py)
file(GLOB _py_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/aeroserv/*.h)

add_custom_command(
  OUTPUT ${_py_out}/_cdef.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_py_out}
  COMMAND ${CMAKE_C_COMPILER} -E -P -undef -nostdinc -I${CMAKE_CURRENT_SOURCE_DIR}/stdinc
          -I${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/include/aeroserv/aeroserv.h -o ${_py_out}/_cdef.h
  DEPENDS ${_py_headers}
  COMMENT "Python: the cffi declarations from the public headers"
  VERBATIM)

set(_py_copied)
foreach(_f ${_py_files})
  get_filename_component(_n ${_f} NAME)
  add_custom_command(OUTPUT ${_py_out}/${_n} COMMAND ${CMAKE_COMMAND} -E copy ${_f} ${_py_out}/${_n}
                     DEPENDS ${_f} VERBATIM)
  list(APPEND _py_copied ${_py_out}/${_n})
endforeach()

# the build tree's library, for the tests and for PYTHONPATH=build/python
file(GENERATE OUTPUT ${_py_out}/_config.py CONTENT
"# Written by CMake (python/CMakeLists.txt): where this package finds libaeroserv.
LIBRARY = \"$<TARGET_SONAME_FILE:aeroserv>\"
SOVERSION = ${AEROSERV_SOVERSION}
")
add_custom_target(aeroserv_python ALL DEPENDS ${_py_out}/_cdef.h ${_py_copied} aeroserv)

# installed: <prefix>/lib/python3/dist-packages/aeroserv (Debian's path for /usr/local and
# /usr), the library found relative to it
set(AEROSERV_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where `aeroserv` is installed, relative to the prefix")
file(RELATIVE_PATH AEROSERV_PY_LIBRARY ${CMAKE_INSTALL_PREFIX}/${AEROSERV_PYTHON_INSTALL_DIR}/aeroserv
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/libaeroserv.so.${AEROSERV_SOVERSION})
configure_file(${_py_src}/_config.py.in ${CMAKE_CURRENT_BINARY_DIR}/install/_config.py @ONLY)
install(FILES ${_py_files} ${_py_out}/_cdef.h ${CMAKE_CURRENT_BINARY_DIR}/install/_config.py
        DESTINATION ${AEROSERV_PYTHON_INSTALL_DIR}/aeroserv)
