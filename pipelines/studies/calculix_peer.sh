#!/usr/bin/env bash
# Study: the meso solver side by side with CalculiX (ccx) on the shared yarn-like block
# (meso/solver/calculix_peer.hpp): both wall times from the same run, and the agreement.
# Usage: pipelines/studies/calculix_peer.sh [BUILD_DIR]   (default: build)
set -euo pipefail
build=${1:-build}
bench="$build/pipelines/wovenform_bench"
[[ -x "$bench" ]] || { echo "calculix_peer: $bench not built (cmake --build $build --target wovenform_bench)" >&2; exit 2; }
command -v ccx >/dev/null || { echo "calculix_peer: ccx not on PATH (scripts/install-deps.sh)" >&2; exit 2; }
"$bench" --benchmark_filter=MesoCalculixPeer --benchmark_format=json 2>/dev/null |
  /usr/bin/python3 -c '
import json, sys
b = json.load(sys.stdin)["benchmarks"][0]
print("shared case: %d dof, C3D8 / 2x2x2 hexahedra, NLGEOM, 10 increments" % b["dof"])
print("  wovenform: %.3f s (%d Newton iterations, UMFPACK)" % (b["ours_s"], b["iterations"]))
print("  ccx:       %.3f s (1 thread)" % b["ccx_s"])
print("  ratio wovenform / ccx: %.2f" % b["ours_over_ccx"])
print("  max |du|/max|u| = %.2e, |dR|/|R| = %.2e" % (b["u_diff_rel"], b["R_diff_rel"]))
'
