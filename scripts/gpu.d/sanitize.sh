# compute-sanitizer memcheck, initcheck, synccheck and racecheck over every fixture (FIXTURES),
# both schedules, at 64x64 x 1 spp; the moving fixtures under every sampler, and bands
el "compute-sanitizer over every fixture, both schedules, 64x64 x 1 spp, 8 at a time"
mkdir -p "$R/sanitize"
san() {  # fixture tool schedule [bands=N | sampler=S]
  local extra=() tag=${4:-}
  case $tag in
    bands=*) extra=(--gpu-band-rows "${tag#bands=}") ;;
    sampler=*) extra=(--sampler "${tag#sampler=}") ;;
  esac
  local log=$R/sanitize/$1-$2-$3${tag:+-$tag}.log
  timeout 150 compute-sanitizer --tool "$2" --error-exitcode 9 "$rg/bin/reyes" render \
    "fixtures/$1.rib" -q --backend gpu --gpu-schedule "$3" --resolution 64x64 --spp 1 \
    "${extra[@]}" -o "/tmp/san-$1-$2-$3$tag.exr" >"$log" 2>&1
  echo "$1 $2 $3 ${tag:+$tag }rc=$? $(grep -E 'ERROR SUMMARY|RACECHECK SUMMARY' "$log" | tail -1)"
}
export -f san; export R rg
# Every fixture with the default (random) strategy; the moving ones also under coherent and
# repetitive (the placement-balanced sample loop, shuffles over the whole warp); and bands.
for rib in $(fixture_files); do
  for tool in memcheck initcheck synccheck racecheck; do
    for sch in megakernel multipass; do echo "$(basename "$rib" .rib) $tool $sch"; done
  done
done | { cat
  for f in mbdof_teapot mb_spin mb_camera dof_row; do
    for smp in coherent repetitive; do
      for tool in memcheck synccheck racecheck; do
        for sch in megakernel multipass; do echo "$f $tool $sch sampler=$smp"; done
      done
    done
  done
  for f in teapot mbdof_teapot mb_spin dof_row; do echo "$f memcheck megakernel bands=7"; done
} | if [[ -n ${FIXTURES:-} ]]; then grep -E "^($(echo $FIXTURES | tr ' ' '|')) "; else cat; fi |
  xargs -P "${SAN_JOBS:-8}" -L 1 bash -c 'san "$@"' _ | sort >"$R/sanitize.txt"
el "$(grep -c 'rc=0' "$R/sanitize.txt") of $(wc -l <"$R/sanitize.txt") sanitizer runs clean"
grep -v "rc=0" "$R/sanitize.txt" | head -20
find "$R/sanitize" -name '*.log' -size -2k -delete  # keep only the logs that say something
