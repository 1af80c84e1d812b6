set terminal pngcairo size 900,520 font 'sans,11'
set output 'docs/figures/fig5_inverse_variances.png'
set datafile separator ','
set key top left
set grid
set terminal pngcairo size 1400,800 font 'sans,10'
set output 'docs/figures/fig5_inverse_variances.png'
set logscale y
set multiplot layout 2,3 title 'Fig. 5: 1/sigma^2 (1/rad^2), pairs sorted by E_t geometric'
set title 'alpha'
plot 'docs/figures/fig5.csv' every ::1 using 1:3 with points pt 7 ps 0.3 title 'geometric (0 shown as 1e-3)', '' every ::1 using 1:4 with points pt 7 ps 0.3 title 'DNN'
set title 'beta'
plot 'docs/figures/fig5.csv' every ::1 using 1:5 with points pt 7 ps 0.3 title 'geometric (0 shown as 1e-3)', '' every ::1 using 1:6 with points pt 7 ps 0.3 title 'DNN'
set title 'yaw'
plot 'docs/figures/fig5.csv' every ::1 using 1:7 with points pt 7 ps 0.3 title 'geometric (0 shown as 1e-3)', '' every ::1 using 1:8 with points pt 7 ps 0.3 title 'DNN'
set title 'pitch'
plot 'docs/figures/fig5.csv' every ::1 using 1:9 with points pt 7 ps 0.3 title 'geometric (0 shown as 1e-3)', '' every ::1 using 1:10 with points pt 7 ps 0.3 title 'DNN'
set title 'roll'
plot 'docs/figures/fig5.csv' every ::1 using 1:11 with points pt 7 ps 0.3 title 'geometric (0 shown as 1e-3)', '' every ::1 using 1:12 with points pt 7 ps 0.3 title 'DNN'
unset multiplot
