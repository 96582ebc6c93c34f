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
[ -e "$prefix/include/aeroserv/../../lib" ] || true
if find "$prefix/include" -name '*internal*' | grep -q .; then echo "private header installed"; exit 1; fi
# 1. pkg-config
cc -std=c11 -Wall -Wextra -Werror "$src/consumer.c" -o "$work/consumer_pc" \
   $(PKG_CONFIG_PATH="$pcdir" pkg-config --cflags --libs aeroserv)
LD_LIBRARY_PATH="$libdir" "$work/consumer_pc"
# 2. find_package(aeroserv)
cmake -S "$src" -B "$work/cmake" -DCMAKE_PREFIX_PATH="$prefix" >"$work/cmake.log"
cmake --build "$work/cmake" >>"$work/cmake.log"
LD_LIBRARY_PATH="$libdir" "$work/cmake/consumer_shared"
"$work/cmake/consumer_static"
echo "install check passed"
