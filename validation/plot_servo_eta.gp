# Paper Fig. 17 with the servo actuator: pitch of the Fig. 13 closed loop, eta = 1 against
# eta = 0.75, and the kinematic flap (eta has no effect there).
# gnuplot -e "dir='results/servo'; kin='results/servo/fig13_beta2_kinematic'; out='x.png'" plot_servo_eta.gp
set terminal pngcairo size 1100,800 font 'sans,12'
set output out
set datafile separator ','
set multiplot layout 2,1 title "Fig. 13 set-up (NACA 64A006, M 0.85, U 3, {/Symbol b}_{max} 2 deg), closed loop, servo {/Symbol w}_s = 5 {/Symbol w}_{/Symbol a}, {/Symbol z}_s = 0.7"
set grid
set key top left
set xlabel '{/Symbol w}_{/Symbol a} t / 2{/Symbol p}'
set ylabel 'pitch {/Symbol a} (deg)'
plot kin.'/closedloop_steps.csv' skip 1 using 3:5 with lines lw 1 lc rgb '#909090' title 'kinematic flap (any {/Symbol h})', \
     dir.'/fig13_beta2_servo/closedloop_steps.csv' skip 1 using 3:5 with lines lw 1 lc rgb '#3060a0' title 'servo, {/Symbol h} = 1', \
     dir.'/fig17_eta075_servo/closedloop_steps.csv' skip 1 using 3:5 with lines lw 1 lc rgb '#c03020' title 'servo, {/Symbol h} = 0.75'
set ylabel 'flap {/Symbol b} (deg)'
plot dir.'/fig13_beta2_servo/closedloop_steps.csv' skip 1 using 3:6 with lines lw 1 lc rgb '#3060a0' title 'servo, {/Symbol h} = 1', \
     dir.'/fig17_eta075_servo/closedloop_steps.csv' skip 1 using 3:6 with lines lw 1 lc rgb '#c03020' title 'servo, {/Symbol h} = 0.75'
unset multiplot
