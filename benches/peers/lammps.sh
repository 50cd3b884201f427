#!/usr/bin/env bash
# Side-by-side throughput of perigrain and LAMMPS's peridynamics package (pair_style peri/pmb)
# on the reference problem: a disk of 256 nodes per diameter, horizon 3.015 spacings,
# 51 433 nodes, 712 520 bonds, plain PMB velocity-Verlet steps without bond breaking; or, with
# SHAPE=sphere, a 3D sphere of N (default 64) spacings across on the body-centred cubic lattice.
#
#   benches/peers/lammps.sh               # defaults: STEPS=400 REPS=3 CORES="1 2" BIND=core
#   STEPS=200 REPS=5 benches/peers/lammps.sh
#   SHAPE=sphere STEPS=40 benches/peers/lammps.sh    # the 3D sphere (N=64: 11.6 M bonds)
#
# BIND is mpirun's --bind-to policy for the multi-core LAMMPS runs (core, none, ...); pinning
# ranks to cores is right on a quiet machine but hurts badly when other jobs share the cores.
#
# For each core count the two codes run alternately, REPS times each, so that noise on a shared
# machine hits both alike; the table gives medians in millions of bond updates per second (each
# bond counted once per step). See README.md next to this script.
set -euo pipefail

STEPS="${STEPS:-400}"
REPS="${REPS:-3}"
CORES="${CORES:-1 2}"
BIND="${BIND:-core}"
SHAPE="${SHAPE:-disk}"
N="${N:-64}"

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
INPUT="$HERE/in.pmb"

die() { echo "lammps.sh: $*" >&2; exit 1; }

command -v lmp >/dev/null 2>&1 ||
  die "LAMMPS ('lmp') is not on PATH. Install it with: apt-get install -y lammps openmpi-bin (Debian/Ubuntu), or build LAMMPS with the PERI package and put 'lmp' on PATH."
for c in $CORES; do
  if [ "$c" -gt 1 ]; then
    command -v mpirun >/dev/null 2>&1 ||
      die "'mpirun' is not on PATH (needed for $c cores). Install it with: apt-get install -y openmpi-bin"
  fi
done
[ -f "$INPUT" ] || die "missing LAMMPS input $INPUT"
[[ "$STEPS" =~ ^[1-9][0-9]*$ ]] || die "STEPS must be a positive integer (got '$STEPS')"
[[ "$REPS" =~ ^[1-9][0-9]*$ ]] || die "REPS must be a positive integer (got '$REPS')"
[[ "$N" =~ ^[1-9][0-9]*$ ]] || die "N must be a positive integer (got '$N')"
case "$SHAPE" in
  disk) EXAMPLE=throughput; LMP_VARS=(-var shape disk -var n 256) ;;
  sphere) EXAMPLE=sphere_throughput; LMP_VARS=(-var shape sphere -var n "$N") ;;
  *) die "SHAPE must be disk or sphere (got '$SHAPE')" ;;
esac

echo "building examples/$EXAMPLE (release) ..." >&2
cargo build --release --quiet --example "$EXAMPLE" --manifest-path "$ROOT/Cargo.toml"
PERIGRAIN="${CARGO_TARGET_DIR:-$ROOT/target}/release/examples/$EXAMPLE"
[ -x "$PERIGRAIN" ] || die "built example not found at $PERIGRAIN"

# LAMMPS writes nothing with -log none, but run it in a scratch directory all the same.
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT

median() { sort -g | awk '{ a[NR] = $1 } END { if (NR % 2) print a[(NR + 1) / 2]; else print (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }

run_lammps() { # cores -> prints bond updates per second
  local cores="$1" out loop directed
  local cmd=(lmp -in "$INPUT" "${LMP_VARS[@]}" -var steps "$STEPS" -log none -nocite)
  if [ "$cores" -gt 1 ]; then
    cmd=(mpirun --allow-run-as-root -np "$cores" --bind-to "$BIND" "${cmd[@]}")
  fi
  out="$(cd "$WORK" && OMP_NUM_THREADS=1 "${cmd[@]}" 2>&1)" || {
    echo "$out" | tail -20 >&2
    die "LAMMPS failed on $cores core(s)"
  }
  loop="$(echo "$out" | sed -n 's/^Loop time of \([0-9.eE+-]*\) on .*/\1/p' | tail -1)"
  directed="$(echo "$out" | sed -n 's/^ *total # of bonds = \([0-9]*\).*/\1/p' | tail -1)"
  [ -n "$loop" ] || die "no 'Loop time of' line in LAMMPS output"
  [ -n "$directed" ] || die "no 'total # of bonds' line in LAMMPS output"
  echo "$directed" >"$WORK/lammps_bonds" # read after the loop (this runs in a subshell)
  echo "lammps cores=$cores steps=$STEPS directed_bonds=$directed loop_seconds=$loop" >&2
  awk -v b="$directed" -v s="$STEPS" -v t="$loop" 'BEGIN { printf "%.6e\n", b / 2 * s / t }'
}

run_perigrain() { # threads -> prints bond updates per second
  local line
  if [ "$SHAPE" = sphere ]; then
    line="$("$PERIGRAIN" --threads "$1" --steps "$STEPS" --n "$N")" || die "perigrain failed on $1 thread(s)"
  else
    line="$("$PERIGRAIN" --threads "$1" --steps "$STEPS" --scene "$HERE/disk_square.ron")" || die "perigrain failed on $1 thread(s)"
  fi
  echo "$line" >&2
  echo "$line" | sed -n 's/.* bonds=\([0-9]*\).*/\1/p' >"$WORK/perigrain_bonds"
  echo "$line" | sed -n 's/.*bond_updates_per_second=\([0-9.eE+-]*\).*/\1/p'
}

declare -A LMP_MED PG_MED
for c in $CORES; do
  lmp_rates=()
  pg_rates=()
  for ((r = 1; r <= REPS; r++)); do
    echo "--- cores=$c repetition $r/$REPS" >&2
    lmp_rates+=("$(run_lammps "$c")")
    pg_rates+=("$(run_perigrain "$c")")
  done
  LMP_MED[$c]="$(printf '%s\n' "${lmp_rates[@]}" | median)"
  PG_MED[$c]="$(printf '%s\n' "${pg_rates[@]}" | median)"
done

LMP_BONDS="$(cat "$WORK/lammps_bonds")"
PG_BONDS="$(cat "$WORK/perigrain_bonds")"

echo >&2
echo "shape=$SHAPE steps=$STEPS reps=$REPS bind=$BIND  LAMMPS total # of bonds (directed)=$LMP_BONDS -> $((LMP_BONDS / 2)) bonds; perigrain bonds=$PG_BONDS"
if [ "$((LMP_BONDS / 2))" != "$PG_BONDS" ] || [ "$((LMP_BONDS % 2))" != 0 ]; then
  echo "WARNING: the bond counts differ: the two codes do not solve the same problem" >&2
fi
printf '%-6s %22s %22s %18s\n' "cores" "LAMMPS [M bond/s]" "perigrain [M bond/s]" "perigrain/LAMMPS"
for c in $CORES; do
  awk -v c="$c" -v l="${LMP_MED[$c]}" -v p="${PG_MED[$c]}" \
    'BEGIN { printf "%-6s %22.1f %22.1f %18.2f\n", c, l / 1e6, p / 1e6, p / l }'
done
