// The public API (include/shadelab/shadelab.h) over the library's layers. A facade only:
// each call converts its arguments, calls the layer that does the work, converts the result
// and turns the layers' shadelab::Error into api::Error with the same message.

#include <shadelab/shadelab.h>

#include <shadelab/api/scene_path.h>
#include <shadelab/core/error.h>
#include <shadelab/core/image.h>
#include <shadelab/import/model_library.h>
#include <shadelab/lab/exact.h>
#include <shadelab/lab/metrics.h>
#include <shadelab/render/backend.h>
#include <shadelab/render/output_image.h>
#include <shadelab/render/renderer.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/scene_json.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <new>

namespace shadelab::api {

namespace fs = std::filesystem;

// ---- errors ----------------------------------------------------------------------------

Error::Error(const std::string& message, ErrorKind kind, std::string jsonPath)
    : std::runtime_error(message), m_kind(kind), m_jsonPath(std::move(jsonPath)) {}

Error::~Error() = default;

namespace {

ErrorKind kindOf(shadelab::ErrorKind kind) {
  switch (kind) {
    case shadelab::ErrorKind::Usage: return ErrorKind::Usage;
    case shadelab::ErrorKind::BadInput: return ErrorKind::BadInput;
    case shadelab::ErrorKind::NoOpenGL: return ErrorKind::NoOpenGL;
    case shadelab::ErrorKind::Internal: return ErrorKind::Internal;
  }
  return ErrorKind::Internal;
}

// Runs `f`, reporting failures as api::Error with the messages `shadelab` prints (after its
// "shadelab: " prefix) and the exit code it would give as the kind.
template <class F>
auto translated(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const api::Error&) {
    throw;
  } catch (const shadelab::Error& e) {
    throw api::Error(e.what(), kindOf(e.kind()), e.jsonPath());
  } catch (const std::bad_alloc&) {
    throw api::Error("out of memory", ErrorKind::BadInput);
  } catch (const std::exception& e) {
    throw api::Error(std::string("internal error: ") + e.what(), ErrorKind::Internal);
  }
}

// The model files of a scene and its copies, loaded once, with the command's import
// settings (default limits; warnings printed as `shadelab` prints them).
struct Models {
  std::mutex mutex;
  import::ModelLibrary library{import::ImportOptions{},
                               [](const std::string& w){std::fprintf(stderr, "shadelab: warning: %s\n", w.c_str());
}
};  // namespace
};  // namespace shadelab::api

}  // namespace

std::string version() { return SHADELAB_VERSION; }

// ---- scenes ----------------------------------------------------------------------------

struct Scene::Impl {
  scene::Scene scene;
  std::shared_ptr<Models> models = std::make_shared<Models>();
};

struct SceneAccess {
  static const scene::Scene& scene(const Scene& s) { return s.m_impl->scene; }
  static scene::PreparedScene prepare(const Scene& s) {
    std::lock_guard<std::mutex> lock(s.m_impl->models->mutex);
    return s.m_impl->models->library.prepare(s.m_impl->scene);
  }
};

Scene::Scene(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
Scene::Scene(const Scene& other) : m_impl(std::make_unique<Impl>(*other.m_impl)) {}
Scene& Scene::operator=(const Scene& other) {
  if (this != &other) m_impl = std::make_unique<Impl>(*other.m_impl);
  return *this;
}
Scene::Scene(Scene&& other) noexcept = default;
Scene& Scene::operator=(Scene&& other) noexcept = default;
Scene::~Scene() = default;

Scene Scene::fromJson(std::string_view json, const fs::path& sourceFile) {
  return translated([&] {
    auto impl = std::make_unique<Impl>();
    impl->scene = scene::parseSceneText(json, sourceFile);
    return Scene(std::move(impl));
  });
}

Scene Scene::fromFile(const fs::path& path) {
  return translated([&] {
    auto impl = std::make_unique<Impl>();
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (!fs::exists(path)) throw shadelab::Error(path.string() + ": no such file");
    if (ext == ".json") {
      impl->scene = scene::loadSceneFile(path);
    } else if (import::isModelFile(path)) {
      std::lock_guard<std::mutex> lock(impl->models->mutex);
      impl->scene = impl->models->library.sceneFor(path);
    } else {
      throw shadelab::Error(path.string() + ": unknown input type '" + ext +
                                "' (expected a .json scene, or an .obj, .gltf or .glb model)",
                            shadelab::ErrorKind::Usage);
    }
    return Scene(std::move(impl));
  });
}

Scene Scene::builtIn(std::string_view name) {
  return translated([&] {
    std::optional<scene::Scene> s = scene::builtInScene(name);
    if (!s) {
      std::string list;
      for (const std::string& n : scene::builtInSceneNames()) list += (list.empty() ? "" : ", ") + n;
      throw shadelab::Error("unknown built-in scene '" + std::string(name) + "' (expected one of: " + list + ")",
                            shadelab::ErrorKind::Usage);
    }
    auto impl = std::make_unique<Impl>();
    impl->scene = std::move(*s);
    return Scene(std::move(impl));
  });
}

std::vector<std::string> Scene::builtInNames() { return scene::builtInSceneNames(); }

Scene& Scene::setJson(std::string_view path, std::string_view json) {
  translated([&] { m_impl->scene = setSceneValue(m_impl->scene, path, json); });
  return *this;
}

Scene& Scene::set(std::string_view path, int value) { return setJson(path, std::to_string(value)); }
Scene& Scene::set(std::string_view path, double value) { return setJson(path, jsonNumber(value)); }
Scene& Scene::set(std::string_view path, bool value) { return setJson(path, value ? "true" : "false"); }
Scene& Scene::set(std::string_view path, std::string_view value) { return setJson(path, jsonString(value)); }
Scene& Scene::set(std::string_view path, const char* value) { return set(path, std::string_view(value)); }

std::string Scene::toJson() const {
  return translated([&] { return scene::sceneToJsonText(m_impl->scene); });
}

int Scene::width() const { return m_impl->scene.render.width; }
int Scene::height() const { return m_impl->scene.render.height; }

std::size_t Scene::triangleCount() const {
  return translated([&] { return SceneAccess::prepare(*this).triangleCount(); });
}

// ---- rendering -------------------------------------------------------------------------

namespace {

Image publicImage(const shadelab::Image& image, const render::RenderMetadata& metadata) {
  Image out;
  out.width = image.width();
  out.height = image.height();
  out.pixels.resize(image.pixelCount() * 4);
  static_assert(sizeof(glm::vec4) == 4 * sizeof(float), "glm::vec4 is four packed floats");
  std::memcpy(out.pixels.data(), image.pixels().data(), out.pixels.size() * sizeof(float));
  out.info = {metadata.backend, metadata.shading,  metadata.interpolation, metadata.models,
              metadata.samples, metadata.exposure, metadata.scene};
  return out;
}

shadelab::Image internalImage(const Image& image, const char* what) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != std::size_t(image.width) * std::size_t(image.height) * 4)
    throw shadelab::Error(std::string(what) + ": expected width * height * 4 values for a " +
                              std::to_string(image.width) + "x" + std::to_string(image.height) + " image, got " +
                              std::to_string(image.pixels.size()),
                          shadelab::ErrorKind::Usage);
  shadelab::Image out(image.width, image.height, shadelab::Image::kUninitialized);
  std::memcpy(out.pixels().data(), image.pixels.data(), image.pixels.size() * sizeof(float));
  return out;
}

}  // namespace

