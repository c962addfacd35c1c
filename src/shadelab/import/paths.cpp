#include <shadelab/import/paths.h>

#include <shadelab/core/error.h>

#include <fstream>
#include <system_error>

namespace shadelab::import {

namespace fs = std::filesystem;

std::string readFileLimited(const fs::path& file, std::size_t maxBytes) {
  std::error_code ec;
  if (fs::is_directory(file, ec)) throw Error(file.string() + ": is a folder, expected a file");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) throw Error(file.string() + ": cannot open: " + ec.message());
  if (size > maxBytes)
    throw Error(file.string() + ": is " + std::to_string(size) + " bytes; the limit is " + std::to_string(maxBytes) +
                " (raise it with --max-bytes)");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot open");
  std::string data(std::size_t(size), '\0');
  in.read(data.data(), std::streamsize(size));
  if (std::size_t(in.gcount()) != size) throw Error(file.string() + ": read error (truncated while reading?)");
  return data;
}

namespace {

// `inner` equals `root` or lies below it, comparing whole components.
bool isInside(const fs::path& root, const fs::path& inner) {
  auto r = root.begin();
  auto i = inner.begin();
  for (; r != root.end(); ++r, ++i) {
    if (r->empty()) continue;  // a trailing separator yields an empty last component
    if (i == inner.end() || *r != *i) return false;
  }
  return true;
}

}  // namespace

fs::path resolveInside(const fs::path& folder, std::string_view ref, const std::string& context) {
  std::string quoted(1, '\'');
  quoted.append(ref).push_back('\'');
  if (ref.empty()) throw Error(context + ": empty file reference");
  if (ref.find('\0') != std::string_view::npos) throw Error(context + ": " + quoted + " contains a NUL byte");
  if (ref.front() == '/' || ref.front() == '\\')
    throw Error(context + ": " + quoted + " is an absolute path; only files inside the model's folder are read");
  // A scheme ("http:", "file:") or a drive letter ("C:") both put ':' before any '/'.
  const std::size_t colon = ref.find(':');
  if (colon != std::string_view::npos && ref.substr(0, colon).find('/') == std::string_view::npos)
    throw Error(context + ": " + quoted +
                " is a URL or drive path; only relative files inside the model's folder are read");
  const fs::path rel = fs::path(std::string(ref)).lexically_normal();
  if (!rel.empty() && *rel.begin() == "..")
    throw Error(context + ": " + quoted + " leaves the model's folder; refused");
  std::error_code ec;
  const fs::path root = fs::weakly_canonical(folder.empty() ? fs::path(".") : folder, ec);
  if (ec) throw Error(context + ": cannot resolve the model's folder: " + ec.message());
  // weakly_canonical follows every symbolic link of the existing prefix.
  const fs::path target = fs::weakly_canonical(root / rel, ec);
  if (ec) throw Error(context + ": cannot resolve " + quoted + ": " + ec.message());
  if (!isInside(root, target))
    throw Error(context + ": " + quoted + " resolves to " + target.string() +
                ", outside the model's folder (a symbolic link?); refused");
  return target;
}

std::string percentDecode(std::string_view uri, const std::string& context) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::string out;
  out.reserve(uri.size());
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] != '%') {
      out += uri[i];
      continue;
    }
    const int hi = i + 2 < uri.size() ? hex(uri[i + 1]) : -1;
    const int lo = i + 2 < uri.size() ? hex(uri[i + 2]) : -1;
    if (hi < 0 || lo < 0) throw Error(context + ": malformed percent escape at character " + std::to_string(i));
    const char c = char(hi * 16 + lo);
    if (c == '\0') throw Error(context + ": the URI decodes to a NUL byte");
    out += c;
    i += 2;
  }
  return out;
}

bool isDataUri(std::string_view uri) { return uri.substr(0, 5) == "data:"; }

std::vector<unsigned char> decodeDataUri(std::string_view uri, std::string& mimeType, const std::string& context) {
  const std::size_t comma = uri.find(',');
  if (!isDataUri(uri) || comma == std::string_view::npos)
    throw Error(context + ": malformed data: URI (expected data:<type>;base64,<payload>)");
  const std::string_view header = uri.substr(5, comma - 5);
  const std::size_t semi = header.rfind(";base64");
  if (semi == std::string_view::npos || semi + 7 != header.size())
    throw Error(context + ": only base64 data: URIs are supported");
  mimeType = std::string(header.substr(0, semi));
  const std::string_view payload = uri.substr(comma + 1);
  // RFC 4648 section 4: 4 characters -> 3 bytes; '=' pads only the end.
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<unsigned char> out;
  out.reserve(payload.size() / 4 * 3 + 3);
  std::uint32_t acc = 0;
  int bits = 0;
  std::size_t padding = 0;
  for (std::size_t i = 0; i < payload.size(); ++i) {
    const char c = payload[i];
    if (c == '=') {
      ++padding;
      continue;
    }
    const int v = value(c);
    if (v < 0 || padding > 0)
      throw Error(context + ": invalid base64 character at offset " + std::to_string(i) + " of the data: URI");
    acc = (acc << 6) | std::uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back((unsigned char)((acc >> bits) & 0xffu));
    }
  }
  if (padding > 2 || bits >= 6) throw Error(context + ": truncated base64 payload in the data: URI");
  return out;
}

}  // namespace shadelab::import
