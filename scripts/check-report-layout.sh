#!/usr/bin/env bash
# Checks the layout of a `vbi reproduce` report in headless Chromium: at each window width,
# no table may be wider than its box (issue 15: the last columns of Tables 3–5, 7, 8, 10 and 11
# could only be seen by scrolling). Legends against data are checked in Rust, where the SVG is
# built (crates/vbi-plot/src/render/mod.rs, tests).
#
# Usage: scripts/check-report-layout.sh REPORT_HTML [WIDTH ...]   (default widths 1400 1024)
# Exit 0: every table fits. Exit 1: a table overflows (each one is listed) or Chromium failed.
# Exit 77: Chromium is not installed (/usr/bin/chromium, or $CHROMIUM): the check is skipped.
#
# The report itself has no scripts. A copy of it gets a small inline script that measures
# every table box (scrollWidth > clientWidth) and writes the result into the page, which
# Chromium's --dump-dom prints.
set -euo pipefail

report="${1:?usage: check-report-layout.sh REPORT_HTML [WIDTH ...]}"
shift
widths=("$@")
if (( ${#widths[@]} == 0 )); then
    widths=(1400 1024)
fi
chromium="${CHROMIUM:-/usr/bin/chromium}"
if [[ ! -x "$chromium" ]]; then
    echo "check-report-layout: skipped: no Chromium at $chromium" >&2
    exit 77
fi
if [[ ! -f "$report" ]]; then
    echo "check-report-layout: no report at $report" >&2
    exit 1
fi

dir="$(cd "$(dirname "$report")" && pwd)"
work="$(mktemp -d)"
probe="$dir/.layout-probe-$$.html"
trap 'rm -rf "$work" "$probe"' EXIT

# The probe sits beside the report so that relative links behave the same.
script='<script>
window.addEventListener("load", function () {
  var bad = [];
  document.querySelectorAll(".table-wrap").forEach(function (box) {
    if (box.scrollWidth > box.clientWidth + 1) {
      var f = box.closest("figure");
      bad.push((f && f.id ? f.id : "?") + " (" + box.scrollWidth + " px in " + box.clientWidth + " px)");
    }
  });
  var tables = document.querySelectorAll(".table-wrap").length;
  var out = document.createElement("pre");
  out.id = "layout-result";
  out.textContent = "LAYOUT tables=" + tables + " overflowing=" + bad.length + (bad.length ? ": " + bad.join("; ") : "");
  document.body.appendChild(out);
});
</script>'
# (After </html> a browser still runs it, as part of the body.)
{ cat "$report"; printf '%s\n' "$script"; } >"$probe"

status=0
for width in "${widths[@]}"; do
    profile="$work/profile-$width"
    mkdir -p "$profile"
    if ! dom="$("$chromium" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
        --disable-background-networking --disable-component-update --disable-sync \
        --hide-scrollbars --user-data-dir="$profile" --window-size="$width,2000" \
        --virtual-time-budget=5000 --dump-dom "file://$probe" 2>"$work/log-$width")"; then
        cat "$work/log-$width" >&2
        echo "check-report-layout: chromium failed at width $width" >&2
        exit 1
    fi
    line="$(grep -o '<pre id="layout-result">LAYOUT tables=[^<]*' <<<"$dom" || true)"
    line="${line#<pre id=\"layout-result\">}"
    if [[ -z "$line" ]]; then
        echo "check-report-layout: width $width: the page did not report its layout" >&2
        exit 1
    fi
    echo "width $width: ${line#LAYOUT }"
    if [[ "$line" != *"overflowing=0"* ]]; then
        status=1
    fi
done
exit "$status"
