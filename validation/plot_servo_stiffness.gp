# The stiff-servo limit: over the Fig. 13 learning period, the pitch's difference from the
# kinematic run and the flap's from the actuator output against omega_s/omega_alpha.
# gnuplot -e "tab='results/servo/stiffness/table.csv'; out='x.png'" plot_servo_stiffness.gp
set terminal pngcairo size 900,600 font 'sans,12'
set output out
set datafile separator ','
set logscale xy
set grid
set key bottom left
set title "Stiff-servo limit, Fig. 13 set-up, learning period (24 samples, 8 steps per T_e)"
set xlabel '{/Symbol w}_s / {/Symbol w}_{/Symbol a}'
set ylabel 'deg'
plot tab skip 1 using ($2 == 0 ? $1 : 1/0):3 with linespoints lw 2 pt 7 lc rgb '#3060a0' title 'max |{/Symbol a} - {/Symbol a}_{kinematic}|, r_{/Symbol b}^2 0.0036, x_{/Symbol b} 0.008', \
     tab skip 1 using ($2 == 1 ? $1 : 1/0):3 with linespoints lw 2 pt 5 lc rgb '#c03020' title 'max |{/Symbol a} - {/Symbol a}_{kinematic}|, r_{/Symbol b}^2 0.001, x_{/Symbol b} 0', \
     tab skip 1 using ($2 == 0 ? $1 : 1/0):5 with linespoints lw 1 dt 2 pt 6 lc rgb '#3060a0' title 'max |{/Symbol b} - {/Symbol b}_a|, r_{/Symbol b}^2 0.0036', \
     tab skip 1 using ($2 == 1 ? $1 : 1/0):5 with linespoints lw 1 dt 2 pt 4 lc rgb '#c03020' title 'max |{/Symbol b} - {/Symbol b}_a|, r_{/Symbol b}^2 0.001'
