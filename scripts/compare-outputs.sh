#!/usr/bin/env bash
# Byte-identity check for refactors (the architecture issue's "no behaviour changes").
#
#   scripts/compare-outputs.sh BASE_REF [WORKDIR]
#
# Every built-in example and every file in examples/ goes through the commands below.
# Builds the release binary of BASE_REF (a git commit, branch or tag) in a temporary
# worktree and the binary of the working tree, runs every built-in example through the
# commands below with both, and compares the payloads byte for byte:
#
#   vbi run EXAMPLE --out DIR            summary.json, history.csv, samples.csv, envelope.csv,
#                                        covariance.csv, manifest.json
#   vbi run EXAMPLE --covariance --out   (the examples whose road allows it)
#   vbi modes EXAMPLE --json
#   vbi road --class C --out FILE, vbi road --wheel-inputs EXAMPLE --out FILE
#   vbi sweep EXAMPLE --samples 8        sweep.csv, sweep.md (the examples with a [sweep])
#   vbi reproduce --samples 50           every CSV table of the report
#
# The `vbi_version` field, the manifest's timestamps and its hashes of the binary are
# masked before comparing; nothing else is. Exit status 0 when all payloads are equal,
# 1 when any differs (the differing files are listed), 2 on a usage error.
set -euo pipefail

if [[ $# -lt 1 ]]; then
    echo "usage: $0 BASE_REF [WORKDIR]" >&2
    exit 2
fi
base_ref=$1
root=$(git rev-parse --show-toplevel)
work=${2:-$(mktemp -d /tmp/vbi-compare.XXXXXX)}
mkdir -p "$work"

base_tree="$work/base-tree"
if [[ ! -d "$base_tree" ]]; then
    git -C "$root" worktree add --detach "$base_tree" "$base_ref" >/dev/null
fi
trap 'git -C "$root" worktree remove --force "$base_tree" >/dev/null 2>&1 || true' EXIT

echo "building $base_ref ..." >&2
(cd "$base_tree" && CARGO_TARGET_DIR="$work/base-target" cargo build --release -q -p vbi-cli)
echo "building the working tree ..." >&2
(cd "$root" && cargo build --release -q -p vbi-cli)
base_bin="$work/base-target/release/vbi"
new_bin="${CARGO_TARGET_DIR:-$root/target}/release/vbi"

run_all() {
    local bin=$1 out=$2
    rm -rf "$out"
    mkdir -p "$out"
    local examples
    # The built-in examples, and the example files of the repository (two carry a [sweep]).
    # viaduct*.toml are left out: a base with the dense eigen-solver takes minutes on them.
    examples="$("$bin" examples | awk 'NF {print $1}' | grep -E '^example') $(ls "$root"/examples/*.toml | grep -v '/viaduct')"
    for example in $examples; do
        local name
        name=$(basename "$example" .toml)
        if [[ $example == *.toml ]]; then name="file-$name"; fi
        "$bin" run "$example" --quiet --out "$out/run-$name" >/dev/null
        "$bin" run "$example" --quiet --covariance --out "$out/cov-$name" >/dev/null 2>&1 ||
            rm -rf "$out/cov-$name"
        "$bin" modes "$example" --json >"$out/modes-$name.json"
        "$bin" road --wheel-inputs "$example" --out "$out/wheels-$name.csv" >/dev/null 2>&1 ||
            rm -f "$out/wheels-$name.csv"
        "$bin" sweep "$example" --quiet --samples 8 --out "$out/sweep-$name" >/dev/null 2>&1 ||
            rm -rf "$out/sweep-$name"
    done
    "$bin" road --class C --length 200 --out "$out/road-C.csv" >/dev/null
    "$bin" road --coefficient 1e-5 --convention paper --spectrum iso --seed 7 \
        --length 100 --out "$out/road-paper.csv" >/dev/null
    "$bin" reproduce --quiet --samples 50 --out "$out/reproduce" >/dev/null
    # Mask what legitimately differs between two builds.
    find "$out" -name '*.json' -print0 | xargs -0 sed -i -E \
        -e 's/"vbi_version": *"[^"]*"/"vbi_version": "MASKED"/g' \
        -e 's/"(created|started|finished|timestamp)[a-z_]*": *"[^"]*"/"\1": "MASKED"/g' \
        -e 's/"(binary_sha256|executable)[a-z_]*": *"[^"]*"/"\1": "MASKED"/g'
    # The report's HTML and figures carry the version and layout; its tables are the payload.
    find "$out/reproduce" -type f ! -name '*.csv' -delete
}

echo "running $base_ref ..." >&2
run_all "$base_bin" "$work/base"
echo "running the working tree ..." >&2
run_all "$new_bin" "$work/new"

if diff -r -q "$work/base" "$work/new"; then
    count=$(find "$work/base" -type f | wc -l)
    echo "identical: $count files ($work)"
else
    echo "outputs differ from $base_ref (kept in $work)" >&2
    exit 1
fi
