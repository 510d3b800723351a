# Made by phri plot; rerun with: gnuplot /work/main/phri-demo/figures/fig13_uvifh_ur_fn.png.gp
set terminal pngcairo size 1000,600 enhanced font 'DejaVu Sans,11'
set output '/work/main/phri-demo/figures/fig13_uvifh_ur_fn.png.tmp.png'
set datafile separator ','
set datafile columnheaders
set grid
set key top right opaque
set title 'u_{VIFH}, u_R and f_N (Fig. 13)'
set xlabel 't [s]'
set ylabel 'm/s'
plot '/work/main/phri-demo/paper_corridor.csv' using (column('t')):(column('u_vifh')) with lines lw 2 title 'u_{VIFH}', '/work/main/phri-demo/paper_corridor.csv' using (column('t')):(column('u')) with lines dt 3 lw 2 title 'u_R', '/work/main/phri-demo/paper_corridor.csv' using (column('t')):(column('f_n')*0.7) with lines dt 2 title 'f_N · 0.7 m/s'
unset output
