#!/usr/bin/env bash
# Regenerate the LAMMPS mdr peer curves (issue 21, check 2): reference_data/lammps_mdr/<case>/.
#   1. tools/lammps.sh (LAMMPS 22 Jul 2025 update 4 from PyPI; idempotent);
#   2. checks that benchmarks/lammps_mdr/spheres*.data are what yade_ext.peers.lammps_mdr makes
#      (the packings are ours and deterministic; a difference is reported, the stored files are used);
#   3. runs each case serially under nice in out/lammps_mdr/<case>/ (about 5 s and 1 min here);
#   4. extracts the CSV files and provenance.json (python3 -m yade_ext.peers.lammps_mdr extract).
# Usage: bash tools/make_lammps_reference.sh [triaxial12] [tableting200]   (default: both)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"
unset PYTHONPATH PYTHONHOME PYENV_VERSION || true
log() { printf '[lammps-ref] %s\n' "$*" >&2; }

cases=("$@")
((${#cases[@]})) || cases=(triaxial12 tableting200)

bash "$ROOT/tools/lammps.sh" >/dev/null

cd "$ROOT"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
/usr/bin/python3 -m yade_ext.peers.lammps_mdr make-data "$tmp"
for f in spheres12.data spheres200.data; do
    cmp -s "$tmp/$f" "benchmarks/lammps_mdr/$f" ||
        log "WARNING: benchmarks/lammps_mdr/$f differs from what yade_ext.peers.lammps_mdr makes now; using the stored file"
done

for case in "${cases[@]}"; do
    input="benchmarks/lammps_mdr/in.$case"
    [[ -f "$input" ]] || { log "no input $input"; exit 2; }
    run="out/lammps_mdr/$case"
    rm -rf "$run"; mkdir -p "$run"
    cmd="../../../bin/lmp -nocite -var datadir ../../../benchmarks/lammps_mdr/ -in ../../../$input"
    log "$case: running in $run: $cmd"
    started="$(date -u +%Y-%m-%dT%H:%M:%S+00:00)"
    start=$(date +%s.%N)
    (cd "$run" && nice -n 10 $cmd > screen.txt 2>&1) || { log "$case: LAMMPS failed:"; tail -5 "$run/screen.txt" >&2; exit 1; }
    end=$(date +%s.%N)
    wall=$(/usr/bin/python3 -c "print(round($end - $start, 2))")
    log "$case: done in $wall s; extracting into reference_data/lammps_mdr/$case"
    /usr/bin/python3 -m yade_ext.peers.lammps_mdr extract "$case" "$run" "reference_data/lammps_mdr/$case" \
        --input "$input" --command "cd $run && nice -n 10 $cmd" --wall-time "$wall" --date "$started"
done
