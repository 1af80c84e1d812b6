set terminal pngcairo size 900,520 font 'sans,11'
set output 'docs/figures/fig6b_forward.png'
set datafile separator ','
set key top left
set grid
set xlabel 'phi_forward: angle between t and the z-axis (deg); rotation < 5 deg'
set ylabel 'mean error (deg)'
set title 'fig6b_forward (136 pairs)'
plot 'docs/figures/fig6b_forward.csv' every ::1 using 1:3 with linespoints title 'E_t geometric', '' every ::1 using 1:4 with linespoints title 'E_t DNN', '' every ::1 using 1:5 with linespoints lw 2 title 'E_t fused', '' every ::1 using 1:6 with linespoints dt 2 title 'E_R geometric', '' every ::1 using 1:8 with linespoints dt 2 lw 2 title 'E_R fused'
