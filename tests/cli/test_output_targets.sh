#!/bin/bash
# Output targets: an existing device, FIFO or socket is written through (never
# replaced by a regular file), a symlink is followed and its target replaced
# (the link stays), modes follow the umask for new files and are kept for
# replaced ones, stdout write errors exit 3, and a side file (.mtl) replacing
# an existing file is named in a warning. Both temp-file paths (O_TMPFILE and
# GEO_OUTPUT_NAMED_TEMP=1) are checked. Devices are made with mknod in the
# test directory (as root only), so the system's /dev/null is never a target.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp="${GEO_TEST_TMP:-/tmp}/cli_output_targets"
rm -rf "$tmp" && mkdir -p "$tmp" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
kind() { stat -c %F "$1"; }
[ "$(kind /dev/null)" = "character special file" ] || fail "/dev/null is not a character device before the test"

printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$tmp/a.off"
"$GEO" convert "$tmp/a.off" "$tmp/ref.obj" || fail "plain convert"

for named in 0 1; do
    export GEO_OUTPUT_NAMED_TEMP=$named
    d="$tmp/named$named"
    mkdir -p "$d"

    # A FIFO is written through to its reader, and stays a FIFO.
    mkfifo "$d/fifo"
    cat "$d/fifo" > "$d/fifo.got" &
    reader=$!
    timeout 20 "$GEO" convert "$tmp/a.off" "$d/fifo" --to obj
    rc=$?
    if [ "$(kind "$d/fifo")" != "fifo" ]; then
        kill $reader 2> /dev/null # it still waits for a writer of the FIFO that is gone
        fail "[$named] the FIFO was replaced: $(kind "$d/fifo")"
    fi
    [ $rc = 0 ] || { kill $reader 2> /dev/null; fail "[$named] write to a FIFO: exit $rc"; }
    wait $reader
    cmp -s "$d/fifo.got" "$tmp/ref.obj" || fail "[$named] the FIFO's reader did not get the mesh"
    ls -A "$d" | grep -q geo-tmp && fail "[$named] a temp file is left beside the FIFO"

    # Character devices (made here: the same devices as /dev/null, /dev/full).
    if [ "$(id -u)" = 0 ] && mknod "$d/null" c 1 3 2>/dev/null && mknod "$d/full" c 1 7; then
        "$GEO" convert "$tmp/a.off" "$d/null" --to obj || fail "[$named] write to a null device"
        [ "$(kind "$d/null")" = "character special file" ] || fail "[$named] the null device was replaced"
        "$GEO" convert "$tmp/a.off" "$d/full" --to obj 2> "$d/full.err"
        rc=$?
        [ $rc = 3 ] || fail "[$named] a full device: exit $rc, expected 3"
        grep -q "No space left" "$d/full.err" || fail "[$named] a full device: no ENOSPC message: $(cat "$d/full.err")"
        [ "$(kind "$d/full")" = "character special file" ] || fail "[$named] the full device was replaced"
        # a link to a device writes through it, and both stay
        ln -s null "$d/null.link"
        "$GEO" convert "$tmp/a.off" "$d/null.link" --to ply || fail "[$named] write through a link to a device"
        [ -L "$d/null.link" ] && [ "$(kind "$d/null")" = "character special file" ] ||
            fail "[$named] the link or the device behind it was replaced"
        # an OBJ with materials on a device gets no .mtl beside the device
        printf 'newmtl red\nKd 1 0 0\n' > "$d/m.mtl"
        printf 'mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n' > "$d/mat.obj"
        "$GEO" convert "$d/mat.obj" "$d/null" --to obj || fail "[$named] OBJ with materials to a device"
        [ -e "$d/null.mtl" ] && fail "[$named] a .mtl was written beside a device"
    else
        echo "note: not root, device cases skipped"
    fi

    # A socket is not replaced either (nothing listens: the write fails).
    if command -v python3 > /dev/null; then
        python3 -c 'import socket,sys; s=socket.socket(socket.AF_UNIX); s.bind(sys.argv[1])' "$d/sock"
        "$GEO" convert "$tmp/a.off" "$d/sock" --to obj 2> /dev/null
        [ "$(kind "$d/sock")" = "socket" ] || fail "[$named] the socket was replaced: $(kind "$d/sock")"
    fi

    # A symlink is followed: the target is replaced, the link kept; a chain
    # and a dangling link (which names the file to create) too.
    mkdir -p "$d/real"
    ln -s real/t.obj "$d/link.obj"
    ln -s link.obj "$d/chain.obj"
    "$GEO" convert "$tmp/a.off" "$d/chain.obj" || fail "[$named] write through a dangling link chain"
    [ -L "$d/link.obj" ] && [ -L "$d/chain.obj" ] || fail "[$named] a link was replaced"
    [ -f "$d/real/t.obj" ] && cmp -s "$d/real/t.obj" "$tmp/ref.obj" || fail "[$named] the link's target was not written"
    chmod 0640 "$d/real/t.obj"
    "$GEO" convert "$tmp/a.off" "$d/link.obj" || fail "[$named] rewrite through a link"
    [ -L "$d/link.obj" ] || fail "[$named] the link was replaced on rewrite"
    [ "$(stat -c %a "$d/real/t.obj")" = 640 ] || fail "[$named] the target's mode changed: $(stat -c %a "$d/real/t.obj")"
    ls -A "$d" | grep -q geo-tmp && fail "[$named] a temp file is left beside the link"
    ls -A "$d/real" | grep -q geo-tmp && fail "[$named] a temp file is left beside the target"

    # New files: 0666 & ~umask; replaced files keep their mode.
    for mask in 077 022 002 027; do
        rm -f "$d/u.obj"
        (umask $mask && "$GEO" convert "$tmp/a.off" "$d/u.obj") || fail "[$named] umask $mask write"
        want=$(printf '%o' $((0666 & ~0$mask)))
        got=$(stat -c %a "$d/u.obj")
        [ "$got" = "$want" ] || fail "[$named] umask $mask: mode $got, expected $want"
    done
    for mode in 600 604 640 755; do
        chmod $mode "$d/u.obj"
        (umask 077 && "$GEO" convert "$tmp/a.off" "$d/u.obj") || fail "[$named] rewrite with mode $mode"
        got=$(stat -c %a "$d/u.obj")
        [ "$got" = "$mode" ] || fail "[$named] an existing file's mode $mode became $got"
    done
