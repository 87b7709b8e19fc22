#include "core/io/json_file.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"

namespace omni::io {
namespace {
std::string join(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

// Builds the document like nlohmann's own DOM parser, and knows at every moment the dotted path
// of the value being read ("frames[3].pan_deg"), so that an error inside the lexer (a number
// out of range, error 406, which nlohmann reports without a position when it throws) names the
// field and the byte. Nesting is bounded: nlohmann's dump() and our checks recurse.
class PathSax {
 public:
  using json = nlohmann::json;
  explicit PathSax(json& root) : root_(root) {}

  bool null() { return put(nullptr); }
  bool boolean(bool v) { return put(v); }
  bool number_integer(json::number_integer_t v) { return put(v); }
  bool number_unsigned(json::number_unsigned_t v) { return put(v); }
  bool number_float(json::number_float_t v, const json::string_t&) { return put(v); }
  bool string(json::string_t& v) { return put(std::move(v)); }
  bool binary(json::binary_t& v) { return put(json::binary(std::move(v))); }
  bool start_object(std::size_t) { return open(json::object()); }
  bool start_array(std::size_t) { return open(json::array()); }
  bool key(json::string_t& k) {
    open_.back().key = k;
    return true;
  }
  bool end_object() {
    open_.pop_back();
    return true;
  }
  bool end_array() { return end_object(); }
  bool parse_error(std::size_t position, const std::string& last_token, const json::exception& e) {
    error_byte_ = position;
    error_token_ = last_token.size() > 40 ? last_token.substr(0, 40) + "..." : last_token;
    error_id_ = e.id;
    error_what_ = e.what();
    error_path_ = path();
    return false;
  }

  /// The dotted path of the value about to be read, in JsonFile's field syntax.
  std::string path() const {
    std::string p;
    for (std::size_t k = 0; k < open_.size(); ++k) {
      const Open& o = open_[k];
      if (o.node->is_array()) {
        // An array holding an open child is reading that child (its last element); the innermost
        // one is about to read its next element.
        const std::size_t reading = o.node->size() - (k + 1 < open_.size() ? 1 : 0);
        p += "[" + std::to_string(reading) + "]";
      } else {
        p += (p.empty() ? "" : ".") + o.key;
      }
    }
    return p;
  }

  static constexpr std::size_t kMaxDepth = 256;
  bool too_deep = false;
  std::size_t error_byte_ = 0;
  int error_id_ = 0;
  std::string error_token_, error_what_, error_path_;

 private:
  struct Open {
    json* node;
    std::string key;  // objects: the key whose value comes next
  };

  // Places `v` where the next value goes; returns where it now lives.
  json* place(json&& v) {
    if (open_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    json& parent = *open_.back().node;
    if (parent.is_array()) {
      parent.push_back(std::move(v));
      return &parent.back();
    }
    json& slot = parent[open_.back().key];
    slot = std::move(v);
    return &slot;
  }
  bool put(json&& v) {
    place(std::move(v));
    return true;
  }
  bool open(json&& container) {
    if (open_.size() >= kMaxDepth) {
      too_deep = true;
      error_path_ = path();
      return false;
    }
    json* node = place(std::move(container));
    open_.push_back({node, ""});
    return true;
  }

  json& root_;
  std::vector<Open> open_;
};

// The value at the dotted path `key` below `node`, or null when a part is missing; then
// `*missing_end` is the length of the key up to the end of the first missing part (the field a
// message names).
const nlohmann::json* find_dotted(const nlohmann::json& node, const std::string& key,
                                  size_t* missing_end) {
  const nlohmann::json* cur = &node;
  size_t start = 0;
  while (true) {
    const size_t dot = key.find('.', start);
    const std::string part =
        key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!cur->is_object() || !cur->contains(part)) {
      *missing_end = dot == std::string::npos ? key.size() : dot;
      return nullptr;
    }
    cur = &(*cur)[part];
    if (dot == std::string::npos) return cur;
    start = dot + 1;
  }
}

}  // namespace

nlohmann::json parse_json(const std::string& name, const std::string& text) {
  nlohmann::json root;
  PathSax sax(root);
  bool ok = false;
  try {
    ok = nlohmann::json::sax_parse(text, &sax);
  } catch (const nlohmann::json::exception& e) {
    // sax_parse reports its errors through parse_error(); this is a safety net.
    throw FormatError(name, sax.path(), std::string("not valid JSON: ") + e.what());
  }
  if (ok) return root;
  if (sax.too_deep) {
    throw FormatError(name, sax.error_path_,
                      "nested deeper than " + std::to_string(PathSax::kMaxDepth) + " levels");
  }
  if (sax.error_id_ == 406) {  // out_of_range: a number the lexer read but a double cannot hold
    throw FormatError(name, sax.error_path_,
                      "number " + sax.error_token_ + " at byte " + std::to_string(sax.error_byte_) +
                          " is out of range (a double holds magnitudes up to about 1.8e308)");
  }
  throw FormatError(
      name, sax.error_path_,
      "not valid JSON at byte " + std::to_string(sax.error_byte_) + ": " + sax.error_what_);
}

JsonFile JsonFile::load(const std::string& path, const std::string& format, int version) {
  const std::string text = read_file(path);
  if (text.empty()) throw FormatError(path, "", "file is empty");
  JsonFile f(path, parse_json(path, text));
  if (!f.root_.is_object()) f.fail("", "expected a JSON object at the top level");
  const std::string got = f.string(f.root_, "format");
  if (got != format) f.fail("format", "expected \"" + format + "\", got \"" + got + "\"");
  const int v = f.integer(f.root_, "version");
  if (v != version) {
    f.fail("version", "this build reads version " + std::to_string(version) +
                          ", the file is version " + std::to_string(v));
  }
  return f;
}

void JsonFile::fail(const std::string& field, const std::string& what) const {
  throw FormatError(path_, field, what);
}

bool JsonFile::has(const nlohmann::json& node, const std::string& key) const {
  size_t missing_end = 0;
  return find_dotted(node, key, &missing_end) != nullptr;
}

const nlohmann::json& JsonFile::at(const nlohmann::json& node, const std::string& key,
                                   const std::string& where) const {
  size_t missing_end = 0;
  const nlohmann::json* v = find_dotted(node, key, &missing_end);
  if (!v) fail(join(where, key.substr(0, missing_end)), "missing");
  return *v;
}

double JsonFile::number(const nlohmann::json& node, const std::string& key,
                        const std::string& where) const {
  const nlohmann::json& v = at(node, key, where);
  if (!v.is_number()) fail(join(where, key), "expected a number, got " + brief(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(join(where, key), "expected a finite number");
  return d;
}

double JsonFile::number_or(const nlohmann::json& node, const std::string& key, double fallback,
                           const std::string& where) const {
  return has(node, key) ? number(node, key, where) : fallback;
}

int JsonFile::integer(const nlohmann::json& node, const std::string& key,
                      const std::string& where) const {
  const nlohmann::json& v = at(node, key, where);
  if (!v.is_number_integer()) fail(join(where, key), "expected an integer, got " + brief(v));
  const bool fits = v.is_number_unsigned()
                        ? v.get<std::uint64_t>() <= std::numeric_limits<int>::max()
                        : v.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
                              v.get<std::int64_t>() <= std::numeric_limits<int>::max();
  if (!fits) fail(join(where, key), "integer " + v.dump() + " is out of range");
  return v.get<int>();
}

std::string JsonFile::string(const nlohmann::json& node, const std::string& key,
                             const std::string& where) const {
  const nlohmann::json& v = at(node, key, where);
  if (!v.is_string()) fail(join(where, key), "expected a string, got " + brief(v));
  return v.get<std::string>();
}

Eigen::Vector3d JsonFile::vec3(const nlohmann::json& node, const std::string& key,
                               const std::string& where) const {
  const nlohmann::json& v = at(node, key, where);
  if (!v.is_array() || v.size() != 3) fail(join(where, key), "expected an array of 3 numbers");
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) {
      fail(join(where, key) + "[" + std::to_string(i) + "]", "expected a finite number");
    }
    out[i] = v[i].get<double>();
  }
  return out;
}

std::string brief(const nlohmann::json& value) {
  if (value.is_object()) return "an object";
  if (value.is_array()) return "an array of " + std::to_string(value.size());
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 40) + "...";
  return text;
}

nlohmann::json make_document(const std::string& format, int version) {
  return nlohmann::json{{"format", format}, {"version", version}};
}

}  // namespace omni::io
