// The fuzz targets' corpora replayed in the ordinary build (and so under the
// sanitizers of CI's second build): every seed in fuzz/seeds/<target>/ is a
// valid file its reader must accept, and every input in
// fuzz/regressions/<target>/ once crashed or exhausted memory and must now be
// answered (accepted or a DataError) without either. tools/fuzz.sh runs the
// fuzzers themselves.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../fuzz/targets.hpp"
#include "file_bytes.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> filesIn(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

bool runOn(const adhuc::fuzz::Target& t, const fs::path& file) {
  const std::string b = fileBytes(file);
  return t.run(reinterpret_cast<const std::uint8_t*>(b.data()), b.size());
}

}  // namespace

TEST(FuzzSeeds, EveryTargetHasSeedsAndAcceptsThem) {
  for (const auto& t : adhuc::fuzz::targets()) {
    SCOPED_TRACE(t.name);
    const auto seeds = filesIn(fs::path(ADHUC_FUZZ_DIR) / "seeds" / t.name);
    EXPECT_FALSE(seeds.empty());
    for (const auto& s : seeds) EXPECT_TRUE(runOn(t, s)) << s;
  }
}

TEST(FuzzSeeds, TruncatedSeedsAreRefusedNotCrashed) {
  // Every seed cut in half: a reader must notice (none of the formats can
  // end half-way through a valid file) and say so with a DataError.
  for (const auto& t : adhuc::fuzz::targets()) {
    SCOPED_TRACE(t.name);
    for (const auto& s : filesIn(fs::path(ADHUC_FUZZ_DIR) / "seeds" / t.name)) {
      const std::string b = fileBytes(s);
      EXPECT_FALSE(t.run(reinterpret_cast<const std::uint8_t*>(b.data()), b.size() / 2)) << s;
    }
  }
}

TEST(FuzzRegressions, InputsThatOnceCrashedAreAnswered) {
  std::size_t replayed = 0;
  for (const auto& t : adhuc::fuzz::targets())
    for (const auto& f : filesIn(fs::path(ADHUC_FUZZ_DIR) / "regressions" / t.name)) {
      SCOPED_TRACE(f.string());
      runOn(t, f);  // a crash, a sanitizer report or an escaping non-DataError fails
      ++replayed;
    }
  EXPECT_GT(replayed, 0u);
}
