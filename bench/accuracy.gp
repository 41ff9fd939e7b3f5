# accuracy.gp — plot of bench/accuracy's tables: error against wall time.
#   gnuplot -e "prefix='bench/results/accuracy'; title='...'" bench/accuracy.gp
# Left: time step dt = t_c/k — errors of the restitution coefficient and of the contact
# duration (phase-averaged, vs analytic) and the elastic energy drift, against the wall
# seconds per unit simulated time of the column. Right: steps per cycle S — paired
# relative difference from the finest S of the mean per-cycle displacement and of dphi (%),
# paired per seed, mean ± sd over seeds, against the wall seconds per cycle.
if (!exists("prefix")) prefix = 'bench/results/accuracy'
if (!exists("title")) title = ''
set terminal pngcairo size 1400,560 font ",10"
set output prefix.'.png'
set multiplot layout 1,2 title title
set logscale xy
set format y "10^{%L}"
set grid
set key top right
set xlabel 'wall seconds per unit of simulated time (column)'
set ylabel 'relative error'
set title 'time step dt = t_c/k'
plot prefix.'-dt.tsv' u 8:3 w lp pt 7 t 'restitution e (phase average)', \
     '' u 8:4 w lp pt 5 t 'contact duration t_c', \
     '' u 8:5 w lp pt 9 t 'energy drift, elastic gas', \
     '' u 8:6 w lp pt 11 t 'energy drift, elastic heap', \
     '' u 8:3:(sprintf('t_c/%g', $1)) w labels offset 0,1 notitle, \
     0.01 w l dt 2 lc rgb 'gray' t '1 %'
# right panel: relative paired differences from the finest S, in % (log scale; the finest
# itself is 0 and not drawn; the error bars are the sd over seeds, clipped at the axis)
stats prefix.'-spc.tsv' u 1 nooutput
Sfin = STATS_max
stats prefix.'-spc.tsv' u ($1 == Sfin ? $2 : 1/0) nooutput
dfin = STATS_mean
set logscale x
set logscale y
set format y "%g"
set yrange [0.1:*]
set xlabel 'wall seconds per cycle (column)'
set ylabel '|difference from the finest S| [%] (mean, bars: sd over seeds)'
set title sprintf('steps per cycle S at dt = t_c/50, against S = %d', Sfin)
set key top right
plot prefix.'-spc.tsv' u 10:($1 == Sfin ? 1/0 : abs(100*$8)):(100*$9) w yerrorlines pt 7 t 'mean per-cycle displacement', \
     '' u 10:($1 == Sfin ? 1/0 : abs(100*$6/dfin)):(100*$7/abs(dfin)) w yerrorlines pt 5 t '{/Symbol D}{/Symbol f} after the run', \
     '' u 10:($1 == Sfin ? 1/0 : abs(100*$8)):(sprintf('S=%d', $1)) w labels offset 0,1.2 notitle, \
     10 w l dt 2 lc rgb 'gray' t '10 %'
unset multiplot
