# Isogai case A: flutter speed index U_f/sqrt(mu) against M (results/isogai_nk: the
# converged inner iterations of 0.3; thin, results/isogai: LU-SGS to 2 orders).
set terminal pngcairo size 900,650 font 'sans,13'
set output out
set datafile separator ','
set datafile missing 'nan'
set grid
set key bottom right box opaque
set title "Isogai case A (NACA 64A010, a = -2, x_{/Symbol a} = 1.8, {/Symbol m} = 60): time-domain Euler"
set xlabel 'Mach number'
set ylabel 'flutter speed index U_{/Symbol \245}/(b {/Symbol w}_{/Symbol a} {/Symbol m}^{1/2})'
set xrange [0.68:0.92]
# lin: the incompressible (Theodorsen, p-k) index of the same section, from aeroserv linflutter
set yrange [0:2.8]
plot dir.'/isogai_nk/flutter_results.csv' skip 1 using 1:5 with linespoints lw 2 pt 7 lc rgb '#c03020' title 'this code (midpoint of the 1 % bracket)', \
     dir.'/isogai/flutter_results.csv' skip 1 using 1:5 with linespoints lw 1 dt 2 pt 6 lc rgb '#e0a090' title 'inner iterations at the cap (before)', \
     lin with lines dt 2 lw 2 lc rgb '#3060a0' title sprintf('Theodorsen, incompressible (any M): %.3f', lin)
