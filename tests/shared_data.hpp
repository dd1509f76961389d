#pragma once
// Real recorded data from ../shared/data (relative to the project root). A
// test that needs a file that is absent is skipped, saying which.
#include <gtest/gtest.h>

#include <filesystem>

inline std::filesystem::path sharedData(const std::filesystem::path& rel) {
  return std::filesystem::path(ADHUC_SHARED_DATA_DIR) / rel;
}

#define ADHUC_REQUIRE_SHARED_DATA(rel)                                                         \
  do {                                                                                         \
    if (!std::filesystem::exists(sharedData(rel)))                                             \
      GTEST_SKIP() << sharedData(rel).string() << " is absent (see ../shared/data/README.md)"; \
  } while (0)
