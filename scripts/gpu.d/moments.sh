# the moment channels under Exposure 1.7 2.2 (sphere): GPU against CPU, this build and the
# bundle's old one when it has one
el "moments under Exposure 1.7 2.2 (sphere): GPU vs CPU, moment channels"
sed 's/^WorldBegin/Exposure 1.7 2.2\nWorldBegin/' fixtures/sphere.rib >/tmp/sphere_exposure.rib
ch=R,G,B,A,Z,R.sum,R.sumsq,G.sum,G.sumsq,B.sum,B.sumsq,count
for side in new old; do
  bin=$rg/verify/bin/reyes; [[ $side == old ]] && bin=$rg/old/verify/bin/reyes
  [[ -x $bin ]] || continue
  $bin render /tmp/sphere_exposure.rib --moments -q -o /tmp/m_cpu.exr
  $bin render /tmp/sphere_exposure.rib --moments -q --backend gpu -o /tmp/m_gpu.exr
  $bin diff /tmp/m_gpu.exr /tmp/m_cpu.exr --channels $ch --fail 0.01 --warn 0.001 >/tmp/m_$side.txt 2>&1
  el "$side build: reyes diff gpu vs cpu (all 12 channels, fail 0.01) rc=$? $(grep -m1 -i 'max abs' /tmp/m_$side.txt)"
  grep -E "verdict|R.sum|B.sumsq" /tmp/m_$side.txt | head -4
done
