#pragma once
// The message of what a call throws, or "" if it throws nothing: for tests
// that check an error names the file, frame and field.
#include <exception>
#include <functional>
#include <string>

inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
