// Built with DYNROUTE_WITH_ZLIB (and zlib): writes a gzip file and reads it back decompressed.
#include <zlib.h>

#include <string>

#include "dynroute/io/file.hpp"
#include "dynroute/io/text_graph.hpp"

std::string write_and_read_gzip(const std::string& path) {
  gzFile gz = gzopen(path.c_str(), "wb");
  gzputs(gz, "p sp 1 0\n");
  gzclose(gz);
  return dynroute::io::read_file(path);
}

std::size_t nodes_of_gzip_dimacs(const std::string& path) {
  return dynroute::io::read_dimacs(path).weighted.graph.num_nodes();
}
