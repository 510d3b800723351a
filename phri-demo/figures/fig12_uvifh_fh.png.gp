# Made by phri plot; rerun with: gnuplot /work/main/phri-demo/figures/fig12_uvifh_fh.png.gp
set terminal pngcairo size 1000,600 enhanced font 'DejaVu Sans,11'
set output '/work/main/phri-demo/figures/fig12_uvifh_fh.png.tmp.png'
set datafile separator ','
set datafile columnheaders
set grid
set key top right opaque
set title 'u_{VIFH} and f_H (Fig. 12)'
set xlabel 't [s]'
set ylabel 'm/s (f_H normalised)'
plot '/work/main/phri-demo/paper_corridor.csv' using (column('t')):(column('u_vifh')) with lines lw 2 title 'u_{VIFH}', '/work/main/phri-demo/paper_corridor.csv' using (column('t')):(column('f_h')/100.0*0.7) with lines dt 2 title 'f_H / 100 N · 0.7 m/s'
unset output
