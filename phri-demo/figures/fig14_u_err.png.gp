# Made by phri plot; rerun with: gnuplot /work/main/phri-demo/figures/fig14_u_err.png.gp
set terminal pngcairo size 1000,600 enhanced font 'DejaVu Sans,11'
set output '/work/main/phri-demo/figures/fig14_u_err.png.tmp.png'
set datafile separator ','
set datafile columnheaders
set grid
set key top right opaque
set title 'Speed error ũ (Fig. 14)'
set xlabel 't [s]'
set ylabel 'ũ [m/s]'
plot '/work/main/phri-demo/paper_corridor.csv' using (column('t')):(column('u_err')) with lines lw 2 title 'ũ'
unset output
