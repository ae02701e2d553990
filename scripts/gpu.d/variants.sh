# the variants that chose the GPU design (docs/gpu.md), the megakernel against multipass: the
# teapot at 1080p x 16 with the nearest-neighbour fill, at shading rate 0.25, with
# --gpu-min-blocks 4 and with hashed sample positions; eye_split at 1080p x 16
variant() {  # name, bench arguments...
  local name=$1
  shift
  timeout 120 "$rg/bin/reyes" bench "$@" --json "$R/variant_$name.json" >"$R/variant_$name.log" 2>&1
  el "$name rc=$?"; grep -E "^gpu-" "$R/variant_$name.log" | tail -2
}
variant teapot_1080p_16spp_nearest fixtures/teapot.rib --resolution 1920x1080 --spp 16 \
  --shading-rate 1 --raster nearest --frames 30 --warmup 3 --backend gpu
variant teapot_1080p_deep fixtures/teapot.rib --resolution 1920x1080 --spp 4 --shading-rate 0.25 \
  --raster bbox --frames 30 --warmup 3 --backend gpu
variant teapot_mk_minblocks4 fixtures/teapot.rib --gpu-min-blocks 4 \
  --resolution 1920x1080 --spp 16 --frames 30 --warmup 3 --backend gpu --gpu-schedule megakernel
variant teapot_mk_hashed_positions fixtures/teapot.rib --gpu-sample-table off \
  --resolution 1920x1080 --spp 16 --frames 30 --warmup 3 --backend gpu --gpu-schedule megakernel
variant eye_split_1080p fixtures/eye_split.rib --resolution 1920x1080 --spp 16 --frames 30 \
  --warmup 3 --backend gpu
