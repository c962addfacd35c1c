// Which of the CPU backend's instruction sets this CPU runs. A renderer picks one per frame
// (RenderOptions::isa, resolveIsa) and every stage of the frame uses it: the kernels
// (shade_kernel.h) and the hand-written AVX-512 paths (avx512.h).
#pragma once

#include <shadelab/render/backend.h>

namespace shadelab::render::cpu {

// Whether this CPU has `isa` (Auto: true).
bool cpuHas(CpuIsa isa);

// The widest instruction set this CPU has (what Auto runs).
CpuIsa widestIsa();

// `requested`, or for Auto widestIsa(). Throws Error(Usage) naming what the CPU has when it
// lacks the set requested.
CpuIsa resolveIsa(CpuIsa requested);

}  // namespace shadelab::render::cpu
