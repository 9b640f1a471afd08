#!/usr/bin/env bash
# The LAMMPS reference of the moving pile (issue 31): `pack --method lammps` on the paper's box
# for gradings A, B, C, seeds 1-20 and friction 0.5, 0.2 and 0, one packing file each in
# compare/lammps-reference/ (G-seedS-muM.json), with its CPU time and peak memory in
# compare/lammps-reference/runs.tsv.
#
# At 4-8 minutes a packing on one core (docs/lammps.md, "What it costs") the 180 packings take
# 12-20 CPU hours, more than one session, so the run resumes: a packing whose file exists is
# skipped, and each file appears whole or not at all (grainpack writes it to a temporary file
# and renames it). Run it niced, where it takes only idle CPU:
#
#   nice -n 19 bash compare/lammps-reference.sh            # all that is missing
#   bash compare/lammps-reference.sh --only "0.5" "A B" "1 2"   # a subset: μ list, gradings, seeds
#
# The order (seed by seed, μ = 0.5 first, the three gradings together) makes a partial run a
# usable sample of every grading at the friction that costs least.
set -euo pipefail
cd "$(dirname "$0")/.."
frictions="0.5 0.2 0"
gradings="A B C"
seeds="$(seq 1 20)"
if [[ "${1:-}" == "--only" ]]; then
  [[ $# -eq 4 ]] || { echo "usage: $0 [--only FRICTIONS GRADINGS SEEDS]" >&2; exit 2; }
  frictions="$2" gradings="$3" seeds="$4"
elif [[ $# -gt 0 ]]; then
  echo "usage: $0 [--only FRICTIONS GRADINGS SEEDS]" >&2
  exit 2
fi
command -v lmp >/dev/null || { echo "lmp: LAMMPS is not installed (README, quick start)" >&2; exit 1; }
cargo build --release --locked --quiet
bin=target/release/grainpack
out=compare/lammps-reference
mkdir -p "$out"
[[ -f "$out/runs.tsv" ]] || printf 'file\tcpu_seconds\twall_seconds\tpeak_kb\texit\n' > "$out/runs.tsv"
for seed in $seeds; do
  for mu in $frictions; do
    for g in $gradings; do
      file="$out/$g-seed$seed-mu$mu.json"
      [[ -e "$file" ]] && continue
      stats=$(mktemp)
      set +e
      /usr/bin/time -o "$stats" -f '%U %S %e %M' \
        "$bin" pack --method lammps --grading "$g" --seed "$seed" --friction "$mu" -o "$file" \
        2>>"$out/stderr.log"
      code=$?
      set -e
      read -r user sys wall peak < <(tail -n 1 "$stats")
      rm -f "$stats"
      printf '%s\t%s\t%s\t%s\t%s\n' "$(basename "$file")" \
        "$(awk -v u="$user" -v s="$sys" 'BEGIN { print u + s }')" "$wall" "$peak" "$code" >> "$out/runs.tsv"
      echo "$(basename "$file"): exit $code, ${wall} s"
    done
  done
done
