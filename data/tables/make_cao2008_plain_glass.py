#!/usr/bin/python3
"""Builds the default material tables (CSV table directory) for the Cao et al. 2008 glass/PP
plain weave from the digitized picture-frame data, standard library only.

Usage: /usr/bin/python3 data/tables/make_cao2008_plain_glass.py [SHARED_DATA_DIR]
Writes data/tables/cao2008_plain_glass/{tension.csv, shear.csv, tables.json}.

Shear: the energy-normalized picture-frame curves (Eq. 10) of the labs (derived Fig. 22 data,
KUL 3rd run on a re-used sample left out) are averaged at each degree where at least three labs
measured (1..52 deg), and F_norm(g) = a1 g + a3 g^3 + a5 g^5 (g in rad) is fitted to that mean
by least squares; C per cell = F_norm(g) cos(g) p1 p2 (FORMULATION.md). Above 52 deg the fit is
an extrapolation (only HKUST measured there).
Tension: ASSUMED parametric law, not measured (no biaxial data was found in a citable source):
T(e) = EA (e - ec (1 - exp(-e/ec))) for e > 0, else 0, with EA from 60 wt% glass in a 1870 tex
yarn (E = 73 GPa, density 2.54 g/cm^3) and a crimp strain ec = 0.5 %.
"""
import csv
import json
import math
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
shared = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "..", "shared", "data")
src = os.path.join(shared, "cao2008", "derived_fig22_converted_with_eq10.csv")
out = os.path.join(here, "cao2008_plain_glass")

# Cao 2008 Table 1: 1.91-1.95 yarns/cm -> 1.93 /cm; 743 g/m^2.
p1 = p2 = 10.0 / 1.93

curves = {}
for r in csv.DictReader(open(src)):
    if r["point_type"] == "frame_clip" or r["variant"].startswith("3rd"):
        continue
    curves.setdefault(r["group"], []).append((float(r["shear_angle_deg"]), float(r["value"])))
for v in curves.values():
    v.sort()


def interp(v, a):
    for (x0, y0), (x1, y1) in zip(v, v[1:]):
        if x0 <= a <= x1 and x1 - x0 < 3.0:  # no interpolation across gaps > 3 deg
            return y0 + (a - x0) / (x1 - x0) * (y1 - y0) if x1 > x0 else y0
    return None


mean = []
for a in range(1, 53):
    vals = [y for y in (interp(v, a) for v in curves.values()) if y is not None]
    if len(vals) >= 3:
        mean.append((math.radians(a), sum(vals) / len(vals), len(vals)))

# least squares F = a1 g + a3 g^3 + a5 g^5 (normal equations, 3 x 3)
basis = lambda g: (g, g ** 3, g ** 5)
A = [[0.0] * 3 for _ in range(3)]
b = [0.0] * 3
for g, f, _ in mean:
    phi = basis(g)
    for i in range(3):
        b[i] += phi[i] * f
        for j in range(3):
            A[i][j] += phi[i] * phi[j]
# Gaussian elimination
for i in range(3):
    for k in range(i + 1, 3):
        m = A[k][i] / A[i][i]
        for j in range(3):
            A[k][j] -= m * A[i][j]
        b[k] -= m * b[i]
coef = [0.0] * 3
for i in reversed(range(3)):
    coef[i] = (b[i] - sum(A[i][j] * coef[j] for j in range(i + 1, 3))) / A[i][i]
fit = lambda g: sum(c * p for c, p in zip(coef, basis(g)))
rms = math.sqrt(sum((fit(g) - f) ** 2 for g, f, _ in mean) / len(mean))

os.makedirs(out, exist_ok=True)
with open(os.path.join(out, "shear.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["gamma_rad", "shear_angle_deg", "C_Nmm"])
    prev = 0.0
    for i in range(141):  # 0..70 deg by 0.5 deg
        g = math.radians(0.5 * i)
        c = max(fit(g) * math.cos(g) * p1 * p2, prev)  # never decreasing
        prev = c
        w.writerow([repr(g), repr(0.5 * i), repr(c)])

EA = 73000.0 * (0.6 * 1870e-6 / 2.54e-3)  # MPa * mm^2: 0.6 x 1.870 g/m / 2.54 g/cm^3
ec = 0.005
T = lambda e: EA * (e - ec * (1 - math.exp(-e / ec))) if e > 0 else 0.0
grid = [-0.01 + 0.001 * i for i in range(61)]  # -1 % .. 5 %
with open(os.path.join(out, "tension.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["eps_warp", "eps_weft", "T11_N", "T22_N"])
    for e1 in grid:
        for e2 in grid:
            w.writerow([repr(e1), repr(e2), repr(T(e1)), repr(T(e2))])

meta = {
    "warp_spacing_mm": p1,
    "weft_spacing_mm": p2,
    "units": "strain: log [-]; T: N per yarn; gamma: rad; C: N mm per cell",
    "tension": {"below": "clamp", "above": "linear"},
    "shear": {"below": "clamp", "above": "linear"},
    "provenance": {
        "fabric": "Twintex glass/PP plain weave (Cao et al. 2008, Composites A 39:1037, Table 1: 743 g/m^2, 1.93 yarns/cm)",
        "shear_source": "Cao et al. 2008 Fig. 22 x Lframe/Lfabric^2 (Eq. 10), labs HKUST, LMSP, UML, UT, KUL 1st run, UN; mean per degree where >= 3 labs (1-52 deg)",
        "shear_fit": "F_norm = %.6g g + %.6g g^3 + %.6g g^5 N/mm (g rad), RMS %.3g N/mm on the lab mean; above 52 deg extrapolated" % (coef[0], coef[1], coef[2], rms),
        "tension_source": "ASSUMED (no citable biaxial data): T = EA (e - ec (1 - exp(-e/ec))), EA = %.0f N (60 wt%% glass of 1870 tex, E 73 GPa), ec = 0.005; T11 independent of e22" % EA,
        "generator": "data/tables/make_cao2008_plain_glass.py",
    },
}
with open(os.path.join(out, "tables.json"), "w") as f:
    json.dump(meta, f, indent=2)
    f.write("\n")
print("fit", coef, "rms", rms, "points", len(mean), "EA", EA)
for a in (10, 20, 30, 40, 50, 60):
    print(a, "deg: F_norm fit %.4f N/mm" % fit(math.radians(a)))
