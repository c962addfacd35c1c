// shadelab's public C++ API (docs/api.md): load a scene (JSON text, a scene file, a model
// file or a built-in scene), change its settings, render it on either backend into an image
// in memory, measure two images with the lab's metrics, and save an image the way
// `shadelab render -o` does. The library behind it (libshadelab, CMake target
// shadelab::shadelab) exports nothing else: the renderer, scene, import and lab code stay
// private, so they may change without breaking a program built against this header.
//
// Conventions: images are linear-light RGBA, 32-bit float, row 0 at the top; colours are
// linear Rec. 709 / sRGB primaries; every function reports failure by throwing
// shadelab::api::Error.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#define SHADELAB_API __attribute__((visibility("default")))

namespace shadelab::api {

// The library's version, "MAJOR.MINOR.PATCH".
SHADELAB_API std::string version();

struct SceneAccess;

// What went wrong; the value is the exit code `shadelab` gives the same failure.
enum class ErrorKind : int {
  Internal = 1,  // a bug in shadelab
  Usage = 2,     // a request that cannot be met: an unknown name, an unknown file extension
  BadInput = 3,  // a scene, model or image that cannot be used
  NoOpenGL = 4,  // no OpenGL context could be created (Backend::Cpu needs none)
};

class SHADELAB_API Error : public std::runtime_error {
 public:
  Error(const std::string& message, ErrorKind kind, std::string jsonPath = {});
  ~Error() override;
  ErrorKind kind() const noexcept { return m_kind; }
  int exitCode() const noexcept { return static_cast<int>(m_kind); }
  // The scene value at fault as a JSON path ("objects[0].mesh.radius"), which the message
  // names too; empty when the error is not about one value (a JSON syntax error names the
  // line and column instead).
  const std::string& jsonPath() const noexcept { return m_jsonPath; }

 private:
  ErrorKind m_kind;
  std::string m_jsonPath;
};

// What made an image: written into OpenEXR headers by saveImage. Empty for an image that
// render() did not make.
struct RenderInfo {
  std::string backend;        // "gl", "cpu", or "exact" (the ray-cast ground truth)
  std::string shading;        // "flat", "gouraud", "phong", "exact"
  std::string interpolation;  // "perspective", "screen"
  std::string models;         // the reflection models drawn, comma-separated ("blinn-phong,cook-torrance")
  int samples = 0;            // MSAA samples per pixel
  float exposure = 1.0f;      // the exposure already applied to the values
  std::string scene;          // the scene or model file; empty for built-in scenes and JSON text
};

// Linear-light RGBA, 32-bit float, row 0 at the top, channels interleaved.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<float> pixels;  // width * height * 4: R, G, B, A of (0, 0), (1, 0), ...
  RenderInfo info;

  float* at(int x, int y) { return pixels.data() + index(x, y); }
  const float* at(int x, int y) const { return pixels.data() + index(x, y); }

 private:
  std::size_t index(int x, int y) const {
    return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 4;
  }
};

// A scene as the scene format describes it (docs/scene-format.md): camera, lights,
// materials, objects and render settings. Copies are independent; model files a scene names
// are loaded once and shared by its copies.
class SHADELAB_API Scene {
 public:
  // Scene file text. `sourceFile` names the scene in messages ("scene.json: objects[0]...")
  // and its folder is where relative "file" paths are resolved; empty: messages name no
  // file, and relative paths are resolved against the current directory.
  static Scene fromJson(std::string_view json, const std::filesystem::path& sourceFile = {});
  // A scene file (.json), or a model (.obj, .gltf, .glb) framed with a light rig as
  // `shadelab render MODEL` frames it (its file is loaded here).
  static Scene fromFile(const std::filesystem::path& path);
  // A built-in scene by name, as `shadelab scene NAME` prints it ("default", "sphere",
  // "cube", "shadows", ...); Error(Usage) for another name.
  static Scene builtIn(std::string_view name = "default");
  static std::vector<std::string> builtInNames();

  Scene(const Scene& other);
  Scene& operator=(const Scene& other);
  Scene(Scene&& other) noexcept;
  Scene& operator=(Scene&& other) noexcept;
  ~Scene();

  // Sets one value as a scene file would, at `path`, the JSON path the error messages print:
  // members joined by '.', array elements as [i], names that are not plain words as
  // ["black plastic"]: "render.width", "camera.position", "objects[1].mesh.radius",
  // "materials.shiny.model". Objects missing on the way are created; array elements must
  // exist. The scene is validated again, so a bad value throws Error(BadInput) with the
  // path, and the scene keeps its previous value. Return *this, to chain.
  Scene& set(std::string_view path, int value);
  Scene& set(std::string_view path, double value);
  Scene& set(std::string_view path, bool value);
  Scene& set(std::string_view path, std::string_view value);  // a JSON string
  Scene& set(std::string_view path, const char* value);       // a JSON string
  // Any value (an array, an object) as JSON text: setJson("camera.position", "[0, 1, 5]").
  Scene& setJson(std::string_view path, std::string_view json);

