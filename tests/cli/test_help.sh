#!/bin/bash
# One vocabulary and one set of exit codes across `geo` and `geo-view`.
# Walks every subcommand `geo --help` lists (none is named here) and checks:
#   - SUBCOMMAND --help exits 0 with the text on stdout and nothing on stderr;
#   - the shared options are spelled and described the same way everywhere:
#     a command that takes --from, --to, --json or -q documents it with the
#     very line `geo --help` gives, and documents no option it does not take;
#   - a command whose usage reads a mesh (an IN, FILE, A or B operand) takes
#     --from; one whose usage writes a mesh (-o OUT or an OUT operand) takes
#     --to and documents -o, --output; both take -q/--quiet;
#   - a bad flag exits 2 with a message on stderr and nothing on stdout;
#   - with the usage line's operands filled in, a missing input file exits 3,
#     a malformed one 1 and, for a mesh reader, one in an unknown format 4
#     (README: 1 bad data, 2 usage, 3 I/O, 4 unsupported).
# Then the same exit codes for geo-view, when it was built.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp=$(mktemp -d "${GEO_TEST_TMP:-/tmp}/help.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# run OUTFILE ERRFILE ARGS...: runs geo, sets $rc
run() {
    local out=$1 err=$2; shift 2
    "$GEO" "$@" > "$out" 2> "$err" < /dev/null
    rc=$?
}

# ---- geo --help: the subcommands and the shared option lines ----
run "$tmp/top.out" "$tmp/top.err" --help
[ $rc -eq 0 ] || fail "geo --help: exit $rc"
[ -s "$tmp/top.out" ] || fail "geo --help: nothing on stdout"
commands=$(sed -n '/^Subcommands:/,/^$/p' "$tmp/top.out" | sed -n 's/^  \([a-z][a-z0-9-]*\)  *.*/\1/p')
[ "$(echo "$commands" | wc -w)" -ge 10 ] || fail "geo --help lists too few subcommands: $commands"
# The canonical line of each shared option is the one geo --help prints.
line_of() { grep -m1 -E "^  $1 " "$tmp/top.out"; }
canon_from=$(line_of '--from FMT')
canon_to=$(line_of '--to FMT')
canon_json=$(line_of '--json')
canon_quiet=$(line_of '-q, --quiet')
for v in canon_from canon_to canon_json canon_quiet; do
    [ -n "${!v}" ] || fail "geo --help does not describe ${v#canon_}"
done
run "$tmp/bad.out" "$tmp/bad.err" --no-such-option
[ $rc -eq 2 ] || fail "geo --no-such-option: exit $rc, expected 2"
[ -s "$tmp/bad.err" ] && [ ! -s "$tmp/bad.out" ] || fail "geo --no-such-option: message not on stderr alone"

# A malformed mesh (a face indexing a vertex that is not there) and a path that is not there.
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n' > "$tmp/bad.obj"
missing=$tmp/no/such/file.obj
# A mesh in no format geo knows (by its extension): unsupported.
cp "$tmp/bad.obj" "$tmp/mesh.xyz"

# takes CMD OPTION [ARG]: does CMD accept the option (before --help, which then exits 0)?
takes() {
    "$GEO" "$1" "${@:2}" --help > /dev/null 2>&1 < /dev/null
}

# documents HELPFILE LINE: the exact line (or, for --json, the line and a ": details" tail)
documents() {
    local line
    while IFS= read -r line; do
        [ "$line" = "$2" ] && return 0
        case $2 in *--json*) case $line in "$2: "*) return 0 ;; esac ;; esac
    done < "$1"
    return 1
}

