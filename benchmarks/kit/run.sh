#!/bin/bash
# Reference runs of the silo benchmark in LIGGGHTS or YADE, printing particle-steps per second.
# Usage: bash run.sh liggghts|yade 10k|40k THREADS [TRANSIENT_STEPS STEADY_STEPS]
# KEEP_LOGS=DIR: copy the run's log into DIR (LIGGGHTS: log.lammps, whose thermo rows hold the
# net crossings every 1000 steps; YADE: screen.out, whose HIST lines hold them)
# Needs: apt-get install -y liggghts openmpi-bin   (and/or)   apt-get install -y yade
set -eu
here=$(cd "$(dirname "$0")" && pwd)
code=$1 n=$2 threads=$3
if [ ! -f "$here/cases/N$n/packing.txt" ]; then
  echo "run.sh: no case N$n in $here/cases (shipped: 10k, 40k)" >&2; exit 2
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# the LIGGGHTS data file and the STL meshes, derived from the shipped packing
case=$work/case
python3 "$here/common/make_case.py" "$here/cases/N$n" "$case"
cd "$work"
if [ "$code" = liggghts ]; then
  trans=${4:-16000} steady=${5:-24000}
  # Debian's LIGGGHTS is built on Open MPI: its launcher, not another MPI's mpirun on the PATH
  mpirun=$(command -v mpirun.openmpi || command -v mpirun)
  "$mpirun" --allow-run-as-root --oversubscribe -np "$threads" liggghts -in "$here/liggghts/discharge.in" \
    -var CASE "$case" -var PX "$threads" -var NTRANS "$trans" -var NSTEADY "$steady" -log log.lammps >screen.out
  natoms=$(grep -m1 -oE "with [0-9]+ atoms" log.lammps | grep -oE "[0-9]+")
  loop=$(grep "Loop time" log.lammps | tail -1)
  secs=$(echo "$loop" | awk '{print $4}')
  steps=$(echo "$loop" | awk '{print $9}')
  cross=$(grep -B2 "Loop time" log.lammps | tail -3 | head -1 | awk '{print $5}')
  if [ -n "${KEEP_LOGS:-}" ]; then cp log.lammps screen.out "$KEEP_LOGS/"; fi
  python3 -c "print(f'liggghts N=$natoms threads=$threads steady_steps=$steps wall_s=$secs particle_steps_per_s={$natoms*$steps/$secs:.4g}')"
elif [ "$code" = yade ]; then
  trans=${4:-1000} steady=${5:-2000}
  SILO_COMMON=$here/common CASE=$case NTRANS=$trans NSTEADY=$steady TAG=$n yade -n -x -j"$threads" "$here/yade/discharge.py" >screen.out 2>&1
  if [ -n "${KEEP_LOGS:-}" ]; then cp screen.out "$KEEP_LOGS/"; fi
  grep '^RESULT yade ' screen.out | sed -E 's/.*N=([0-9]+).*steady_steps=([0-9]+) steady_wall=([0-9.]+) steady_psps=([0-9.e+]+).*/yade N=\1 threads='"$threads"' steady_steps=\2 wall_s=\3 particle_steps_per_s=\4/'
else
  echo "usage: run.sh liggghts|yade 10k|40k THREADS [TRANSIENT_STEPS STEADY_STEPS]" >&2; exit 2
fi
