#!/usr/bin/env bash
# Installs ParaView for tearlab's headless ParaView view (scripts/paraview.sh), in one
# idempotent step. Optional: nothing in the build or the tests needs ParaView.
#
# What it does
#   1. apt-get installs `paraview xvfb xauth` (ParaView 5.11.0 on Debian 12: pvbatch, pvserver,
#      the GUI; Xvfb because pvbatch aborts without an X server).
#   2. Downloads python3-paraview with `apt-get download` into a temp dir and unpacks it with
#      `dpkg-deb -x` into a private prefix, default /opt/tearlab-paraview (override with
#      $TEARLAB_PARAVIEW_PREFIX). It is NOT installed with dpkg.
#   3. Checks that python3-vtk9 and libvtk9-dev are still installed and that
#      `xvfb-run -a pvbatch` can `import paraview.simple` with
#      PYTHONPATH=$PREFIX/usr/lib/python3/dist-packages.
#
# Why the private prefix
#   Debian's `paraview` package ships no Python module; that is in python3-paraview, which
#   declares `Conflicts: python3-vtk9`. Installing it with apt would remove python3-vtk9 and
#   libvtk9-dev, which the tearlab build and its Python tools need. Unpacked into a private
#   prefix and put on PYTHONPATH for pvbatch only, it coexists with them. (The unpacked
#   pvpython segfaults because the system VTK modules shadow ParaView's: use pvbatch.)
#
# Cost (Debian 12, 2 cores): paraview + Xvfb are up to 76 packages / 700 MB on disk (41 new
# packages / ~470 MB on a machine that already has tearlab's build packages), plus 106 MB in the
# prefix (an 11 MB download). Time: 35 s there with the .debs in apt's cache, about 70 s plus
# the download otherwise. A second run finds everything in place and only re-runs the checks
# (4-9 s, mostly pvbatch starting).
#
# Usage: scripts/install_paraview.sh        (root, or a user with sudo)
# Exit status: 0 when ParaView is usable, non-zero with one "[tearlab] ERROR:" line otherwise.
set -euo pipefail

PREFIX="${TEARLAB_PARAVIEW_PREFIX:-/opt/tearlab-paraview}"
PKGS=(paraview xvfb xauth)
KEEP=(python3-vtk9 libvtk9-dev)   # the build's packages that python3-paraview conflicts with
STAMP="$PREFIX/.tearlab-python3-paraview-version"
PYDIR="$PREFIX/usr/lib/python3/dist-packages"

die() { echo "[tearlab] ERROR: $*" >&2; exit 1; }
log() { echo "[tearlab] $*"; }
installed() { [ "$(dpkg-query -W -f='${Status}' "$1" 2>/dev/null || true)" = "install ok installed" ]; }

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || die "not root and no sudo: run this script as root"
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
APT_OPTS=(-y -q -o DPkg::Lock::Timeout=600 --no-install-recommends)

TMP=$(mktemp -d /tmp/tearlab-paraview.XXXXXX)
trap 'rm -rf "$TMP"' EXIT

# --- 1. apt packages --------------------------------------------------------------------------
missing=()
for p in "${PKGS[@]}"; do installed "$p" || missing+=("$p"); done

lists_present() { compgen -G "/var/lib/apt/lists/*_Packages*" >/dev/null; }
all_known() { for p in "$@"; do apt-cache show "$p" >/dev/null 2>&1 || return 1; done; }
updated=0
apt_update() { [ "$updated" = 1 ] && return 0; $SUDO apt-get update -q >"$TMP/update.log" 2>&1 \
  || { cat "$TMP/update.log" >&2; die "apt-get update failed"; }; updated=1; }

if ! lists_present || ! all_known "${PKGS[@]}" python3-paraview; then apt_update; fi

