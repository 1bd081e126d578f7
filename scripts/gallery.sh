#!/usr/bin/env bash
# scripts/gallery.sh [--threads N] [--fresh]
# The README's gallery: runs the four paper scenarios at their small size with the lattice
# (brittle cylinder, ductile cylinder, blade concertina, cone petals) into out/gallery/<name>/ and
# renders the last frame of each with `tearlab render` into docs/figures/gallery_<name>.png.
# A finished run (summary.json exit_status "ok") is reused unless --fresh or its scenario file
# changed since; an interrupted one is resumed. Needs a build (./scripts/build.sh). Measured on the 2-core machine: about 40 minutes
# of runs on 2 threads (docs/results.md lists each run's wall time), a few seconds of rendering.
set -euo pipefail
cd "$(dirname "$0")/.."
threads=$(nproc)
fresh=0
while [ $# -gt 0 ]; do
  case "$1" in
    --threads) threads="$2"; shift 2 ;;
    --fresh) fresh=1; shift ;;
    *) echo "usage: scripts/gallery.sh [--threads N] [--fresh]" >&2; exit 2 ;;
  esac
done
bin=build/apps/tearlab
[ -x "$bin" ] || { echo "gallery.sh: $bin not built: run ./scripts/build.sh" >&2; exit 2; }
mkdir -p docs/figures
for name in brittle_cylinder_small ductile_cylinder_small concertina_blade_small perforation_cone_small; do
  out="out/gallery/$name"
  status=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1])).get("exit_status",""))' \
    "$out/summary.json" 2>/dev/null || true)
  # a run older than its scenario file is run again
  if [ "$fresh" = 1 ] || [ "$status" != ok ] || [ "scenarios/$name.toml" -nt "$out/summary.json" ]; then
    if [ "$fresh" = 0 ] && [ "$status" = interrupted ] && [ -f "$out/checkpoint.bin" ] \
      && [ ! "scenarios/$name.toml" -nt "$out/checkpoint.bin" ]; then
      echo "gallery: resuming $name"
      "$bin" resume "$out" --quiet
    else
      echo "gallery: running $name ($threads threads)"
      "$bin" run "scenarios/$name.toml" --out "$out" --overwrite --threads "$threads" --quiet
    fi
  fi
  "$bin" render "$out" --frame last --size 960x540 -o "docs/figures/gallery_$name.png"
done
