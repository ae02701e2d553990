# what the unfused (mul_rn) rasterizer arithmetic costs: the static teapot and the coherent
# mbdof teapot at 1920x1080 16 spp, this build against the bundle's old one (scripts/gpu
# bundle --old REV), interleaved so drift shows, and the teapot with --dicing per-leaf; and what
# bands cost (the teapot whole, in 4 and in 16 bands)
B="bench --resolution 1920x1080 --spp 16 --shading-rate 1 --raster bbox --frames 30 --warmup 5 --backend gpu --gpu-schedule both"
for side in new old new old; do
  bin=$rg/bin/reyes
  [[ $side == old ]] && bin=$rg/old/bin/reyes
  [[ -x $bin ]] || continue
  timeout 60 $bin $B fixtures/teapot.rib >>"$R/bench_teapot_$side.log" 2>&1
  el "teapot $side rc=$?"; grep -E "^gpu-" "$R/bench_teapot_$side.log" | tail -2
  if [[ $side == new ]]; then
    # Per-leaf dicing (no watertight stitching): the work the old commits did, so the
    # comparison with one from before the crack-free dicing isolates the other changes.
    timeout 60 $bin $B --dicing per-leaf fixtures/teapot.rib >>"$R/bench_teapot_perleaf_new.log" 2>&1
    el "teapot per-leaf dicing new rc=$?"; grep -E "^gpu-" "$R/bench_teapot_perleaf_new.log" | tail -2
  fi
  timeout 90 $bin ${B/--frames 30 --warmup 5/--frames 10 --warmup 2} fixtures/mbdof_teapot.rib \
    --sampler coherent >>"$R/bench_mbdof_$side.log" 2>&1
  el "mbdof coherent $side rc=$?"; grep -E "^gpu-|efficiency" "$R/bench_mbdof_$side.log" | tail -3
done
for rows in 0 270 68 0; do
  timeout 90 "$rg/bin/reyes" $B --gpu-band-rows $rows fixtures/teapot.rib \
    >>"$R/bench_bands_$rows.log" 2>&1
  el "teapot, bands of $rows rows (0: whole) rc=$?"; grep -E "^gpu-" "$R/bench_bands_$rows.log" | tail -2
done