  // The scene as scene file text, every key written; Scene::fromJson(toJson(), file) is
  // this scene again.
  std::string toJson() const;
  int width() const;
  int height() const;
  // Triangles of every object's mesh (model files are loaded to count theirs).
  std::size_t triangleCount() const;

 private:
  struct Impl;
  explicit Scene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
  friend struct SceneAccess;  // the library's own functions reach the scene inside
};

enum class Backend {
  Gl,   // OpenGL 3.3 core through headless EGL (Mesa llvmpipe, or a GPU)
  Cpu,  // the reference rasterizer
};

struct RenderOptions {
  Backend backend = Backend::Gl;
  int threads = 0;                   // CPU backend and exact renderer; 0: all hardware threads
  std::string eglPlatform = "auto";  // GL backend: "auto", "device" (a GPU) or "surfaceless" (Mesa)
};

// Renders scenes; keeps the GL context, compiled programs and frame buffers between renders,
// so repeated renders cost only drawing. One render at a time: calls from several threads
// take turns (use one Renderer per thread to render in parallel on the CPU backend).
class SHADELAB_API Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(Renderer&& other) noexcept;
  Renderer& operator=(Renderer&& other) noexcept;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // The image `shadelab render SCENE -o out.pfm` writes, with alpha: linear light, the
  // scene's exposure applied, no tone mapping or encoding; alpha is the covered fraction of
  // each pixel (with "background": "none" the colour is premultiplied by it). A scene whose
  // render.shading is "exact" gives the lab's ground truth, ray cast on the CPU (analytic
  // primitives only; options.backend is not used). Throws Error(NoOpenGL) when the GL
  // backend has no context, Error(BadInput) for a scene that cannot be drawn.
  Image render(const Scene& scene, const RenderOptions& options = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

// One-off render with a Renderer of its own (a GL render creates a context each call).
SHADELAB_API Image render(const Scene& scene, const RenderOptions& options = {});

// The lab's metrics of one image region (docs/lab.md, "The metrics"). RMSE, PSNR, maximum
// error and SSIM compare display-encoded values in [0, 1]; the highlight is measured on
// linear luminance.
struct RegionMetrics {
  std::size_t pixels = 0;
  double rmse = 0.0;
  double psnr = 0.0;  // dB, peak 1; +infinity when the region matches exactly
  double maxError = 0.0;
  double ssim = 1.0;
  double peakReference = 0.0;  // the highlight's linear luminance in the reference
  double peakTest = 0.0;
  double peakError = 0.0;  // (test - reference) / reference
  double peakShift = 0.0;  // pixels between the two highlights
};

// Over the whole image, the interior (covered pixels farther than 2 pixels from an edge of
// the reference's coverage) and the silhouette band (pixels within 2 pixels of one).
struct Comparison {
  RegionMetrics all;
  RegionMetrics interior;
  RegionMetrics silhouette;
};

// `test` against `reference` (same size, linear as render() returns them). The reference's
// alpha gives the regions: covered where alpha >= 0.5, an edge where 0 < alpha < 1 or where
// coverage changes. Both images are display-encoded with `displayedAs`'s tone map and
// encoding first (their exposure is already applied); without a scene, clamp and sRGB.
// Throws Error(Usage) for images of different sizes.
SHADELAB_API Comparison compare(const Image& reference, const Image& test);
SHADELAB_API Comparison compare(const Image& reference, const Image& test, const Scene& displayedAs);

struct SaveOptions {
  bool exrFloat = false;  // OpenEXR: 32-bit float channels instead of half
};

// Writes `image` (as render() returns it) to `path` as `shadelab render -o` writes its
// render, by the extension: .png (8-bit, the scene's tone map and encoding; RGBA with
// straight alpha when its background is "none"), .pfm (linear float RGB), .exr (linear RGBA,
// ZIP, image.info as header attributes), .hdr (Radiance RGBE). Through a temporary file that
// is renamed, so a failure leaves no file. Throws Error(Usage) for another extension or a
// missing folder, Error(BadInput) when the file cannot be written.
SHADELAB_API void saveImage(const std::filesystem::path& path, const Image& image, const Scene& scene,
                            const SaveOptions& options = {});

}  // namespace shadelab::api
