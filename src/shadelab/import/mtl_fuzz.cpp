// libFuzzer target: MTL text (scripts/fuzz.sh; corpus tests/fuzz_corpus/mtl).
#include <shadelab/core/error.h>
#include <shadelab/import/budget.h>
#include <shadelab/import/fuzz_common.h>
#include <shadelab/import/obj.h>

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shadelab::import;
  try {
    ImportedModel model;
    Budget budget(fuzzOptions().limits, "fuzz.mtl");
    parseMtl(std::string_view(reinterpret_cast<const char*>(data), size), fuzzFolder() / "fuzz.mtl", fuzzFolder(),
             model, budget);
  } catch (const shadelab::Error&) {
  }
  return 0;
}
