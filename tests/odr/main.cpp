// One program, two translation units: this one built without DYNROUTE_WITH_ZLIB, the other with
// it. Each must keep its own read_file: the zlib one decompresses, this one reports the gzip file
// with its fix. If the two inline definitions were merged (an ODR violation), one of the two
// checks below would see the other's behaviour.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "dynroute/io/file.hpp"
#include "dynroute/io/text_graph.hpp"

std::string write_and_read_gzip(const std::string& path);
std::size_t nodes_of_gzip_dimacs(const std::string& path);

TEST_CASE("read_file with and without zlib in one program") {
  const auto path = (std::filesystem::temp_directory_path() / "dynroute-odr-test.gr.gz").string();
  CHECK(write_and_read_gzip(path) == "p sp 1 0\n");
  CHECK_THROWS_WITH_AS(dynroute::io::read_file(path),
                       (path + ": file is gzip-compressed, but dynroute was built without zlib: "
                               "link the CMake target dynroute::gzip (or decompress the file "
                               "first)")
                           .c_str(),
                       dynroute::ParseError);
  // The readers' read_* functions call read_file: each unit keeps its own build of them too.
  CHECK(nodes_of_gzip_dimacs(path) == 1);
  CHECK_THROWS_AS(dynroute::io::read_dimacs(path), dynroute::ParseError);
  std::filesystem::remove(path);
}
