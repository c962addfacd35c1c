// Loads a scene (a file, or the built-in default scene), renders it on the CPU backend and
// saves it: usage `render_scene OUT.png|.exr|.hdr|.pfm [SCENE.json|MODEL]`.
#include <shadelab/shadelab.h>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT [SCENE]\n", argv[0]);
    return 2;
  }
  namespace api = shadelab::api;
  try {
    api::Scene scene = argc > 2 ? api::Scene::fromFile(argv[2]) : api::Scene::builtIn("default");
    scene.set("render.width", 320).set("render.height", 240).set("render.shading", "gouraud");
    api::RenderOptions options;
    options.backend = api::Backend::Cpu;
    const api::Image image = api::render(scene, options);
    api::saveImage(argv[1], image, scene);
    std::printf("%s: %dx%d, %zu triangles, shadelab %s\n", argv[1], image.width, image.height, scene.triangleCount(),
                api::version().c_str());
  } catch (const api::Error& e) {
    std::fprintf(stderr, "render_scene: %s\n", e.what());
    return e.exitCode();
  }
  return 0;
}
