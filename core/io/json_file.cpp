#include "core/io/json_file.hpp"

#include <cmath>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"

namespace omni::io {
namespace {
std::string join(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}
}  // namespace

JsonFile JsonFile::load(const std::string& path, const std::string& format, int version) {
  const std::string text = read_file(path);
  if (text.empty()) throw FormatError(path, "", "file is empty");
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw FormatError(path, "",
                      "not valid JSON at byte " + std::to_string(e.byte) + ": " + e.what());
  }
  JsonFile f(path, std::move(root));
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
  const nlohmann::json* cur = &node;
  size_t start = 0;
  while (true) {
    const size_t dot = key.find('.', start);
    const std::string part =
        key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!cur->is_object() || !cur->contains(part)) return false;
    cur = &(*cur)[part];
    if (dot == std::string::npos) return true;
    start = dot + 1;
  }
}

const nlohmann::json& JsonFile::at(const nlohmann::json& node, const std::string& key,
                                   const std::string& where) const {
  const nlohmann::json* cur = &node;
  size_t start = 0;
  while (true) {
    const size_t dot = key.find('.', start);
    const std::string part =
        key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!cur->is_object() || !cur->contains(part)) {
      fail(join(where, key.substr(0, dot == std::string::npos ? key.size() : dot)), "missing");
    }
    cur = &(*cur)[part];
    if (dot == std::string::npos) return *cur;
    start = dot + 1;
  }
}

double JsonFile::number(const nlohmann::json& node, const std::string& key,
                        const std::string& where) const {
  const nlohmann::json& v = at(node, key, where);
  if (!v.is_number()) fail(join(where, key), "expected a number, got " + v.dump());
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
  if (!v.is_number_integer()) fail(join(where, key), "expected an integer, got " + v.dump());
  return v.get<int>();
}

std::string JsonFile::string(const nlohmann::json& node, const std::string& key,
                             const std::string& where) const {
  const nlohmann::json& v = at(node, key, where);
  if (!v.is_string()) fail(join(where, key), "expected a string, got " + v.dump());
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

nlohmann::json make_document(const std::string& format, int version) {
  return nlohmann::json{{"format", format}, {"version", version}};
}

}  // namespace omni::io
