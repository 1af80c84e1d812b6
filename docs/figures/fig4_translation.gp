set terminal pngcairo size 900,520 font 'sans,11'
set output 'docs/figures/fig4_translation.png'
set datafile separator ','
set key top left
set grid
set xlabel 'pairs sorted by geometric 1/sigma_t^2 (low to high)'
set ylabel 'translation error (deg), moving mean over 40'
set title 'Fig. 4 (400 pairs)'
plot 'docs/figures/fig4.csv' every ::1 using 1:3 with lines title 'geometric', '' every ::1 using 1:4 with lines title 'DNN', '' every ::1 using 1:5 with lines lw 2 title 'fused'