if [ ${#missing[@]} -gt 0 ]; then
  # Refuse an install that would remove the build's packages (it should not: only
  # python3-paraview conflicts with them, and it is never installed through apt here).
  if $SUDO apt-get install -s "${APT_OPTS[@]}" "${missing[@]}" >"$TMP/sim.log" 2>&1; then
    for k in "${KEEP[@]}"; do
      if grep -qE "^Remv ${k}[ :]" "$TMP/sim.log"; then
        die "installing ${missing[*]} would remove $k (needed by the build); not installing"
      fi
    done
  fi
  log "installing ${missing[*]} with apt (about 700 MB, a few minutes)"
  if ! $SUDO apt-get install "${APT_OPTS[@]}" "${missing[@]}" >"$TMP/install.log" 2>&1; then
    apt_update
    $SUDO apt-get install "${APT_OPTS[@]}" "${missing[@]}" >"$TMP/install.log" 2>&1 \
      || { tail -n 20 "$TMP/install.log" >&2; die "apt-get install ${missing[*]} failed"; }
  fi
fi
for p in "${PKGS[@]}"; do installed "$p" || die "package $p is not installed after apt-get install"; done

# --- 2. python3-paraview into the private prefix ----------------------------------------------
pv_version=$(dpkg-query -W -f='${Version}' paraview)
if [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$pv_version" ] && [ -d "$PYDIR/paraview" ]; then
  log "python3-paraview $pv_version already unpacked in $PREFIX"
else
  log "downloading python3-paraview=$pv_version (11 MB) and unpacking it into $PREFIX"
  # apt-get download as root warns that it cannot drop privileges to _apt in a private temp
  # dir: it downloads into a subdirectory that _apt may write (sticky, like /tmp); the rest of
  # $TMP stays private
  mkdir "$TMP/dl"
  chmod 1777 "$TMP/dl"
  if ! (cd "$TMP/dl" && apt-get download -q "python3-paraview=$pv_version" >"$TMP/download.log" 2>&1); then
    apt_update
    (cd "$TMP/dl" && apt-get download -q "python3-paraview=$pv_version" >"$TMP/download.log" 2>&1) \
      || { cat "$TMP/download.log" >&2; die "apt-get download python3-paraview=$pv_version failed"; }
  fi
  deb=$(compgen -G "$TMP/dl/python3-paraview_*.deb" | head -n 1) || true
  [ -n "$deb" ] || die "apt-get download left no python3-paraview .deb in $TMP"
  mkdir "$TMP/stage"
  dpkg-deb -x "$deb" "$TMP/stage" || die "dpkg-deb -x $deb failed"
  [ -d "$TMP/stage/usr/lib/python3/dist-packages/paraview" ] \
    || die "python3-paraview has no usr/lib/python3/dist-packages/paraview (layout changed?)"
  echo "$pv_version" >"$TMP/stage/.tearlab-python3-paraview-version"
  chmod 0755 "$TMP/stage"
  $SUDO mkdir -p "$(dirname "$PREFIX")"
  $SUDO rm -rf "$PREFIX.new"
  $SUDO mv "$TMP/stage" "$PREFIX.new"
  # replace an earlier unpacked copy only (never a directory that is something else)
  if [ -e "$PREFIX" ] && [ ! -f "$PREFIX/.tearlab-python3-paraview-version" ] && [ -n "$(ls -A "$PREFIX" 2>/dev/null)" ]; then
    $SUDO rm -rf "$PREFIX.new"
    die "$PREFIX exists and is not an unpacked python3-paraview of this script: set TEARLAB_PARAVIEW_PREFIX elsewhere"
  fi
  $SUDO rm -rf "$PREFIX"
  $SUDO mv "$PREFIX.new" "$PREFIX"
fi

# --- 3. checks --------------------------------------------------------------------------------
for k in "${KEEP[@]}"; do
  installed "$k" || die "$k is no longer installed (dpkg-query status is not 'install ok installed');" \
    "the tearlab build needs it: run scripts/install_deps.sh"
done
if installed python3-paraview; then
  die "python3-paraview is installed through dpkg: it conflicts with python3-vtk9; remove it" \
    "(apt-get remove python3-paraview) and rerun scripts/install_deps.sh"
fi

cat >"$TMP/check.py" <<'EOF'
import paraview
from paraview.simple import GetParaViewVersion
print("TEARLAB_PARAVIEW_OK", GetParaViewVersion())
EOF
if ! PYTHONPATH="$PYDIR${PYTHONPATH:+:$PYTHONPATH}" timeout 300 \
     xvfb-run -a -n $((200 + RANDOM % 700)) -s "-screen 0 640x480x24 -noreset" pvbatch "$TMP/check.py" >"$TMP/check.log" 2>&1 \
   || ! grep -q TEARLAB_PARAVIEW_OK "$TMP/check.log"; then
  tail -n 20 "$TMP/check.log" >&2
  die "xvfb-run -a pvbatch cannot import paraview.simple with PYTHONPATH=$PYDIR"
fi
log "ParaView ready: $(grep TEARLAB_PARAVIEW_OK "$TMP/check.log" | sed 's/TEARLAB_PARAVIEW_OK //')," \
  "Python module in $PREFIX; python3-vtk9 and libvtk9-dev still installed. Run scripts/paraview.sh OUTDIR"
