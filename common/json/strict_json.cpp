#include "json/strict_json.hpp"

#include <cmath>
#include <istream>

namespace adh::json_io {
namespace {
using nlohmann::json;

// Builds the document as nlohmann's own DOM parser does, with an explicit stack (no recursion),
// and knows at every event the JSON pointer of the value being read.
class StrictSax final : public nlohmann::json_sax<json> {
 public:
  StrictSax(StrictJson& out, std::size_t max_depth) : out_(out), max_depth_(max_depth) {}

  bool null() override { return place(nullptr); }
  bool boolean(bool v) override { return place(v); }
  bool number_integer(number_integer_t v) override { return place(v); }
  bool number_unsigned(number_unsigned_t v) override { return place(v); }
  bool number_float(number_float_t v, const string_t& text) override {
    // nlohmann reads 1e400 as inf: a number a double cannot hold is the client's mistake.
    if (!std::isfinite(v)) fault(JsonFault::non_finite, pointer_here(), "number '" + text + "' is outside the range of a double");
    return place(v);
  }
  bool string(string_t& v) override { return place(std::move(v)); }
  bool binary(binary_t&) override { return false; }  // not produced by the JSON lexer

  bool start_object(std::size_t) override { return open(json::object()); }
  bool start_array(std::size_t) override { return open(json::array()); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }

  bool key(string_t& k) override {
    // Last-wins would silently drop what the client meant; name the key instead.
    if (stack_.back()->contains(k))
      fault(JsonFault::duplicate_key, container_pointer() + "/" + json_pointer_escape(k), "duplicate key '" + k + "'");
    key_ = std::move(k);
    return true;
  }

  bool parse_error(std::size_t byte, const std::string&, const nlohmann::detail::exception& e) override {
    // nlohmann's lexer reports a number no double can hold (1e400, 400 digits) as out_of_range 406.
    if (e.id == 406) fault(JsonFault::non_finite, pointer_here(), "number is outside the range of a double");
    else fault(JsonFault::syntax, "", "byte " + std::to_string(byte) + ": " + e.what());
    return false;
  }

 private:
  bool open(json empty) {
    if (stack_.size() >= max_depth_) {
      fault(JsonFault::too_deep, pointer_here(),
            "nested deeper than " + std::to_string(max_depth_) + " levels of objects and arrays");
      return false;  // stops the parser here: nothing deeper is read
    }
    stack_.push_back(slot(std::move(empty)));
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }
  bool place(json v) {
    slot(std::move(v));
    return true;
  }
  // Stores v where the parser is (array end, object member, or the root) and returns it.
  json* slot(json v) {
    if (stack_.empty()) {
      out_.doc = std::move(v);
      return &out_.doc;
    }
    json& top = *stack_.back();
    if (top.is_array()) {
      top.push_back(std::move(v));
      return &top.back();
    }
    json& member = top[key_];
    member = std::move(v);
    return &member;
  }
  // The pointer of the value about to be placed (computed only when there is a fault).
  std::string pointer_here() const {
    if (stack_.empty()) return "";
    const json& top = *stack_.back();
    return container_pointer() + "/" + (top.is_array() ? std::to_string(top.size()) : json_pointer_escape(key_));
  }
  // The pointer of the innermost open object or array.
  std::string container_pointer() const {
    std::string p;
    for (std::size_t i = 0; i + 1 < stack_.size(); ++i) {
      const json& level = *stack_[i];
      p += "/" + (level.is_array() ? std::to_string(level.size() - 1) : json_pointer_escape(member_key_of(level, *stack_[i + 1])));
    }
    return p;
  }
  // The key under which `child` sits in `parent` (a linear scan; only on a fault).
  static std::string member_key_of(const json& parent, const json& child) {
    for (auto it = parent.begin(); it != parent.end(); ++it)
      if (&it.value() == &child) return it.key();
    return "";
  }
  void fault(JsonFault kind, std::string pointer, std::string message) {
    if (out_.fault == JsonFault::none) out_.fault = kind;
    if (out_.errors.size() < kMaxFieldErrors) out_.errors.push_back({std::move(pointer), std::move(message)});
  }

  StrictJson& out_;
  std::size_t max_depth_;
  std::vector<json*> stack_;  // the open objects and arrays, outermost first
  std::string key_;           // the key of the member being read in the innermost object
};

template <class Input>
StrictJson parse_with_limits(Input&& input, std::size_t max_depth) {
  StrictJson out;
  StrictSax sax(out, max_depth);
  const bool complete = json::sax_parse(std::forward<Input>(input), &sax, nlohmann::json::input_format_t::json, true);
  if (!complete && out.fault == JsonFault::none) {
    out.fault = JsonFault::syntax;
    out.errors.push_back({"", "incomplete JSON document"});
  }
  if (out.fault != JsonFault::none) out.doc = nullptr;
  return out;
}

}  // namespace

std::string json_pointer_escape(std::string_view token) {
  std::string out;
  for (char c : token) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

StrictJson parse_strict_json(std::string_view text, std::size_t max_depth) { return parse_with_limits(text, max_depth); }

StrictJson parse_strict_json(std::istream& in, std::size_t max_depth) { return parse_with_limits(in, max_depth); }

json read_json(std::string_view text, const std::string& source, std::size_t max_depth) {
  StrictJson parsed = parse_strict_json(text, max_depth);
  if (parsed.fault == JsonFault::none) return std::move(parsed.doc);
  const api::FieldError& first = parsed.errors.front();
  throw JsonReadError(source + ": " + (first.pointer.empty() ? std::string() : "at " + first.pointer + ": ") + first.message,
                      parsed.fault);
}

}  // namespace adh::json_io
