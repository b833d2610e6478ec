#!/usr/bin/env bash
# Build the OpenFOAM solvers xdemFoam and xdemSolidFoam with wmake against Debian's packaged
# OpenFOAM v1912 libraries (the package ships no headers and no wmake, so both
# come from the Debian source tarball, fetched with apt-get source: steps 1-3 below).
# Called by scripts/bootstrap after the CMake build (it links the coupler
# library build/lib/libxdem_coupler.a). Idempotent; a few seconds when built.
#
# Usage: openfoam-coupling/build-openfoam.sh            (XDEM_BUILD = build dir)
# Result: $XDEM_BUILD/bin/xdemFoam, $XDEM_BUILD/bin/xdemSolidFoam
# SPDX-License-Identifier: GPL-3.0-or-later
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${XDEM_BUILD:-$ROOT/build}"
mkdir -p "$BUILD"
BUILD="$(cd "$BUILD" && pwd)"
OFB="$BUILD/openfoam"
TARBALL_GLOB="openfoam_1912*.orig.tar.*"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
log() { echo "build-openfoam: $*"; }

[ -x /usr/bin/pimpleFoam ] && [ -e /usr/lib/libfiniteVolume.so ] || {
  echo "build-openfoam: Debian packages openfoam and libopenfoam are missing (scripts/bootstrap installs them)" >&2
  exit 1
}
[ -f "$BUILD/lib/libxdem_coupler.a" ] || {
  echo "build-openfoam: $BUILD/lib/libxdem_coupler.a missing; run the CMake build first (scripts/bootstrap)" >&2
  exit 1
}

# 1. Source tarball -> only the parts needed to compile against the libraries.
mkdir -p "$OFB/download"
if [ ! -f "$OFB/.extracted" ]; then
  t0=$(date +%s)
  if ! ls "$OFB"/download/$TARBALL_GLOB >/dev/null 2>&1; then
    if ! (cd "$OFB/download" && apt-get source --download-only openfoam >/dev/null 2>&1); then
      # No deb-src entry yet: add one mirroring the binary sources.
      src=/etc/apt/sources.list.d/xdem-deb-src.sources
      if [ -f /etc/apt/sources.list.d/debian.sources ]; then
        log "adding a deb-src entry ($src)"
        sed -e 's/^Types:.*/Types: deb-src/' /etc/apt/sources.list.d/debian.sources | $SUDO tee "$src" >/dev/null
      else
        grep -h '^deb ' /etc/apt/sources.list 2>/dev/null | sed 's/^deb /deb-src /' | $SUDO tee /etc/apt/sources.list.d/xdem-deb-src.list >/dev/null
      fi
      $SUDO apt-get update -qq
      (cd "$OFB/download" && apt-get source --download-only openfoam >/dev/null)
    fi
  fi
  tarball=$(ls "$OFB"/download/$TARBALL_GLOB | head -1)
  top=$( (tar tf "$tarball" 2>/dev/null || true) | head -1 | cut -d/ -f1)
  log "extracting wmake, etc and the needed src/ libraries from $(basename "$tarball")"
  rm -rf "$OFB/$top"
  tar xf "$tarball" -C "$OFB" \
    "$top/wmake" "$top/etc" "$top/bin" "$top/META-INFO" \
    "$top/src/OpenFOAM" "$top/src/OSspecific" "$top/src/finiteVolume" \
    "$top/src/meshTools" "$top/src/fileFormats" "$top/src/surfMesh"
  ln -sfn "$top" "$OFB/OpenFOAM-src"
  touch "$OFB/.extracted"
  log "extracted in $(( $(date +%s) - t0 )) s"
fi
SRC="$OFB/OpenFOAM-src"
# The gas thermo, chemistry and turbulence of xdemFoam (rhoReactionThermo: basic, specie,
# reactionThermo and the compressible transport models they include; the chemistry
# model and its ODE solvers; the voidage-weighted compressible turbulence models);
# also added to trees extracted before.
THERMO_DIRS="thermophysicalModels/basic thermophysicalModels/specie thermophysicalModels/solidSpecie
  thermophysicalModels/reactionThermo transportModels/compressible thermophysicalModels/chemistryModel
  ODE TurbulenceModels/turbulenceModels TurbulenceModels/compressible TurbulenceModels/phaseCompressible"
if [ ! -f "$OFB/.extracted-turbulence" ]; then
  tarball=$(ls "$OFB"/download/$TARBALL_GLOB | head -1)
  top=$(basename "$(readlink -f "$SRC")")
  log "extracting the thermophysical model headers from $(basename "$tarball")"
  # shellcheck disable=SC2086
  tar xf "$tarball" -C "$OFB" $(for d in $THERMO_DIRS; do echo "$top/src/$d"; done)
  rm -f "$OFB/.wmake-ready"
  touch "$OFB/.extracted-turbulence"
fi

# 2. The tarball's own environment (Debian's /usr/share/openfoam/etc/bashrc is
#    broken); neither bashrc survives set -u.
set +eu
# shellcheck disable=SC1091
source "$SRC/etc/bashrc" >/dev/null 2>&1
set -eu
[ -n "${WM_PROJECT_DIR:-}" ] || { echo "build-openfoam: sourcing $SRC/etc/bashrc failed" >&2; exit 1; }

# 3. wmake helpers and lnInclude trees, once.
if [ ! -f "$OFB/.wmake-ready" ]; then
  t0=$(date +%s)
  (cd "$WM_DIR/src" && ./Allmake >"$OFB/wmake-helpers.log" 2>&1)
  for d in OpenFOAM OSspecific/POSIX finiteVolume meshTools fileFormats surfMesh $THERMO_DIRS; do
    wmakeLnInclude -u "$SRC/src/$d" >/dev/null
  done
  touch "$OFB/.wmake-ready"
  log "wmake ready in $(( $(date +%s) - t0 )) s"
fi

# 4. The solvers (xdemFoam: CFD-DEM; xdemSolidFoam: the structure): sources copied
#    (mtimes kept) so wmake's objects stay out of the source tree; relink when the
#    coupler library changed.
mkdir -p "$BUILD/bin"
export XDEM_BIN="$BUILD/bin" XDEM_LIB="$BUILD/lib" XDEM_COUPLER_INC="$ROOT/openfoam-coupling/coupler"
for solver in xdemFoam xdemSolidFoam; do
  mkdir -p "$OFB/$solver"
  cp -rp "$ROOT/openfoam-coupling/$solver/." "$OFB/$solver/"
  if [ -f "$BUILD/bin/$solver" ] && [ "$BUILD/lib/libxdem_coupler.a" -nt "$BUILD/bin/$solver" ]; then
    rm -f "$BUILD/bin/$solver"
  fi
  t0=$(date +%s)
  if ! (cd "$OFB/$solver" && wmake -j"$(nproc)" >"$OFB/$solver.log" 2>&1); then
    grep -E "error|Error" -A3 "$OFB/$solver.log" | head -40 >&2
    echo "build-openfoam: wmake of $solver failed; full log: $OFB/$solver.log" >&2
    exit 1
  fi
  [ -x "$BUILD/bin/$solver" ] || { echo "build-openfoam: $BUILD/bin/$solver not produced; see $OFB/$solver.log" >&2; exit 1; }
  log "$solver ready ($BUILD/bin/$solver, $(( $(date +%s) - t0 )) s)"
done
