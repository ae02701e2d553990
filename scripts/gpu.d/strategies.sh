# the repetitive and random strategies of the mbdof teapot at 1080p x 16 (megakernel), this
# build and the bundle's old one: what the unfused arithmetic and the corner-bound pre-reject
# cost where placements and sample tests dominate
S="bench --resolution 1920x1080 --spp 16 --shading-rate 1 --raster bbox --frames 3 --warmup 1 --backend gpu --gpu-schedule megakernel"
for side in new old; do
  bin=$rg/bin/reyes
  [[ $side == old ]] && bin=$rg/old/bin/reyes
  [[ -x $bin ]] || continue
  for sampler in repetitive random; do
    timeout 120 $bin $S fixtures/mbdof_teapot.rib --sampler $sampler \
      >>"$R/bench_${sampler}_$side.log" 2>&1
    el "mbdof $sampler $side rc=$?"; grep -E "^gpu-" "$R/bench_${sampler}_$side.log" | tail -1
  done
done
