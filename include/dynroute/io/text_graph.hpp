// Readers for the text graph formats of the 9th DIMACS challenge and of PACE 2016.
//
// Contract
//   DIMACS shortest-path `.gr`: comment lines `c ...`, one problem line `p sp <n> <m>`, then m arc
//   lines `a <tail> <head> <weight>` with 1-based ids and integer weights in [0, 2^32).
//   PACE treewidth `.gr`: comment lines `c ...`, one problem line `p tw <n> <m>`, then m lines
//   `<u> <v>` (1-based, undirected). Each edge becomes two arcs, u->v and v->u, both weighted
//   splitmix_weight(u, v) with the ids as numbered in the file.
//   Node i of the file is NodeId(i - 1) of the graph (TextGraph::first_id says so).
//   Checked, as ParseError with file:line: a missing, repeated or malformed problem line; an
//   unknown line type; a malformed arc or edge line; ids outside [1, n]; negative or oversized
//   weights; a count of arcs/edges different from the problem line's; an empty graph (n == 0);
//   a problem line announcing more nodes than TextGraphLimits::max_nodes (default 2^25, above
//   the 23.9 M nodes of the biggest DIMACS road graph; pass a larger limit for bigger inputs), or
//   more than the file's lines can name plus TextGraphLimits::max_unnamed_nodes (65,536).
//   Memory for arcs is reserved for at most what the input's bytes can hold, never for a count a
//   header merely announces, so a short file cannot make the reader allocate gigabytes.
//   gzip-compressed files are read when dynroute::gzip is linked (see io/file.hpp).
//   Complexity: O(file size + n + m).
#pragma once

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/graph/weighted_graph.hpp"
#include "dynroute/io/file.hpp"
#include "dynroute/io/grid.hpp"

namespace dynroute::io {

struct TextGraph {
  WeightedGraph<std::uint32_t> weighted;
  std::uint32_t first_id = 1;  // the file's id of NodeId(0)
};

// What a problem line may announce.
struct TextGraphLimits {
  std::size_t max_nodes = std::size_t{1} << 25;
  // Nodes beyond those the file's lines can name (two per line of at least 4 bytes): isolated
  // nodes cost memory and carry nothing, so a few-byte header cannot announce millions of them.
  std::size_t max_unnamed_nodes = std::size_t{1} << 16;
};

TextGraph parse_dimacs(std::string_view text, const std::string& source,
                       const TextGraphLimits& limits = {});
TextGraph parse_pace(std::string_view text, const std::string& source,
                     const TextGraphLimits& limits = {});
DYNROUTE_FILE_ABI_BEGIN  // they call io::read_file, whose body depends on DYNROUTE_WITH_ZLIB
    inline TextGraph
    read_dimacs(const std::string& path, const TextGraphLimits& limits = {}) {
  return parse_dimacs(io::read_file(path), path, limits);
}
inline TextGraph read_pace(const std::string& path, const TextGraphLimits& limits = {}) {
  return parse_pace(io::read_file(path), path, limits);
}
DYNROUTE_FILE_ABI_END

// ---------------------------------------------------------------------------------------------
// Implementation

namespace detail {

// Splits text into lines and lines into whitespace-separated tokens, counting lines from 1.
class LineTokens {
 public:
  explicit LineTokens(std::string_view text) : rest_(text) {}

  bool next_line() {
    if (rest_.empty()) return false;
    const std::size_t nl = rest_.find('\n');
    std::string_view line = rest_.substr(0, nl);
    rest_ = nl == std::string_view::npos ? std::string_view() : rest_.substr(nl + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_no_;
    tokens_.clear();
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      const std::size_t start = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (i > start) tokens_.push_back(line.substr(start, i - start));
    }
    return true;
  }
  std::size_t line_no() const noexcept { return line_no_; }
  const std::vector<std::string_view>& tokens() const noexcept { return tokens_; }

