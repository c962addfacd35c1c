// The kernels of shade_kernel.h for AVX-512 (F, VL, BW, DQ) with AVX2 + FMA (shade_kernel_isa.h says how they vectorize).
#include "shade_kernel_isa.h"

#if defined(__x86_64__)

namespace shadelab::render::cpu {

namespace {

// 512-bit vectors preferred: GCC's target option; clang (the sanitizer builds) ignores a
// target attribute that names it and takes min_vector_width instead.
#if defined(__clang__)
#define SHADELAB_AVX512 target("avx512f,avx512vl,avx512bw,avx512dq,avx2,fma"), min_vector_width(512)
#else
#define SHADELAB_AVX512 target("avx512f,avx512vl,avx512bw,avx512dq,avx2,fma,prefer-vector-width=512")
#endif
#define SHADELAB_TARGET __attribute__((SHADELAB_AVX512))
#define SHADELAB_KERNEL __attribute__((flatten, noinline, hot, SHADELAB_AVX512))
#define SHADELAB_STREAM_BYTES 64
namespace kernelsAvx512 {
#include "shade_kernel_body.inc"
}  // namespace kernelsAvx512

}  // namespace

const ShadeKernels& avx512ShadeKernels() {
  static const ShadeKernels kernels = {kernelsAvx512::shadeLanesBody,         kernelsAvx512::interpolateDispatch,
                                       kernelsAvx512::interpolateRowDispatch, kernelsAvx512::spanDepthsBody,
                                       kernelsAvx512::depthTestSpanBody,      avx512::resolveRow,
                                       kernelsAvx512::storeLaneColorsBody,    avx512::storeGouraudColors,
                                       kernelsTextureAvx512::uvLanes,         kernelsTextureAvx512::footprintLanes,
                                       kernelsTextureAvx512::tapLanes,        kernelsTextureAvx512::texturedLaneInputs};
  return kernels;
}

}  // namespace shadelab::render::cpu

#endif  // __x86_64__
