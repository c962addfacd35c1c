#include <shadelab/import/gltf_buffers.h>

#include <shadelab/core/error.h>
#include <shadelab/import/paths.h>

#include <algorithm>
#include <cstring>
#include <system_error>

namespace shadelab::import::gltf {

namespace fs = std::filesystem;

namespace {

constexpr std::uint32_t kGlbMagic = 0x46546C67;   // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942;   // "BIN\0"

std::uint32_t readU32(const unsigned char* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

std::uint64_t componentSize(int type) {
  switch (type) {
    case 5120:
    case 5121: return 1;
    case 5122:
    case 5123: return 2;
    default: return 4;  // 5125, 5126
  }
}

// One component as its stored type, converted to T; normalized integers per the glTF 2.0
// specification, section 3.11 ("Animations"/"normalized" table): c / (2^(b-1) - 1) clamped
// at -1 for signed, c / (2^b - 1) for unsigned.
template <class T>
T component(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case 5120: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? T(std::max(float(v) / 127.0f, -1.0f)) : T(v);
    }
    case 5121: {
      std::uint8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? T(float(v) / 255.0f) : T(v);
    }
    case 5122: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? T(std::max(float(v) / 32767.0f, -1.0f)) : T(v);
    }
    case 5123: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? T(float(v) / 65535.0f) : T(v);
    }
    case 5125: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return T(v);
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return T(v);
    }
  }
}

}  // namespace

bool isGlb(std::span<const unsigned char> data) { return data.size() >= 4 && readU32(data.data()) == kGlbMagic; }

GlbChunks readGlb(std::span<const unsigned char> data, const std::string& file) {
  const unsigned char* p = data.data();
  const std::size_t size = data.size();
  if (size < 12) throw Error(file + ": truncated .glb: " + std::to_string(size) + " bytes, the header alone is 12");
  const std::uint32_t version = readU32(p + 4);
  if (version != 2)
    throw Error(file + ": .glb container version " + std::to_string(version) + "; only version 2 is supported");
  const std::uint64_t length = readU32(p + 8);
  if (length > size)
    throw Error(file + ": truncated .glb: the header says " + std::to_string(length) + " bytes, the file has " +
                std::to_string(size));
  GlbChunks out;
  bool haveJson = false;
  std::uint64_t offset = 12;
  int chunk = 0;
  while (offset + 8 <= length) {
    const std::uint64_t chunkLength = readU32(p + offset);
    const std::uint32_t chunkType = readU32(p + offset + 4);
    if (chunkLength > length - offset - 8)
      throw Error(file + ": truncated .glb: chunk " + std::to_string(chunk) + " claims " + std::to_string(chunkLength) +
                  " bytes, " + std::to_string(length - offset - 8) + " remain");
    const unsigned char* body = p + offset + 8;
    if (chunk == 0) {
      if (chunkType != kChunkJson) throw Error(file + ": .glb: the first chunk must be JSON");
      out.json = std::string_view(reinterpret_cast<const char*>(body), std::size_t(chunkLength));
      haveJson = true;
    } else if (chunk == 1 && chunkType == kChunkBin) {
      out.bin = std::span<const unsigned char>(body, std::size_t(chunkLength));
      out.haveBin = true;
    }
    // Other chunks are skipped, as the specification requires.
    offset += 8 + chunkLength;
    ++chunk;
  }
  if (!haveJson) throw Error(file + ": .glb has no JSON chunk");
  return out;
}

void Buffers::read(const GlbChunks& glb) {
  readBuffers(glb);
  readBufferViews();
}

void Buffers::readBuffers(const GlbChunks& glb) {
  const json& buffers = m_doc.array("buffers");
  const std::string& file = m_doc.fileName();
  for (std::size_t i = 0; i < buffers.size(); ++i) {
    const std::string path = element("buffers", i);
    const json& b = m_doc.objectAt(buffers, i, "buffers");
    const std::int64_t byteLength = m_doc.requiredInteger(b, "byteLength", path, 1);
    Buffer out;
    out.length = std::uint64_t(byteLength);
    const json* uri = m_doc.find(b, "uri");
    if (uri) {
      if (!uri->is_string()) m_doc.fail(member(path, "uri"), "expected a string, got " + kindOf(*uri));
      const std::string u = uri->get<std::string>();
      if (isDataUri(u)) {
        std::string mime;
        m_budget.chargeBytes(u.size() / 4 * 3, member(path, "uri"));
        out.owned = decodeDataUri(u, mime, file + ": " + member(path, "uri"));
      } else {
        const std::string ctx = file + ": " + member(path, "uri");
        const fs::path found = resolveInside(m_root, percentDecode(u, ctx), ctx);
        std::error_code ec;
        if (!fs::is_regular_file(found, ec))
          m_doc.fail(member(path, "uri"), "'" + u + "' not found in the model's folder");
        const std::uintmax_t size = fs::file_size(found, ec);
        if (!ec) m_budget.chargeBytes(size, member(path, "uri") + " '" + u + "'");
        const std::string data = readFileLimited(found, m_budget.limits().maxBytes);
        out.owned.assign(data.begin(), data.end());
      }
      out.data = out.owned.data();
      out.size = out.owned.size();
    } else {
      if (i != 0 || !glb.haveBin)
        m_doc.fail(path, "has no uri" + std::string(glb.haveBin ? "; only buffers[0] may refer to the .glb BIN chunk"
                                                                : " and the file has no .glb BIN chunk"));
      out.data = glb.bin.data();
      out.size = glb.bin.size();
    }
    if (out.size < out.length)
      m_doc.fail(member(path, "byteLength"), "is " + std::to_string(out.length) + " but the data holds only " +
                                                 std::to_string(out.size) + " bytes (truncated?)");
    m_buffers.push_back(std::move(out));
    m_buffers.back().data = m_buffers.back().owned.empty() ? m_buffers.back().data : m_buffers.back().owned.data();
  }
}

