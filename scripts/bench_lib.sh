# Shared helpers of the benchmark scripts (sourced, not run): the median of numbers on
# stdin, and fields of oobleck-shear's `done:` line on stdin.
median() { sort -g | awk '{a[NR]=$1} END {if (NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }
# CPU seconds per unit strain
rate() { sed 's/.*(\([0-9.]*\) cpu s per unit strain).*/\1/'; }
# steps taken
steps() { sed 's/.*, \([0-9]*\) steps.*/\1/'; }
# steps taken and rejected, as `N (R rejected)`
steps_rejected() { sed 's/.*, \([0-9]*\) steps (\([0-9]*\) rejected).*/\1 (\2 rejected)/'; }
# the share of the steps each step rule set (`steps set by:`)
set_by() { sed 's/.*steps set by: //'; }
