// shade_kernel.h's table per instruction set: shade_kernel_x86_64.cpp, shade_kernel_avx2.cpp
// and shade_kernel_avx512.cpp compile the same kernels (shade_kernel_body.inc) for each.
#include <shadelab/render/cpu/shade_kernel.h>

#include <shadelab/core/error.h>

namespace shadelab::render::cpu {

const ShadeKernels& baselineShadeKernels();
const ShadeKernels& avx2ShadeKernels();
const ShadeKernels& avx512ShadeKernels();

const ShadeKernels& shadeKernels(CpuIsa isa) {
#if defined(__x86_64__)
  if (isa == CpuIsa::Avx512) return avx512ShadeKernels();
  if (isa == CpuIsa::Avx2) return avx2ShadeKernels();
#endif
  SHADELAB_ASSERT(isa == CpuIsa::X86_64, "render::cpu::shadeKernels(): resolve Auto first (resolveIsa)");
  return baselineShadeKernels();
}

}  // namespace shadelab::render::cpu
