#!/bin/bash
# Seeds 1-5 of each spec, one solve at a time, --time-limit 60: solved count, median and max of
# the plan's total_seconds, and every seed's time.
#   IDPRTL=build/bin/idprtl bash benchmarks/seeds_table.sh SPEC...
B=${IDPRTL:-build/bin/idprtl}
P=$(mktemp --suffix .json)
trap 'rm -f "$P"' EXIT
for f in "$@"; do
  ts=""; ok=0
  for s in 1 2 3 4 5; do
    rm -f $P
    "$B" solve "$f" --seed $s --time-limit 60 -q -o "$P" > /dev/null 2>&1
    st=$(python3 -c "import json;print(json.load(open('$P'))['status'])"); [ "$st" = feasible ] && ok=$((ok+1))
    t=$(python3 -c "import json;print('%.2f'%json.load(open('$P'))['stats']['total_seconds'])" 2>/dev/null)
    ts="$ts $t"
  done
  med=$(python3 -c "import statistics,sys;v=[float(x) for x in sys.argv[1:]];print('%.2f %.2f'%(statistics.median(v),max(v)))" $ts)
  echo "$(basename $f .yaml) $ok/5 median,max $med | $ts"
done
