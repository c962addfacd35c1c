// Reading model files and the files they refer to, safely: an external reference resolves
// only inside the model's folder (or below it). Refused: absolute paths, drive letters and
// UNC names, URI schemes (http:, file:, ...), references that climb out with "..", and
// symbolic links whose target lies outside the folder.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace shadelab::import {

// The whole file, refusing one larger than maxBytes before reading it. Throws
// Error(BadInput) "<file>: cannot open ..." / "<file>: is N bytes; the limit is ...".
std::string readFileLimited(const std::filesystem::path& file, std::size_t maxBytes);

// Resolves the relative reference `ref` (already percent-decoded; '/' separated) against
// `folder`. Returns the canonical path, which may not exist (the caller decides whether a
// missing file is an error or a warning). Throws Error(BadInput) "<context>: '<ref>' ..."
// when the reference is empty, absolute, has a scheme or drive, or leaves the folder
// (lexically or through a symbolic link).
std::filesystem::path resolveInside(const std::filesystem::path& folder, std::string_view ref,
                                    const std::string& context);

// RFC 3986 percent-decoding of a URI reference; throws Error(BadInput) "<context>: ..." for
// a malformed escape or a decoded NUL byte.
std::string percentDecode(std::string_view uri, const std::string& context);

// True when `uri` is a data: URI (RFC 2397).
bool isDataUri(std::string_view uri);
// Decodes a base64 data: URI's payload; `mimeType` receives its media type. Throws
// Error(BadInput) "<context>: ..." when it is not base64 or malformed.
std::vector<unsigned char> decodeDataUri(std::string_view uri, std::string& mimeType, const std::string& context);

}  // namespace shadelab::import
