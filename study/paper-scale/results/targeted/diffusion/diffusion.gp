set terminal pngcairo size 900,650 font "DejaVu Sans,12" enhanced
set output "results/targeted/diffusion/diffusion.png"
set logscale xy; set format y "10^{%L}"; set key left top font ",10"
set yrange [1e-16:0.01]
set linetype 1 lc rgb "#7b2cbf"
set linetype 2 lc rgb "#009e73"
set linetype 3 lc rgb "#0072b2"
set linetype 4 lc rgb "#e69f00"
set linetype 5 lc rgb "#d55e00"
set linetype 6 lc rgb "#56b4e9"
set linetype 7 lc rgb "#000000"
set linetype 8 lc rgb "#cc79a7"
set xlabel "height h [d]"; set ylabel "D [d^2 per cycle]"; set xrange [2:250]
set title "D(h) per slice of 1 d; dashed: the paper's D ∝ h^4 (saturated σ_{yy}), through each run at 50 d"
plot "results/targeted/diffusion/diffusion_slices.tsv" index 0 using 2:3 with points pt 7 ps 0.35 lc 1 title "3dTc", (x >= 5 && x <= 110 ? 6.96e-15 * (x / 50.0)**4 : 1/0) with lines dt 2 lc 1 notitle, "results/targeted/diffusion/diffusion_slices.tsv" index 1 using 2:3 with points pt 7 ps 0.35 lc 2 title "5.3dTc", (x >= 5 && x <= 110 ? 3.32e-13 * (x / 50.0)**4 : 1/0) with lines dt 2 lc 2 notitle, "results/targeted/diffusion/diffusion_slices.tsv" index 2 using 2:3 with points pt 7 ps 0.35 lc 3 title "13dTc", (x >= 5 && x <= 110 ? 1.36e-11 * (x / 50.0)**4 : 1/0) with lines dt 2 lc 3 notitle, "results/targeted/diffusion/diffusion_slices.tsv" index 3 using 2:3 with points pt 7 ps 0.35 lc 4 title "27dTc", (x >= 5 && x <= 110 ? 3.31e-09 * (x / 50.0)**4 : 1/0) with lines dt 2 lc 4 notitle, "results/targeted/diffusion/diffusion_slices.tsv" index 4 using 2:3 with points pt 7 ps 0.35 lc 5 title "53dTc", (x >= 5 && x <= 110 ? 1.01e-09 * (x / 50.0)**4 : 1/0) with lines dt 2 lc 5 notitle, "results/targeted/diffusion/diffusion_slices.tsv" index 5 using 2:3 with points pt 7 ps 0.35 lc 6 title "27dTc-steady", (x >= 5 && x <= 110 ? 5.41e-12 * (x / 50.0)**4 : 1/0) with lines dt 2 lc 6 notitle, "results/targeted/diffusion/diffusion_slices.tsv" index 6 using 2:3 with points pt 7 ps 0.35 lc 7 title "53dTc-steady", (x >= 5 && x <= 110 ? 6.94e-11 * (x / 50.0)**4 : 1/0) with lines dt 2 lc 7 notitle
