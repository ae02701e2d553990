# peak device memory (nvidia-smi polled) of the teapot at 1080p, 4K and 8K x 16 spp, and at 8K
# under --gpu-max-memory 8G and 4G (sampled in bands, or refused)
el "peak device memory of one render (nvidia-smi every 50 ms; the CUDA context included)"
for run in "1920x1080" "3840x2160" "7680x4320" "7680x4320 --gpu-max-memory 8G" \
  "7680x4320 --gpu-max-memory 4G"; do
  set -- $run
  res=$1; shift
  tag=${res}${1:+-limit$2}
  rm -f "$R/mem.done"; echo 0 >"$R/mem.peak"
  (peak=0; while [[ ! -f $R/mem.done ]]; do
     u=$(nvidia-smi --query-gpu=memory.used --format=csv,noheader,nounits | head -1)
     ((u > peak)) && peak=$u && echo "$peak" >"$R/mem.peak"; sleep 0.05; done) &
  poller=$!
  s0=$(date +%s.%N)
  timeout 120 "$rg/bin/reyes" render fixtures/teapot.rib --backend gpu --resolution "$res" \
    --spp 16 -q "$@" --stats "$R/mem_$tag.json" -o /tmp/mem.exr >>"$R/mem.log" 2>&1
  rc=$?; s1=$(date +%s.%N); touch "$R/mem.done"; wait $poller
  el "$res $* rc=$rc: peak $(cat "$R/mem.peak") MiB on the device," \
    "$(grep -oE '"bands": ?[0-9]+' "$R/mem_$tag.json"), $(awk "BEGIN{print $s1 - $s0}") s the command"
done
