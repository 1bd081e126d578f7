#!/usr/bin/env bash
# Runs one scenario with the built tearlab, plots its crack path (crack_path.png) and renders its
# last frame (render_last.png, `tearlab render`).
set -euo pipefail
cd "$(dirname "$0")/.."
scenario="$1"; shift
name=$(basename "$scenario" .toml)
out="out/$name"
args=("$@")
for ((k = 0; k < ${#args[@]}; k++)); do
  case "${args[k]}" in
    --out|-o) [ $((k + 1)) -lt ${#args[@]} ] && out="${args[k+1]}" ;;
    --out=*) out="${args[k]#--out=}" ;;
  esac
done
build/apps/tearlab run "$scenario" --overwrite "$@"
if [ -f "$out/crack_path.csv" ]; then
  /usr/bin/python3 scripts/plot_crack_path.py "$out"
fi
if [ -f "$out/series.pvd" ]; then
  # the last frame as a picture (under Xvfb when there is no display)
  build/apps/tearlab render "$out" --frame last -o "$out/render_last.png" \
    || echo "warning: the run is complete, but rendering its last frame failed (see above)" >&2
fi
echo "open $out/series.pvd in ParaView (or: build/apps/tearlab render $out --frame all)"
