# Fig. 10: U_f(M) of the NACA 64A006 section, flap free and locked, with the Theodorsen
# (incompressible) values: the boundary with the converged inner iterations of 0.3
# (results/fig10_nk) and, thin, the same searches with LU-SGS to 2 orders, most steps at
# the inner cap (results/fig10_modal; docs/validation.md 6.4).
# gnuplot -e "dir='results'; out='x.png'" plot_fig10.gp
set terminal pngcairo size 1000,700 font 'sans,13'
set output out
set datafile separator ','
set datafile missing 'nan'
set grid
set key bottom left
set title "Paper Fig. 10: flutter boundary of the NACA 64A006 section ({/Symbol m} = 50), time-domain Euler"
set xlabel 'Mach number'
set ylabel 'U_f = U_{/Symbol \245}/(b {/Symbol w}_{/Symbol a})'
set xrange [0.69:0.91]
set yrange [2.0:4.1]
plot dir.'/fig10_nk/free/flutter_results.csv' skip 1 using 1:2:3:4 with yerrorlines lw 2 pt 7 lc rgb '#c03020' title '3 DOF, flap free', \
     dir.'/fig10_nk/locked/flutter_results.csv' skip 1 using 1:2:3:4 with yerrorlines lw 2 pt 5 lc rgb '#3060a0' title '2 DOF, flap locked', \
     dir.'/fig10_modal/free/flutter_results.csv' skip 1 using 1:2 with linespoints lw 1 dt 2 pt 6 lc rgb '#e0a090' title 'flap free, inner iterations at the cap (before)', \
     dir.'/fig10_modal/locked/flutter_results.csv' skip 1 using 1:2 with linespoints lw 1 dt 2 pt 4 lc rgb '#90b0e0' title 'flap locked, inner iterations at the cap (before)', \
     3.4660 with lines dt 2 lc rgb '#c03020' title 'Theodorsen, flap free (3.466)', \
     3.4930 with lines dt 3 lc rgb '#3060a0' title 'Theodorsen, flap locked (3.493)'
