// ShadeKernels' textured-lane kernels (shade_kernel.h: uvLanes, footprintLanes, tapLanes),
// compiled for baseline x86-64, AVX2 + FMA and AVX-512 in this one file. Their values must be
// those of uvFootprint and trilinearTaps bit for bit (the texels read, and so the images, are
// then the same), so the file is compiled without contraction into FMAs (-ffp-contract=off,
// src/shadelab/CMakeLists.txt; GCC's optimize attribute would keep the kernels from inlining
// what they call), without errno from math functions and without trapping math (neither
// changes a value; both let GCC vectorize floor and the comparisons' selects). How the loops
// vectorize: shade_kernel_isa.h; scripts/check-vectorization.sh checks them.
#include "shade_kernel_isa.h"

namespace shadelab::render::cpu {

#define SHADELAB_KERNEL __attribute__((flatten, noinline, hot))
namespace kernelsTextureBaseline {
#include "texture_lanes_body.inc"
}  // namespace kernelsTextureBaseline
#undef SHADELAB_KERNEL

#if defined(__x86_64__)
#define SHADELAB_KERNEL __attribute__((flatten, noinline, hot, target("avx2,fma")))
namespace kernelsTextureAvx2 {
#include "texture_lanes_body.inc"
}  // namespace kernelsTextureAvx2
#undef SHADELAB_KERNEL

// As shade_kernel_avx512.cpp's SHADELAB_AVX512.
#if defined(__clang__)
#define SHADELAB_KERNEL \
  __attribute__((flatten, noinline, hot, target("avx512f,avx512vl,avx512bw,avx512dq,avx2,fma"), min_vector_width(512)))
#else
#define SHADELAB_KERNEL \
  __attribute__((flatten, noinline, hot, target("avx512f,avx512vl,avx512bw,avx512dq,avx2,fma,prefer-vector-width=512")))
#endif
namespace kernelsTextureAvx512 {
#include "texture_lanes_body.inc"
}  // namespace kernelsTextureAvx512
#undef SHADELAB_KERNEL
#endif

}  // namespace shadelab::render::cpu
