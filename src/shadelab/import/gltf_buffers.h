// The binary side of a glTF file (import/gltf.h): the .glb container (spec 4.4), buffers,
// buffer views and accessors (spec 3.6), with every offset, length, stride and count checked
// against the data present before it is used, and every allocation charged to the Budget
// first. Internal to the import layer.
#pragma once

#include <shadelab/import/budget.h>
#include <shadelab/import/gltf_document.h>

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace shadelab::import::gltf {

// A .glb's JSON chunk and, when present, its BIN chunk (both views into the file's bytes).
struct GlbChunks {
  std::string_view json;
  std::span<const unsigned char> bin;
  bool haveBin = false;
};

// True when the data starts with the .glb magic "glTF".
bool isGlb(std::span<const unsigned char> data);
// Splits a .glb into its chunks; throws Error(BadInput) "<file>: truncated .glb: ..." etc.
GlbChunks readGlb(std::span<const unsigned char> data, const std::string& file);

class Buffers {
 public:
  // `root` is the folder external URIs must stay inside.
  Buffers(const Document& doc, std::filesystem::path root, Budget& budget)
      : m_doc(doc), m_root(std::move(root)), m_budget(budget) {}

  // Reads `buffers` (external files, data: URIs, or buffers[0] = the .glb BIN chunk) and
  // `bufferViews`, checking each against what exists.
  void read(const GlbChunks& glb);

  // The bytes of bufferViews[view] (an index the caller has checked).
  std::span<const unsigned char> viewBytes(int view) const;

  // accessors[accessor]'s values as T (float or std::uint32_t), `components` per element
  // (which must match its type), sparse substitution applied; `componentTypes` lists the
  // component types allowed for this use, `use` names it in messages.
  template <class T>
  std::vector<T> read(int accessor, int components, std::initializer_list<int> componentTypes, const std::string& use);

 private:
  struct Buffer {
    std::vector<unsigned char> owned;
    const unsigned char* data = nullptr;
    std::size_t size = 0;
    std::uint64_t length = 0;
  };
  struct View {
    std::size_t buffer = 0;
    std::uint64_t offset = 0;
    std::uint64_t length = 0;
    std::uint64_t stride = 0;  // 0: tightly packed
  };
  struct Accessor {
    int componentType = 0;
    int components = 0;
    bool normalized = false;
    std::uint64_t count = 0;
  };

  void readBuffers(const GlbChunks& glb);
  void readBufferViews();
  Accessor accessorHeader(int idx) const;
  const unsigned char* viewData(int viewIndex, std::uint64_t offset, std::uint64_t count, std::uint64_t elementSize,
                                std::uint64_t& stride, const std::string& path) const;
  template <class T>
  void readSparse(const json& s, const std::string& path, const Accessor& h, std::vector<T>& out) const;

  const Document& m_doc;
  std::filesystem::path m_root;
  Budget& m_budget;
  std::vector<Buffer> m_buffers;
  std::vector<View> m_views;
};

}  // namespace shadelab::import::gltf
