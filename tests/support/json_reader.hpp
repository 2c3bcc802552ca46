// A small JSON reader for the tests, written apart from trigrasp's writer (report/json.hpp) so
// that a test reads back what a user's parser would. Strict enough for the writer's output:
// objects, arrays, strings (with the escapes the writer uses), numbers, true, false, null.
#pragma once

#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace trigrasp::test {

struct Json {
  enum class Type { Null, Bool, Number, String, Array, Object } type = Type::Null;
  bool boolean = false;
  double number = 0.0;
  std::string string;
  std::vector<Json> array;
  std::map<std::string, Json> object;

  const Json& operator[](const std::string& key) const {
    const auto it = object.find(key);
    if (type != Type::Object || it == object.end()) throw std::runtime_error("JSON: no key '" + key + "'");
    return it->second;
  }
  const Json& operator[](std::size_t i) const {
    if (type != Type::Array || i >= array.size()) throw std::runtime_error("JSON: no element " + std::to_string(i));
    return array[i];
  }
  bool has(const std::string& key) const { return type == Type::Object && object.count(key) > 0; }
  std::size_t size() const { return type == Type::Array ? array.size() : object.size(); }
};

namespace detail {
class JsonParser {
 public:
  explicit JsonParser(const std::string& text) : s_(text) {}
  Json parse() {
    Json v = value();
    skip();
    if (i_ != s_.size()) fail("text after the value");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw std::runtime_error("JSON: " + what + " at " + std::to_string(i_)); }
  void skip() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t' || s_[i_] == '\r')) ++i_;
  }
  bool eat(char c) {
    skip();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!eat(c)) fail(std::string("expected '") + c + "'");
  }
  Json value() {
    skip();
    if (i_ >= s_.size()) fail("unexpected end");
    Json v;
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      v.type = Json::Type::Object;
      if (eat('}')) return v;
      do {
        skip();
        const std::string key = string_literal();
        expect(':');
        v.object[key] = value();
      } while (eat(','));
      expect('}');
    } else if (c == '[') {
      ++i_;
      v.type = Json::Type::Array;
      if (eat(']')) return v;
      do v.array.push_back(value());
      while (eat(','));
      expect(']');
    } else if (c == '"') {
      v.type = Json::Type::String;
      v.string = string_literal();
    } else if (s_.compare(i_, 4, "true") == 0 || s_.compare(i_, 5, "false") == 0) {
      v.type = Json::Type::Bool;
      v.boolean = s_[i_] == 't';
      i_ += v.boolean ? 4 : 5;
    } else if (s_.compare(i_, 4, "null") == 0) {
      i_ += 4;
    } else {
      const char* begin = s_.c_str() + i_;
      char* end = nullptr;
      v.type = Json::Type::Number;
      v.number = std::strtod(begin, &end);
      if (end == begin) fail("not a value");
      i_ += static_cast<std::size_t>(end - begin);
    }
    return v;
  }
  std::string string_literal() {
    if (i_ >= s_.size() || s_[i_] != '"') fail("expected a string");
    ++i_;
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (c == '\\') {
        if (i_ >= s_.size()) fail("unfinished escape");
        c = s_[i_++];
        if (c == 'n') c = '\n';
        else if (c == 't') c = '\t';
        else if (c == 'u') {
          if (i_ + 4 > s_.size()) fail("short \\u escape");
          out += "\\u" + s_.substr(i_, 4);  // kept as written: the tests compare ASCII names
          i_ += 4;
          continue;
        }
      }
      out += c;
    }
    if (i_ >= s_.size()) fail("unterminated string");
    ++i_;
    return out;
  }
  const std::string& s_;
  std::size_t i_ = 0;
};
}  // namespace detail

inline Json parse_json(const std::string& text) { return detail::JsonParser(text).parse(); }

}  // namespace trigrasp::test
