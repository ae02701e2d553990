// A product rounded on its own, never fused into a multiply-add.
//
// nvcc's default (--fmad=true, the production build) contracts a * b + c into one fused
// multiply-add, which rounds once where the host rounds twice, and it may contract the same
// expression differently in two kernels that inline it. The arithmetic the oracle recomputes on
// the host from a grid's dumped positions (projection, interpolation between motion keys, the
// thin-lens shift, depth interpolation, the lens disk map) writes its products with mul_rn: the
// device's __fmul_rn / __dmul_rn are never merged into an FMA, so that arithmetic rounds on the
// device as on the host in every build, and a sample's coverage and key do not depend on the
// build. The host does not contract here: x86-64 without -mfma has no fused instruction, and
// the verification build adds -ffp-contract=off.
#pragma once

#include "reyes/core/hd.h"

namespace reyes {

template <typename T>
REYES_HDI T mul_rn(T a, T b) {
#if defined(__CUDA_ARCH__)
  static_assert(sizeof(T) == 4 || sizeof(T) == 8, "mul_rn: float or double");
  if constexpr (sizeof(T) == 4)
    return __fmul_rn(a, b);
  else
    return __dmul_rn(a, b);
#else
  return a * b;
#endif
}

}  // namespace reyes
