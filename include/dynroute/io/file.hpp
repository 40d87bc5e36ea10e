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

// The bytes of a gzip stream, decompressed (several concatenated members are read in turn).
// Throws ParseError (line 0) naming `source` if they are corrupt or truncated, or if dynroute was
// built without zlib. Bytes that are not gzip are returned as they are.
inline std::string gunzip_if_compressed(std::string bytes, const std::string& source) {
  if (!looks_gzipped(bytes)) return bytes;
#if defined(DYNROUTE_WITH_ZLIB)
  if (bytes.size() > 0xffffffffu) throw ParseError(source, 0, "gzip input over 4 GiB");
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) throw ParseError(source, 0, "cannot start zlib");
  struct End {
    z_stream& zs;
    ~End() { inflateEnd(&zs); }
  } end{zs};
  zs.next_in = reinterpret_cast<Bytef*>(bytes.data());
  zs.avail_in = static_cast<uInt>(bytes.size());
  std::string out;
  char chunk[1 << 16];
  for (;;) {
    zs.next_out = reinterpret_cast<Bytef*>(chunk);
    zs.avail_out = sizeof chunk;
    const int rc = inflate(&zs, Z_NO_FLUSH);
    out.append(chunk, sizeof chunk - zs.avail_out);
    if (rc == Z_STREAM_END) {
      if (zs.avail_in == 0) return out;
      if (inflateReset(&zs) != Z_OK) throw ParseError(source, 0, "cannot restart zlib");
      continue;  // the next member
    }
    if (rc == Z_BUF_ERROR) throw ParseError(source, 0, "truncated gzip data");
    if (rc != Z_OK) {
      throw ParseError(source, 0,
                       std::string("corrupt gzip data: ") + (zs.msg ? zs.msg : "zlib error"));
    }
    if (zs.avail_in == 0 && zs.avail_out != 0) {
      throw ParseError(source, 0, "truncated gzip data");
    }
  }
#else
  throw ParseError(source, 0,
                   "file is gzip-compressed, but dynroute was built without zlib: link the CMake "
                   "target dynroute::gzip (or decompress the file first)");
#endif
}

// The file's contents, decompressed if it is gzip. Throws ParseError (line 0) if it cannot be read.
inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, "cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return gunzip_if_compressed(std::move(buffer).str(), path);
}

DYNROUTE_FILE_ABI_END

}  // namespace dynroute::io