# usage_scan CMD MODE [INPUT OUTDIR]: reads CMD's usage lines, leaving out
# [optional] and (grouped) parts and option values. MODE args prints, one per
# line, the arguments of the first line with an input operand: INPUT for it,
# outputs in OUTDIR, the first of a|b|c. MODE class prints "READS WRITES": 1
# when a line has a mesh operand (IN, FILE, A, B; PATCHES is no mesh), and
# when one writes a mesh (-o OUT or an OUT operand, no fixed extension).
usage_scan() {
    sed -n -e "s/^Usage: geo $1 //p" -e "s/^       geo $1 //p" "$tmp/$1.help" |
        awk -v mode="$2" -v input="${3:-}" -v dir="${4:-}" '
        function out_path(t,   ext) {
            ext = "obj"
            if (t ~ /^OUT\.[a-z0-9]+$/) ext = substr(t, 5)
            else if (t ~ /^OUT\.\(/) { ext = substr(t, 6); sub(/[|)].*/, "", ext) }
            return dir "/out." ext
        }
        {
            n = split($0, tok, " "); depth = 0; m = 0; has_input = 0
            for (i = 1; i <= n; i++) {
                t = tok[i]; u = t
                opens = gsub(/[[(]/, "", u); u = t; closes = gsub(/[])]/, "", u)
                # a group starts with its bracket: IN.(svg|obj) is one operand
                if (depth > 0 || t ~ /^[[(]/) { depth += opens - closes; continue }
                if (t == "-o") {
                    if (tok[i + 1] == "OUT") writes = 1
                    args[++m] = "-o"; args[++m] = out_path(tok[++i]); continue
                }
                if (t ~ /^-/) { if (i < n && tok[i + 1] !~ /^[-[(]/) i++; continue }
                if (t ~ /^(IN|FILE|A|B)($|\.)/) reads = 1
                if (t ~ /^(IN|FILE|A|B|PATCHES)($|\.)/) { args[++m] = input; has_input = 1; continue }
                if (t ~ /^OUT($|\.)/) { if (t == "OUT") writes = 1; args[++m] = out_path(t); continue }
                if (t ~ /\|/) { sub(/\|.*/, "", t); args[++m] = t; continue }
                if (t ~ /^[a-z][a-z0-9-]*$/) { args[++m] = t; continue }
            }
            if (mode == "args" && has_input && !done) { for (i = 1; i <= m; i++) print args[i]; done = 1 }
        }
        END { if (mode == "class") print reads + 0, writes + 0 }'
}

# check_doc TAKEN FLAG CANONICAL-LINE, for $cmd and its $help: an option
# taken is documented in the shared words, one not taken is not documented.
check_doc() {
    [ -n "$3" ] || return 0 # geo --help lacks the line: reported above
    if [ "$1" -eq 1 ]; then
        documents "$help" "$3" || fail "geo $cmd --help does not describe $2 as geo --help does ('$3')"
    elif grep -qE -- "^ +$2( |,|$)" "$help"; then
        fail "geo $cmd --help documents $2, which it does not take"
    fi
}

for cmd in $commands; do
    failures_before=$failures
    # --help: exit 0, the text on stdout, stderr quiet
    run "$tmp/$cmd.help" "$tmp/$cmd.help.err" "$cmd" --help
    [ $rc -eq 0 ] || fail "geo $cmd --help: exit $rc"
    [ -s "$tmp/$cmd.help" ] || fail "geo $cmd --help: nothing on stdout"
    [ -s "$tmp/$cmd.help.err" ] && fail "geo $cmd --help: wrote on stderr: $(head -c 200 "$tmp/$cmd.help.err")"
    help=$tmp/$cmd.help
    # A command left out of this build (geo render without a GL backend's
    # headers) prints its help whatever else it is given: nothing more to ask it.
    if takes "$cmd" --no-such-option; then
        echo "geo $cmd parses no options in this build: only its --help checked"
        continue
    fi

    # what the usage says the command reads and writes
    read -r reads writes < <(usage_scan "$cmd" class)

    # the options it takes
    takes "$cmd" --from obj && t_from=1 || t_from=0
    takes "$cmd" --to obj && t_to=1 || t_to=0
    takes "$cmd" --json && t_json=1 || t_json=0
    takes "$cmd" --quiet && takes "$cmd" -q && t_quiet=1 || t_quiet=0
    takes "$cmd" --output "$tmp/x" && takes "$cmd" -o "$tmp/x" && t_output=1 || t_output=0

    [ $reads -eq 1 ] && [ $t_from -eq 0 ] && fail "geo $cmd reads a mesh but does not take --from"
    [ $writes -eq 1 ] && [ $t_to -eq 0 ] && fail "geo $cmd writes a mesh but does not take --to"
    if [ $t_from -eq 1 ] || [ $t_to -eq 1 ]; then
        [ $t_quiet -eq 1 ] || fail "geo $cmd reads or writes a mesh but does not take -q, --quiet"
    fi
    if [ $t_to -eq 1 ]; then
        [ $t_output -eq 1 ] || fail "geo $cmd writes a mesh but does not take -o, --output"
        grep -qE '^  -o, --output ' "$help" || fail "geo $cmd --help does not document -o, --output"
    fi
    # taken <=> documented, in the shared words
    check_doc $t_from --from "$canon_from"
    check_doc $t_to --to "$canon_to"
    check_doc $t_json --json "$canon_json"
    check_doc $t_quiet -q "$canon_quiet"

    # a bad flag: usage error, message on stderr, stdout untouched
    run "$tmp/$cmd.bad.out" "$tmp/$cmd.bad.err" "$cmd" --no-such-option
    [ $rc -eq 2 ] || fail "geo $cmd --no-such-option: exit $rc, expected 2"
    [ -s "$tmp/$cmd.bad.err" ] || fail "geo $cmd --no-such-option: no message on stderr"
    [ -s "$tmp/$cmd.bad.out" ] && fail "geo $cmd --no-such-option: wrote on stdout"

    # the input: missing is an I/O error, malformed is bad data
    mkdir -p "$tmp/$cmd.out"
    mapfile -t args < <(usage_scan "$cmd" args "$missing" "$tmp/$cmd.out")
    if [ ${#args[@]} -gt 0 ]; then
        echo "  run: geo $cmd ${args[*]}"
        run "$tmp/$cmd.missing.out" "$tmp/$cmd.missing.err" "$cmd" "${args[@]}"
        # a backend this build lacks (geo compress without Draco) says so before reading
        if [ $rc -eq 4 ] && grep -qE "not built in|built without" "$tmp/$cmd.missing.err"; then
            echo "geo $cmd: $(head -1 "$tmp/$cmd.missing.err"): input checks skipped"
            continue
        fi
        [ $rc -eq 3 ] || fail "geo $cmd ${args[*]}: missing input: exit $rc, expected 3 ($(head -c 200 "$tmp/$cmd.missing.err"))"
        grep -q "file.obj" "$tmp/$cmd.missing.err" || fail "geo $cmd: missing input: the message does not name the file"
        mapfile -t args < <(usage_scan "$cmd" args "$tmp/bad.obj" "$tmp/$cmd.out")
        run "$tmp/$cmd.malformed.out" "$tmp/$cmd.malformed.err" "$cmd" "${args[@]}"
        [ $rc -eq 1 ] || fail "geo $cmd ${args[*]}: malformed input: exit $rc, expected 1 ($(head -c 200 "$tmp/$cmd.malformed.err"))"
        [ -s "$tmp/$cmd.malformed.err" ] || fail "geo $cmd: malformed input: no message on stderr"
        if [ $t_from -eq 1 ]; then
            mapfile -t args < <(usage_scan "$cmd" args "$tmp/mesh.xyz" "$tmp/$cmd.out")
            run "$tmp/$cmd.xyz.out" "$tmp/$cmd.xyz.err" "$cmd" "${args[@]}"
            [ $rc -eq 4 ] || fail "geo $cmd ${args[*]}: unknown format: exit $rc, expected 4"
        fi
    fi
    [ $failures -eq $failures_before ] && echo "ok: geo $cmd"
done

# ---- geo-view: the same exit codes ----
view=${GEO_VIEW:-}
[ -n "$view" ] || { [ -n "${GEO_BUILD_DIR:-}" ] && view=$GEO_BUILD_DIR/viewer/geo-view; }
[ -n "$view" ] || view=$(dirname "$GEO")/../viewer/geo-view
if [ -x "$view" ]; then
    # The file is read before a window opens, so no display is needed for these.
    v() { env -u DISPLAY -u WAYLAND_DISPLAY "$view" "$@" > "$tmp/view.out" 2> "$tmp/view.err" < /dev/null; rc=$?; }
    v --help
    [ $rc -eq 0 ] && [ -s "$tmp/view.out" ] && [ ! -s "$tmp/view.err" ] || fail "geo-view --help: exit $rc"
    v --no-such-option "$tmp/bad.obj"
    [ $rc -eq 2 ] || fail "geo-view --no-such-option: exit $rc, expected 2"
    [ -s "$tmp/view.err" ] && [ ! -s "$tmp/view.out" ] || fail "geo-view --no-such-option: message not on stderr alone"
    v "$missing"
    [ $rc -eq 3 ] || fail "geo-view missing file: exit $rc, expected 3"
    v "$tmp/bad.obj"
    [ $rc -eq 1 ] || fail "geo-view malformed file: exit $rc, expected 1"
    v "$tmp/mesh.xyz"
    [ $rc -eq 4 ] || fail "geo-view unknown format: exit $rc, expected 4"
    v --view sideways "$tmp/bad.obj"
    [ $rc -eq 2 ] || fail "geo-view --view sideways: exit $rc, expected 2"
    echo "ok: geo-view"
else
    echo "geo-view not built: its exit codes not checked"
fi

[ $failures -eq 0 ] || { echo "$failures failures"; exit 1; }
echo "all subcommands agree"
