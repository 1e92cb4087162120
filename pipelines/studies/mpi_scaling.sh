#!/usr/bin/env bash
# Study: a meso table set on 1 process x 1 thread, 2 MPI ranks x 1 thread and 1 process x 2
# threads: wall times side by side, the longest case (the critical path), and the case CSVs of
# the three runs compared byte for byte.
# Usage: pipelines/studies/mpi_scaling.sh [BUILD_DIR] [OUT_DIR] [WEAVE] [DENSITY]
#   default: build out/mpi_scaling data/weaves/twill22_carbon.json default (the issue's set:
#   about 25 min per run on this 2-core machine; a coarse plain set takes minutes)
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
run one_process_1_thread 1
run two_ranks_1_thread 1 mpirun -n 2 --oversubscribe
run one_process_2_threads 2
/usr/bin/python3 - "$out" <<'PY'
import json, os, sys, filecmp
out = sys.argv[1]
times = {}
for line in open(os.path.join(out, "times.txt")):
    name, t0, t1 = line.split()
    times[name] = float(t1) - float(t0)
base = float(times["one_process_1_thread"])
print("%-24s %10s %8s  %s" % ("run", "wall [s]", "ratio", "longest case [s]"))
for name, t in times.items():
    s = json.load(open(os.path.join(out, name, "summary.json")))
    longest = max(s["load_cases"], key=lambda c: c["wall_time_s"])
    print("%-24s %10.1f %8.2f  %s %.1f" % (name, float(t), base / float(t), longest["name"],
                                          longest["wall_time_s"]))
a = os.path.join(out, "one_process_1_thread", "cases")
for other in ("two_ranks_1_thread", "one_process_2_threads"):
    b = os.path.join(out, other, "cases")
    csv = sorted(f for f in os.listdir(a) if f.endswith(".csv"))
    same = [f for f in csv if filecmp.cmp(os.path.join(a, f), os.path.join(b, f), shallow=False)]
    print("%s: %d of %d case CSVs equal byte for byte to one process's" % (other, len(same), len(csv)))
PY
