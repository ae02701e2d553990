# every fixture rendered by the bundle's old and this verification build (scripts/gpu bundle
# --old REV), megakernel and multipass, outputs compared bit for bit (scripts/compare-builds gpu)
[[ -x $rg/old/verify/bin/reyes ]] || { el "compare: no old verification build in the bundle"; exit 1; }
el "compare-builds gpu: old $(cat $rg/old/COMMIT) vs new $(cat $rg/COMMIT), verification builds"
timeout 300 scripts/compare-builds "$rg/old/verify/bin/reyes" "$rg/verify/bin/reyes" gpu "$R/compare-builds" \
  >"$R/compare_builds_gpu.txt" 2>&1
el "compare-builds rc=$?"; tail -14 "$R/compare_builds_gpu.txt"
