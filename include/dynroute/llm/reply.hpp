// The model's reply: {"choice": N, "reason": "..."} read strictly, without a JSON library (the
// core stays free of one; the HTTP backend uses nlohmann_json for the envelope).
//
// Contract
//   parse_reply(content, choices, max_reason_chars): the content is one JSON object, optionally
//   inside a ```json fence, with surrounding whitespace. "choice" must be an integer (JSON number
//   without fraction or exponent, or such a number in a string) in [1, choices]; "reason" must
//   be a string (escapes decoded, \u included; cut to max_reason_chars bytes, never inside a UTF-8
//   sequence, invalid UTF-8 and control characters replaced by '?'). Other
//   members are skipped. Returns the 0-based index and the reason.
//   Checked: anything else throws LlmError: malformed (not JSON, trailing text, also after a
//   fence, containers nested deeper than 32 levels, the object being level 1, a missing or mistyped
//   member, an unpaired surrogate) or out_of_range (a choice outside [1, choices]), naming what it
//   found (at most 80 characters of it). Complexity: O(content size), no recursion deeper than 32.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "dynroute/llm/backend.hpp"

namespace dynroute::llm {

struct ModelChoice {
  std::size_t index = 0;  // 0-based candidate
  std::string reason;
};

ModelChoice parse_reply(std::string_view content, std::size_t choices,
                        std::size_t max_reason_chars = 240);

// ---------------------------------------------------------------------------------------------
// Implementation

namespace detail {

inline std::string excerpt(std::string_view text) {
  std::string out = printable(text, 80);
  if (text.size() > out.size()) out += "...";
  return "'" + out + "'";
}

// A cursor over one JSON text: the members of the top-level object, scalars kept as their text.
class JsonCursor {
 public:
  explicit JsonCursor(std::string_view text) : text_(text) {}

  // Calls member(key, kind, value) for each member of the top-level object: kind 's' for a
  // string (decoded), 'n' for a number (its text), 'o' for anything else (skipped).
  template <class F>
  void read_object(F&& member) {
    space();
    expect('{');
    space();
    if (take('}')) return finish();
    do {
      space();
      const std::string key = string();
      space();
      expect(':');
      space();
      if (peek() == '"') {
        member(key, 's', string());
      } else if (peek() == '-' || (peek() >= '0' && peek() <= '9')) {
        member(key, 'n', number());
      } else {
        skip_value(2);  // (the object itself is level 1)
        member(key, 'o', std::string());
      }
      space();
    } while (take(','));
    expect('}');
    finish();
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw LlmError(LlmFailure::malformed,
                   what + " at offset " + std::to_string(at_) + " of " + excerpt(text_));
  }
  char peek() const { return at_ < text_.size() ? text_[at_] : '\0'; }
  bool take(char c) {
    if (peek() != c || at_ >= text_.size()) return false;
    ++at_;
    return true;
  }
  void expect(char c) {
    if (!take(c)) fail(std::string("expected '") + c + "'");
  }
  void space() {
    while (at_ < text_.size() &&
           (text_[at_] == ' ' || text_[at_] == '\n' || text_[at_] == '\r' || text_[at_] == '\t'))
      ++at_;
  }
  void finish() {
    space();
    if (at_ != text_.size()) fail("text after the object");
  }

  std::string number() {
    const std::size_t start = at_;
    take('-');
    if (take('0')) {
    } else if (peek() >= '1' && peek() <= '9') {
      digits();
    } else {
      fail("a number without digits");
    }
    if (take('.')) {
      if (!digits()) fail("a fraction without digits");
    }
    if (take('e') || take('E')) {
      if (!take('+')) take('-');
      if (!digits()) fail("an exponent without digits");
    }
    return std::string(text_.substr(start, at_ - start));
  }
  bool digits() {
    const std::size_t start = at_;
    while (peek() >= '0' && peek() <= '9') ++at_;
    return at_ > start;
  }

