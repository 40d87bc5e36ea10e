// Writes a small SUMO net as XML text from fuzzer bytes: a structure-aware input for the net
// harness. Byte-level mutation of XML rarely turns one attribute into a value that breaks a range
// check (in ten minutes it did not, docs/fuzzing.md). Here the numbers are valid ones except at
// most one, which a byte picks and which is drawn from a list of edge values (0, negative, inf,
// nan, huge, empty); references (edge, lane, via, traffic light, link index) come from the ids
// the net has or one just past them. So most generated nets parse and reach the turn graph, and
// each check of the reader is one byte away. The text then goes through the reader like any file.
#pragma once

#include <string>
#include <vector>

#include "fuzz/fuzz_support.hpp"

namespace dynroute::fuzz {

// An id in [0, count), or, one time in 64, count itself: one past the ids the net has.
inline std::uint32_t reference(Bytes& in, std::uint32_t count) {
  return in.below(64) == 0 ? count : in.below(count);
}

// The numbers of one generated net: valid ones, but the one numbered `bad` (if any) an edge value.
class NetNumbers {
 public:
  explicit NetNumbers(Bytes& in) : in_(in), bad_(in.below(40)) {}
  const char* next() {
    static const char* const valid[] = {"10", "5.5", "13.89", "100", "3", "0.1", "250", "30"};
    static const char* const edge[] = {"0",     "-1",     "-40", "inf", "-inf", "nan",
                                       "1e308", "1e-300", "",    "x",   "0x10", "1e9"};
    return count_++ == bad_ ? edge[in_.below(12)] : valid[in_.below(8)];
  }

 private:
  Bytes& in_;
  std::uint32_t bad_, count_ = 0;
};

inline std::string generated_net(Bytes& in) {
  NetNumbers numbers(in);
  const auto edge_value = [&numbers](Bytes&) { return numbers.next(); };
  const std::uint32_t junctions = 2 + in.below(4), edges = 1 + in.below(6);
  const std::uint32_t internals = in.below(3), lights = in.below(2);
  std::string xml = "<net version=\"1.9\">\n";
  const auto lane = [&](const std::string& id, std::uint32_t index) {
    xml += "  <lane id=\"" + id + "\" index=\"" + std::to_string(index) + "\" speed=\"" +
           edge_value(in) + "\" length=\"" + edge_value(in) + "\"" +
           (in.below(4) == 0 ? " allow=\"bus\"" : "") + "/>\n";
  };
  for (std::uint32_t i = 0; i < internals; ++i) {
    xml += " <edge id=\":J_" + std::to_string(i) + "\" function=\"internal\">\n";
    lane(":J_" + std::to_string(i) + "_0", 0);
    xml += " </edge>\n";
  }
  for (std::uint32_t e = 0; e < edges; ++e) {
    const std::string id = "E" + std::to_string(e);
    xml += " <edge id=\"" + id + "\" from=\"J" + std::to_string(in.below(junctions)) + "\" to=\"J" +
           std::to_string(reference(in, junctions)) + "\" priority=\"1\">\n";
    const std::uint32_t lanes = 1 + in.below(2);
    for (std::uint32_t l = 0; l < lanes; ++l) lane(id + "_" + std::to_string(l), l);
    xml += " </edge>\n";
  }
  std::vector<std::uint32_t> links_of(lights);
  for (std::uint32_t t = 0; t < lights; ++t) {
    xml += " <tlLogic id=\"T" + std::to_string(t) + "\" type=\"static\" programID=\"0\" offset=\"" +
           edge_value(in) + "\">\n";
    // One state length per program (a byte in 64 gives a phase another one), at least one phase.
    const std::uint32_t phases = in.below(64) == 0 ? 0 : 1 + in.below(3), links = 1 + in.below(4);
    links_of[t] = links;
    for (std::uint32_t p = 0; p < phases; ++p) {
      std::string state;
      const std::uint32_t n = in.below(64) == 0 ? links + 1 : links;
      for (std::uint32_t k = 0; k < n; ++k) state += "GgyrsoOu"[in.below(8)];
      xml +=
          "  <phase duration=\"" + std::string(edge_value(in)) + "\" state=\"" + state + "\"/>\n";
    }
    xml += " </tlLogic>\n";
  }
  for (std::uint32_t j = 0; j < junctions; ++j) {
    xml += " <junction id=\"J" + std::to_string(j) + "\" type=\"" +
           (in.below(2) ? "traffic_light" : "priority") + "\" x=\"0\" y=\"0\"/>\n";
  }
  for (std::uint32_t c = 0, n = in.below(8); c < n; ++c) {
    xml += " <connection from=\"E" + std::to_string(reference(in, edges)) + "\" to=\"E" +
           std::to_string(reference(in, edges)) + "\" fromLane=\"" +
           std::to_string(reference(in, 1)) + "\" toLane=\"" + std::to_string(reference(in, 1)) +
           "\"";
    if (internals > 0 && in.below(2)) {
      xml += " via=\":J_" + std::to_string(reference(in, internals)) + "_0\"";
    }
    if (lights > 0 && in.below(2)) {
      const std::uint32_t tl = reference(in, lights);
      const std::uint32_t links = tl < lights ? links_of[tl] : 1;
      xml += " tl=\"T" + std::to_string(tl) + "\" linkIndex=\"" +
             std::to_string(in.below(64) == 0 ? -1 : static_cast<int>(reference(in, links))) + "\"";
    }
    xml += " dir=\"s\" state=\"M\"/>\n";
  }
  for (std::uint32_t c = 0, n = internals > 0 ? in.below(3) : 0; c < n; ++c) {
    xml += " <connection from=\":J_" + std::to_string(in.below(internals)) + "\" to=\"E" +
           std::to_string(in.below(edges)) + "\" fromLane=\"0\" toLane=\"0\"";
    if (in.below(8) == 0) xml += " via=\":J_" + std::to_string(in.below(internals)) + "_0\"";
    xml += " dir=\"s\" state=\"M\"/>\n";
  }
  return xml + "</net>\n";
}

}  // namespace dynroute::fuzz
