// Reading whole input files, gzip-compressed or not.
//
// Gzip input needs zlib: link the CMake target dynroute::gzip (it defines DYNROUTE_WITH_ZLIB).
// Without it a gzip file is reported as such, with the fix, instead of being parsed as garbage.
#pragma once

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "dynroute/core/error.hpp"

#if defined(DYNROUTE_WITH_ZLIB)
#include <zlib.h>
#endif

namespace dynroute::io {

inline bool looks_gzipped(const std::string& bytes) noexcept {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
         static_cast<unsigned char>(bytes[1]) == 0x8b;
}

}  // namespace dynroute::io

// The zlib and the plain build of read_file, and of every inline function that calls it (the
// read_* functions of the readers), live in different inline namespaces: translation units built
// with and without DYNROUTE_WITH_ZLIB then link together without two different definitions of
// one inline function (the one-definition rule).
#if defined(DYNROUTE_WITH_ZLIB)
#define DYNROUTE_FILE_ABI_BEGIN inline namespace with_zlib {
#else
#define DYNROUTE_FILE_ABI_BEGIN inline namespace without_zlib {
#endif
#define DYNROUTE_FILE_ABI_END }

namespace dynroute::io {
DYNROUTE_FILE_ABI_BEGIN

// The file's contents, decompressed if it is gzip. Throws ParseError (line 0) if it cannot be read.
inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, "cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  std::string bytes = std::move(buffer).str();
  if (!looks_gzipped(bytes)) return bytes;
#if defined(DYNROUTE_WITH_ZLIB)
  gzFile gz = gzopen(path.c_str(), "rb");
  if (gz == nullptr) throw ParseError(path, 0, "cannot open gzip file");
  std::string out;
  char chunk[1 << 16];
  for (;;) {
    const int got = gzread(gz, chunk, sizeof chunk);
    if (got < 0) {
      int code = 0;
      const std::string msg = gzerror(gz, &code);
      gzclose(gz);
      throw ParseError(path, 0, "corrupt gzip data: " + msg);
    }
    if (got == 0) break;
    out.append(chunk, static_cast<std::size_t>(got));
  }
  const bool clean_eof = gzclose(gz) == Z_OK;
  if (!clean_eof) throw ParseError(path, 0, "truncated or corrupt gzip data");
  return out;
#else
  throw ParseError(path, 0,
                   "file is gzip-compressed, but dynroute was built without zlib: link the CMake "
                   "target dynroute::gzip (or decompress the file first)");
#endif
}

DYNROUTE_FILE_ABI_END

}  // namespace dynroute::io
