// read_json: recursive descent with a depth bound and a value budget, see json_reader.h.
#include "io/json_reader.h"

#include <algorithm>
#include <charconv>

namespace tp::detail {
namespace {

// The one-letter escapes and the characters they stand for.
constexpr std::string_view kEscapeLetters = "\"\\/bfnrt";
constexpr std::string_view kEscapedChars = "\"\\/\b\f\n\r\t";

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

void append_utf8(std::string& out, std::uint32_t code) {
  if (code < 0x80) {
    out.push_back(static_cast<char>(code));
  } else if (code < 0x800) {
    out.push_back(static_cast<char>(0xC0 | (code >> 6)));
    out.push_back(static_cast<char>(0x80 | (code & 0x3F)));
  } else if (code < 0x10000) {
    out.push_back(static_cast<char>(0xE0 | (code >> 12)));
    out.push_back(static_cast<char>(0x80 | ((code >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (code & 0x3F)));
  } else {
    out.push_back(static_cast<char>(0xF0 | (code >> 18)));
    out.push_back(static_cast<char>(0x80 | ((code >> 12) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | ((code >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (code & 0x3F)));
  }
}

class Reader {
 public:
  explicit Reader(std::string_view text) : text_(text) {}

  Result<JsonValue> document() {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // a UTF-8 byte order mark
    JsonValue root;
    if (!value(root, 0)) return error();
    skip_space();
    if (pos_ != text_.size()) return fail("unexpected content after the document");
    return root;
  }

 private:
  Status error() const {
    return parse_error("invalid JSON at byte " + std::to_string(pos_) + ": " + problem_);
  }
  Status fail(const char* problem) {
    problem_ = problem;
    return error();
  }
  bool refuse(const char* problem) {
    problem_ = problem;
    return false;
  }

  void skip_space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                   text_[pos_] == '\n' || text_[pos_] == '\r')) {
      ++pos_;
    }
  }
  bool consume(std::string_view word) {
    if (text_.substr(pos_, word.size()) != word) return false;
    pos_ += word.size();
    return true;
  }

  bool value(JsonValue& out, int depth) {
    if (depth > kMaxJsonDepth) return refuse("nested too deeply");
    if (++values_ > kMaxJsonValues) return refuse("too many values");
    skip_space();
    if (pos_ >= text_.size()) return refuse("unexpected end");
    const char c = text_[pos_];
    if (c == '{') return object(out, depth);
    if (c == '[') return array(out, depth);
    if (c == '"') {
      out.kind = JsonValue::Kind::kString;
      ++pos_;
      return string(out.text);
    }
    if (consume("true")) {
      out.kind = JsonValue::Kind::kBool;
      out.boolean = true;
      return true;
    }
    if (consume("false")) {
      out.kind = JsonValue::Kind::kBool;
      return true;
    }
    if (consume("null")) return true;
    return number(out);
  }

  // Consumes `c` (after spaces) when it comes next.
  bool consume_char(char c) {
    skip_space();
    if (pos_ >= text_.size() || text_[pos_] != c) return false;
    ++pos_;
    return true;
  }

  bool object(JsonValue& out, int depth) {
    out.kind = JsonValue::Kind::kObject;
    ++pos_;
    if (consume_char('}')) return true;
    do {
      if (!consume_char('"')) return refuse("expected a member name");
      std::string key;
      if (!string(key)) return false;
      if (!consume_char(':')) return refuse("expected ':'");
      out.keys.push_back(std::move(key));
      out.items.emplace_back();
      if (!value(out.items.back(), depth + 1)) return false;
    } while (consume_char(','));
    if (!consume_char('}')) return refuse("expected ',' or '}'");
    std::vector<std::string_view> sorted(out.keys.begin(), out.keys.end());
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
      return refuse("an object has a duplicate member name");
    }
    return true;
  }

  bool array(JsonValue& out, int depth) {
    out.kind = JsonValue::Kind::kArray;
    ++pos_;
    if (consume_char(']')) return true;
    do {
      out.items.emplace_back();
      if (!value(out.items.back(), depth + 1)) return false;
    } while (consume_char(','));
    return consume_char(']') || refuse("expected ',' or ']'");
  }

  // Four hex digits of a \u escape.
  bool hex4(std::uint32_t& code) {
    if (pos_ + 4 > text_.size()) return refuse("truncated \\u escape");
    code = 0;
    for (int i = 0; i < 4; ++i) {
      const int d = hex_digit(text_[pos_++]);
      if (d < 0) return refuse("invalid \\u escape");
      code = code * 16 + static_cast<std::uint32_t>(d);
    }
    return true;
  }

  // Decodes the string whose opening quote was consumed; leaves pos_ after the closing quote.
  bool string(std::string& out) {
    while (pos_ < text_.size()) {
      const char c = text_[pos_++];
      if (c == '"') return true;
      if (static_cast<unsigned char>(c) < 0x20) return refuse("control character in a string");
      if (c != '\\') {
        out.push_back(c);
        continue;
      }
      if (pos_ >= text_.size()) break;
      const char e = text_[pos_++];
      if (const std::size_t k = kEscapeLetters.find(e); k != std::string_view::npos) {
        out.push_back(kEscapedChars[k]);
        continue;
      }
      if (e != 'u') return refuse("invalid escape in a string");
      std::uint32_t code = 0;
      if (!hex4(code)) return false;
      if (code >= 0xD800 && code < 0xDC00) {
        std::uint32_t low = 0;
        if (!consume("\\u") || !hex4(low) || low < 0xDC00 || low >= 0xE000) {
          return refuse("unpaired surrogate in a \\u escape");
        }
        code = 0x10000 + ((code - 0xD800) << 10) + (low - 0xDC00);
      } else if (code >= 0xDC00 && code < 0xE000) {
        return refuse("unpaired surrogate in a \\u escape");
      }
      append_utf8(out, code);
    }
    return refuse("unterminated string");
  }

  // -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)?
  bool number(JsonValue& out) {
    const std::size_t start = pos_;
    const auto digits = [this] {
      const std::size_t from = pos_;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
      return pos_ - from;
    };
    if (pos_ < text_.size() && text_[pos_] == '-') ++pos_;
    const std::size_t int_start = pos_;
    const std::size_t int_digits = digits();
    if (int_digits == 0 || (int_digits > 1 && text_[int_start] == '0')) {
      pos_ = start;
      return refuse("invalid value");
    }
    bool integral = true;
    if (pos_ < text_.size() && text_[pos_] == '.') {
      ++pos_;
      if (digits() == 0) return refuse("invalid number");
      integral = false;
    }
    if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
      if (digits() == 0) return refuse("invalid number");
      integral = false;
    }
    const char* first = text_.data() + start;
    const char* last = text_.data() + pos_;
    out.kind = JsonValue::Kind::kNumber;
    if (integral) {
      std::int64_t i = 0;
      const auto [end, ec] = std::from_chars(first, last, i);
      if (ec == std::errc() && end == last) out.integer = i;
    }
    const auto [end, ec] = std::from_chars(first, last, out.number);
    if (ec == std::errc::result_out_of_range) {
      return refuse("number out of range");
    }
    return ec == std::errc() || refuse("invalid number");
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t values_ = 0;
  const char* problem_ = "";
};

}  // namespace

const JsonValue* JsonValue::find(std::string_view key) const {
  if (kind != Kind::kObject) return nullptr;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (keys[i] == key) return &items[i];
  }
  return nullptr;
}

Result<std::uint64_t> size_member(const JsonValue& object, std::string_view key,
                                  const std::string& what, std::optional<std::uint64_t> fallback) {
  const JsonValue* member = object.find(key);
  if (member == nullptr) {
    if (fallback) return *fallback;
    return parse_error(what + " has no '" + std::string(key) + "'");
  }
  if (!member->integer || *member->integer < 0 || *member->integer > kMaxJsonSize) {
    return parse_error(what + " has an invalid '" + std::string(key) + "'");
  }
  return static_cast<std::uint64_t>(*member->integer);
}

Result<std::optional<std::vector<double>>> numbers_member(const JsonValue& object,
                                                          std::string_view key, std::size_t count,
                                                          const std::string& what) {
  const JsonValue* member = object.find(key);
  if (member == nullptr) return std::optional<std::vector<double>>();
  if (!member->is_array() || member->items.size() != count) {
    return parse_error(what + " has a '" + std::string(key) + "' that is not " +
                       std::to_string(count) + " numbers");
  }
  std::vector<double> out;
  for (const JsonValue& item : member->items) {
    if (item.kind != JsonValue::Kind::kNumber) {
      return parse_error(what + " has a '" + std::string(key) + "' that is not all numbers");
    }
    out.push_back(item.number);
  }
  return std::optional<std::vector<double>>(std::move(out));
}

Result<std::span<const JsonValue>> array_member(const JsonValue& object, std::string_view key,
                                                const std::string& what) {
  const JsonValue* member = object.find(key);
  if (member == nullptr) return std::span<const JsonValue>();
  if (!member->is_array()) {
    return parse_error(what + " has a '" + std::string(key) + "' that is not an array");
  }
  return std::span<const JsonValue>(member->items);
}

Result<JsonValue> read_json(std::string_view text) { return Reader(text).document(); }

}  // namespace tp::detail
