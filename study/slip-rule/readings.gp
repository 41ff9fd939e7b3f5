# readings.gp — the other readings under "cut" at 3 Delta T_c (k_t ∝ r_eff/R from rkt/ too): phi(n) - phi(0) and the
# phase-0 kinetic energy per cycle, each reading against the reference run (gnuplot
# readings.gp, from study/slip-rule/; writes results/readings.png from the tables of
# analyse.sh). g = 1 has its own energy scale (m g d is 9.81 times smaller).
set terminal pngcairo size 1400,560 font ',12'
set output 'results/readings.png'
set multiplot layout 1,2 title 'The readings under "cut", seed 1, 3 ΔT_c, dt = t_c/20 (S = 10000; g = 1: S = 31300)'
set key right center
set xlabel 'cycle n'
set ylabel 'φ(n) − φ(0)'
set format y '%.1e'
d = 'results/rcut/'
f(p) = d.p.'/observables_'.p.'.tsv'
phi0(p) = real(system("awk -F'\t' 'NR==2{print $6}' ".f(p)))
a0 = phi0('p000'); a1 = phi0('p001'); a2 = phi0('p002'); a3 = phi0('p003'); a4 = phi0('p004')
k(p) = 'results/rkt/'.p.'/observables_'.p.'.tsv'
phik(p) = real(system("awk -F'\t' 'NR==2{print $6}' ".k(p)))
b0 = phik('p000'); b1 = phik('p001')
plot f('p000') u 4:($6-a0) w l lw 2 lc rgb '#1f4e9c' t 'reference (g = 9.81, drag 3)', \
     f('p001') u 4:($6-a1) w l lw 2 lc rgb '#e67e22' t 'g = 1', \
     f('p002') u 4:($6-a2) w l lw 2 lc rgb '#27ae60' t 'less relaxed (drag off at KE 1e-4)', \
     f('p003') u 4:($6-a3) w l lw 2 lc rgb '#8e44ad' t 'looser (settling drag 30)', \
     f('p004') u 4:($6-a4) w l lw 2 lc rgb '#7f7f7f' dt 2 t 'ΔT = 0', \
     k('p000') u 4:($6-b0) w l lw 2 lc rgb '#c0392b' t 'k_t ∝ r_{eff}/R, own packing', \
     k('p001') u 4:($6-b1) w l lw 2 lc rgb '#c0392b' dt 3 t 'k_t ∝ r_{eff}/R, reference packing'
set logscale y
set format y '10^{%L}'
set ylabel 'kinetic energy at phase 0 [m d² / t², 7500 grains]'
set key bottom right
plot f('p000') u 4:7 w l lw 2 lc rgb '#1f4e9c' t 'reference', \
     f('p001') u 4:7 w l lw 2 lc rgb '#e67e22' t 'g = 1', \
     f('p002') u 4:7 w l lw 2 lc rgb '#27ae60' t 'less relaxed', \
     f('p003') u 4:7 w l lw 2 lc rgb '#8e44ad' t 'looser', \
     f('p004') u 4:7 w l lw 2 lc rgb '#7f7f7f' dt 2 t 'ΔT = 0', \
     k('p000') u 4:7 w l lw 2 lc rgb '#c0392b' t 'k_t ∝ r_{eff}/R, own', \
     k('p001') u 4:7 w l lw 2 lc rgb '#c0392b' dt 3 t 'k_t ∝ r_{eff}/R, reference'
unset multiplot
