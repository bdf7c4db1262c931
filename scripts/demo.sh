#!/bin/sh
# `make demo`: the main job on the bundled scenes.
#  1. projects the default environment (data/env/studio.exr, CC0) onto SH at orders 2 and 8 and
#     prints the coefficients and the time taken;
#  2. bakes the homework's scene (tests/data/games202/prt.xml: Mary, shadowed) as the homework
#     does, and the Cornell box (data/scenes/cornell/prt.xml: two bounces, colour bleeding);
# and says where the results are.
set -e
BUILD=${1:-build}
PRT="$BUILD/bin/prt"
OUT=out/demo
ENV=data/env/studio.exr
mkdir -p "$OUT"
now() { date +%s.%N; }
elapsed() { awk -v s="$1" -v e="$(now)" 'BEGIN { printf "%.3f s", e - s }'; }

for order in 2 8; do
  start=$(now)
  "$PRT" light "$ENV" --order "$order" -o "$OUT/light_order$order.txt"
  took=$(elapsed "$start")
  echo "== $ENV projected at order $order ($(( (order + 1) * (order + 1) )) coefficients, r g b per line), $took:"
  if [ "$order" -le 2 ]; then cat "$OUT/light_order$order.txt"; else head -n 9 "$OUT/light_order$order.txt"; echo "   ... ($(wc -l < "$OUT/light_order$order.txt") lines)"; fi
done

echo
echo "== the homework scene (Mary, shadowed, PRTSampleCount 100):"
mkdir -p "$OUT/mary" "$OUT/cornell"
"$PRT" bake tests/data/games202/prt.xml -o "$OUT/mary"
echo "== the Cornell box (interreflection, 2 bounces, 1024 samples):"
"$PRT" bake data/scenes/cornell/prt.xml -o "$OUT/cornell"
echo
echo "Results in $OUT/:"
echo "  light_order2.txt, light_order8.txt   SH of $ENV (GAMES202 light.txt format)"
echo "  mary/light.txt, mary/transport.txt   drop-in files for the homework's WebGL page"
echo "  mary/transport.prtt, cornell/transport.prtt   binary per-vertex transport (docs/formats.md)"
