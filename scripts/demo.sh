#!/bin/sh
# `make demo`: the main job on the bundled scenes.
#  1. projects the default environment (data/env/studio.exr, CC0) onto SH at orders 2 and 8 and
#     prints the coefficients and the time taken;
#  2. bakes the homework's scene (tests/data/games202/prt.xml: Mary in the Indoor cube map) as
#     the homework does, unshadowed, shadowed and interreflected, and renders a PNG of each
#     plus a turning-environment animation (prt-render, headless OSMesa), and one WebGL page of
#     the three (out/demo/mary.html, prt-render --html);
#  3. bakes and renders the Cornell box (data/scenes/cornell/prt.xml: two bounces, colour
#     bleeding; the light windowed against ringing, --window nonneg);
#  4. bakes the texel scene (data/scenes/texels: a floor quad with a box and a sphere on it, one
#     UV atlas) per texel and per vertex, shadowed, and renders both from the same camera;
# and says where the results are.
set -e
BUILD=${1:-build}
PRT="$BUILD/bin/prt"
RENDER="$BUILD/bin/prt-render"
OUT=out/demo
ENV=data/env/studio.exr
MARY=tests/data/games202/mary.obj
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
for type in unshadowed shadowed interreflection; do
  echo "== the homework scene (Mary), $type:"
  mkdir -p "$OUT/mary_$type"
  "$PRT" bake tests/data/games202/prt.xml --type "$type" -o "$OUT/mary_$type"
  # Framed by the renderer's default camera, the environment behind her.
  "$RENDER" --mesh "$MARY" --light "$OUT/mary_$type/light.txt" --transport "$OUT/mary_$type/transport.txt" \
    --background --exposure 1.65 -o "$OUT/mary_$type.png"
done
# The homework's other half: one WebGL page with the three modes (a toggle), the environment
# turned in the page by SH rotation; opens from disk in a browser, no server (docs/webgl.md).
"$RENDER" --mesh "$MARY" --light "$OUT/mary_shadowed/light.txt" \
  --mode unshadowed="$OUT/mary_unshadowed/transport.txt" --mode shadowed="$OUT/mary_shadowed/transport.txt" \
  --mode interreflection="$OUT/mary_interreflection/transport.txt" --background --exposure 1.65 --html "$OUT/mary.html"
# The homework's own camera (prt.xml's), to compare with the course's WebGL page.
"$RENDER" --mesh "$MARY" --light "$OUT/mary_shadowed/light.txt" --transport "$OUT/mary_shadowed/transport.txt" \
  --homework-camera --exposure 1.65 -o "$OUT/mary_shadowed_homework_camera.png"
"$RENDER" --mesh "$MARY" --light "$OUT/mary_shadowed/light.txt" --transport "$OUT/mary_shadowed/transport.prtt" \
  --background --width 256 --height 256 --exposure 1.65 --frames 36 --gif "$OUT/mary_turn.gif"

echo "== the Cornell box (interreflection, 2 bounces, 1024 samples, window nonneg):"
mkdir -p "$OUT/cornell"
# The environment's sun rings at order 2 (-22% of its peak): the weakest window that leaves its
# radiance non-negative (docs/lighting.md section 3).
"$PRT" bake data/scenes/cornell/prt.xml --window nonneg -o "$OUT/cornell" --gltf "$OUT/cornell/cornell.glb"
"$RENDER" --mesh data/scenes/cornell/cornell_box_tess.obj --light "$OUT/cornell/light.txt" \
  --transport "$OUT/cornell/transport.prtt" --eye 278,273,-800 --target 278,273,0 --fov 39.3 --exposure 1 \
  -o "$OUT/cornell.png"

echo "== the texel scene, shadowed, per texel (512x512 atlas, 1024 samples, window nonneg as the Cornell box) and per vertex:"
TEXELS=data/scenes/texels/texels.obj
TEXELS_VIEW="--eye 1.9,2.6,5.0 --target 0,0.3,0 --fov 40 --exposure 0.6"
mkdir -p "$OUT/texels" "$OUT/texels_per_vertex"
start=$(now)
"$PRT" bake --mesh "$TEXELS" --env "$ENV" --type shadowed --samples 1024 --window nonneg --texels 512x512 -o "$OUT/texels"
"$RENDER" --mesh "$TEXELS" --light "$OUT/texels/light.txt" --texels "$OUT/texels/transport_texels.exr" \
  $TEXELS_VIEW -o "$OUT/texels.png"
echo "   per texel: $(elapsed "$start")"
# The floor is one quad: its 4 vertices see past the objects, so per vertex it has no shadows.
"$PRT" bake --mesh "$TEXELS" --env "$ENV" --type shadowed --samples 1024 --window nonneg -o "$OUT/texels_per_vertex"
"$RENDER" --mesh "$TEXELS" --light "$OUT/texels_per_vertex/light.txt" \
  --transport "$OUT/texels_per_vertex/transport.prtt" $TEXELS_VIEW -o "$OUT/texels_per_vertex.png"

echo
echo "Results in $OUT/:"
echo "  light_order2.txt, light_order8.txt      SH of $ENV (GAMES202 light.txt format)"
echo "  mary_{unshadowed,shadowed,interreflection}/light.txt, transport.txt, transport.prtt"
echo "                                          drop-in files for the homework's WebGL page + binary"
echo "  mary_unshadowed.png, mary_shadowed.png, mary_interreflection.png   rendered by prt-render"
echo "  mary.html                               the three modes in one WebGL page (open it in a browser: drag, wheel, keys)"
echo "  mary_shadowed_homework_camera.png       the same through the homework's camera (its WebGL view)"
echo "  mary_turn.gif                           the environment turning around Mary (36 frames)"
echo "  cornell/transport.prtt, cornell.png     the Cornell box with colour bleeding"
echo "  cornell/cornell.glb                     the same bake inside a glTF asset (_PRT_T* vertex attributes)"
echo "  texels/transport_texels.exr, texels.png the texel scene baked per texel (contact shadows on a 2-triangle floor)"
echo "  texels_per_vertex.png                   the same scene baked per vertex: no shadows on the floor"
