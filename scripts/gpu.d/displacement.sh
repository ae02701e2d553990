# reyes verify --backend both on the displaced fixtures
# (verification build: the oracle and the physical check on the GPU's dumps), then the cost: the
# displaced teapot with and without displacement at 1920x1080 16 spp, the plain teapot, per-leaf
# dicing and the bundle's old build, interleaved so drift shows
el "verify --backend both (verification build) on the displaced fixtures"
for f in displaced_sphere heightmap_plane displaced_teapot; do
  timeout 120 "$rg/verify/bin/reyes" verify "fixtures/$f.rib" --backend both --resolution 256x256 \
    --spp 4 -q --report "$R/verify_$f" >"$R/verify_$f.log" 2>&1
  el "verify $f rc=$?"; grep -E "holes|oracle|verdict|cpu vs gpu|gpu vs" "$R/verify_$f.log" | head -8
done
rm -rf "$R"/verify_*/cpu "$R"/verify_*/gpu  # the dumps: too large to bring back
B="bench --resolution 1920x1080 --spp 16 --shading-rate 1 --raster bbox --frames 30 --warmup 5 --backend gpu --gpu-schedule both"
# disp-on / disp-off: the displaced teapot with and without its displacement (this build);
# static: the plain teapot (this build); per-leaf: the same dicing the old build does, against
# old (the bundle's old build): what the motion and displacement code costs a static frame.
for side in disp-on disp-off static per-leaf old disp-on disp-off static per-leaf old; do
  bin=$rg/bin/reyes scene=fixtures/displaced_teapot.rib extra=""
  case $side in
    disp-off) extra="--displacement off" ;;
    static) scene=fixtures/teapot.rib ;;
    per-leaf) scene=fixtures/teapot.rib extra="--dicing per-leaf" ;;
    old) bin=$rg/old/bin/reyes scene=fixtures/teapot.rib ;;
  esac
  [[ -x $bin ]] || continue
  timeout 90 $bin $B $scene $extra >>"$R/bench_$side.log" 2>&1
  el "$side rc=$?"; grep -E "^gpu-|micropoly" "$R/bench_$side.log" | tail -3
done
