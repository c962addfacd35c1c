// shadelab._shadelab: the public C++ API (include/shadelab/shadelab.h) for Python, through
// pybind11. shadelab/__init__.py turns dicts, JSON strings and paths into scenes and is
// what users call (docs/python.md). Images are float32 numpy arrays (H, W, 4) that own the
// library's pixels without a copy; the GIL is released while C++ works, so other Python
// threads run during a render.

#include <shadelab/shadelab.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstring>
#include <string>
#include <vector>

namespace py = pybind11;
namespace api = shadelab::api;

namespace {

// The exception classes, created once at import (module state; the translator reaches them).
struct ErrorTypes {
  PyObject* base = nullptr;
  PyObject* usage = nullptr;
  PyObject* badInput = nullptr;
  PyObject* noOpenGL = nullptr;
};
ErrorTypes g_errors;

PyObject* errorType(api::ErrorKind kind) {
  switch (kind) {
    case api::ErrorKind::Usage: return g_errors.usage;
    case api::ErrorKind::BadInput: return g_errors.badInput;
    case api::ErrorKind::NoOpenGL: return g_errors.noOpenGL;
    case api::ErrorKind::Internal: break;
  }
  return g_errors.base;
}

// Raises the Python exception for `e`: its class by kind, str() the command line's message,
// .json_path the scene value at fault (None when there is none), .exit_code the command's.
void raise(const api::Error& e) {
  PyObject* type = errorType(e.kind());
  py::object error = py::reinterpret_borrow<py::object>(type)(e.what());
  error.attr("json_path") = e.jsonPath().empty() ? py::object(py::none()) : py::object(py::str(e.jsonPath()));
  error.attr("exit_code") = e.exitCode();
  PyErr_SetObject(type, error.ptr());
}

PyObject* newError(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  PyObject* type = PyErr_NewExceptionWithDoc((std::string("shadelab.") + name).c_str(), doc, bases, nullptr);
  if (!type) throw py::error_already_set();
  m.add_object(name, py::reinterpret_borrow<py::object>(type));
  return type;
}

// An image as a numpy array that owns its pixels (moved, not copied).
py::array_t<float> toArray(api::Image&& image) {
  auto* pixels = new std::vector<float>(std::move(image.pixels));
  py::capsule owner(pixels, [](void* p) { delete static_cast<std::vector<float>*>(p); });
  const py::ssize_t w = image.width, h = image.height, f = sizeof(float);
  return py::array_t<float>({h, w, py::ssize_t(4)}, {w * 4 * f, 4 * f, f}, pixels->data(), owner);
}

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

// (H, W, 4) or (H, W, 3) (alpha 1) values as an image.
api::Image fromArray(const FloatArray& a, const char* name) {
  if (a.ndim() != 3 || (a.shape(2) != 3 && a.shape(2) != 4) || a.shape(0) < 1 || a.shape(1) < 1)
    throw api::Error(std::string(name) + ": expected an array of shape (height, width, 4) or (height, width, 3)",
                     api::ErrorKind::Usage);
  api::Image image;
  image.height = int(a.shape(0));
  image.width = int(a.shape(1));
  const std::size_t n = std::size_t(image.width) * std::size_t(image.height);
  image.pixels.resize(n * 4);
  const float* src = a.data();
  if (a.shape(2) == 4) {
    std::memcpy(image.pixels.data(), src, n * 4 * sizeof(float));
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      std::memcpy(&image.pixels[4 * i], src + 3 * i, 3 * sizeof(float));
      image.pixels[4 * i + 3] = 1.0f;
    }
  }
  return image;
}

api::Backend parseBackend(const std::string& name) {
  if (name == "gl") return api::Backend::Gl;
  if (name == "cpu") return api::Backend::Cpu;
  throw api::Error("backend: unknown '" + name + "'; expected 'gl' or 'cpu'", api::ErrorKind::Usage);
}

