# Upper-surface -Cp at six phases of the third cycle (the paper's Fig. 6 layout).
# gnuplot -e "dir='results/fig6'; out='../docs/img/fig6_flap_cp.png'" plot_fig6.gp
set terminal pngcairo size 1200,1100 font 'sans,11'
set output out

set multiplot layout 3,2 title "NACA 64A006, flap at 0.75 c, M = 0.854, k = 0.179, beta = 1 deg sin(omega t): upper surface, 3rd cycle"
set xrange [0:1]
set yrange [-0.25:0.65]
set grid
set xlabel 'x/c'
set ylabel '-C_p'
# upper surface: rows from the trailing edge (index 0) to the leading edge (smallest x)
do for [ph in "0 60 120 180 240 300"] {
  f = dir.'/wall_cp_phase_'.ph.'.upper'
  set title sprintf('beta = 1.0 sin(%s deg)', ph)
  plot f using 1:2 with lines lw 2 lc rgb '#3060a0' notitle
}
unset multiplot
