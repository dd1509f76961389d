#pragma once
// A whole file's bytes (empty if it cannot be read): what a test compares
// byte for byte.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

inline std::string fileBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
