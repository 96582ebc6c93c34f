# gnuplot -e "dir='results'; out='../docs/img/steady_naca0012.png'" plot_steady.gp
# reads dir/steady_grid.dat (h, Cl M0.8, Cl M0.5) and dir/steady_farfield.dat (c/R, ...)
set terminal pngcairo size 1400,600 font 'sans,12'
set output out
set multiplot layout 1,2 title "NACA 0012, alpha = 1.25 deg: lift coefficient (libaeroserv, LU-SGS to 10 orders)"
set key bottom right
set grid
set ylabel 'C_l'
set yrange [0.16:0.37]
set xlabel 'h = 1/sqrt(nodes)  (O-meshes 128x32, 256x64, 512x128; far field 25 c)'
set xrange [0:0.018]
plot dir.'/steady_grid.dat' using 1:2 with linespoints pt 7 lw 2 title 'M = 0.80', \
     '' using 1:3 with linespoints pt 5 lw 2 title 'M = 0.50', \
     0.3546 with lines dt 2 lc rgb '#c03020' title 'Vassberg-Jameson CFL3D 2048^2, 150 c (M 0.8)', \
     0.3482 with lines dt 3 lc rgb '#c03020' title 'Vassberg-Jameson extrapolated (M 0.8)', \
     0.17978 with lines dt 2 lc rgb '#3060a0' title 'Vassberg-Jameson extrapolated (M 0.5)'
set xlabel 'c/R  (256-node surface; far-field radius R = 25, 50, 100, 200, 400 c)'
set xrange [0:0.045]
plot dir.'/steady_farfield.dat' using 1:2 with linespoints pt 7 lw 2 title 'M = 0.80', \
     '' using 1:3 with linespoints pt 5 lw 2 title 'M = 0.50', \
     0.3546 with lines dt 2 lc rgb '#c03020' notitle, 0.3482 with lines dt 3 lc rgb '#c03020' notitle, \
     0.17978 with lines dt 2 lc rgb '#3060a0' notitle
unset multiplot
