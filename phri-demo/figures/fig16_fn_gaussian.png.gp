# Made by phri plot; rerun with: gnuplot /work/main/phri-demo/figures/fig16_fn_gaussian.png.gp
set terminal pngcairo size 1000,600 enhanced font 'DejaVu Sans,11'
set output '/work/main/phri-demo/figures/fig16_fn_gaussian.png.tmp.png'
set datafile separator ','
set datafile columnheaders
set grid
set key top right opaque
set title 'Normal force f_N with and without the Gaussian zone (Fig. 16)'
set xlabel 't [s]'
set ylabel 'f_N'
plot '/work/main/phri-demo/paper_corridor.csv' using (column('t')):(column('f_n')) with lines lw 2 title 'with Gaussian zone (as run)', '/work/main/phri-demo/paper_corridor.csv' using (column('t')):(column('f_n_alt')) with lines dt 2 lw 2 title 'without Gaussian zone (same scans)'
unset output