void Buffers::readBufferViews() {
  const json& views = m_doc.array("bufferViews");
  for (std::size_t i = 0; i < views.size(); ++i) {
    const std::string path = element("bufferViews", i);
    const json& v = m_doc.objectAt(views, i, "bufferViews");
    View out;
    out.buffer = std::size_t(m_doc.index(v, "buffer", path, "buffers", true));
    out.offset = std::uint64_t(m_doc.integer(v, "byteOffset", path).value_or(0));
    out.length = std::uint64_t(m_doc.requiredInteger(v, "byteLength", path, 1));
    if (const auto stride = m_doc.integer(v, "byteStride", path, 4, 252)) {
      if (*stride % 4 != 0)
        m_doc.fail(member(path, "byteStride"), "is " + std::to_string(*stride) + "; expected a multiple of 4");
      out.stride = std::uint64_t(*stride);
    }
    const std::uint64_t bufferLength = m_buffers[out.buffer].length;
    if (out.offset > bufferLength || out.length > bufferLength - out.offset)
      m_doc.fail(path, "byteOffset " + std::to_string(out.offset) + " + byteLength " + std::to_string(out.length) +
                           " runs past the end of buffers[" + std::to_string(out.buffer) + "] (" +
                           std::to_string(bufferLength) + " bytes)");
    m_views.push_back(out);
  }
}

std::span<const unsigned char> Buffers::viewBytes(int view) const {
  const View& v = m_views[std::size_t(view)];
  return {m_buffers[v.buffer].data + v.offset, std::size_t(v.length)};
}

// ---- accessors (spec section 3.6.2) -----------------------------------------------------

Buffers::Accessor Buffers::accessorHeader(int idx) const {
  const std::string path = element("accessors", std::size_t(idx));
  const json& a = m_doc.objectAt(m_doc.array("accessors"), std::size_t(idx), "accessors");
  Accessor out;
  out.componentType = int(m_doc.requiredInteger(a, "componentType", path, 5120, 5126));
  if (out.componentType == 5124)
    m_doc.fail(member(path, "componentType"), "5124 (INT) is not a valid glTF component type");
  const std::string type = m_doc.string(a, "type", path);
  static const std::pair<const char*, int> kTypes[] = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4},
                                                       {"MAT2", 4},   {"MAT3", 9}, {"MAT4", 16}};
  for (const auto& [name, n] : kTypes)
    if (type == name) out.components = n;
  if (out.components == 0)
    m_doc.fail(member(path, "type"), "'" + type + "' is not SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4");
  out.normalized = m_doc.boolean(a, "normalized", path, false);
  if (out.normalized && (out.componentType == 5126 || out.componentType == 5125))
    m_doc.fail(member(path, "normalized"), "is true, but only 8- and 16-bit integer accessors may be normalized");
  out.count = std::uint64_t(m_doc.requiredInteger(a, "count", path, 1));
  return out;
}

// The bytes [offset, offset + (count - 1) * stride + elementSize) of the view must exist.
const unsigned char* Buffers::viewData(int viewIndex, std::uint64_t offset, std::uint64_t count,
                                       std::uint64_t elementSize, std::uint64_t& stride,
                                       const std::string& path) const {
  const View& view = m_views[std::size_t(viewIndex)];
  if (view.stride != 0 && view.stride < elementSize)
    m_doc.fail(path, "bufferViews[" + std::to_string(viewIndex) + "].byteStride " + std::to_string(view.stride) +
                         " is smaller than one element (" + std::to_string(elementSize) + " bytes)");
  stride = view.stride != 0 ? view.stride : elementSize;
  // count <= 2^53 and stride <= 2^8 (or elementSize <= 64): no overflow below 2^62.
  const std::uint64_t span = (count - 1) * stride + elementSize;
  if (offset > view.length || span > view.length - offset)
    m_doc.fail(path, std::to_string(count) + " elements of " + std::to_string(elementSize) + " bytes (stride " +
                         std::to_string(stride) + ") from byteOffset " + std::to_string(offset) + " need " +
                         std::to_string(offset + span) + " bytes, but bufferViews[" + std::to_string(viewIndex) +
                         "] has " + std::to_string(view.length));
  return m_buffers[view.buffer].data + view.offset + offset;
}

