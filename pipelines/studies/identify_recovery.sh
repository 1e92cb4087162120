#!/usr/bin/env bash
# Study: does `wovenform identify` recover known parameters from a curve the meso itself made?
# 1. the shear of the coarse plain glass cell with the shipped parameters (the truth), with the
#    shear settings identify uses for points 20 and 40 deg (to 45 deg, 23 records, 9000 steps,
#    identify's default fixed drive);
# 2. that curve as a normalized shear force dataset (F_norm = C / (cos(gamma) p1 p2));
# 3. identify K_comp_MPa and shear_pretension_N_mm from a start 2x / 0.5x away from the truth,
#    on POINTS;
# 4. a table: truth, start, identified, relative error, evaluations, time.
# Usage: pipelines/studies/identify_recovery.sh [BUILD_DIR] [OUT_DIR] [MAX_EVALS] [POINTS] [FIT]
#   POINTS: the fit angles, comma separated (default 20,40; the truth's shear goes to 45 deg)
#   FIT: both (default) or pretension (K_comp_MPa kept at the truth, the pre-load alone fitted)
# About 8 min on 2 cores (one shear test of the coarse cell per evaluation, 17-25 s; 21 evaluations
# at 10,20,30,40 with the default Levenberg-Marquardt).
set -euo pipefail
build=${1:-build}
out=${2:-out/identify_recovery}
evals=${3:-24}
points=${4:-20,40}
fit=${5:-both}
case "$fit" in
  both) names=K_comp_MPa,virtual_tests/shear_pretension_N_mm; bounds=0.03:0.3,0.2:3 ;;
  pretension) names=virtual_tests/shear_pretension_N_mm; bounds=0.2:3 ;;
  *) echo "identify_recovery: FIT is both or pretension, not $fit" >&2; exit 2 ;;
esac
wf="$build/pipelines/wovenform"
[[ -x "$wf" ]] || { echo "identify_recovery: $wf not built (make build)" >&2; exit 2; }
py=/usr/bin/python3
mkdir -p "$out"
weave=data/weaves/plain_glass.json
# the truth: the shipped file with identify's shear settings, rays k = 0 and inf only
$py - "$weave" "$out/truth.json" "$out/start.json" "$fit" <<'EOF'
import json, sys
w = json.load(open(sys.argv[1]))
vt = w["virtual_tests"]
vt.update({"k_values": [0, "inf"], "shear_max_deg": 45, "increments_shear": 23,
           "explicit_steps_shear": round(vt["explicit_steps_shear"] * 45 / 60),
           "explicit_adaptive_rate": False})
json.dump(w, open(sys.argv[2], "w"), indent=1)
s = json.load(open(sys.argv[1]))
s.pop("identification", None)
if sys.argv[4] == "both":
    s["material"]["K_comp_MPa"] *= 2
s["virtual_tests"]["shear_pretension_N_mm"] *= 0.5
json.dump(s, open(sys.argv[3], "w"), indent=1)
EOF
t0=$(date +%s)
"$wf" meso "$out/truth.json" --density coarse -o "$out/truth" > "$out/truth.log" 2>&1
t1=$(date +%s)
$py - "$weave" "$out/truth/cases/shear.csv" "$out/truth_curve.csv" <<'EOF'
import csv, json, math, sys
w = json.load(open(sys.argv[1]))
p1, p2 = w["warp"]["spacing_mm"], w["weft"]["spacing_mm"]
rows = list(csv.DictReader(open(sys.argv[2])))
with open(sys.argv[3], "w") as f:
    f.write("test,group,legend_label,shear_angle_deg,value,unit\n")
    for r in rows[1:]:
        g = float(r["gamma_rad"])
        f.write("picture_frame,meso,meso truth,%s,%.12g,N/mm\n" % (r["shear_angle_deg"], float(r["C_Nmm"]) / (math.cos(g) * p1 * p2)))
EOF
"$wf" identify "$out/start.json" --data "$out/truth_curve.csv" \
  --fit "$names" --points "$points" --bounds "$bounds" \
  --density coarse --max-evals "$evals" -o "$out/fit" | tee "$out/fit.log"
t2=$(date +%s)
$py - "$out/truth.json" "$out/start.json" "$out/fit/summary.json" "$((t1 - t0))" "$((t2 - t1))" <<'EOF'
import json, sys
t, s, f = (json.load(open(p)) for p in sys.argv[1:4])
truth = [t["material"]["K_comp_MPa"], t["virtual_tests"]["shear_pretension_N_mm"]]
start = [s["material"]["K_comp_MPa"], s["virtual_tests"]["shear_pretension_N_mm"]]
names = ["K_comp_MPa", "shear_pretension_N_mm"]
print("%-26s %10s %10s %12s %9s" % ("parameter", "truth", "start", "identified", "error"))
for n, a, b in zip(names, truth, start):
    if n in f["identified"]:
        c = f["identified"][n]
        print("%-26s %10.5g %10.5g %12.5g %8.2f%%" % (n, a, b, c, 100 * (c / a - 1)))
print("objective %.4g after %d evaluations (best %d, %d failed, %s); truth curve %s s, identification %s s"
      % (f["error"], f["evaluations"], f["best_evaluation"], f["failed_evaluations"], f["stop_reason"],
         sys.argv[4], sys.argv[5]))
EOF
