#!/bin/sh
# `make demo`: projects the bundled default environment (data/env/studio.exr, CC0) onto SH at
# orders 2 and 8 with the command-line tool, prints the coefficients and the time taken, and
# says where the results are.
set -e
BUILD=${1:-build}
OUT=out/demo
ENV=data/env/studio.exr
mkdir -p "$OUT"
for order in 2 8; do
  start=$(date +%s.%N)
  "$BUILD/bin/prt" light "$ENV" --order "$order" -o "$OUT/light_order$order.txt"
  end=$(date +%s.%N)
  echo "== $ENV projected at order $order ($(( (order + 1) * (order + 1) )) coefficients, r g b per line):"
  if [ "$order" -le 2 ]; then cat "$OUT/light_order$order.txt"; else head -n 9 "$OUT/light_order$order.txt"; echo "   ... ($(wc -l < "$OUT/light_order$order.txt") lines)"; fi
  awk -v s="$start" -v e="$end" 'BEGIN { printf "   time: %.3f s (whole command: context, kernel build or cache, EXR decode, projection)\n", e - s }'
done
echo
echo "Results: $OUT/light_order2.txt and $OUT/light_order8.txt (GAMES202 light.txt format)"
