# plot.gp — the decisive set: phi(n) - phi(0) and the phase-0 kinetic energy per cycle,
# both slip rules, three packings (gnuplot plot.gp, from study/slip-rule/; writes
# results/decisive.png from the tables of analyse.sh)
set terminal pngcairo size 1400,560 font ',12'
set output 'results/decisive.png'
set multiplot layout 1,2 title 'Default family, 3 ΔT_c, dt = t_c/50, S = 25000, 1000 cycles: slip rule "cut" (blue) and "never" (red), seeds 1–3'
set key top left
set xlabel 'cycle n'
set ylabel 'φ(n) − φ(0)'
set format y '%.1e'
d = 'results/decisive/'
f(p) = d.p.'/observables_'.p.'.tsv'
phi0(p) = real(system("awk -F'\t' 'NR==2{print $6}' ".f(p)))
a0 = phi0('p000'); a1 = phi0('p001'); a2 = phi0('p002'); a3 = phi0('p003'); a4 = phi0('p004'); a5 = phi0('p005')
plot f('p000') u 4:($6-a0) w l lw 2 lc rgb '#1f4e9c' dt 1 t 'cut, seed 1', \
     f('p002') u 4:($6-a2) w l lw 2 lc rgb '#1f4e9c' dt 2 t 'cut, seed 2', \
     f('p004') u 4:($6-a4) w l lw 2 lc rgb '#1f4e9c' dt 3 t 'cut, seed 3', \
     f('p001') u 4:($6-a1) w l lw 2 lc rgb '#c0392b' dt 1 t 'never, seed 1', \
     f('p003') u 4:($6-a3) w l lw 2 lc rgb '#c0392b' dt 2 t 'never, seed 2', \
     f('p005') u 4:($6-a5) w l lw 2 lc rgb '#c0392b' dt 3 t 'never, seed 3'
set logscale y
set format y '10^{%L}'
set ylabel 'kinetic energy at phase 0 [m d² / t², 7500 grains]'
set key top left maxrows 3 width -2
set yrange [1e-4:1e5]
plot f('p000') u 4:7 w l lw 2 lc rgb '#1f4e9c' dt 1 t 'cut, seed 1', \
     f('p002') u 4:7 w l lw 2 lc rgb '#1f4e9c' dt 2 t 'cut, seed 2', \
     f('p004') u 4:7 w l lw 2 lc rgb '#1f4e9c' dt 3 t 'cut, seed 3', \
     f('p001') u 4:7 w l lw 2 lc rgb '#c0392b' dt 1 t 'never, seed 1', \
     f('p003') u 4:7 w l lw 2 lc rgb '#c0392b' dt 2 t 'never, seed 2', \
     f('p005') u 4:7 w l lw 2 lc rgb '#c0392b' dt 3 t 'never, seed 3'
unset multiplot
