#!/usr/bin/env bash
# Fuzz scenario parsing, validation, model building and the step plan for a bounded time;
# or the measured-profile CSV reader, or the CSV readers of `vbi plot`.
#
#   scripts/fuzz.sh [SECONDS] [libfuzzer|mutate] [scenario|profile_csv|plot_csv]
#
# TARGET (default scenario) picks what is fuzzed; profile_csv and plot_csv need
# libFuzzer (the stable driver mutates scenarios only) and start from fuzz/seeds/TARGET/.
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
target="${3:-scenario}"

if [[ -z "$engine" ]]; then
    if cargo +nightly --version >/dev/null 2>&1 && cargo fuzz --version >/dev/null 2>&1; then
        engine=libfuzzer
    else
        engine=mutate
    fi
fi

case "$engine" in
libfuzzer)
    corpus=fuzz/corpus/$target
    mkdir -p "$corpus"
    case "$target" in
    scenario)
        # Seed the corpus with every example and every bad scenario (idempotent copies).
        for f in examples/*.toml crates/vbi-scenario/tests/bad/*.toml; do
            cp -f "$f" "$corpus/seed-$(basename "$(dirname "$f")")-$(basename "$f")"
        done
        dict=(-dict=scenario.dict)
        ;;
    profile_csv | plot_csv)
        cp -f fuzz/seeds/"$target"/* "$corpus"/
        dict=()
        ;;
    *)
        echo "unknown target $target (scenario, profile_csv, plot_csv)" >&2
        exit 2
        ;;
    esac
    cd fuzz
    # -timeout: an input that takes 10 s is a finding (a hang); -rss_limit_mb: so is
    # one that needs 4 GB. -max_len: scenarios are small; the examples are < 3 kB.
    exec cargo +nightly fuzz run --features libfuzzer "$target" "corpus/$target" -- \
        -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=4096 \
        "${dict[@]}" -print_final_stats=1
    ;;
mutate)
    if [[ "$target" != scenario ]]; then
        echo "the stable driver mutates scenarios only; use libfuzzer for $target" >&2
        exit 2
    fi
    exec cargo run --release --manifest-path fuzz/Cargo.toml --bin mutate -- "$seconds"
    ;;
*)
    echo "usage: scripts/fuzz.sh [SECONDS] [libfuzzer|mutate]" >&2
    exit 2
    ;;
esac