 private:
  std::string_view rest_;
  std::size_t line_no_ = 0;
  std::vector<std::string_view> tokens_;
};

inline bool parse_int(std::string_view token, std::int64_t& out) {
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, out);
  return ec == std::errc() && ptr == end;
}

// Reads "p <kind> n m"; returns false if the line is not of that shape.
inline bool parse_problem_line(const std::vector<std::string_view>& tok, std::string_view kind,
                               std::int64_t& n, std::int64_t& m) {
  return tok.size() == 4 && tok[1] == kind && parse_int(tok[2], n) && parse_int(tok[3], m) &&
         n >= 0 && m >= 0 && n < 0xFFFFFFF0LL && m < 0x7FFFFFF0LL;
}

// Checks a problem line ("p <kind> n m", the first of the file) and reads n and m.
inline void read_problem_line(const std::vector<std::string_view>& tok, std::string_view kind,
                              std::size_t text_size, const TextGraphLimits& limits,
                              const std::string& source, std::size_t line, std::int64_t& n,
                              std::int64_t& m) {
  if (!parse_problem_line(tok, kind, n, m)) {
    throw ParseError(
        source, line,
        "malformed problem line; expected 'p " + std::string(kind) + " <nodes> <edges>'");
  }
  if (n == 0) throw ParseError(source, line, "empty graph: the problem line announces 0 nodes");
  if (static_cast<std::size_t>(n) > limits.max_nodes) {
    throw ParseError(source, line,
                     "the problem line announces " + std::to_string(n) + " nodes; the limit is " +
                         std::to_string(limits.max_nodes) + " (TextGraphLimits::max_nodes)");
  }
  const std::size_t nameable = 2 * (text_size / 4 + 1);
  if (static_cast<std::size_t>(n) > nameable + limits.max_unnamed_nodes) {
    throw ParseError(source, line,
                     "the problem line announces " + std::to_string(n) + " nodes, but " +
                         std::to_string(text_size) + " bytes can name at most " +
                         std::to_string(nameable) + " of them (plus " +
                         std::to_string(limits.max_unnamed_nodes) +
                         " unnamed: TextGraphLimits::max_unnamed_nodes)");
  }
}

// A node id token of a line: an integer in [1, n].
inline std::uint32_t read_node_id(std::string_view token, std::int64_t n, std::string_view usage,
                                  const std::string& source, std::size_t line) {
  std::int64_t id = 0;
  if (!parse_int(token, id)) {
    throw ParseError(
        source, line,
        "node id '" + std::string(token) + "' is not an integer; expected " + std::string(usage));
  }
  if (id < 1 || id > n) {
    throw ParseError(
        source, line,
        "node id " + std::to_string(id) + " is out of range [1, " + std::to_string(n) + "]");
  }
  return static_cast<std::uint32_t>(id);
}

template <class LineHandler>
TextGraph parse_text_graph(std::string_view text, const std::string& source, std::string_view kind,
                           std::string_view usage, const TextGraphLimits& limits,
                           LineHandler&& handle_line) {
  LineTokens lines(text);
  std::int64_t n = -1, m = -1, seen = 0;
  std::size_t problem_line = 0;
  std::vector<ArcEnds> arcs;
  std::vector<std::uint32_t> weights;
  const std::string problem_shape = "'p " + std::string(kind) + " <nodes> <edges>'";
  while (lines.next_line()) {
    const auto& tok = lines.tokens();
    if (tok.empty() || tok[0] == "c") continue;
    if (tok[0] == "p") {
      if (problem_line != 0) {
        throw ParseError(
            source, lines.line_no(),
            "second problem line (the first is on line " + std::to_string(problem_line) + ")");
      }
      read_problem_line(tok, kind, text.size(), limits, source, lines.line_no(), n, m);
      problem_line = lines.line_no();
      // Every arc or edge line takes at least 4 bytes ("1 2\n"), and an edge gives two arcs.
      const auto room = std::min<std::size_t>(static_cast<std::size_t>(m), text.size() / 4 + 1);
      arcs.reserve(2 * room);
      weights.reserve(2 * room);
      continue;
    }
    if (problem_line == 0) {
      throw ParseError(
          source, lines.line_no(),
          "'" + std::string(tok[0]) + "' line before the problem line " + problem_shape);
    }
    const auto node = [&](std::string_view token) {
      return read_node_id(token, n, usage, source, lines.line_no());
    };
    handle_line(tok, lines.line_no(), node, arcs, weights);
    ++seen;
  }
  if (problem_line == 0) throw ParseError(source, 0, "no problem line " + problem_shape);
  if (seen != m) {
    throw ParseError(source, problem_line,
                     "the problem line announces " + std::to_string(m) + " " +
                         (kind == "sp" ? "arcs" : "edges") + ", but the file has " +
                         std::to_string(seen));
  }
  return TextGraph{make_weighted_graph<std::uint32_t>(static_cast<std::size_t>(n), arcs, weights),
                   1};
}

}  // namespace detail

inline TextGraph parse_dimacs(std::string_view text, const std::string& source,
                              const TextGraphLimits& limits) {
  constexpr std::string_view usage = "'a <tail> <head> <weight>'";
  return detail::parse_text_graph(
      text, source, "sp", usage, limits,
      [&](const std::vector<std::string_view>& tok, std::size_t line, auto&& node,
          std::vector<ArcEnds>& arcs, std::vector<std::uint32_t>& weights) {
        if (tok[0] != "a") {
          throw ParseError(
              source, line,
              "unexpected line type '" + std::string(tok[0]) + "'; expected 'c', 'p' or 'a'");
        }
        if (tok.size() != 4) {
          throw ParseError(source, line, "malformed arc line; expected " + std::string(usage));
        }
        const std::uint32_t u = node(tok[1]);
        const std::uint32_t v = node(tok[2]);
        std::int64_t w = 0;
        if (!detail::parse_int(tok[3], w)) {
          throw ParseError(source, line, "weight '" + std::string(tok[3]) + "' is not an integer");
        }
        if (w < 0 || w > 0xFFFFFFFFLL) {
          throw ParseError(source, line,
                           "weight " + std::to_string(w) + " is outside [0, 4294967295]");
        }
        arcs.push_back({NodeId(u - 1), NodeId(v - 1)});
        weights.push_back(static_cast<std::uint32_t>(w));
      });
}

inline TextGraph parse_pace(std::string_view text, const std::string& source,
                            const TextGraphLimits& limits) {
  constexpr std::string_view usage = "'<u> <v>'";
  return detail::parse_text_graph(
      text, source, "tw", usage, limits,
      [&](const std::vector<std::string_view>& tok, std::size_t line, auto&& node,
          std::vector<ArcEnds>& arcs, std::vector<std::uint32_t>& weights) {
        if (tok.size() != 2) {
          throw ParseError(source, line, "malformed edge line; expected " + std::string(usage));
        }
        const std::uint32_t u = node(tok[0]);
        const std::uint32_t v = node(tok[1]);
        const std::uint32_t w = splitmix_weight(u, v);
        arcs.push_back({NodeId(u - 1), NodeId(v - 1)});
        weights.push_back(w);
        arcs.push_back({NodeId(v - 1), NodeId(u - 1)});
        weights.push_back(w);
      });
}

}  // namespace dynroute::io
