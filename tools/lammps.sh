#!/usr/bin/env bash
# Set up LAMMPS 22 Jul 2025 (update 4) for the MDR peer runs (issue 21), idempotently:
#   1. Debian's libmpich12 (apt), if missing: the wheel's lmp links libmpi.so.12;
#   2. the PyPI wheel lammps==2025.7.22.4.0, downloaded once (pip download --no-deps, SHA-256
#      checked) into ${YADE_EXT_CACHE:-/var/cache/yade_ext}/lammps-2025.7.22.4.0/ and unpacked
#      there (never pip-installed: nothing of it goes into any Python environment);
#   3. a private lib dir with libmpi.so.12 -> Debian's libmpich.so.12 (MPICH's ABI name);
#   4. a check that the binary runs and has pair granular with the mdr normal model and
#      fix wall/gran/region (a two-atom run 0 with the mdr model).
# Prints the path of the wrapper that runs lmp with the right environment: bin/lmp of this clone
# (it reads the same cache path). Re-running when all is there takes about a second.
#
# Environment:
#   YADE_EXT_CACHE   cache root (default /var/cache/yade_ext)
#   PIP              the pip command used for the download (default: Debian's python3 -m pip,
#                    else pip3/pip on PATH; any pip can download a wheel)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=tools/lammps-config.sh
source "$ROOT/tools/lammps-config.sh"

log() { printf '[lammps] %s\n' "$*" >&2; }

# ---------------------------------------------------------------- 1. libmpich12
if ! dpkg-query -W -f='${Status}' libmpich12 2>/dev/null | grep -q "install ok installed"; then
    log "installing Debian package libmpich12"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libmpich12 >&2
fi
MPICH_LIB="$(dpkg -L libmpich12 | grep -E '/libmpich\.so\.12$' | head -1)"
[[ -n "$MPICH_LIB" && -e "$MPICH_LIB" ]] || { log "libmpich.so.12 not found in libmpich12"; exit 1; }

# ---------------------------------------------------------------- 2. the wheel
mkdir -p "$LAMMPS_HOME"
wheel_ok() { [[ -f "$LAMMPS_WHEEL" ]] && echo "$LAMMPS_WHEEL_SHA256  $LAMMPS_WHEEL" | sha256sum -c --status; }
if ! wheel_ok; then
    rm -f "$LAMMPS_WHEEL"
    if [[ -n "${PIP:-}" ]]; then pip_cmd=($PIP)
    elif /usr/bin/python3 -m pip --version >/dev/null 2>&1; then pip_cmd=(/usr/bin/python3 -m pip)
    elif command -v pip3 >/dev/null; then pip_cmd=(pip3)
    else pip_cmd=(pip); fi
    log "downloading lammps==$LAMMPS_PYPI_VERSION with ${pip_cmd[*]}"
    tmp="$(mktemp -d "$LAMMPS_HOME/download.XXXXXX")"
    "${pip_cmd[@]}" download --no-deps --only-binary=:all: --disable-pip-version-check \
        --platform manylinux_2_28_x86_64 --python-version 3.11 \
        -d "$tmp" "lammps==$LAMMPS_PYPI_VERSION" >&2
    mv "$tmp/$(basename "$LAMMPS_WHEEL")" "$LAMMPS_WHEEL"
    rm -rf "$tmp"
    wheel_ok || { log "SHA-256 of $LAMMPS_WHEEL is not $LAMMPS_WHEEL_SHA256"; exit 1; }
fi

# ---------------------------------------------------------------- 3. unpack + libmpi.so.12
stamp="$LAMMPS_HOME/unpacked.ok"
if [[ ! -f "$stamp" || "$(cat "$stamp")" != "$LAMMPS_WHEEL_SHA256" ]]; then
    log "unpacking $(basename "$LAMMPS_WHEEL")"
    rm -rf "$LAMMPS_HOME/root" "$LAMMPS_HOME/root.tmp"
    /usr/bin/python3 - "$LAMMPS_WHEEL" "$LAMMPS_HOME/root.tmp" <<'EOF'
import sys, zipfile, os
wheel, dest = sys.argv[1:3]
with zipfile.ZipFile(wheel) as z:
    for info in z.infolist():
        path = z.extract(info, dest)
        mode = (info.external_attr >> 16) & 0o777
        if mode and not info.is_dir():
            os.chmod(path, mode)   # zipfile drops the executable bits
EOF
    mv "$LAMMPS_HOME/root.tmp" "$LAMMPS_HOME/root"
    echo "$LAMMPS_WHEEL_SHA256" > "$stamp"
fi
mkdir -p "$LAMMPS_HOME/mpilib"
ln -sfn "$MPICH_LIB" "$LAMMPS_HOME/mpilib/libmpi.so.12"

# ---------------------------------------------------------------- 4. check
check_stamp="$LAMMPS_HOME/check.ok"
if [[ ! -f "$check_stamp" || "$(cat "$check_stamp")" != "$LAMMPS_WHEEL_SHA256" ]]; then
    help="$("$ROOT/bin/lmp" -h)" || { log "lmp -h failed"; exit 1; }
    grep -q "22 Jul 2025 - Update 4" <<<"$help" || { log "lmp -h: not LAMMPS 22 Jul 2025 - Update 4"; exit 1; }
    for word in GRANULAR granular wall/gran/region; do
        grep -qw -- "$word" <<<"$help" || { log "lmp -h does not list $word"; exit 1; }
    done
    # lmp -h lists pair styles, not the granular sub-models: a two-atom run 0 with mdr proves it
    tdir="$(mktemp -d)"
    cat > "$tdir/in.check" <<'EOF'
units si
atom_style sphere 1
atom_modify map array
comm_modify vel yes
newton off
boundary f f f
region box block -2 2 -2 2 -2 2
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single 0.99 0 0
set group all diameter 1.0 density 1000
pair_style granular
pair_coeff * * mdr 1e9 0.3 5e7 0 0.5 0.2 damping mdr 1 tangential linear_history 1e8 0 0.5
region wall plane 0 0 -1 0 0 1 side in units box
fix w all wall/gran/region granular mdr 1e9 0.3 5e7 0 0.5 0.2 damping mdr 1 tangential linear_history 1e8 0 0.5 region wall contacts
fix 1 all nve/sphere
timestep 1e-6
run 0
EOF
    if ! (cd "$tdir" && "$ROOT/bin/lmp" -nocite -log none -in in.check > out.txt 2>&1); then
        log "the mdr check run failed:"; tail -5 "$tdir/out.txt" >&2; exit 1
    fi
    rm -rf "$tdir"
    echo "$LAMMPS_WHEEL_SHA256" > "$check_stamp"
    log "lmp has GRANULAR (pair granular, mdr normal model, fix wall/gran/region)"
fi

echo "$ROOT/bin/lmp"
