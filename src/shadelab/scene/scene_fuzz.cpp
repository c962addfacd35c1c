// libFuzzer target: scene JSON (scripts/fuzz.sh; corpus tests/fuzz_corpus/scene, seeded with
// scenes/*.json and the JSON examples of the docs). Any input either parses or throws
// shadelab::Error. One that parses must prepare (small budgets, no model files) or throw
// Error, and must print as text that parses back and prints the same (sceneToJsonText's
// round trip); anything else (a crash, a sanitizer report, a failed round trip) is a bug.
#include <shadelab/core/error.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene_json.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shadelab::scene;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Scene scene;
  try {
    scene = parseSceneText(text, "fuzz/scene.json");
  } catch (const shadelab::Error&) {
    return 0;
  }
  const std::string printed = sceneToJsonText(scene);
  try {
    const std::string again = sceneToJsonText(parseSceneText(printed, "fuzz/scene.json"));
    if (again != printed) {
      std::fprintf(stderr, "round trip changed the scene:\n%s\n---\n%s\n", printed.c_str(), again.c_str());
      std::abort();
    }
  } catch (const shadelab::Error& e) {
    std::fprintf(stderr, "a printed scene does not parse: %s\n%s\n", e.what(), printed.c_str());
    std::abort();
  }
  try {
    prepareScene(scene, {}, RenderLimits{200'000, 32u << 20});
  } catch (const shadelab::Error&) {
  }
  return 0;
}