done
unset GEO_OUTPUT_NAMED_TEMP

# Standard output errors, including those only the final flush sees: exit 3.
"$GEO" shape icosphere --level 1 -o "$tmp/ico.obj" -q || fail "shape"
check_full() {
    "$@" > /dev/full 2> "$tmp/full.err"
    rc=$?
    [ $rc = 3 ] || fail "$* > /dev/full: exit $rc, expected 3"
    [ -s "$tmp/full.err" ] || fail "$* > /dev/full: no message"
}
check_full "$GEO" info "$tmp/a.off"
check_full "$GEO" info "$tmp/a.off" --json
check_full "$GEO" convert "$tmp/a.off" - --to obj
check_full "$GEO" simplify "$tmp/ico.obj" --ratio 0.5 -o "$tmp/s.obj" --json
check_full "$GEO" compare "$tmp/ico.obj" "$tmp/ico.obj" --json
check_full "$GEO" --help
"$GEO" info "$tmp/a.off" > /dev/null || fail "info to /dev/null"

# A side file that replaces an existing file is named in a warning.
printf 'newmtl red\nKd 1 0 0\n' > "$tmp/m.mtl"
printf 'mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n' > "$tmp/mat.obj"
"$GEO" convert "$tmp/mat.obj" "$tmp/new.obj" 2> "$tmp/new.err" || fail "OBJ with materials"
grep -q warning "$tmp/new.err" && fail "a warning for a fresh .mtl: $(cat "$tmp/new.err")"
echo "the user's own notes" > "$tmp/own.mtl"
"$GEO" convert "$tmp/mat.obj" "$tmp/own.obj" 2> "$tmp/own.err" || fail "OBJ over an existing .mtl"
grep -q "warning: .*own.mtl" "$tmp/own.err" || fail "no warning naming the replaced .mtl: $(cat "$tmp/own.err")"

[ "$(kind /dev/null)" = "character special file" ] || fail "/dev/null is no longer a character device"
echo "output targets: ok"
