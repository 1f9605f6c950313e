// The JSON parser of json.h: recursive descent over RFC 8259 text.
#include "io/mesh/json.h"

#include <charconv>
#include <cmath>
#include <string>
#include <string_view>
#include <system_error>

#include "core/text.h"

namespace lsvdag::detail {
namespace {

constexpr int kMaxJsonDepth = 64;
constexpr uint64_t kMaxJsonValues = uint64_t(1) << 23;

// A recursive-descent parser of RFC 8259 JSON, with a depth limit.
class JsonParser {
 public:
  JsonParser(const char* data, size_t size, size_t fileOffset, const std::string& name)
      : p_(data), n_(size), offset_(fileOffset), name_(name) {}

  Status parse(Json* out) {
    skipSpace();
    LSVDAG_RETURN_IF_ERROR(value(out, 0));
    skipSpace();
    if (i_ != n_) return error("unexpected " + what() + " after the top-level value");
    return Status::ok();
  }

 private:
  Status error(const std::string& what) const {
    return invalidInput(name_ + ": malformed JSON at byte " + std::to_string(offset_ + i_) + ": " +
                        what);
  }
  std::string what() const {
    if (i_ >= n_) return "end of text";
    return "character " + quoted(std::string_view(p_ + i_, 1));
  }
  void skipSpace() {
    while (i_ < n_ && (p_[i_] == ' ' || p_[i_] == '\t' || p_[i_] == '\n' || p_[i_] == '\r')) ++i_;
  }
  bool literal(std::string_view word) {
    if (n_ - i_ < word.size() || std::string_view(p_ + i_, word.size()) != word) return false;
    i_ += word.size();
    return true;
  }

