# the RenderMan-geometry benchmark (docs/benchmarks.md): the teapot, 10,000 quadrics, 12,500
# polygons without and with vertex N and Cs, 10,752 subdivision faces at 1920x1080 x 16, CPU and
# both schedules (GEOMETRY_FRAMES, default 10); and what a patch scene pays for them: the teapot
# on this build and on OLD_REYES (a tar.xz of bin/reyes of an earlier commit, default
# .gpu-bundle/old-reyes.tar.xz), interleaved
el "RenderMan geometry: the teapot, 10,000 quadrics, 12,500 polygons and 10,752 subdivision faces, CPU and both schedules"
scripts/make-primitive-scenes "$R/prims" >/dev/null
scripts/make-subdivision-scenes "$R/prims" >/dev/null
G="bench --resolution 1920x1080 --spp 16 --shading-rate 1 --raster bbox --frames ${GEOMETRY_FRAMES:-10} --warmup 2 --cpu-frames 2 --backend both --gpu-schedule both"
for scene in fixtures/teapot.rib "$R/prims/quadric_field.rib" "$R/prims/polygon_field.rib" \
  "$R/prims/polygon_field_smooth.rib" "$R/prims/subdiv_field.rib"; do
  tag=$(basename "$scene" .rib)
  timeout 300 "$rg/bin/reyes" $G "$scene" --json "$R/geometry_$tag.json" >"$R/geometry_$tag.log" 2>&1
  el "$tag rc=$?"; grep -E "^(cpu|gpu)|patches" "$R/geometry_$tag.log" | tail -5
done
old=${OLD_REYES:-.gpu-bundle/old-reyes.tar.xz}
if [ -f "$old" ]; then
  mkdir -p "$R/old" && tar -xJf "$old" -C "$R/old"
  el "the teapot on this build and on $(cat "$R/old/COMMIT" 2>/dev/null), interleaved"
  P="bench --resolution 1920x1080 --spp 16 --shading-rate 1 --raster bbox --frames 20 --warmup 3 --cpu-frames 3 --backend both --gpu-schedule both"
  for round in 1 2; do
    for side in new old; do
      bin="$rg/bin/reyes"; [ $side = old ] && bin="$R/old/bin/reyes"
      timeout 120 "$bin" $P fixtures/teapot.rib >>"$R/paysnothing_$side.log" 2>&1
      el "teapot $side round $round rc=$?: $(grep -E '^(cpu|gpu)' "$R/paysnothing_$side.log" | tail -3 | tr '\n' ' ')"
    done
  done
fi
