#!/bin/sh
# check_symbols.sh LIB.so LIB.a: every exported dynamic symbol starts with aeroserv_, and
# the library holds no writable global data (no mutable global state).
set -eu
so=$1 a=$2
bad=$(nm -D --defined-only "$so" | awk '{print $3}' | grep -v '^aeroserv_' || true)
if [ -n "$bad" ]; then
  echo "exported symbols without the aeroserv_ prefix:"; echo "$bad"; exit 1
fi
n=$(nm -D --defined-only "$so" | grep -c ' T aeroserv_' || true)
echo "exported functions: $n (all aeroserv_)"
[ "$n" -gt 0 ] || { echo "no exported function"; exit 1; }
# writable data (.data, .bss, common) in our own objects; .data.rel.ro (const tables
# of pointers, read-only after relocation) is not writable
data=$(objdump -t "$a" 2>/dev/null | awk '$0 ~ /[ \t]O[ \t]/ || $0 ~ /\*COM\*/' |
       grep -E '[[:space:]](\.data|\.bss|\*COM\*)([.[:space:]]|$)' | grep -v '\.data\.rel\.ro' || true)
if [ -n "$data" ]; then
  echo "writable global or static data in the library:"; echo "$data"; exit 1
fi
echo "no writable global data"
soname=$(objdump -p "$so" | awk '/SONAME/ {print $2}')
echo "SONAME $soname"
case "$soname" in libaeroserv.so.0) ;; *) echo "unexpected SONAME"; exit 1;; esac
