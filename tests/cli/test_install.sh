#!/bin/bash
# Installs libgeo into a temporary prefix and builds the README's C example
# against it twice: through find_package(libgeo) and through pkg-config. Then
# the same for tests/consumer/backends.c, which calls every optional backend's
# header: each must link in every build and answer as the build says
# ($GEO_BUILD_DIR/backends.txt: GEO_OK when built in, GEO_ERR_UNSUPPORTED when not).
set -euo pipefail
: "${GEO_BUILD_DIR:?}" "${GEO_SOURCE_DIR:?}" "${GEO_TEST_TMP:?}"
work=$GEO_TEST_TMP/install
rm -rf "$work" && mkdir -p "$work/consumer"
cmake --install "$GEO_BUILD_DIR" --prefix "$work/prefix" >/dev/null

# The example is the first ```c block of the README.
awk '/^```c$/{on=1; next} /^```$/{if(on){exit}} on' "$GEO_SOURCE_DIR/README.md" > "$work/consumer/example.c"
test -s "$work/consumer/example.c"
cp "$GEO_SOURCE_DIR/tests/consumer/CMakeLists.txt" "$GEO_SOURCE_DIR/tests/consumer/backends.c" "$work/consumer/"

# A sanitized libgeo needs its consumers built with the same runtime.
flags=""
[ "${GEO_TEST_SANITIZE:-0}" = 1 ] && flags="-fsanitize=address,undefined"
cmake -S "$work/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_C_FLAGS="$flags" \
    -DCMAKE_EXE_LINKER_FLAGS="$flags" >/dev/null
cmake --build "$work/build" >/dev/null
libpath="$work/prefix/lib:$work/prefix/lib/x86_64-linux-gnu"
LD_LIBRARY_PATH=$libpath "$work/build/consumer" > "$work/out1.txt"
grep -q "faces" "$work/out1.txt"
LD_LIBRARY_PATH=$libpath "$work/build/backends" > "$work/backends1.txt"
if ! diff <(sort "$GEO_BUILD_DIR/backends.txt") <(sort "$work/backends1.txt"); then
    echo "the installed backends answer otherwise than the build says (< build, > installed)" >&2
    exit 1
fi

pcdir=$(dirname "$(find "$work/prefix" -name libgeo.pc | head -1)")
# shellcheck disable=SC2086
PKG_CONFIG_PATH=$pcdir cc -std=c11 -Wall -Wextra -Werror $flags "$work/consumer/example.c" -o "$work/consumer_pc" \
    $(PKG_CONFIG_PATH=$pcdir pkg-config --cflags --libs libgeo)
LD_LIBRARY_PATH="$(dirname "$pcdir")" "$work/consumer_pc" > "$work/out2.txt"
cmp "$work/out1.txt" "$work/out2.txt"
# shellcheck disable=SC2086
PKG_CONFIG_PATH=$pcdir cc -std=c11 -Wall -Wextra -Werror -Wpedantic $flags "$work/consumer/backends.c" \
    -o "$work/backends_pc" $(PKG_CONFIG_PATH=$pcdir pkg-config --cflags --libs libgeo)
LD_LIBRARY_PATH="$(dirname "$pcdir")" "$work/backends_pc" > "$work/backends2.txt"
cmp "$work/backends1.txt" "$work/backends2.txt"
echo "installed libgeo: find_package and pkg-config consumers agree ($(sort "$work/backends1.txt" | tr '\n' ' '))"
