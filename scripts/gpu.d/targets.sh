# the frames of GPU performance's targets table (docs/benchmarks.md): teapot, mbdof_teapot
# coherent, repetitive and random, and the 10,000-patch domes_10k, at 1920x1080 x 16, both
# schedules, this build against the bundle's old one (scripts/gpu bundle --old REV
# --old-production-only), interleaved new/old/new/old so drift shows; bench JSON (frame
# times, stages, sample-test efficiency) in targets/SCENE-SIDE-ROUND.json
el "targets table: this build against old $(cat "$rg/old/COMMIT" 2>/dev/null)"
scripts/make-stress-scenes "$R/stress" >/dev/null
mkdir -p "$R/targets"
B="bench --resolution 1920x1080 --spp 16 --shading-rate 1 --raster bbox --backend gpu --gpu-schedule both"
round=0
for side in new old new old; do
  bin=$rg/bin/reyes
  [[ $side == old ]] && bin=$rg/old/bin/reyes
  [[ -x $bin ]] || { el "no $side binary"; continue; }
  [[ $side == new ]] && round=$((round + 1))
  for frame in "teapot fixtures/teapot.rib --frames 20 --warmup 3" \
    "coherent fixtures/mbdof_teapot.rib --sampler coherent --frames 10 --warmup 2" \
    "repetitive fixtures/mbdof_teapot.rib --sampler repetitive --frames 5 --warmup 1" \
    "random fixtures/mbdof_teapot.rib --sampler random --frames 2 --warmup 1" \
    "domes_10k $R/stress/domes_10k.rib --frames 10 --warmup 2"; do
    read -r tag args <<<"$frame"
    out=$R/targets/$tag-$side-$round
    timeout 120 "$bin" $B $args --json "$out.json" >"$out.log" 2>&1
    el "$tag $side round $round rc=$?: $(grep -E '^gpu-|efficiency' "$out.log" | tr -s ' ' | tr '\n' ' ')"
  done
done
