# Made by phri plot; rerun with: gnuplot /work/main/phri-demo/figures/fig17_ft_gaussian.png.gp
set terminal pngcairo size 1000,600 enhanced font 'DejaVu Sans,11'
set output '/work/main/phri-demo/figures/fig17_ft_gaussian.png.tmp.png'
set datafile separator ','
set datafile columnheaders
set grid
set key top right opaque
set title 'Tangential force f_T with and without the Gaussian zone (Fig. 17)'
set xlabel 't [s]'
set ylabel 'f_T'
plot '/work/main/phri-demo/paper_corridor.csv' using (column('t')):(column('f_t')) with lines lw 2 title 'with Gaussian zone (as run)', '/work/main/phri-demo/paper_corridor.csv' using (column('t')):(column('f_t_alt')) with lines dt 2 lw 2 title 'without Gaussian zone (same scans)'
unset output
