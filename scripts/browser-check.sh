#!/usr/bin/env bash
# Loads an HTML page (a latentmap report) in headless Chromium, fails when any <img> did not
# load, and saves a screenshot.
#
#   scripts/browser-check.sh PAGE.html [SCREENSHOT.png]     (default: PAGE.png next to PAGE.html)
#
# Installs Debian's `chromium` when it is missing (idempotent; needs root or sudo).
# How: the page itself has no script. A throw-away copy of it is written next to it (so relative
# image paths resolve the same), with a few lines appended that, after the load event, list
# every image whose naturalWidth is 0; Chromium's --dump-dom prints the resulting DOM and
# this script reads that list. The copy is removed afterwards.
# Exit: 0 all images loaded; 1 broken images or the page did not load; 2 usage.
set -euo pipefail

if [[ $# -lt 1 || $# -gt 2 || ! -f "$1" ]]; then
  echo "usage: $0 PAGE.html [SCREENSHOT.png]" >&2
  exit 2
fi
page=$(realpath "$1")
shot=${2:-${page%.*}.png}
shot=$(realpath -m "$shot")

browser=""
for candidate in chromium chromium-browser; do
  if command -v "$candidate" >/dev/null 2>&1; then browser=$(command -v "$candidate"); break; fi
done
if [[ -z "$browser" ]]; then
  echo "browser-check: installing Debian's chromium" >&2
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium >/dev/null ||
    { "${sudo_cmd[@]}" apt-get update >/dev/null && "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium >/dev/null; }
  browser=$(command -v chromium)
fi

profile=$(mktemp -d)
probe="$(dirname "$page")/.browser-check-$$.html"
dom=$(mktemp)
cleanup() { rm -rf "$profile" "$dom" "$probe"; }
trap cleanup EXIT

flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking
       --disable-component-update --disable-sync --disable-extensions --mute-audio --hide-scrollbars
       --user-data-dir="$profile")

# The probe: the page plus a check that runs after every image has either loaded or failed.
check='<script>
window.addEventListener("load", function () {
  var bad = [];
  for (var i = 0; i < document.images.length; i++) {
    var img = document.images[i];
    if (!img.complete || img.naturalWidth === 0) bad.push((img.getAttribute("src") || "(no src)").slice(0, 160));
  }
  var out = document.createElement("pre");
  out.id = "lm-browser-check";
  // Markers are built by concatenation so the dumped script text never matches them.
  var m = "LM-" + "RESULT", e = "LM-" + "FINISH";
  out.textContent = m + " images=" + document.images.length + " broken=" + bad.length + "\n" + bad.join("\n") + "\n" + e;
  document.body.appendChild(out);
});
</script>'
# perl is in every Debian base system; the check goes before the last </body>.
LM_CHECK="$check" perl -0777 -pe 'my $c = $ENV{LM_CHECK}; s{</body>(?![\s\S]*</body>)}{$c</body>} or $_ .= $c' \
  "$page" >"$probe"

timeout 120 "$browser" "${flags[@]}" --run-all-compositor-stages-before-draw --virtual-time-budget=10000 \
  --dump-dom "file://$probe" >"$dom" 2>/dev/null || true
result=$(sed -n '/LM-RESULT/,/LM-FINISH/p' "$dom" | sed 's/<[^>]*>//g')
if [[ -z "$result" ]]; then
  echo "browser-check: FAIL: $page did not load in Chromium (no check output)" >&2
  exit 1
fi
summary=$(echo "$result" | head -n1)
images=$(echo "$summary" | sed -n 's/.*images=\([0-9]*\).*/\1/p')
broken=$(echo "$summary" | sed -n 's/.*broken=\([0-9]*\).*/\1/p')

timeout 120 "$browser" "${flags[@]}" --window-size=1280,2000 --screenshot="$shot" "file://$page" >/dev/null 2>&1 || true
if [[ ! -s "$shot" ]]; then
  echo "browser-check: FAIL: no screenshot written to $shot" >&2
  exit 1
fi

if [[ "$broken" != "0" ]]; then
  echo "browser-check: FAIL: $broken of $images images did not load in $page:" >&2
  echo "$result" | sed -n '2,$p' | grep -v '^LM-FINISH$' | sed 's/^/  /' >&2
  exit 1
fi
echo "browser-check: ok: $images images loaded in $page; screenshot $shot"
