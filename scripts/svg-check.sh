#!/usr/bin/env bash
# Opens every SVG figure of a run folder in headless Chromium and compares its screenshot with
# the PNG of the same figure (written by `latentmap figures --format both`).
#
#   scripts/svg-check.sh RUN [MAX_MEAN]     MAX_MEAN: largest mean |svg − png| per channel, 0..255 (default 8)
#
# Each SVG is screenshot at its PNG's size; both images are decoded by a few lines of Python
# (standard library only: zlib and the PNG filters) and the mean absolute difference per
# channel, the share of pixels more than 64 apart and the PNG's own mean difference from white
# are printed per figure. Antialiasing and
# the two text rasterisers differ, so equal drawings still differ a little at edges.
# Exit: 0 every SVG rendered and is within MAX_MEAN; 1 otherwise; 2 usage.
set -euo pipefail

if [[ $# -lt 1 || $# -gt 2 || ! -d "$1/figures" ]]; then
  echo "usage: $0 RUN [MAX_MEAN]" >&2
  exit 2
fi
figures=$(realpath "$1/figures")
max_mean=${2:-8}
browser=$(command -v chromium || command -v chromium-browser || true)
if [[ -z "$browser" ]]; then
  echo "svg-check: needs chromium (scripts/browser-check.sh installs it)" >&2
  exit 1
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
flags=(--headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking --disable-sync
       --disable-extensions --hide-scrollbars --force-device-scale-factor=1 --user-data-dir="$work/profile")

compare_py='
import struct, sys, zlib
def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and interlace == 0, path
            ch = {0: 1, 2: 3, 4: 2, 6: 4}[ctype]
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride, rows, prev = zlib.decompress(idat), w * ch, [], bytearray(w * ch)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - ch] if i >= ch else 0
            b, c = prev[i], prev[i - ch] if i >= ch else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line); prev = line
    return w, h, ch, rows
w1, h1, c1, a = read_png(sys.argv[1]); w2, h2, c2, b = read_png(sys.argv[2])
w, h = min(w1, w2), min(h1, h2)
total = far = ink = 0
for y in range(h):
    for x in range(w):
        d = max(abs(a[y][x * c1 + k] - b[y][x * c2 + k]) for k in range(3))
        total += sum(abs(a[y][x * c1 + k] - b[y][x * c2 + k]) for k in range(3)); far += d > 64
        ink += sum(255 - a[y][x * c1 + k] for k in range(3))
# ink: the PNG against a white page, so a blank screenshot cannot pass as "alike".
print("%.2f %.2f %.2f %dx%d %dx%d" % (total / (3.0 * w * h), 100.0 * far / (w * h), ink / (3.0 * w * h), w1, h1, w2, h2))
'

status=0
count=0
for svg in "$figures"/*.svg; do
  png=${svg%.svg}.png
  [[ -f "$png" ]] || { echo "svg-check: $(basename "$svg"): no PNG beside it" >&2; status=1; continue; }
  size=$(python3 -c 'import struct,sys; d=open(sys.argv[1],"rb").read(24); print("%d,%d" % struct.unpack(">II", d[16:24]))' "$png")
  shot="$work/$(basename "${svg%.svg}").png"
  timeout 60 "$browser" "${flags[@]}" --window-size="$size" --screenshot="$shot" "file://$svg" >/dev/null 2>&1 || true
  if [[ ! -s "$shot" ]]; then
    echo "svg-check: FAIL $(basename "$svg"): Chromium wrote no screenshot" >&2
    status=1
    continue
  fi
  read -r mean far ink png_size shot_size < <(python3 -c "$compare_py" "$png" "$shot")
  verdict=ok
  # Alike: within MAX_MEAN, sizes equal, and under a quarter of the PNG's own difference from white.
  if python3 -c "import sys; sys.exit(0 if float('$mean') <= float('$max_mean') and float('$mean') < 0.25 * float('$ink') and '$png_size' == '$shot_size' else 1)"; then :; else verdict=FAIL; status=1; fi
  printf '%-40s mean %6s  >64: %6s%%  vs white %6s  png %s  svg %s  %s\n' "$(basename "$svg")" "$mean" "$far" "$ink" "$png_size" "$shot_size" "$verdict"
  count=$((count + 1))
done
echo "svg-check: $count SVGs compared in $figures"
exit $status
