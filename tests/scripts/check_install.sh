#!/bin/sh
# check_install.sh BUILD_DIR CONSUMER_SRC WORK: install into a temporary prefix, then build
# a small external program with pkg-config and with find_package(aeroserv), and run it.
set -eu
build=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
prefix="$work/prefix"
cmake --install "$build" --prefix "$prefix" >"$work/install.log"
pcdir=$(dirname "$(find "$prefix" -name aeroserv.pc | head -n 1)")
libdir=$(dirname "$pcdir")
for f in "$prefix/include/aeroserv/aeroserv.h" "$libdir/libaeroserv.a" "$libdir/libaeroserv.so.0" \
         "$libdir/cmake/aeroserv/aeroservConfig.cmake"; do
  [ -e "$f" ] || { echo "not installed: $f"; exit 1; }
done
[ -s "$prefix/share/doc/aeroserv/api.md" ] && [ -s "$prefix/share/doc/aeroserv/theory.md" ] \
  || { echo "documentation not installed in $prefix/share/doc/aeroserv"; exit 1; }
if find "$prefix/include" -name '*internal*' | grep -q .; then echo "private header installed"; exit 1; fi
# 0. the installed program runs from this prefix as it is (its RPATH is $ORIGIN/../lib...)
env -u LD_LIBRARY_PATH "$prefix/bin/aeroserv" version | grep -q "^aeroserv [0-9]" \
  || { echo "the installed aeroserv does not run from $prefix"; exit 1; }
# 1. pkg-config, linked as the README says (-Wl,-rpath with pkg-config's libdir): it runs
#    without LD_LIBRARY_PATH
export PKG_CONFIG_PATH="$pcdir"
cc -std=c11 -Wall -Wextra -Werror "$src/consumer.c" -o "$work/consumer_pc" \
   $(pkg-config --cflags --libs aeroserv) -Wl,-rpath,"$(pkg-config --variable=libdir aeroserv)"
env -u LD_LIBRARY_PATH "$work/consumer_pc"
# 2. find_package(aeroserv): CMake puts the imported library's directory in the build
#    tree's RPATH
cmake -S "$src" -B "$work/cmake" -DCMAKE_PREFIX_PATH="$prefix" >"$work/cmake.log"
cmake --build "$work/cmake" >>"$work/cmake.log"
env -u LD_LIBRARY_PATH "$work/cmake/consumer_shared"
"$work/cmake/consumer_static"
# 3. the Python package from the prefix, finding the installed library relative to itself
pydir="$prefix/lib/python3/dist-packages"
[ -s "$pydir/aeroserv/_cdef.h" ] || { echo "the Python package is not installed in $pydir"; exit 1; }
env -u LD_LIBRARY_PATH -u AEROSERV_LIBRARY PYTHONPATH="$pydir" /usr/bin/python3 -c '
import aeroserv, os, sys
lib = os.path.realpath(aeroserv._lib._config.LIBRARY if os.path.isabs(aeroserv._lib._config.LIBRARY) else
                       os.path.join(os.path.dirname(aeroserv._lib.__file__), aeroserv._lib._config.LIBRARY))
assert lib.startswith(os.path.realpath(sys.argv[1])), lib
af = aeroserv.Airfoil("NACA0012")
assert aeroserv.Mesh.generate(af, n_surface=32, n_layers=8).n_nodes == 256
print("installed Python package", aeroserv.__version__, "uses", lib)' "$prefix"
echo "install check passed"