py::dict regionDict(const api::RegionMetrics& r) {
  py::dict d;
  d["pixels"] = r.pixels;
  d["rmse"] = r.rmse;
  d["psnr"] = r.psnr;
  d["max_error"] = r.maxError;
  d["ssim"] = r.ssim;
  d["peak_reference"] = r.peakReference;
  d["peak_test"] = r.peakTest;
  d["peak_error"] = r.peakError;
  d["peak_shift"] = r.peakShift;
  return d;
}

}  // namespace

PYBIND11_MODULE(_shadelab, m) {
  m.doc() = "shadelab's C++ API; use the shadelab package, which wraps it";
  m.attr("__version__") = api::version();

  g_errors.base = newError(m, "Error", PyExc_RuntimeError,
                           "A shadelab failure; str() is the message the command line prints, json_path the scene "
                           "value at fault (or None), exit_code the command's exit code.");
  const auto withValueError = [](PyObject* base) {
    return py::make_tuple(py::handle(base), py::handle(PyExc_ValueError));
  };
  py::tuple valueBases = withValueError(g_errors.base);
  g_errors.usage = newError(m, "UsageError", valueBases.ptr(), "A request that cannot be met (exit code 2).");
  g_errors.badInput =
      newError(m, "BadInputError", valueBases.ptr(), "A scene, model or image that cannot be used (exit code 3).");
  g_errors.noOpenGL = newError(m, "NoOpenGLError", g_errors.base,
                               "No OpenGL context could be created (exit code 4); backend='cpu' needs none.");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const api::Error& e) {
      raise(e);
    }
  });

  py::class_<api::Scene>(m, "_Scene")
      // A string, not a path: pybind11 would pass an empty default through pathlib as ".".
      .def_static(
          "from_json",
          [](std::string_view json, const std::string& sourceFile) { return api::Scene::fromJson(json, sourceFile); },
          py::arg("json"), py::arg("source_file") = "")
      .def_static("from_file",
                  [](const std::filesystem::path& path) {
                    py::gil_scoped_release release;  // may load a large model
                    return api::Scene::fromFile(path);
                  })
      .def_static("builtin", &api::Scene::builtIn, py::arg("name") = "default")
      .def_static("builtin_names", &api::Scene::builtInNames)
      .def("set_json", [](api::Scene& s, std::string_view path, std::string_view json) { s.setJson(path, json); })
      .def("to_json", &api::Scene::toJson)
      .def("triangle_count", [](const api::Scene& s) {
        py::gil_scoped_release release;
        return s.triangleCount();
      });

  py::class_<api::Renderer>(m, "_Renderer")
      .def(py::init<>())
      .def("render", [](api::Renderer& r, const api::Scene& scene, const std::string& backend, int threads,
                        const std::string& eglPlatform) {
        api::RenderOptions options;
        options.backend = parseBackend(backend);
        options.threads = threads;
        options.eglPlatform = eglPlatform;
        api::Image image;
        {
          py::gil_scoped_release release;
          image = r.render(scene, options);
        }
        return toArray(std::move(image));
      });

  m.def("_compare", [](const FloatArray& reference, const FloatArray& test, const api::Scene* displayedAs) {
    const api::Image ref = fromArray(reference, "reference");
    const api::Image img = fromArray(test, "test");
    api::Comparison c;
    {
      py::gil_scoped_release release;
      c = displayedAs ? api::compare(ref, img, *displayedAs) : api::compare(ref, img);
    }
    py::dict d;
    d["all"] = regionDict(c.all);
    d["interior"] = regionDict(c.interior);
    d["silhouette"] = regionDict(c.silhouette);
    return d;
  });

  m.def("_save",
        [](const std::filesystem::path& path, const FloatArray& image, const api::Scene& scene, bool exrFloat) {
          const api::Image img = fromArray(image, "image");
          py::gil_scoped_release release;
          api::saveImage(path, img, scene, api::SaveOptions{exrFloat});
        });
}
