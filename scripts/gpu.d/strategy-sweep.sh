# the three time/lens strategies against a converged GPU render (1024 spp, random), per spp:
# time, samples tested, sample-test efficiency, RMSE and the error's structure (mbdof_teapot,
# dof_row); the static teapot's default axes on the GPU; the strategies on the host's CPU
for scene in mbdof_teapot dof_row; do
  el "strategies: $scene 640x360, reference 1024 spp random (GPU)"
  timeout 120 $rg/bin/reyes render fixtures/$scene.rib --backend gpu --resolution 640x360 \
    --spp 1024 --sampler random -q -o /tmp/ref_$scene.exr
  el "reference rc=$?"
  timeout 240 $rg/bin/reyes sweep fixtures/$scene.rib --backend gpu --resolution 640x360 \
    --axis sampler=coherent,random,repetitive --axis spp=4,16,64 --frames 5 -q \
    --reference /tmp/ref_$scene.exr --report "$R/sweep_$scene" >/tmp/sweep_$scene.log 2>&1
  el "sweep $scene rc=$?"; cut -d, -f1-40 "$R/sweep_$scene/points.csv" | head -12
done
el "static teapot, default axes on the GPU, reference 1024 spp shading rate 0.25 (GPU)"
timeout 120 $rg/bin/reyes render fixtures/teapot.rib --backend gpu --spp 1024 --shading-rate 0.25 \
  -q -o /tmp/ref_teapot.exr
timeout 240 $rg/bin/reyes sweep fixtures/teapot.rib --backend gpu --frames 5 -q \
  --reference /tmp/ref_teapot.exr --report "$R/sweep_teapot_gpu" >/tmp/sweep_teapot.log 2>&1
el "sweep teapot gpu rc=$?"; cut -d, -f1-12 "$R/sweep_teapot_gpu/points.csv" | head -30
el "strategies on the CPU (16 cores): mbdof_teapot 640x360 16 spp"
for tl in coherent repetitive random; do
  timeout 100 $rg/bin/reyes bench fixtures/mbdof_teapot.rib --backend cpu --resolution 640x360 \
    --spp 16 --frames 2 --sampler $tl --json "$R/bench_cpu_mbdof_$tl.json" >/tmp/bc_$tl.log 2>&1
  el "cpu bench $tl rc=$?"; grep -E "^cpu|tested|efficiency" /tmp/bc_$tl.log
done
