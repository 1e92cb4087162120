#!/usr/bin/env bash
# Study: a meso table set on 1 process x 1 thread, 2 MPI ranks x 1 thread and 1 process x 2
# threads: wall times side by side, the longest case (the critical path), and the case CSVs of
# the three runs compared byte for byte.
# Usage: pipelines/studies/mpi_scaling.sh [BUILD_DIR] [OUT_DIR] [WEAVE] [DENSITY]
#   default: build out/mpi_scaling data/weaves/twill22_carbon.json default (about an hour per
#   run on this 2-core machine with the 2x2x2-point hexahedra; the coarse glass twill 20-30 min,
#   a coarse plain set minutes)
# RUNS (environment): the runs and their order, a subset of the default
#   "one_process_1_thread two_ranks_1_thread one_process_2_threads"; one_process_1_thread (else
#   the first run) is the baseline of the ratios and of the byte-for-byte comparison.
set -euo pipefail
build=${1:-build}
out=${2:-out/mpi_scaling}
weave=${3:-data/weaves/twill22_carbon.json}
density=${4:-default}
wf="$build/pipelines/wovenform"
[[ -x "$wf" ]] || { echo "mpi_scaling: $wf not built (make build)" >&2; exit 2; }
command -v mpirun >/dev/null || { echo "mpi_scaling: mpirun not found (scripts/install-deps.sh)" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
mkdir -p "$out"
run() {  # name, launcher..., then the threads
  local name=$1 threads=$2; shift 2
  local t0; t0=$(date +%s.%N)
  "$@" "$wf" --quiet --threads "$threads" meso "$weave" --density "$density" -o "$out/$name" \
    > "$out/$name.log" 2>&1 || echo "mpi_scaling: $name exited $? (see $out/$name.log)" >&2
  echo "$name $t0 $(date +%s.%N)" >> "$out/times.txt"
}
rm -f "$out/times.txt"
runs=${RUNS:-one_process_1_thread two_ranks_1_thread one_process_2_threads}
for name in $runs; do
  case $name in
    one_process_1_thread) run one_process_1_thread 1 ;;
    two_ranks_1_thread) run two_ranks_1_thread 1 mpirun -n 2 --oversubscribe ;;
    one_process_2_threads) run one_process_2_threads 2 ;;
    *) echo "mpi_scaling: unknown run '$name' in RUNS (expected one_process_1_thread, two_ranks_1_thread or one_process_2_threads)" >&2; exit 2 ;;
  esac
done
/usr/bin/python3 - "$out" <<'PY'
import json, os, sys, filecmp
out = sys.argv[1]
times = {}
for line in open(os.path.join(out, "times.txt")):
    name, t0, t1 = line.split()
    times[name] = float(t1) - float(t0)
names = sorted(times, key=lambda n: n != "one_process_1_thread")  # the baseline first
base = float(times[names[0]])
# The model: the cases are independent, so N workers (ranks or threads) need at least the longest
# case (the critical path) and the sum of the cases over N.
print("%-24s %10s %8s %14s %14s  %s" % ("run", "wall [s]", "ratio", "sum cases [s]",
                                         "model [s]", "longest case [s]"))
for name in names:
    t = times[name]
    s = json.load(open(os.path.join(out, name, "summary.json")))
    longest = max(s["load_cases"], key=lambda c: c["wall_time_s"])
    total = sum(c["wall_time_s"] for c in s["load_cases"])
    workers = 1 if name == "one_process_1_thread" else 2
    model = max(longest["wall_time_s"], total / workers)
    print("%-24s %10.1f %8.2f %14.1f %14.1f  %s %.1f" % (name, float(t), base / float(t), total,
                                                        model, longest["name"],
                                                        longest["wall_time_s"]))
a = os.path.join(out, names[0], "cases")
for other in names[1:]:
    b = os.path.join(out, other, "cases")
    csv = sorted(f for f in os.listdir(a) if f.endswith(".csv"))
    same = [f for f in csv if filecmp.cmp(os.path.join(a, f), os.path.join(b, f), shallow=False)]
    print("%s: %d of %d case CSVs equal byte for byte to %s's" % (other, len(same), len(csv), names[0]))
PY
