# the GPU tests of the production and the verification build side by side (the moving
# oracle on the production build's dumps, megakernel vs multipass stage by stage, the
# device-memory limit, the injected trap); the step fails when a test fails
el "GPU tests, production and verification builds in parallel"
for b in bin verify/bin; do
  tag=${b%%/*}
  (timeout "${TEST_TIMEOUT:-330}" "$rg/$b/reyes_gpu_tests" --gtest_output=json:"$R/gpu_tests_$tag.json" \
    >"$R/gpu_tests_$tag.log" 2>&1; echo "$tag rc=$?" >"$R/rc_$tag") &
done
wait
for b in bin verify; do
  el "$(cat "$R/rc_$b") $(grep -cE '^\[       OK \]' "$R/gpu_tests_$b.log") ok," \
    "$(grep -E '^\[  FAILED  \]' "$R/gpu_tests_$b.log" | sort -u | head -40 | tr '\n' ' ')"
  grep -E '^\[gpu\] megakernel vs multipass' "$R/gpu_tests_$b.log"
done
grep -q "rc=0" "$R/rc_bin" && grep -q "rc=0" "$R/rc_verify"
