# the planted GPU faults (scripts/gpu faults-build): every faulty test suite at once (the
# static and moving fixtures against the CPU, megakernel vs multipass); per fault, the tests
# that failed; a fault no test catches is "MISSED" (the step fails). Carry [".gpu-bundle",
# ".gpu-faults"].
filter='Fixtures/GpuVsReference.*:MovingFixtures/GpuMotionVsReference.*:GpuRenderer.MegakernelEqualsMultipass:GpuRenderer.TwoRunsAreIdentical'
fg=/tmp/reyes-gpu-faults
rm -rf "$fg" && mkdir -p "$fg" && xz -dc .gpu-faults/faults.tar.xz | tar -C "$fg" -xf -
for d in "$fg"/*/; do
  (timeout "${TEST_TIMEOUT:-400}" "$d/reyes_gpu_tests" --gtest_filter="$filter" --gtest_brief=1 >"$d/log" 2>&1
   echo $? >"$d/rc") &
done
wait
missed=0
{
printf '%-44s %-5s %s\n' fault rc "failed tests (caught by)"
for d in "$fg"/*/; do
  name=$(basename "$d")
  failed=$(grep -E '^\[  FAILED  \] ' "$d/log" | grep -v 'listed below' | sed 's/^\[  FAILED  \] //; s/,.*//' | sort -u | tr '\n' ' ')
  [[ -z $failed ]] && { failed="MISSED"; missed=1; }
  printf '%-44s %-5s %s\n' "$name" "$(cat "$d/rc")" "$failed"
done
} >"$R/faults.txt"
cat "$R/faults.txt"
exit $missed
