#!/usr/bin/env bash
# Rewrites the regression references in tests/reference/ from the current code, then lays out
# what changed for review (see tests/regression/README.md: when updating is right).
#
#   scripts/update_references.sh [BUILD_DIR]       default BUILD_DIR: build
#
# Every reference that is not identical to this build's output is rewritten. It builds
# sphmovie and the regression tests, keeps a copy of the old references in
# BUILD_DIR/reference-before/, runs the reference tests in update mode, and for every image that
# changed writes a diff image (old in grey, differences in red) to BUILD_DIR/reference-review/
# and prints `sphmovie diff`'s verdict; for every changed metrics CSV it prints the diff.
# Nothing is committed: look at the images, then `git add tests/reference` yourself.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(realpath -m "${1:-$root/build}")
if [[ ! -f "$build/CMakeCache.txt" ]]; then
    echo "usage: $0 [BUILD_DIR]  -- $build is not a configured build directory" >&2
    echo "  configure one first: cmake -S $root -B $build -DCMAKE_BUILD_TYPE=Release" >&2
    exit 2
fi
ref="$root/tests/reference"
before="$build/reference-before"
review="$build/reference-review"

cmake --build "$build" -j"$(nproc)" --target sphmovie regression_tests
rm -rf "$before" "$review"
mkdir -p "$ref" "$review"
cp -a "$ref" "$before"

echo "== rewriting references (UPDATE_REFERENCES=1)"
(cd "$build" && UPDATE_REFERENCES=1 \
    ctest -L render -R '^Reference(Images|Metrics)\.' -j"$(nproc)" --output-on-failure) |
    grep -E 'tests passed|Failed|\*\*\*' || true

echo "== review"
sphmovie="$build/app/sphmovie"
changed=0
for new in "$ref"/*.png; do
    name=$(basename "$new")
    old="$before/$name"
    if [[ ! -f "$old" ]]; then
        echo "NEW      $name  (no old reference: look at $new)"
        changed=1
    elif ! cmp -s "$old" "$new"; then
        echo "CHANGED  $name"
        "$sphmovie" diff "$old" "$new" --threshold 3e-5 --out "$review/${name%.png}.diff.png" | sed 's/^/         /' ||
            true
        echo "         old $old"
        echo "         new $new"
        changed=1
    fi
done
for new in "$ref"/*.csv; do
    name=$(basename "$new")
    old="$before/$name"
    if [[ ! -f "$old" ]]; then
        echo "NEW      $name"
        changed=1
    elif ! cmp -s "$old" "$new"; then
        echo "CHANGED  $name"
        diff -u "$old" "$new" | sed 's/^/         /' || true
        changed=1
    fi
done
if [[ $changed == 0 ]]; then
    echo "no reference changed"
    exit 0
fi
echo
echo "Diff images: $review/  (open them next to the old and new PNGs)"
echo "Reference folder: $(du -sh "$ref" | cut -f1) (keep it under 2 MB)"
echo "If every change is the one you intended: git add tests/reference && git commit"
echo "Otherwise restore the old ones: git checkout -- tests/reference"
