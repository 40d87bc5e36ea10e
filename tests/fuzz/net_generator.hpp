// Writes a small SUMO net as XML text from fuzzer bytes: a structure-aware input for the net
// harness. Byte-level mutation of XML rarely turns one attribute into a value that breaks a range
// check (in ten minutes it did not, docs/fuzzing.md); here every number is drawn from a list of
// edge values (0, negative, inf, nan, huge) and every reference (edge, lane, via, traffic light,
// link index) from the ids the net has or from one just past them, so the reader's checks are
// reached in a few runs. The text then goes through the reader like any file.
#pragma once

#include <string>

#include "fuzz/fuzz_support.hpp"

namespace dynroute::fuzz {

inline const char* edge_value(Bytes& in) {
  static const char* const values[] = {"10",   "5.5", "0",     "-1",     "-40", "inf",
                                       "-inf", "nan", "1e308", "1e-300", "3",   "13.89",
                                       "",     "x",   "0x10",  "100"};
  return values[in.below(16)];
}

inline std::string generated_net(Bytes& in) {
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
           std::to_string(in.below(junctions + 1)) + "\" priority=\"1\">\n";
    const std::uint32_t lanes = 1 + in.below(2);
    for (std::uint32_t l = 0; l < lanes; ++l) lane(id + "_" + std::to_string(l), l);
    xml += " </edge>\n";
  }
  for (std::uint32_t t = 0; t < lights; ++t) {
    xml += " <tlLogic id=\"T" + std::to_string(t) + "\" type=\"static\" programID=\"0\" offset=\"" +
           edge_value(in) + "\">\n";
    const std::uint32_t phases = in.below(4);
    for (std::uint32_t p = 0; p < phases; ++p) {
      std::string state;
      for (std::uint32_t k = 0, n = in.below(4); k < n; ++k) state += "GgyrsoOu"[in.below(8)];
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
    xml += " <connection from=\"E" + std::to_string(in.below(edges + 1)) + "\" to=\"E" +
           std::to_string(in.below(edges + 1)) + "\" fromLane=\"" + std::to_string(in.below(3)) +
           "\" toLane=\"" + std::to_string(in.below(3)) + "\"";
    if (internals > 0 && in.below(2)) {
      xml += " via=\":J_" + std::to_string(in.below(internals + 1)) + "_0\"";
    }
    if (in.below(2)) {
      xml += " tl=\"T" + std::to_string(in.below(lights + 1)) + "\" linkIndex=\"" +
             std::to_string(static_cast<int>(in.below(5)) - 1) + "\"";
    }
    xml += " dir=\"s\" state=\"M\"/>\n";
  }
  for (std::uint32_t c = 0, n = internals > 0 ? in.below(3) : 0; c < n; ++c) {
    xml += " <connection from=\":J_" + std::to_string(in.below(internals)) + "\" to=\"E" +
           std::to_string(in.below(edges)) + "\" fromLane=\"0\" toLane=\"0\"";
    if (in.below(2)) xml += " via=\":J_" + std::to_string(in.below(internals)) + "_0\"";
    xml += " dir=\"s\" state=\"M\"/>\n";
  }
  return xml + "</net>\n";
}

}  // namespace dynroute::fuzz
