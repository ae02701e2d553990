# what strict arithmetic costs: the production and the verification build's frame times
# interleaved, teapot, mbdof_teapot (coherent), displaced_teapot and the 10,000-patch domes_10k
# at 1920x1080 x 16 (COST_ROUNDS rounds, default 2)
el "strict against contracted arithmetic: production and verification builds interleaved"
scripts/make-stress-scenes "$R/stress" >/dev/null
C="bench --resolution 1920x1080 --spp 16 --shading-rate 1 --raster bbox --frames 10 --warmup 2 --backend gpu --gpu-schedule both"
for round in $(seq 1 "${COST_ROUNDS:-2}"); do
  for scene in fixtures/teapot.rib "fixtures/mbdof_teapot.rib --sampler coherent" \
    fixtures/displaced_teapot.rib "$R/stress/domes_10k.rib"; do
    for b in bin verify/bin; do
      tag=$(basename "${scene%% *}" .rib)-${b%%/*}
      timeout 90 "$rg/$b/reyes" $C $scene >>"$R/cost_$tag.log" 2>&1
      el "$tag round $round rc=$?: $(grep -E '^gpu-' "$R/cost_$tag.log" | tail -2 | tr '\n' ' ')"
    done
  done
done
