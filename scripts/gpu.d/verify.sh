# reyes verify --backend both over every fixture (FIXTURES) on the verification build (strict
# IEEE: the GPU's dumps equal the CPU's), without the physical check
mkdir -p "$R/verify"
el "verify --backend both (verification build)"
for f in $(fixture_files); do
  n=$(basename "$f" .rib)
  timeout 120 $rg/verify/bin/reyes verify "$f" --backend both --report "$R"/verify/$n --no-physical \
    >"$R"/verify/$n.log 2>&1
  el "verify $n rc=$? $(grep '^verdict' "$R"/verify/$n.log)"
  grep -E " (fail|warn) " "$R"/verify/$n.log | head -4
done
find "$R/verify" -name '*.exr' -delete
find "$R/verify" -type d \( -name cpu -o -name gpu -o -name double \) -prune -exec rm -rf {} +