  std::string string() {
    expect('"');
    std::string out;
    while (true) {
      if (at_ >= text_.size()) fail("an unterminated string");
      const char c = text_[at_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("a control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      escape(out);
    }
  }
  void escape(std::string& out) {
    if (at_ >= text_.size()) fail("an unterminated escape");
    const char c = text_[at_++];
    switch (c) {
      case '"':
        out += '"';
        break;
      case '\\':
        out += '\\';
        break;
      case '/':
        out += '/';
        break;
      case 'b':
        out += '\b';
        break;
      case 'f':
        out += '\f';
        break;
      case 'n':
        out += '\n';
        break;
      case 'r':
        out += '\r';
        break;
      case 't':
        out += '\t';
        break;
      case 'u':
        unicode(out);
        break;
      default:
        fail(std::string("an unknown escape '\\") + c + "'");
    }
  }
  std::uint32_t hex4() {
    std::uint32_t value = 0;
    for (int i = 0; i < 4; ++i) {
      const char c = peek();
      ++at_;
      value <<= 4;
      if (c >= '0' && c <= '9') {
        value |= static_cast<std::uint32_t>(c - '0');
      } else if (c >= 'a' && c <= 'f') {
        value |= static_cast<std::uint32_t>(c - 'a' + 10);
      } else if (c >= 'A' && c <= 'F') {
        value |= static_cast<std::uint32_t>(c - 'A' + 10);
      } else {
        fail("a \\u escape without four hex digits");
      }
    }
    return value;
  }
  void unicode(std::string& out) {
    std::uint32_t code = hex4();
    if (code >= 0xDC00 && code <= 0xDFFF) fail("an unpaired low surrogate");
    if (code >= 0xD800 && code <= 0xDBFF) {
      if (!take('\\') || !take('u')) fail("an unpaired high surrogate");
      const std::uint32_t low = hex4();
      if (low < 0xDC00 || low > 0xDFFF) fail("an unpaired high surrogate");
      code = 0x10000 + ((code - 0xD800) << 10) + (low - 0xDC00);
    }
    append_utf8(out, code);
  }
  static void append_utf8(std::string& out, std::uint32_t code) {
    if (code < 0x80) {
      out += static_cast<char>(code);
    } else if (code < 0x800) {
      out += static_cast<char>(0xC0 | (code >> 6));
      out += static_cast<char>(0x80 | (code & 0x3F));
    } else if (code < 0x10000) {
      out += static_cast<char>(0xE0 | (code >> 12));
      out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (code & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (code >> 18));
      out += static_cast<char>(0x80 | ((code >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (code & 0x3F));
    }
  }

  // Skips any JSON value; a container in it is at level `depth` (the top object is level 1).
  void skip_value(int depth) {
    const char c = peek();
    if ((c == '{' || c == '[') && depth > 32) fail("nesting deeper than 32");
    if (c == '"') {
      string();
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      number();
    } else if (c == '{' || c == '[') {
      skip_container(depth, c == '{' ? '}' : ']', c == '{');
    } else if (!literal("true") && !literal("false") && !literal("null")) {
      fail("an unexpected character");
    }
  }
  void skip_container(int depth, char close, bool object) {
    ++at_;
    space();
    if (take(close)) return;
    do {
      space();
      if (object) {
        string();
        space();
        expect(':');
        space();
      }
      skip_value(depth + 1);
      space();
    } while (take(','));
    expect(close);
  }
  bool literal(std::string_view word) {
    if (text_.substr(at_, word.size()) != word) return false;
    at_ += word.size();
    return true;
  }

  std::string_view text_;
  std::size_t at_ = 0;
};

// The object inside an optional ``` or ```json fence, which must close the content (only
// whitespace after it); anything else is returned as it is, for the parser to judge.
inline std::string_view unfenced(std::string_view content) {
  const auto first = content.find_first_not_of(" \n\r\t");
  if (first == std::string_view::npos || content.substr(first, 3) != "```") return content;
  const auto open = content.find('\n', first);
  if (open == std::string_view::npos) return content;
  const std::string_view language = content.substr(first + 3, open - first - 3);
  if (language != "" && language != "json" && language != "json\r") return content;
  const auto close = content.rfind("```");
  if (close <= open || content.find_first_not_of(" \n\r\t", close + 3) != std::string_view::npos) {
    return content;
  }
  return content.substr(open + 1, close - open - 1);
}

// An integer choice from a number's text or a string holding one (JSON's integer syntax: no
// leading zeros, no fraction or exponent); nothing if it is not one. Beyond 18 digits it is
// clamped (to +-10^18), which is out of any range of candidates all the same.
inline std::optional<long long> integer(const std::string& text) {
  const std::size_t start = !text.empty() && text[0] == '-' ? 1 : 0;
  if (start == text.size() || (text[start] == '0' && text.size() > start + 1)) return std::nullopt;
  long long value = 0;
  for (std::size_t i = start; i < text.size(); ++i) {
    if (text[i] < '0' || text[i] > '9') return std::nullopt;
    value = value < 100000000000000000LL ? value * 10 + (text[i] - '0') : 1000000000000000000LL;
  }
  return start == 1 ? -value : value;
}

}  // namespace detail

inline ModelChoice parse_reply(std::string_view content, std::size_t choices,
                               std::size_t max_reason_chars) {
  std::optional<std::string> choice, reason;
  char choice_kind = 0;
  detail::JsonCursor(detail::unfenced(content))
      .read_object([&](const std::string& key, char kind, std::string value) {
        if (key == "choice") {
          choice = std::move(value);
          choice_kind = kind;
        } else if (key == "reason" && kind == 's') {
          reason = std::move(value);
        } else if (key == "reason") {
          throw LlmError(LlmFailure::malformed,
                         "\"reason\" is not a string in " + detail::excerpt(content));
        }
      });
  if (!choice || choice_kind == 'o') {
    throw LlmError(LlmFailure::malformed, "no integer \"choice\" in " + detail::excerpt(content));
  }
  const std::optional<long long> number = detail::integer(*choice);
  if (!number) {
    throw LlmError(LlmFailure::malformed,
                   "\"choice\" " + detail::excerpt(*choice) + " is not an integer");
  }
  if (*number < 1 || static_cast<unsigned long long>(*number) > choices) {
    throw LlmError(LlmFailure::out_of_range, "choice " + std::to_string(*number) +
                                                 " is not a path in [1, " +
                                                 std::to_string(choices) + "]");
  }
  if (!reason) {
    throw LlmError(LlmFailure::malformed, "no string \"reason\" in " + detail::excerpt(content));
  }
  return {static_cast<std::size_t>(*number - 1), detail::printable(*reason, max_reason_chars)};
}

}  // namespace dynroute::llm
