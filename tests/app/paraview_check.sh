#!/usr/bin/env bash
# Test driver for scripts/paraview.sh (the ParaView view of a run), registered with ctest with
# SKIP_RETURN_CODE 77.
#
#   tests/app/paraview_check.sh RUN_DIR [TEARLAB_BIN]
#
# RUN_DIR: a run directory (series.pvd). With TEARLAB_BIN, a short lattice run is made there
# first (--overwrite): scenarios/brittle_cylinder_small.toml, tool.travel = 2, a frame per unit.
# Checks, for `--frame last --size 640x400 -o FILE` and `--frame all --size 320x200 -o PREFIX`:
# exit status 0, the PNGs exist (one per frame of series.pvd for "all"), have the requested size
# (PNG header), and are not all background (at least 1 % of the pixels differ from white).
# Exit status: 0 pass, 1 fail, 77 skipped (ParaView not installed: scripts/install_paraview.sh).
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
PREFIX="${TEARLAB_PARAVIEW_PREFIX:-/opt/tearlab-paraview}"

if ! command -v pvbatch >/dev/null 2>&1 || [ ! -f "$PREFIX/usr/lib/python3/dist-packages/paraview/simple.py" ] \
   || { [ -z "${DISPLAY:-}" ] && ! command -v xvfb-run >/dev/null 2>&1; }; then
  echo "SKIPPED: ParaView not installed (scripts/install_paraview.sh)"
  exit 77
fi

fail() { echo "FAIL: $*" >&2; exit 1; }
[ $# -ge 1 ] || fail "usage: $0 RUN_DIR [TEARLAB_BIN]"
run_dir="$1"
tearlab="${2:-}"

if [ -n "$tearlab" ]; then
  "$tearlab" run "$root/scenarios/brittle_cylinder_small.toml" --set tool.travel=2 --set output.frame_interval=1 \
    --out "$run_dir" --overwrite --threads 1 --quiet || fail "tearlab run into $run_dir failed"
fi
[ -f "$run_dir/series.pvd" ] || fail "$run_dir/series.pvd not found"

PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
tmp=$(mktemp -d /tmp/tearlab-paraview-check.XXXXXX)
trap 'rm -rf "$tmp"' EXIT

# check_png FILE W H: size from the IHDR chunk, then the share of non-white pixels (stdlib only:
# inflate the IDAT stream and undo the PNG row filters).
check_png() {
  "$PY" - "$1" "$2" "$3" <<'EOF'
import struct, sys, zlib
path, W, H = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
data = open(path, "rb").read()
if data[:8] != b"\x89PNG\r\n\x1a\n":
    sys.exit("%s: not a PNG" % path)
pos, idat, ihdr = 8, [], None
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IHDR":
        ihdr = struct.unpack(">IIBBBBB", body)
    elif kind == b"IDAT":
        idat.append(body)
    pos += 12 + n
w, h, depth, ctype, _, _, interlace = ihdr
if (w, h) != (W, H):
    sys.exit("%s: %dx%d, expected %dx%d" % (path, w, h, W, H))
if depth != 8 or ctype not in (2, 6) or interlace:
    sys.exit("%s: unexpected PNG format (depth %d, colour type %d, interlace %d)" % (path, depth, ctype, interlace))
bpp = 3 if ctype == 2 else 4
raw = zlib.decompress(b"".join(idat))
stride = w * bpp
prev = bytearray(stride)
other = 0
for y in range(h):
    f = raw[y * (stride + 1)]
    line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
    for i in range(stride):
        a = line[i - bpp] if i >= bpp else 0
        b = prev[i]
        c = prev[i - bpp] if i >= bpp else 0
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    for x in range(0, stride, bpp):
        if line[x] < 250 or line[x + 1] < 250 or line[x + 2] < 250:
            other += 1
    prev = line
share = other / float(w * h)
if share < 0.01:
    sys.exit("%s: %.3f %% of the pixels differ from the white background (expected >= 1 %%)" % (path, 100 * share))
print("ok %s %dx%d, %.1f %% non-background" % (path, w, h, 100 * share))
EOF
}

t0=$(date +%s)
"$root/scripts/paraview.sh" "$run_dir" --frame last --view iso --size 640x400 -o "$tmp/last.png" \
  || fail "scripts/paraview.sh $run_dir --frame last exited with $?"
[ -f "$tmp/last.png" ] || fail "no $tmp/last.png"
check_png "$tmp/last.png" 640 400 || fail "bad PNG for --frame last"

"$root/scripts/paraview.sh" "$run_dir" --frame all --view top --size 320x200 -o "$tmp/all.png" \
  || fail "scripts/paraview.sh $run_dir --frame all exited with $?"
frames=$(grep -c '<DataSet' "$run_dir/series.pvd")
pngs=$(compgen -G "$tmp/all_[0-9][0-9][0-9][0-9][0-9][0-9].png" | wc -l)
[ "$pngs" -eq "$frames" ] || fail "--frame all wrote $pngs PNGs for $frames frames"
for f in "$tmp"/all_*.png; do check_png "$f" 320 200 || fail "bad PNG $f"; done
echo "PASS: scripts/paraview.sh on $run_dir ($frames frames) in $(( $(date +%s) - t0 )) s"
