// The kernels of shade_kernel.h for baseline x86-64 (SSE2) (shade_kernel_isa.h says how they vectorize).
#include "shade_kernel_isa.h"

namespace shadelab::render::cpu {

namespace {

#define SHADELAB_TARGET
#define SHADELAB_KERNEL __attribute__((flatten, noinline, hot))
#define SHADELAB_STREAM_BYTES 16
namespace kernelsBaseline {
#include "shade_kernel_body.inc"
}  // namespace kernelsBaseline

}  // namespace

const ShadeKernels& baselineShadeKernels() {
  static const ShadeKernels kernels = {
      kernelsBaseline::shadeLanesBody,         kernelsBaseline::interpolateDispatch,
      kernelsBaseline::interpolateRowDispatch, kernelsBaseline::spanDepthsBody,
      kernelsBaseline::depthTestSpanBody,      kernelsBaseline::resolveRowBody,
      kernelsBaseline::storeLaneColorsBody,    kernelsBaseline::storeGouraudBody,
      kernelsTextureBaseline::uvLanes,         kernelsTextureBaseline::footprintLanes,
      kernelsTextureBaseline::tapLanes,        kernelsTextureBaseline::texturedLaneInputs};
  return kernels;
}

}  // namespace shadelab::render::cpu