template <class T>
std::vector<T> Buffers::read(int idx, int components, std::initializer_list<int> componentTypes,
                             const std::string& use) {
  const std::string path = element("accessors", std::size_t(idx));
  const json& a = m_doc.array("accessors")[std::size_t(idx)];
  const Accessor h = accessorHeader(idx);
  if (h.components != components)
    m_doc.fail(use, "accessors[" + std::to_string(idx) + "] has " + std::to_string(h.components) +
                        " components per element; expected " + std::to_string(components));
  if (std::find(componentTypes.begin(), componentTypes.end(), h.componentType) == componentTypes.end())
    m_doc.fail(use, "accessors[" + std::to_string(idx) + "].componentType " + std::to_string(h.componentType) +
                        " is not allowed here");
  const std::uint64_t csize = componentSize(h.componentType);
  const std::uint64_t esize = csize * std::uint64_t(components);
  const int bv = m_doc.index(a, "bufferView", path, "bufferViews", false);
  std::uint64_t stride = 0;
  const unsigned char* base = nullptr;
  if (bv >= 0) {
    const std::uint64_t offset = std::uint64_t(m_doc.integer(a, "byteOffset", path).value_or(0));
    base = viewData(bv, offset, h.count, esize, stride, path);
  }
  // Charged after the bounds check, so a count that overruns its view says so.
  m_budget.chargeBytes(h.count * std::uint64_t(components) * sizeof(T), path);
  std::vector<T> out(std::size_t(h.count) * std::size_t(components), T(0));
  if (base) {
    for (std::size_t i = 0; i < h.count; ++i)
      for (int c = 0; c < components; ++c)
        out[i * std::size_t(components) + std::size_t(c)] =
            component<T>(base + i * stride + std::uint64_t(c) * csize, h.componentType, h.normalized);
  }
  if (const json* sparse = m_doc.findObject(a, "sparse", path)) readSparse(*sparse, member(path, "sparse"), h, out);
  return out;
}

template <class T>
void Buffers::readSparse(const json& s, const std::string& path, const Accessor& h, std::vector<T>& out) const {
  const std::uint64_t count = std::uint64_t(m_doc.requiredInteger(s, "count", path, 1));
  if (count > h.count)
    m_doc.fail(member(path, "count"),
               "is " + std::to_string(count) + ", more than the accessor's " + std::to_string(h.count));
  const json* indices = m_doc.findObject(s, "indices", path);
  const json* values = m_doc.findObject(s, "values", path);
  if (!indices || !values) m_doc.fail(path, "needs 'indices' and 'values'");
  const std::string ip = member(path, "indices"), vp = member(path, "values");
  const int itype = int(m_doc.requiredInteger(*indices, "componentType", ip, 5121, 5125));
  if (itype != 5121 && itype != 5123 && itype != 5125)
    m_doc.fail(member(ip, "componentType"), "must be 5121, 5123 or 5125");
  std::uint64_t istride = 0, vstride = 0;
  const std::uint64_t esize = componentSize(h.componentType) * std::uint64_t(h.components);
  const unsigned char* ib = viewData(m_doc.index(*indices, "bufferView", ip, "bufferViews", true),
                                     std::uint64_t(m_doc.integer(*indices, "byteOffset", ip).value_or(0)), count,
                                     componentSize(itype), istride, ip);
  const unsigned char* vb =
      viewData(m_doc.index(*values, "bufferView", vp, "bufferViews", true),
               std::uint64_t(m_doc.integer(*values, "byteOffset", vp).value_or(0)), count, esize, vstride, vp);
  // Sparse views are tightly packed whatever byteStride says (spec 3.6.2.3).
  istride = componentSize(itype);
  vstride = esize;
  for (std::uint64_t k = 0; k < count; ++k) {
    const std::uint32_t target = component<std::uint32_t>(ib + k * istride, itype, false);
    if (target >= h.count)
      m_doc.fail(ip, "index " + std::to_string(target) + " at element " + std::to_string(k) +
                         " is out of range (the accessor has " + std::to_string(h.count) + " elements)");
    for (int c = 0; c < h.components; ++c)
      out[std::size_t(target) * std::size_t(h.components) + std::size_t(c)] = component<T>(
          vb + k * vstride + std::uint64_t(c) * componentSize(h.componentType), h.componentType, h.normalized);
  }
}

template std::vector<float> Buffers::read<float>(int, int, std::initializer_list<int>, const std::string&);
template std::vector<std::uint32_t> Buffers::read<std::uint32_t>(int, int, std::initializer_list<int>,
                                                                 const std::string&);

}  // namespace shadelab::import::gltf
