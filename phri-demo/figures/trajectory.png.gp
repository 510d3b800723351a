# Made by phri plot; rerun with: gnuplot /work/main/phri-demo/figures/trajectory.png.gp
set terminal pngcairo size 1000,600 enhanced font 'DejaVu Sans,11'
set output '/work/main/phri-demo/figures/trajectory.png.tmp.png'
set datafile separator ','
set datafile columnheaders
set grid
set key top right opaque
set title 'Trajectory on the map'
set xlabel 'x [m]'
set ylabel 'y [m]'
set size ratio -1
set key outside right top
plot '/work/main/phri-demo/figures/map.csv' using 1:2 with lines lw 3 lc rgb 'black' title 'map', '/work/main/phri-demo/paper_corridor.csv' using (column('x')):(column('y')) with lines lw 2 lc rgb '#1f77b4' title 'robot'
unset output
