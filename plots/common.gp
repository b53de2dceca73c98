# common.gp -- shared settings: TSV files with a "# " header line, PNG output.
set terminal pngcairo size 900,600 enhanced font "Sans,12"
set datafile separator "\t"
set datafile commentschars "#"
set grid
set key top left
