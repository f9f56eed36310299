#!/usr/bin/env bash
# Draws the run time against error of the fidelity levels (issue 6, item 5) from
# data/validation/results/fidelity/fidelity.csv: L of each level relative to the same case's paper-level L,
# against the level's cost relative to paper's, with the target box (cost <= 1/10, |error| <= 10 %).
#   tests/bench/fidelity_plot.sh [OUT.png]   (default manuals/figures/fidelity_cost_vs_error.png)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/manuals/figures/fidelity_cost_vs_error.png}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
/usr/bin/python3 - "$root/data/validation/results/fidelity/fidelity.csv" "$tmp" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(line for line in open(sys.argv[1]) if not line.startswith("#")))
paper = {r["case"]: r for r in rows if r["level"] == "paper"}
with open(sys.argv[2] + "/points.dat", "w") as f:
    for r in rows:
        if r["level"] == "paper":
            continue
        p = paper[r["case"]]
        err = float(r["L_mean_m"]) / float(p["L_mean_m"]) - 1
        # standard error of the difference of the two seed means (0 when one seed each)
        se = 0.0
        if r["L_sd_m"] and p["L_sd_m"]:
            se = math.sqrt(float(r["L_sd_m"]) ** 2 / int(r["seeds"]) + float(p["L_sd_m"]) ** 2 / int(p["seeds"]))
            se /= float(p["L_mean_m"])
        f.write(f'{float(r["cost_ratio"])} {100 * err} {100 * se} "{r["case"]} {r["level"]}"\n')
PY
cat > "$tmp/plot.gp" <<GP
set terminal pngcairo size 900,600 noenhanced
set output '$out'
set title 'Fidelity levels: error of L against paper fidelity vs cost (fidelity.csv)'
set xlabel 'cost relative to paper fidelity (CPU time; 3-D clear rows: particle-steps)'
set ylabel 'L / L_paper - 1 [%]'
set logscale x
set xrange [0.02:3]
set yrange [-20:20]
set grid
set key top left
set object 1 rect from 0.02,-10 to 0.1,10 fc rgb '#d0f0d0' fs solid 0.5 noborder behind
set label 1 'target: cost <= 1/10, |error| <= 10 %' at 0.021,17
plot '$tmp/points.dat' using 1:2:3 with yerrorbars pt 7 ps 1.5 lc rgb '#1f77b4' title 'level (error bar: se of the seed means)', \\
     '' using 1:2:4 with labels left offset 1,0 font ',8' notitle, 0 lc rgb 'gray' notitle
GP
gnuplot "$tmp/plot.gp"
echo "wrote $out"
