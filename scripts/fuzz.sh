#!/usr/bin/env bash
# Fuzz scenario parsing, validation, model building and the step plan for a bounded time.
#
#   scripts/fuzz.sh [SECONDS] [libfuzzer|mutate]
#
# SECONDS (default 600) bounds the run. The engine is libFuzzer through cargo-fuzz
# (needs a nightly toolchain and `cargo install cargo-fuzz`); without them, or when
# `mutate` is asked for, the stable random-mutation driver fuzz/src/bin/mutate.rs runs
# instead. Both start from examples/*.toml and crates/vbi-scenario/tests/bad/*.toml.
# Findings: fuzz/artifacts/scenario/ (libFuzzer) or fuzz/artifacts/mutate/ (driver).
# Exit code 0 if nothing panicked. See docs/robustness.md.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-600}"
engine="${2:-}"

if [[ -z "$engine" ]]; then
    if cargo +nightly --version >/dev/null 2>&1 && cargo fuzz --version >/dev/null 2>&1; then
        engine=libfuzzer
    else
        engine=mutate
    fi
fi

case "$engine" in
libfuzzer)
    corpus=fuzz/corpus/scenario
    mkdir -p "$corpus"
    # Seed the corpus with every example and every bad scenario (idempotent copies).
    for f in examples/*.toml crates/vbi-scenario/tests/bad/*.toml; do
        cp -f "$f" "$corpus/seed-$(basename "$(dirname "$f")")-$(basename "$f")"
    done
    cd fuzz
    # -timeout: an input that takes 10 s is a finding (a hang); -rss_limit_mb: so is
    # one that needs 4 GB. -max_len: scenarios are small; the examples are < 3 kB.
    exec cargo +nightly fuzz run --features libfuzzer scenario "corpus/scenario" -- \
        -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=4096 \
        -dict=scenario.dict -print_final_stats=1
    ;;
mutate)
    exec cargo run --release --manifest-path fuzz/Cargo.toml --bin mutate -- "$seconds"
    ;;
*)
    echo "usage: scripts/fuzz.sh [SECONDS] [libfuzzer|mutate]" >&2
    exit 2
    ;;
esac
