#include <shadelab/render/cpu/isa.h>

#include <shadelab/core/error.h>

#include <string>

namespace shadelab::render::cpu {

bool cpuHas(CpuIsa isa) {
#if defined(__x86_64__)
  switch (isa) {
    case CpuIsa::Avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq");
    case CpuIsa::Avx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    default: return true;
  }
#else
  return isa == CpuIsa::Auto || isa == CpuIsa::Scalar || isa == CpuIsa::X86_64;
#endif
}

CpuIsa widestIsa() {
  static const CpuIsa widest = cpuHas(CpuIsa::Avx512) ? CpuIsa::Avx512
                               : cpuHas(CpuIsa::Avx2) ? CpuIsa::Avx2
                                                      : CpuIsa::X86_64;
  return widest;
}

CpuIsa resolveIsa(CpuIsa requested) {
  if (requested == CpuIsa::Auto) return widestIsa();
  if (!cpuHas(requested))
    throw Error("cpu backend: --isa " + std::string(toString(requested)) +
                    ": this CPU does not have it (the widest it has is " + std::string(toString(widestIsa())) + ")",
                ErrorKind::Usage);
  return requested;
}

}  // namespace shadelab::render::cpu
