// Shared by the SUMO XML readers: a pugixml document's text with its line index, and the checked
// attribute accessors that turn every bad value into a ParseError naming file:line.
#pragma once

#include <pugixml.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "dynroute/core/error.hpp"

namespace dynroute::io::detail {

class XmlReader {
 public:
  XmlReader(const std::string& text, const std::string& source) : text_(text), source_(source) {
    for (std::size_t i = 0; i < text.size(); ++i) {
      if (text[i] == '\n') newlines_.push_back(i);
    }
  }

  // Parses the text; malformed XML is a ParseError at the line where pugixml stopped.
  void load(pugi::xml_document& doc) const {
    const pugi::xml_parse_result ok = doc.load_buffer(text_.data(), text_.size());
    if (!ok) {
      throw ParseError(source_,
                       line_of(static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, ok.offset))),
                       std::string("malformed XML: ") + ok.description());
    }
  }
  // The root element, which must be <expected>.
  pugi::xml_node root(const pugi::xml_document& doc, const char* expected, const char* what) const {
    const pugi::xml_node node = doc.child(expected);
    if (!node) {
      throw ParseError(source_, line_of(doc.first_child()),
                       std::string("not a ") + what + ": the root element is <" +
                           doc.first_child().name() + ">, expected <" + expected + ">");
    }
    return node;
  }

  std::size_t line_of(std::size_t offset) const {
    return static_cast<std::size_t>(std::upper_bound(newlines_.begin(), newlines_.end(), offset) -
                                    newlines_.begin()) +
           1;
  }
  std::size_t line_of(pugi::xml_node node) const {
    return node
               ? line_of(static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, node.offset_debug())))
               : 0;
  }
  [[noreturn]] void fail(pugi::xml_node node, const std::string& message) const {
    throw ParseError(source_, line_of(node), message);
  }

  std::string required(pugi::xml_node node, const char* attr) const {
    const pugi::xml_attribute a = node.attribute(attr);
    if (!a) fail(node, "<" + std::string(node.name()) + "> lacks the attribute '" + attr + "'");
    return a.value();
  }
  // A required finite number (inf and NaN, which from_chars accepts, are rejected).
  double number(pugi::xml_node node, const char* attr) const {
    const std::string text = required(node, attr);
    double value = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(value)) {
      fail(node, "<" + std::string(node.name()) + "> attribute " + attr + "='" + text +
                     "' is not a finite number");
    }
    return value;
  }
  // An optional integer: `fallback` if the attribute is absent, else it must parse whole.
  template <class Int>
  Int integer(pugi::xml_node node, const char* attr, Int fallback) const {
    const pugi::xml_attribute a = node.attribute(attr);
    if (!a) return fallback;
    const std::string_view text = a.value();
    Int value = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || ptr != text.data() + text.size()) {
      fail(node, "<" + std::string(node.name()) + "> attribute " + attr + "='" + std::string(text) +
                     "' is not an integer");
    }
    return value;
  }
  std::uint32_t index(pugi::xml_node node, const char* attr) const {
    const std::string text = required(node, attr);
    std::uint32_t value = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || ptr != text.data() + text.size()) {
      fail(node, "<" + std::string(node.name()) + "> attribute " + attr + "='" + text +
                     "' is not a non-negative integer");
    }
    return value;
  }

 protected:
  const std::string& source() const noexcept { return source_; }

 private:
  const std::string& text_;
  const std::string& source_;
  std::vector<std::size_t> newlines_;
};

}  // namespace dynroute::io::detail
