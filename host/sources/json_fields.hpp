#pragma once
// Reading JSON fields with messages that name the file and the field path,
// e.g. "s1/labels.json: frames[3].people[0].box: expected 4 numbers, got 3".
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "adhuc/sources/frame_source.hpp"

namespace adhuc::jsonf {

struct Where {
  std::string file;  // as shown to the user
  std::string path;  // field path inside the file, "" for the top level

  Where field(const std::string& key) const {
    return {file, path.empty() ? key : path + "." + key};
  }
  Where item(std::size_t i) const { return {file, path + "[" + std::to_string(i) + "]"}; }
  [[noreturn]] void fail(const std::string& what) const {
    throw DataError(file + ": " + (path.empty() ? "" : path + ": ") + what);
  }
};

inline std::string typeOf(const nlohmann::json& j) { return j.type_name(); }

inline const nlohmann::json& require(const nlohmann::json& obj, const char* key, const Where& w) {
  if (!obj.is_object()) w.fail("expected an object, got " + typeOf(obj));
  auto it = obj.find(key);
  if (it == obj.end()) w.field(key).fail("missing");
  return *it;
}

inline const nlohmann::json* optional(const nlohmann::json& obj, const char* key) {
  auto it = obj.find(key);
  return it == obj.end() || it->is_null() ? nullptr : &*it;
}

inline double number(const nlohmann::json& j, const Where& w) {
  if (!j.is_number()) w.fail("expected a number, got " + typeOf(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) w.fail("expected a finite number");
  return v;
}

inline std::int64_t integer(const nlohmann::json& j, const Where& w, std::int64_t lo,
                            std::int64_t hi) {
  const double v = number(j, w);
  if (v != std::floor(v)) w.fail("expected an integer, got " + j.dump());
  if (v < double(lo) || v > double(hi))
    w.fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
           j.dump());
  return std::int64_t(v);
}

inline double positive(const nlohmann::json& j, const Where& w) {
  const double v = number(j, w);
  if (!(v > 0)) w.fail("expected a positive number, got " + j.dump());
  return v;
}

inline const std::string& string(const nlohmann::json& j, const Where& w) {
  if (!j.is_string()) w.fail("expected a string, got " + typeOf(j));
  return j.get_ref<const std::string&>();
}

inline const nlohmann::json& array(const nlohmann::json& j, const Where& w) {
  if (!j.is_array()) w.fail("expected an array, got " + typeOf(j));
  return j;
}

}  // namespace adhuc::jsonf
