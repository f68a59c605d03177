#!/usr/bin/env bash
# Screenshot an HTML report with headless Chromium, to look at it as a reader would.
#
# Usage: scripts/screenshot-report.sh [REPORT_HTML] [OUTPUT_PNG]
#   REPORT_HTML  default out/report/index.html
#   OUTPUT_PNG   default <report dir>/screenshot.png
# Installs Debian's chromium when /usr/bin/chromium is absent (needs root and the package mirror).
# The page must open offline: Chromium runs with networking features off.
set -euo pipefail

report="${1:-out/report/index.html}"
if [[ ! -f "$report" ]]; then
    echo "screenshot-report: no report at $report" >&2
    exit 1
fi
report_abs="$(cd "$(dirname "$report")" && pwd)/$(basename "$report")"
out="${2:-$(dirname "$report_abs")/screenshot.png}"
out_dir="$(dirname "$out")"
mkdir -p "$out_dir"
out_abs="$(cd "$out_dir" && pwd)/$(basename "$out")"

if [[ ! -x /usr/bin/chromium ]]; then
    echo "screenshot-report: installing chromium" >&2
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y chromium
fi

profile="$(mktemp -d)"
trap 'rm -rf "$profile"' EXIT
rm -f "$out_abs"
# Chromium prints harmless DBus/GPU noise on stderr; keep it out of the way unless it fails.
if ! /usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --hide-scrollbars --user-data-dir="$profile" --window-size=1400,4000 \
    --screenshot="$out_abs" "file://$report_abs" >"$profile/log" 2>&1; then
    cat "$profile/log" >&2
    echo "screenshot-report: chromium failed" >&2
    exit 1
fi

if [[ ! -f "$out_abs" ]]; then
    cat "$profile/log" >&2
    echo "screenshot-report: no screenshot was written" >&2
    exit 1
fi
size=$(stat -c %s "$out_abs")
# A blank 1400×4000 page compresses to a few kB; a page with figures is far larger.
if (( size < 20000 )); then
    echo "screenshot-report: $out_abs is only $size bytes: the page looks blank" >&2
    exit 1
fi
echo "$out_abs ($size bytes)"
