#!/usr/bin/env bash
# Reproduce the paper's model-side figures from the command line into figures/.
# Needs the [plot] extra (scripts/run.sh installs it).
set -euo pipefail
out=${1:-figures}
mkdir -p "$out"
for p in LJ KC Lebedeva; do
  contactlaws figure pes      -p "$p" -o "$out/pes_$p.png"        # Fig. PES: energy surface at g_n = 0.3366 nm
  contactlaws figure paths    -p "$p" -o "$out/paths_$p.png"      # Figs. energy, F_AB1: sliding paths
  contactlaws figure sticking -p "$p" -o "$out/sticking_$p.png"   # Fig. F_max: sticking limit over g_n
  contactlaws figure pressure -p "$p" -o "$out/pressure_$p.png"   # Fig. pressure_fit: p(g_n) for AA/AB/SP
done
for c in 1 2 3; do
  contactlaws figure compare --case $c -o "$out/pullout_case$c.png"              # Fig. cnt_pull_force (rigid)
  contactlaws figure compare --case $c --mode twist -o "$out/twist_case$c.png"   # Fig. cnt_twist_force (rigid)
  contactlaws figure map --case $c --field t1 --u 0.05 -o "$out/t1_case$c.png"   # Figs. 14-19, rigid tubes
done
# the multi-shell law gives the armchair Case 2 a rigid pull-out force
contactlaws figure compare --case 2 --law multishell -p LJ-scan-K3 -o "$out/pullout_case2_multishell.png"
# shell FE fields on the unrolled tube (Figs. 14-22), coarse mesh
for c in 1 2; do
  contactlaws figure femap --case $c --field pressure --step 3 -o "$out/fe_p_case$c.png"
  contactlaws figure femap --case $c --field t1 --step 1 -o "$out/fe_t1_case$c.png"
done
