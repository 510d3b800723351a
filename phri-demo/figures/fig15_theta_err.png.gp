# Made by phri plot; rerun with: gnuplot /work/main/phri-demo/figures/fig15_theta_err.png.gp
set terminal pngcairo size 1000,600 enhanced font 'DejaVu Sans,11'
set output '/work/main/phri-demo/figures/fig15_theta_err.png.tmp.png'
set datafile separator ','
set datafile columnheaders
set grid
set key top right opaque
set title 'Orientation error θ̃ (Fig. 15)'
set xlabel 't [s]'
set ylabel 'θ̃ [rad]'
plot '/work/main/phri-demo/paper_corridor.csv' using (column('t')):(column('theta_err')) with lines lw 2 title 'θ̃'
unset output
