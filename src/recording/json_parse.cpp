// parse_json_text: nlohmann's parser, with the key path of the value being
// read kept for the errors the parser raises inside a value.
#include "recording/json_util.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace probeless {

using nlohmann::json;

namespace {

// Builds the document like json::parse, and keeps the key path of the value
// being read ("camera.fx", "pose.R_world_from_camera[3]"), so that errors the
// parser raises inside a value (a number that overflows a double) can say
// where they are.
class KeyPathSax {
 public:
  explicit KeyPathSax(json& doc) : dom_(doc, true) {}

  bool null() {
    return value([&] { return dom_.null(); });
  }
  bool boolean(bool v) {
    return value([&] { return dom_.boolean(v); });
  }
  bool number_integer(json::number_integer_t v) {
    return value([&] { return dom_.number_integer(v); });
  }
  bool number_unsigned(json::number_unsigned_t v) {
    return value([&] { return dom_.number_unsigned(v); });
  }
  bool number_float(json::number_float_t v, const json::string_t& s) {
    return value([&] { return dom_.number_float(v, s); });
  }
  bool string(json::string_t& v) {
    return value([&] { return dom_.string(v); });
  }
  bool binary(json::binary_t& v) {
    return value([&] { return dom_.binary(v); });
  }
  bool start_object(std::size_t n) {
    value_starts();
    levels_.push_back({false, "", 0});
    return dom_.start_object(n);
  }
  bool key(json::string_t& k) {
    levels_.back().key = k;
    return dom_.key(k);
  }
  bool end_object() {
    levels_.pop_back();
    return dom_.end_object();
  }
  bool start_array(std::size_t n) {
    value_starts();
    levels_.push_back({true, "", 0});
    return dom_.start_array(n);
  }
  bool end_array() {
    levels_.pop_back();
    return dom_.end_array();
  }
  bool parse_error(std::size_t position, const std::string&, const json::exception& ex) {
    error_ = ex.what();
    error_position_ = position;
    error_is_syntax_ = dynamic_cast<const json::parse_error*>(&ex) != nullptr;
    error_path_ = path();
    return false;
  }

  const std::string& error() const { return error_; }
  std::size_t error_position() const { return error_position_; }
  bool error_is_syntax() const { return error_is_syntax_; }
  const std::string& error_path() const { return error_path_; }

 private:
  struct Level {
    bool array;
    std::string key;    // objects: the key being read
    std::size_t count;  // arrays: values started so far
  };

  void value_starts() {
    if (!levels_.empty() && levels_.back().array) ++levels_.back().count;
  }
  template <class Forward>
  bool value(Forward forward) {
    value_starts();
    return forward();
  }
  // The innermost array's element is the one being read (not yet counted);
  // arrays further out are inside their last started element.
  std::string path() const {
    std::string out;
    for (std::size_t i = 0; i < levels_.size(); ++i) {
      const Level& l = levels_[i];
      if (l.array) {
        const std::size_t index = i + 1 == levels_.size() ? l.count : l.count - 1;
        out += "[" + std::to_string(index) + "]";
      } else if (!l.key.empty()) {
        out += (out.empty() ? "" : ".") + l.key;
      }
    }
    return out;
  }

  nlohmann::detail::json_sax_dom_parser<json> dom_;
  std::vector<Level> levels_;
  std::string error_, error_path_;
  std::size_t error_position_ = 0;
  bool error_is_syntax_ = false;
};

}  // namespace

json parse_json_text(const std::string& text, const std::string& file, int base_line) {
  json doc;
  KeyPathSax sax(doc);
  if (json::sax_parse(text, &sax)) return doc;
  // The error's 1-based byte offset; count newlines before it.
  const auto upto = std::min<std::size_t>(sax.error_position(), text.size());
  const int line = base_line +
                   static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(upto), '\n')) +
                   (base_line > 0 ? 0 : 1);
  std::string msg = sax.error();
  // nlohmann's message starts with "[json.exception.parse_error.101] "; keep the explanation.
  if (const auto pos = msg.find("] "); pos != std::string::npos) msg = msg.substr(pos + 2);
  if (sax.error_is_syntax() || sax.error_path().empty()) throw InputError(file, line, "invalid JSON: " + msg);
  throw InputError(file, line, sax.error_path() + ": " + msg);
}

}  // namespace probeless