struct Renderer::Impl {
  std::mutex mutex;
  render::Renderer renderer;
};

Renderer::Renderer() : m_impl(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&& other) noexcept = default;
Renderer& Renderer::operator=(Renderer&& other) noexcept = default;

Image Renderer::render(const Scene& scene, const RenderOptions& options) {
  return translated([&] {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    const scene::PreparedScene prepared = SceneAccess::prepare(scene);
    render::RenderResult result;
    std::string backend;
    if (prepared.render.shading == scene::Shading::Exact) {
      lab::checkExactSupported(prepared);
      result = lab::renderExact(prepared, options.threads);
      backend = "exact";
    } else {
      render::RenderOptions o;
      o.backend = options.backend == Backend::Cpu ? render::BackendKind::Cpu : render::BackendKind::Gl;
      o.threads = options.threads;
      o.eglPlatform = options.eglPlatform;
      result = m_impl->renderer.render(prepared, o);
      backend = render::toString(o.backend);
    }
    return publicImage(render::exposedImage(std::move(result.image), prepared.render),
                       render::describeRender(prepared, backend));
  });
}

Image render(const Scene& scene, const RenderOptions& options) { return Renderer().render(scene, options); }

// ---- comparing -------------------------------------------------------------------------

namespace {

RegionMetrics publicMetrics(const lab::RegionMetrics& m) {
  return {m.pixels, m.rmse, m.psnr, m.maxError, m.ssim, m.peakReference, m.peakTest, m.peakError, m.peakShift};
}

Comparison compareAs(const Image& reference, const Image& test, scene::RenderSettings settings) {
  return translated([&] {
    const shadelab::Image ref = internalImage(reference, "compare(): reference");
    const shadelab::Image img = internalImage(test, "compare(): test");
    if (ref.width() != img.width() || ref.height() != img.height())
      throw shadelab::Error("compare(): the reference is " + std::to_string(ref.width()) + "x" +
                                std::to_string(ref.height()) + ", the test image " + std::to_string(img.width()) + "x" +
                                std::to_string(img.height()),
                            shadelab::ErrorKind::Usage);
    settings.exposure = 1.0f;  // render() applied it
    const lab::Comparison c = lab::compareImages(ref, img, lab::makeRegions(lab::coverageFromAlpha(ref)), settings);
    return Comparison{publicMetrics(c.all), publicMetrics(c.interior), publicMetrics(c.silhouette)};
  });
}

}  // namespace

Comparison compare(const Image& reference, const Image& test) { return compareAs(reference, test, {}); }

Comparison compare(const Image& reference, const Image& test, const Scene& displayedAs) {
  return compareAs(reference, test, SceneAccess::scene(displayedAs).render);
}

// ---- saving ----------------------------------------------------------------------------

void saveImage(const fs::path& path, const Image& image, const Scene& scene, const SaveOptions& options) {
  translated([&] {
    render::checkOutputPath(path);
    const RenderInfo& i = image.info;
    const render::RenderMetadata metadata{i.backend, i.shading,  i.interpolation, i.models,
                                          i.samples, i.exposure, i.scene};
    render::writeOutputImage(path, internalImage(image, "saveImage()"), SceneAccess::scene(scene).render, metadata,
                             options.exrFloat ? ExrPixelType::Float : ExrPixelType::Half);
  });
}

}  // namespace shadelab::api
