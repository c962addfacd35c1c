// The kernels of shade_kernel.h for AVX2 + FMA (shade_kernel_isa.h says how they vectorize).
#include "shade_kernel_isa.h"

#if defined(__x86_64__)

namespace shadelab::render::cpu {

namespace {

#define SHADELAB_TARGET __attribute__((target("avx2,fma")))
#define SHADELAB_KERNEL __attribute__((flatten, noinline, hot, target("avx2,fma")))
#define SHADELAB_STREAM_BYTES 32
namespace kernelsAvx2 {
#include "shade_kernel_body.inc"
}  // namespace kernelsAvx2

}  // namespace

const ShadeKernels& avx2ShadeKernels() {
  static const ShadeKernels kernels = {
      kernelsAvx2::shadeLanesBody,        kernelsAvx2::interpolateDispatch, kernelsAvx2::interpolateRowDispatch,
      kernelsAvx2::spanDepthsBody,        kernelsAvx2::depthTestSpanBody,   kernelsAvx2::resolveRowBody,
      kernelsAvx2::storeLaneColorsBody,   kernelsAvx2::storeGouraudBody,    kernelsTextureAvx2::uvLanes,
      kernelsTextureAvx2::footprintLanes, kernelsTextureAvx2::tapLanes,     kernelsTextureAvx2::texturedLaneInputs};
  return kernels;
}

}  // namespace shadelab::render::cpu

#endif  // __x86_64__
