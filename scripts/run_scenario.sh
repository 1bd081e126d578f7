#!/usr/bin/env bash
# Runs one scenario with the built tearlab and plots its crack path (crack_path.png).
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
echo "open $out/series.pvd in ParaView"
