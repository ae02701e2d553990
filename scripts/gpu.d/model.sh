# the error model on the production build: reyes verify --backend both over every fixture
# (FIXTURES) and the stress family, both schedules, and (MODEL_TABLE=0 skips it) the
# containment table of the GPU against the CPU's double render
scripts/make-stress-scenes "$R/stress" >/dev/null
el "verify --backend both, every fixture and stress scene, both schedules (production build)"
stress=("$R"/stress/*.rib)
[[ -n ${FIXTURES:-} ]] && stress=()
for rib in $(fixture_files) "${stress[@]}"; do
  for sch in megakernel multipass; do echo "$rib $sch"; done
done | xargs -P "${VERIFY_JOBS:-4}" -L 1 bash -c '
  name=$(basename "$0" .rib)
  timeout 240 "'"$rg"'/bin/reyes" verify "$0" --backend both --gpu-schedule "$1" \
    --resolution 256x256 --spp 4 --report "'"$R"'/verify/$name-$1" -q \
    >"'"$R"'/verify-$name-$1.log" 2>&1
  echo "$name $1 rc=$?"' | sort >"$R/verify.txt"
el "$(grep -c 'rc=0' "$R/verify.txt") pass, $(grep -c 'rc=1' "$R/verify.txt") warn, of $(wc -l <"$R/verify.txt")"
grep -v "rc=0" "$R/verify.txt"
find "$R/verify" -name '*.exr' -delete; find "$R/verify" -type d -name cpu -o -type d -name gpu -o -type d -name double | xargs rm -rf
if [[ ${MODEL_TABLE:-1} == 1 ]]; then
  el "containment table, GPU production (megakernel) against the CPU's double render"
  timeout 300 scripts/error-model-table --reyes "$rg/bin/reyes" --backend gpu \
    --gpu-schedule megakernel /tmp/reyes-model-table >"$R/model-table-gpu.md" 2>&1
  el "rc=$?"; cat "$R/model-table-gpu.md"
fi
