// The model's reply: {"choice": N, "reason": "..."} read strictly, without a JSON library (the
// core stays free of one; the HTTP backend uses nlohmann_json for the envelope).
//
// Contract
//   parse_reply(content, choices, max_reason_chars): the content is one JSON object, optionally
//   inside a ```json fence, with surrounding whitespace. "choice" must be an integer (JSON number
//   without fraction or exponent, or such a number in a string) in [1, choices]; "reason" must
//   be a string (escapes decoded, \u included; cut to max_reason_chars bytes, never inside a UTF-8
//   sequence). Other
//   members are skipped. Returns the 0-based index and the reason.
//   Checked: anything else throws LlmError: malformed (not JSON, trailing text, nesting deeper
//   than 32, a missing or mistyped member, an unpaired surrogate) or out_of_range (a choice
//   outside [1, choices]), naming what it found (at most 80 characters of it).
//   Complexity: O(content size), no recursion deeper than 32.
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
  std::string out(text.substr(0, 80));
  if (text.size() > 80) out += "...";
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
        skip_value(1);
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

  // Skips any JSON value; depth counts the enclosing objects and arrays.
  void skip_value(int depth) {
    if (depth > 32) fail("nesting deeper than 32");
    const char c = peek();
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

// The object inside an optional ```json ... ``` fence.
inline std::string_view unfenced(std::string_view content) {
  const auto first = content.find_first_not_of(" \n\r\t");
  if (first == std::string_view::npos || content.substr(first, 3) != "```") return content;
  const auto open = content.find('\n', first);
  const auto close = content.rfind("```");
  if (open == std::string_view::npos || close <= open) return content;
  return content.substr(open + 1, close - open - 1);
}

// An integer choice from a number's text or a string holding one; nothing if it is not one.
inline std::optional<long long> integer(const std::string& text) {
  if (text.empty() || text.size() > 18) return std::nullopt;
  std::size_t i = text[0] == '-' ? 1 : 0;
  if (i == text.size()) return std::nullopt;
  long long value = 0;
  for (; i < text.size(); ++i) {
    if (text[i] < '0' || text[i] > '9') return std::nullopt;
    value = value * 10 + (text[i] - '0');
  }
  return text[0] == '-' ? -value : value;
}

// Cuts `text` to at most `bytes` without splitting a UTF-8 sequence.
inline void truncate_utf8(std::string& text, std::size_t bytes) {
  if (text.size() <= bytes) return;
  text.resize(bytes);
  std::size_t lead = text.size();
  while (lead > 0 && (static_cast<unsigned char>(text[lead - 1]) & 0xC0) == 0x80) --lead;
  if (lead == 0) return text.clear();
  const auto byte = static_cast<unsigned char>(text[lead - 1]);
  const std::size_t length = byte < 0x80 ? 1 : byte >= 0xF0 ? 4 : byte >= 0xE0 ? 3 : 2;
  if (lead - 1 + length > text.size()) text.resize(lead - 1);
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
  detail::truncate_utf8(*reason, max_reason_chars);
  return {static_cast<std::size_t>(*number - 1), std::move(*reason)};
}

}  // namespace dynroute::llm
