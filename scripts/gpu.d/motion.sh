# motion blur and depth of field: mbdof_teapot at 1920x1080 16 spp per time/lens strategy,
# both schedules, and memcheck/racecheck on it
el "motion: mbdof_teapot 1920x1080 16 spp per strategy (production build)"
M="bench fixtures/mbdof_teapot.rib --resolution 1920x1080 --spp 16 --frames 20 --warmup 3"
for tl in coherent repetitive random; do
  timeout 200 $rg/bin/reyes $M --backend gpu --gpu-schedule both --sampler $tl \
    --json "$R/bench_mbdof_$tl.json" >/tmp/bench_mb_$tl.log 2>&1
  el "bench mbdof $tl rc=$?"; grep -E "^gpu-|tested|efficiency|multipass /" /tmp/bench_mb_$tl.log
done
for tool in memcheck racecheck; do
  for tl in random coherent; do
    timeout 120 compute-sanitizer --tool $tool --error-exitcode 9 $rg/bin/reyes render \
      fixtures/mbdof_teapot.rib --backend gpu --sampler $tl --resolution 128x128 --spp 4 -q \
      -o /tmp/s.exr >/tmp/san_mb_$tool.log 2>&1
    el "$tool mbdof $tl rc=$? $(grep -E 'ERROR SUMMARY|RACECHECK SUMMARY' /tmp/san_mb_$tool.log | head -1)"
  done
done
