# the GPU series of the speed/accuracy sweep: the teapot's default grid and the mbdof teapot's
# strategies x spp, both backends (docs/tradeoffs.md)
el "sweep: teapot default grid, both backends"
timeout 240 "$rg/bin/reyes" sweep fixtures/teapot.rib --backend both --resolution 256x256 \
  --report "$R/sweep-teapot" >"$R/sweep-teapot.log" 2>&1
el "rc=$?"; tail -3 "$R/sweep-teapot.log"
el "sweep: mbdof teapot strategies x spp, both backends"
timeout 300 "$rg/bin/reyes" sweep fixtures/mbdof_teapot.rib --backend both \
  --axis sampler=coherent,random,repetitive --axis spp=4,16 --frames 3 \
  --report "$R/sweep-mbdof" >"$R/sweep-mbdof.log" 2>&1
el "rc=$?"; tail -3 "$R/sweep-mbdof.log"
