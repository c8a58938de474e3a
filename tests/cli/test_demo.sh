#!/bin/bash
# The README's main job, `geo demo`, as a new user runs it: from a folder far
# from the checkout, with no ../shared beside it and GEO_SHARED_DATA unset, the
# inputs must come from the project's data/ (found from the executable) and the
# Debian data packages, and the whole gallery must be written. Then the same
# from an installed copy, which reads share/libgeo.
set -euo pipefail
: "${GEO:?}" "${GEO_SOURCE_DIR:?}" "${GEO_BUILD_DIR:?}"
unset GEO_SHARED_DATA
work=$(mktemp -d "${TMPDIR:-/tmp}/geo-demo-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
check=$GEO_SOURCE_DIR/tests/demo/check-gallery
cgal_tar=/usr/share/doc/libcgal-dev/data.tar.gz

cd "$work"
# Without a GL backend (or a build without the renderer) there is no contact sheet.
gallery_flag=""
"$GEO" shape box -o box.obj -q && "$GEO" render box.obj -o box.png --size 16x16 -q 2> /dev/null ||
    gallery_flag=--no-gallery
rm -f box.obj box.png
rc=0
"$GEO" demo -o geo-demo > demo.log 2> demo.err || rc=$?
if [ ! -r "$cgal_tar" ]; then
    # No bunny: said loudly, the rest still written, and the exit status tells.
    [ $rc -eq 3 ] || { echo "demo without libcgal-demo: exit $rc, expected 3"; cat demo.err; exit 1; }
    grep -q "MISSING INPUT: the Stanford bunny" demo.err
    grep -q "lod_0.obj, lod_1.obj, lod_2.obj: MISSING INPUT" demo.log
    [ ! -e geo-demo/lod_0.obj ] && [ -s geo-demo/teapot.obj ] && [ -s geo-demo/uv_planet.obj ]
    echo "demo: libcgal-demo is not installed: the bunny was reported missing, the rest written (skipping)"
    exit 77
fi
[ $rc -eq 0 ] || { echo "geo demo: exit $rc"; cat demo.err; exit 1; }
bash "$check" geo-demo demo.log $gallery_flag

# No stand-in for a missing input: with the bunny's archive named elsewhere
# (and no ../shared), the demo says so on stderr and in its log, writes the
# rest, and exits 3.
mkdir nobunny
rc=0
(cd nobunny && CGAL_DATA_TAR=/nonexistent/data.tar.gz "$GEO" demo -o geo-demo > demo.log 2> demo.err) || rc=$?
[ $rc -eq 3 ] || { echo "demo with the bunny missing: exit $rc, expected 3"; cat nobunny/demo.err; exit 1; }
grep -q "MISSING INPUT: the Stanford bunny not found in libcgal-demo's /nonexistent/data.tar.gz" nobunny/demo.err
grep -q "lod_0.obj, lod_1.obj, lod_2.obj: MISSING INPUT" nobunny/demo.log
grep -q "INCOMPLETE" nobunny/demo.log
[ ! -e nobunny/geo-demo/lod_0.obj ]
[ -s nobunny/geo-demo/teapot.obj ] && [ -s nobunny/geo-demo/uv_planet.png ]

# Installed: bin/geo finds share/libgeo beside it.
cmake --install "$GEO_BUILD_DIR" --prefix "$work/prefix" > /dev/null
[ -s "$work/prefix/share/libgeo/teapot.bpt" ] && [ -s "$work/prefix/share/libgeo/SOURCES.md" ]
mkdir elsewhere && cd elsewhere
"$work/prefix/bin/geo" demo -o geo-demo > demo.log 2> demo.err || { cat demo.err; exit 1; }
grep -qF "teapot.obj: Newell's teapot ($work/prefix/share/libgeo/teapot.bpt)" demo.log ||
    { echo "installed geo demo did not read share/libgeo:"; grep teapot demo.log; exit 1; }
grep -qF "triangulate-ear.obj: gear with five holes ($work/prefix/share/libgeo/gear.json)" demo.log
echo "demo: the full gallery from the build tree's data/ and from the installed share/libgeo"
