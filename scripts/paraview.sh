#!/usr/bin/env bash
# Renders a tearlab run with ParaView (pvbatch), headless, with the camera directions and colours of
# `tearlab render`: see scripts/paraview_view.py for what it shows.
#
#   scripts/paraview.sh OUTDIR [--frame last|all|N] [--view auto|iso|top|side|below] [--field NAME]
#                              [-o FILE.png] [--size WxH] [--preset NAME]
#   scripts/paraview.sh --gui OUTDIR [same options]   opens the ParaView GUI on that view
#
# Writes OUTDIR/paraview/frame_NNNNNN.png by default. Needs scripts/install_paraview.sh (ParaView
# with its Python module in a private prefix, $TEARLAB_PARAVIEW_PREFIX or /opt/tearlab-paraview).
# Runs pvbatch under `xvfb-run -a` when DISPLAY is not set. Exit status: pvbatch's (0 = written).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
view_py="$here/paraview_view.py"
PREFIX="${TEARLAB_PARAVIEW_PREFIX:-/opt/tearlab-paraview}"
PYDIR="$PREFIX/usr/lib/python3/dist-packages"

usage() { sed -n '5,7p' "$0" | sed 's/^# \{0,3\}//'; }
die() { echo "scripts/paraview.sh: error: $*" >&2; exit 2; }

gui=0
if [ "${1:-}" = "--gui" ]; then gui=1; shift; fi
case "${1:-}" in
  "") usage >&2; exit 2 ;;
  -h|--help) usage; echo; sed -n '/^What it shows/,/^Uses ParaView/p' "$view_py"; exit 0 ;;
esac

if [ "$gui" = 1 ]; then tool=paraview; else tool=pvbatch; fi
tool_path=$(command -v "$tool" 2>/dev/null) || die "$tool not found: run scripts/install_paraview.sh first"
# the real path (/usr/bin, not /bin): pvbatch puts a dist-packages found next to its executable
# first on sys.path, and from /bin that is //lib/python3/dist-packages with the system VTK
tool_path=$(readlink -f "$tool_path")
[ -f "$PYDIR/paraview/simple.py" ] \
  || die "ParaView's Python module is not in $PREFIX: run scripts/install_paraview.sh first" \
         "(or set TEARLAB_PARAVIEW_PREFIX to where it put it)"
[ -f "$1/series.pvd" ] || die "$1/series.pvd not found (OUTDIR must be a run directory)"

export PYTHONPATH="$PYDIR${PYTHONPATH:+:$PYTHONPATH}"

if [ "$gui" = 1 ]; then
  [ -n "${DISPLAY:-}" ] || die "--gui needs a display (DISPLAY is not set)"
  TEARLAB_PARAVIEW_ARGS="$(printf '%q ' "$@")" exec "$tool_path" --script="$view_py"
fi

if [ -n "${DISPLAY:-}" ]; then
  exec "$tool_path" "$view_py" "$@"
fi
command -v xvfb-run >/dev/null 2>&1 \
  || die "xvfb-run not found and no DISPLAY: run scripts/install_paraview.sh first"
# Xvfb resets when its last client disconnects, and pvbatch connects twice (an OpenGL probe, then
# the view): a connection during the reset fails ("bad X server connection", abort). -noreset
# stops that (2 failures in 5 runs without it on a loaded machine, 0 in 10 with it). And
# `xvfb-run -a` can race with another xvfb-run on the same display number: start the search for
# a free one at a random number instead of 99, and retry that failure twice.
err=$(mktemp /tmp/tearlab-paraview-err.XXXXXX)
trap 'rm -f "$err"' EXIT
for attempt in 1 2 3; do
  rc=0
  xvfb-run -a -n $((200 + RANDOM % 700)) -s "-screen 0 1920x1080x24 -noreset" \
    "$tool_path" "$view_py" "$@" 2>"$err" || rc=$?
  if [ "$rc" -ne 0 ] && [ "$attempt" -lt 3 ] && grep -q "bad X server connection" "$err"; then
    echo "scripts/paraview.sh: X server not ready (attempt $attempt), retrying" >&2
    sleep $((attempt * 2))
    continue
  fi
  cat "$err" >&2
  exit "$rc"
done