  Status value(Json* out, int depth) {
    if (++values_ > kMaxJsonValues) {
      return outOfRange(name_ + ": the JSON holds more than " + std::to_string(kMaxJsonValues) +
                        " values");
    }
    if (i_ >= n_) return error("expected a value, found the end of text");
    const char c = p_[i_];
    if (c == '{' || c == '[') {
      if (depth >= kMaxJsonDepth) {
        return error("nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
      }
      return c == '{' ? object(out, depth + 1) : array(out, depth + 1);
    }
    if (c == '"') {
      out->kind = Json::Kind::kString;
      return string(&out->text);
    }
    if (c == '-' || (c >= '0' && c <= '9')) return number(out);
    if (literal("true") || literal("false")) {
      out->kind = Json::Kind::kBool;
      out->boolean = c == 't';
      return Status::ok();
    }
    if (literal("null")) return Status::ok();
    return error("expected a value, found " + what());
  }

  Status object(Json* out, int depth) {
    out->kind = Json::Kind::kObject;
    ++i_;
    skipSpace();
    if (i_ < n_ && p_[i_] == '}') {
      ++i_;
      return Status::ok();
    }
    while (true) {
      skipSpace();
      if (i_ >= n_ || p_[i_] != '"') return error("expected a member name, found " + what());
      std::string key;
      LSVDAG_RETURN_IF_ERROR(string(&key));
      skipSpace();
      if (i_ >= n_ || p_[i_] != ':') return error("expected ':', found " + what());
      ++i_;
      skipSpace();
      out->members.emplace_back(std::move(key), Json());
      LSVDAG_RETURN_IF_ERROR(value(&out->members.back().second, depth));
      skipSpace();
      if (i_ < n_ && p_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < n_ && p_[i_] == '}') {
        ++i_;
        return Status::ok();
      }
      return error("expected ',' or '}', found " + what());
    }
  }

  Status array(Json* out, int depth) {
    out->kind = Json::Kind::kArray;
    ++i_;
    skipSpace();
    if (i_ < n_ && p_[i_] == ']') {
      ++i_;
      return Status::ok();
    }
    while (true) {
      skipSpace();
      out->items.emplace_back();
      LSVDAG_RETURN_IF_ERROR(value(&out->items.back(), depth));
      skipSpace();
      if (i_ < n_ && p_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < n_ && p_[i_] == ']') {
        ++i_;
        return Status::ok();
      }
      return error("expected ',' or ']', found " + what());
    }
  }

  static int hex(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }

  Status hex4(uint32_t* v) {
    if (n_ - i_ < 4) return error("a \\u escape cut short");
    *v = 0;
    for (int k = 0; k < 4; ++k) {
      const int h = hex(p_[i_ + k]);
      if (h < 0) return error("a \\u escape with a non-hex digit");
      *v = *v << 4 | uint32_t(h);
    }
    i_ += 4;
    return Status::ok();
  }

  static void appendUtf8(std::string* s, uint32_t cp) {
    if (cp < 0x80) {
      s->push_back(char(cp));
    } else if (cp < 0x800) {
      s->push_back(char(0xC0 | cp >> 6));
      s->push_back(char(0x80 | (cp & 0x3F)));
    } else if (cp < 0x10000) {
      s->push_back(char(0xE0 | cp >> 12));
      s->push_back(char(0x80 | (cp >> 6 & 0x3F)));
      s->push_back(char(0x80 | (cp & 0x3F)));
    } else {
      s->push_back(char(0xF0 | cp >> 18));
      s->push_back(char(0x80 | (cp >> 12 & 0x3F)));
      s->push_back(char(0x80 | (cp >> 6 & 0x3F)));
      s->push_back(char(0x80 | (cp & 0x3F)));
    }
  }

  Status string(std::string* out) {
    ++i_;  // the opening quote
    while (true) {
      const size_t start = i_;
      while (i_ < n_ && p_[i_] != '"' && p_[i_] != '\\' &&
             static_cast<unsigned char>(p_[i_]) >= 0x20)
        ++i_;
      out->append(p_ + start, i_ - start);
      if (i_ >= n_) return error("a string not closed before the end of text");
      const char c = p_[i_];
      if (c == '"') {
        ++i_;
        return Status::ok();
      }
      if (c != '\\') return error("a control character in a string");
      if (++i_ >= n_) return error("an escape cut short");
      const char e = p_[i_++];
      switch (e) {
        case '"':
        case '\\':
        case '/':
          out->push_back(e);
          break;
        case 'b':
          out->push_back('\b');
          break;
        case 'f':
          out->push_back('\f');
          break;
        case 'n':
          out->push_back('\n');
          break;
        case 'r':
          out->push_back('\r');
          break;
        case 't':
          out->push_back('\t');
          break;
        case 'u': {
          uint32_t cp = 0;
          LSVDAG_RETURN_IF_ERROR(hex4(&cp));
          if (cp >= 0xD800 && cp < 0xDC00 && n_ - i_ >= 2 && p_[i_] == '\\' && p_[i_ + 1] == 'u') {
            i_ += 2;
            uint32_t low = 0;
            LSVDAG_RETURN_IF_ERROR(hex4(&low));
            if (low < 0xDC00 || low >= 0xE000) return error("a lone UTF-16 surrogate");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
          } else if (cp >= 0xD800 && cp < 0xE000) {
            return error("a lone UTF-16 surrogate");
          }
          appendUtf8(out, cp);
          break;
        }
        default:
          i_ -= 1;
          return error("an unknown escape \\" + quoted(std::string_view(&e, 1)));
      }
    }
  }

  Status number(Json* out) {
    const size_t start = i_;
    if (p_[i_] == '-') ++i_;
    auto digits = [&] {
      const size_t from = i_;
      while (i_ < n_ && p_[i_] >= '0' && p_[i_] <= '9') ++i_;
      return i_ - from;
    };
    if (i_ < n_ && p_[i_] == '0') {
      ++i_;
    } else if (digits() == 0) {
      return error("a number without digits");
    }
    if (i_ < n_ && p_[i_] == '.') {
      ++i_;
      if (digits() == 0) return error("a number without digits after '.'");
    }
    if (i_ < n_ && (p_[i_] == 'e' || p_[i_] == 'E')) {
      ++i_;
      if (i_ < n_ && (p_[i_] == '+' || p_[i_] == '-')) ++i_;
      if (digits() == 0) return error("a number without exponent digits");
    }
    out->kind = Json::Kind::kNumber;
    const auto r = std::from_chars(p_ + start, p_ + i_, out->number);
    if (r.ec == std::errc::result_out_of_range) {
      // Huge magnitudes become infinite, tiny ones zero; the checks below refuse
      // what they cannot use.
      out->number = p_[start] == '-' ? -HUGE_VAL : HUGE_VAL;
      for (size_t k = start; k < i_; ++k) {
        if (p_[k] == 'e' || p_[k] == 'E') {
          if (k + 1 < i_ && p_[k + 1] == '-') out->number = 0;
          break;
        }
      }
    } else if (r.ec != std::errc() || r.ptr != p_ + i_) {
      return error("a number that does not parse");
    }
    return Status::ok();
  }

  const char* p_;
  size_t n_;
  size_t i_ = 0;
  size_t offset_;
  const std::string& name_;
  uint64_t values_ = 0;
};

}  // namespace

Status parseJson(const char* data, size_t size, size_t fileOffset, const std::string& name,
                 Json* out) {
  return JsonParser(data, size, fileOffset, name).parse(out);
}

}  // namespace lsvdag::detail
