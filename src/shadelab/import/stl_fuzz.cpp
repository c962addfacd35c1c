// libFuzzer target: STL files (scripts/fuzz.sh; corpus tests/fuzz_corpus/stl). Any input
// either loads or throws shadelab::Error; anything else (a crash, a sanitizer report, an
// assertion in geometry/) is a bug.
#include <shadelab/core/error.h>
#include <shadelab/import/fuzz_common.h>
#include <shadelab/import/stl.h>

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shadelab::import;
  try {
    parseStl(std::string_view(reinterpret_cast<const char*>(data), size), fuzzFolder() / "fuzz.stl", fuzzOptions());
  } catch (const shadelab::Error&) {
  }
  return 0;
}
