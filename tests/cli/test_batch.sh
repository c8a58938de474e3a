#!/bin/bash
# geo batch end to end: real jobs (simplify, normals, convert, tessellate on
# data/ and ../shared/data) with one failing and one crashing job; the JOBS
# checks before anything runs; a journal resumed after kill -9 of the batch
# with no job run twice and no partial output; timeout and memory limit; and
# the same outputs from -j 1, -j 2 and `mpirun -np 3` (skipped without mpirun
# or in a geo built without MPI).
set -uo pipefail
: "${GEO:?}" "${GEO_TEST_TMP:?}"
src=${GEO_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
dir=$GEO_TEST_TMP/cli_batch
rm -rf "$dir" && mkdir -p "$dir"
cd "$dir" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
sanitize=${GEO_TEST_SANITIZE:-0}

# ---- inputs: the tea pot from data/, the shared models when present, a sphere geo makes
mkdir -p in
"$GEO" tessellate "$src/data/teapot.bpt" --level 6 -o in/teapot.obj -q || exit 1
"$GEO" shape sphere --segments 48 --rings 24 -o "in/sphere one.obj" -q || exit 1
models=(in/teapot.obj "in/sphere one.obj")
shared=${GEO_SHARED_DATA:-}
for m in bunny-small cow suzanne teddy; do
    if [ -n "$shared" ] && [ -r "$shared/models/$m.obj" ]; then
        models+=("$shared/models/$m.obj")
    fi
done
[ ${#models[@]} -gt 2 ] || echo "note: ../shared/data absent: the batch runs on data/ and generated meshes only"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n' > in/bad.obj

# make_jobs OUTDIR: the real jobs, one simplify, normals and convert per model
make_jobs() {
    local out=$1 m name
    echo "# real jobs into $out"
    for m in "${models[@]}"; do
        name=$(basename "$m" .obj); name=${name// /_}
        printf "simplify '%s' --ratio 0.3 -o %s/%s_s.obj -q\n" "$m" "$out" "$name"
        printf "geo normals '%s' --crease 40 -o %s/%s_n.obj -q\n" "$m" "$out" "$name"
        printf "convert '%s' %s/%s.ply -q\n" "$m" "$out" "$name"
        echo
    done
}

# ---- 1. a batch with one failing and one crashing job
mkdir -p out1
{ make_jobs out1
  echo "simplify in/bad.obj -o out1/bad_s.obj   # bad input: exit 1"
  echo "info in/teapot.obj crash-here            # aborts (GEO_TEST_ABORT_ON)"
} > jobs1.txt
total=$(grep -cvE '^\s*(#|$)' jobs1.txt)
bad_line=$(grep -n 'in/bad.obj' jobs1.txt | cut -d: -f1)
crash_line=$(grep -n 'crash-here' jobs1.txt | cut -d: -f1)
GEO_TEST_ABORT_ON=crash-here "$GEO" batch jobs1.txt -j 2 --keep-going > b1.out 2> b1.err; rc=$?
[ $rc -eq 1 ] || fail "a batch with failures: exit $rc, expected 1"
grep -q "^geo batch: jobs1.txt:$bad_line: exit 1: .*bad.obj" b1.err || fail "the bad-input job is not listed: $(cat b1.err)"
grep -q "^geo batch: jobs1.txt:$crash_line: killed by signal 6" b1.err || fail "the crashing job is not listed: $(cat b1.err)"
grep -q "^geo batch: $total job(s): $((total - 2)) ok, 2 failed in" b1.err || fail "summary: $(tail -1 b1.err)"
[ "$(grep -c '^geo batch: jobs1.txt:' b1.err)" -eq 2 ] || fail "more failures listed than the two: $(cat b1.err)"
[ -e out1/bad_s.obj ] && fail "the failed job left an output"
for m in "${models[@]}"; do
    name=$(basename "$m" .obj); name=${name// /_}
    for f in out1/${name}_s.obj out1/${name}_n.obj out1/$name.ply; do
        "$GEO" info "$f" -q > /dev/null 2>&1 || fail "$f: missing or unreadable"
    done
done
"$GEO" info out1/teapot_s.obj --json | python3 -c '
import json, sys; d = json.load(sys.stdin); assert 0 < d["faces"] < 1000, d' || fail "out1/teapot_s.obj is no simplified tea pot"
# without --keep-going the first failure stops the batch: jobs after it are not run
printf 'simplify in/bad.obj -o stop_a.obj\nsimplify in/teapot.obj --ratio 0.5 -o stop_b.obj\n' > stop.txt
"$GEO" batch stop.txt -j 1 2> stop.err; rc=$?
[ $rc -eq 1 ] && [ ! -e stop_b.obj ] && grep -q "1 failed, 1 not run" stop.err || fail "no --keep-going: exit $rc, $(cat stop.err)"
echo "ok: jobs, failures and summary"

# ---- a progress line on a terminal only
grep -q $'\r' b1.err && fail "a progress line although stderr is no terminal"
if command -v script > /dev/null; then
    # script(1) gives the batch a pseudo-terminal; each job sleeps in a FIFO's open until the timeout
    mkfifo in/slow.obj
    printf 'info in/slow.obj\ninfo in/slow.obj --json\n' > tty.txt
    script -qec "'$GEO' batch tty.txt -j 1 --timeout 0.6 --keep-going" /dev/null > tty.out 2>&1 < /dev/null
    grep -q "geo batch: 0 done, 1 failed, 1 running, 2 total, .* jobs/s, ETA " tty.out ||
        fail "no progress line on a terminal: $(tr '\r' '\n' < tty.out | head -5)"
else
    echo "note: script(1) not found: the progress line on a terminal is not checked"
fi

# ---- 2. JOBS is checked before anything runs
printf 'simplify in/teapot.obj -o c1.obj\nfoo bar\nsimplify in/teapot.obj > c2.obj\nnormals "open\n' > bad_jobs.txt
"$GEO" batch bad_jobs.txt 2> bad_jobs.err; rc=$?
[ $rc -eq 1 ] || fail "malformed JOBS: exit $rc, expected 1"
for l in 2 3 4; do grep -q "bad_jobs.txt:$l:" bad_jobs.err || fail "malformed line $l not reported: $(cat bad_jobs.err)"; done
[ -e c1.obj ] && fail "a job ran although JOBS is malformed"
printf 'simplify in/teapot.obj -o same.obj\nnormals in/teapot.obj -o ./x/../same.obj\n' > collide.txt
"$GEO" batch collide.txt 2> collide.err; rc=$?
[ $rc -eq 1 ] && grep -q "collide.txt:2: output .*same.obj is also written by line 1" collide.err || fail "colliding outputs: exit $rc, $(cat collide.err)"
[ -e same.obj ] && fail "a job ran although two write one output"
"$GEO" batch no-such-jobs.txt 2> /dev/null; rc=$?
[ $rc -eq 3 ] || fail "missing JOBS: exit $rc, expected 3"
for bad in "-j 0" "--timeout 0" "--timeout x" "--memory 1"; do
    # shellcheck disable=SC2086
    "$GEO" batch jobs1.txt $bad 2> /dev/null; rc=$?
    [ $rc -eq 2 ] || fail "geo batch $bad: exit $rc, expected 2"
done
echo "ok: JOBS checks"

# ---- 3. journal: kill -9 half-way, rerun, nothing twice, nothing partial
mkdir -p out3
: > jobs3.txt
for i in $(seq 1 24); do
    echo "simplify in/teapot.obj --ratio 0.$((i % 9 + 1)) -o out3/t$i.obj -q" >> jobs3.txt
    echo "terrain --method fft --size 256 --seed $i -o out3/h$i.png -q" >> jobs3.txt
done
njobs=$(wc -l < jobs3.txt)
"$GEO" batch jobs3.txt -j 2 --journal j3.log > /dev/null 2> b3a.err &
pid=$!
for _ in $(seq 1 400); do
    n=$(grep -c '^ok ' j3.log 2> /dev/null || true)
    [ "${n:-0}" -ge 8 ] && break
    sleep 0.02
done
kill -9 $pid 2> /dev/null
wait $pid 2> /dev/null
sleep 0.3 # the jobs die with the batch (PR_SET_PDEATHSIG)
first=$(grep -c '^ok ' j3.log)
if [ "$first" -ge "$njobs" ]; then
    echo "note: the batch finished before the kill: the resume is checked on a finished journal"
fi
ls -A out3 | grep -q 'geo-tmp' && fail "a temporary file was left after kill -9: $(ls -A out3)"
for f in out3/*; do
    "$GEO" info "$f" -q > /dev/null 2>&1 || {
        case $f in *.png) python3 -c 'import sys; d=open(sys.argv[1],"rb").read(); assert d[:8]==b"\x89PNG\r\n\x1a\n" and d[-8:-4]==b"IEND"' "$f" ;; *) false ;; esac
    } || fail "partial output after kill -9: $f"
done
# the outputs of journaled jobs and their times, before the rerun
declare -A before
while read -r _ line _; do
    out=$(sed -n "${line}p" jobs3.txt | sed 's/.* -o \([^ ]*\).*/\1/')
    before[$out]=$(stat -c %Y.%y "$out")
done < <(grep '^ok ' j3.log)
sleep 1.1 # a rewritten output would have a later mtime
"$GEO" batch jobs3.txt -j 2 --journal j3.log 2> b3b.err; rc=$?
[ $rc -eq 0 ] || fail "rerun after kill -9: exit $rc: $(cat b3b.err)"
grep -q "$((njobs - first)) ok, 0 failed, $first skipped" b3b.err || fail "rerun summary: $(tail -1 b3b.err) (first run $first ok)"
# every job exactly once in the journal
dups=$(grep '^ok ' j3.log | awk '{print $2}' | sort | uniq -d)
[ -z "$dups" ] || fail "jobs journaled twice: $dups"
[ "$(grep -c '^ok ' j3.log)" -eq "$njobs" ] || fail "journal: $(grep -c '^ok ' j3.log) ok records for $njobs jobs"
for out in "${!before[@]}"; do
    [ "$(stat -c %Y.%y "$out")" = "${before[$out]}" ] || fail "$out was written again on the rerun"
done
for i in $(seq 1 24); do [ -s out3/t$i.obj ] && [ -s out3/h$i.png ] || fail "out3: job $i's outputs missing"; done
# an edited line is a new job; the others stay done
sed -i 's/--seed 5 /--seed 500 /' jobs3.txt
"$GEO" batch jobs3.txt --journal j3.log 2> b3c.err; rc=$?
[ $rc -eq 0 ] && grep -q "1 ok, 0 failed, $((njobs - 1)) skipped" b3c.err || fail "edited line: exit $rc, $(tail -1 b3c.err)"
# a journal of another JOBS file is refused
"$GEO" batch jobs1.txt --journal j3.log 2> b3d.err; rc=$?
[ $rc -eq 1 ] && grep -q "the journal of another job file" b3d.err || fail "foreign journal: exit $rc, $(cat b3d.err)"
echo "ok: journal resume ($first of $njobs done before kill -9)"

# ---- 4. timeout (a job blocked opening a FIFO nobody writes) and memory limit
mkfifo in/hang.obj
printf 'info in/hang.obj\nsimplify in/teapot.obj --ratio 0.5 -o t_ok.obj -q\n' > hang.txt
start=$(date +%s.%N)
"$GEO" batch hang.txt --timeout 1 --keep-going 2> hang.err; rc=$?
took=$(python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$start" "$(date +%s.%N)")
[ $rc -eq 1 ] && grep -q "hang.txt:1: timed out after" hang.err && [ -s t_ok.obj ] || fail "timeout: exit $rc, $(cat hang.err)"
python3 -c "import sys; assert float(sys.argv[1]) < 8, sys.argv[1]" "$took" || fail "timeout: the batch took $took s"
if [ "$sanitize" = 1 ] || [ "$sanitize" = ON ]; then
    echo "note: sanitizers reserve more address space than RLIMIT_AS allows: --memory not checked"
else
    # an 8192^2 FFT terrain needs over 1 GiB: within its own --memory-limit, not within --memory 200
    printf 'terrain --method fft --size 8192 --memory-limit 8192 -o big.png -q\nterrain --method fft --size 64 -o small.png -q\n' > mem.txt
    "$GEO" batch mem.txt --memory 200 --keep-going 2> mem.err; rc=$?
    [ $rc -eq 1 ] && grep -q "mem.txt:1: " mem.err && [ ! -e big.png ] && [ -s small.png ] || fail "memory limit: exit $rc, $(cat mem.err)"
fi
echo "ok: timeout and memory limit"

# ---- 5. the same outputs from -j 1, -j 2 and MPI ranks
hashes() { (cd "$1" && sha256sum -- * | sort -k2); }
for j in 1 2; do
    mkdir -p outj$j
    make_jobs outj$j > jobsj$j.txt
    "$GEO" batch jobsj$j.txt -j $j 2> bj$j.err || fail "-j $j: $(cat bj$j.err)"
done
[ "$(hashes outj1)" = "$(hashes outj2)" ] || fail "-j 1 and -j 2 made different outputs"
if ! command -v mpirun > /dev/null; then
    echo "note: mpirun not found (Debian openmpi-bin): the MPI run is skipped"
else
    export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
    # Open MPI keeps allocations to its exit: LeakSanitizer would fail every rank
    [ "$sanitize" = 1 ] || [ "$sanitize" = ON ] && export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
    mpi=(mpirun --oversubscribe -np 3)
    [ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
    mkdir -p outm
    make_jobs outm > jobsm.txt
    "${mpi[@]}" "$GEO" batch jobsm.txt --journal jm.log > bm.out 2> bm.err; rc=$?
    if [ $rc -ne 0 ] && grep -q "built without MPI" bm.err; then
        echo "note: this geo is built without MPI (GEO_WITH_MPI): the MPI run is skipped"
    else
        [ $rc -eq 0 ] || fail "mpirun -np 3: exit $rc: $(head -c 2000 bm.err)"
        [ "$(hashes outj2)" = "$(hashes outm)" ] || fail "mpirun -np 3 and -j 2 made different outputs"
        [ "$(grep -c '^ok ' jm.log)" -eq "$(grep -cvE '^\s*(#|$)' jobsm.txt)" ] || fail "MPI journal: $(cat jm.log)"
        # failures come back to rank 0 with their message
        GEO_TEST_ABORT_ON=crash-here "${mpi[@]}" -x GEO_TEST_ABORT_ON "$GEO" batch jobs1.txt --keep-going > bm1.out 2> bm1.err; rc=$?
        grep -q "^geo batch: jobs1.txt:$crash_line: killed by signal 6" bm1.err && grep -q "^geo batch: jobs1.txt:$bad_line: exit 1" bm1.err ||
            fail "MPI failures: $(head -c 2000 bm1.err)"
        # more ranks than jobs
        printf 'simplify in/teapot.obj --ratio 0.5 -o one.obj -q\n' > one.txt
        "${mpi[@]}" "$GEO" batch one.txt > /dev/null 2> bm2.err || fail "3 ranks, 1 job: $(head -c 2000 bm2.err)"
        [ -s one.obj ] || fail "3 ranks, 1 job: no output"
        grep -q "2 worker rank(s) for 1 job(s) to run: 1 stay idle" bm2.err || fail "3 ranks, 1 job: no note: $(head -c 2000 bm2.err)"
        echo "ok: mpirun -np 3 = -j 2 = -j 1"
    fi
fi

[ $failures -eq 0 ] || { echo "$failures failures"; exit 1; }
echo "geo batch: ok"
