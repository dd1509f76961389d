#pragma once
// The fuzz targets: one per reader of the files a stranger can hand the
// engine. Each takes the bytes of one file, gives them to the reader through a
// file (the readers take paths, as users call them) and says whether the
// reader accepted them. A DataError is the expected answer to bad bytes;
// anything else (another exception, a crash, a sanitizer report, a hang or
// an allocation past libFuzzer's limit) is a finding.
//
// Used by the libFuzzer programs (fuzz/fuzz_main.cpp, tools/fuzz.sh) and by
// the regression test (tests/test_fuzz_regressions.cpp), which replays
// fuzz/seeds/<target>/ (every seed must be accepted) and
// fuzz/regressions/<target>/ (every input that once crashed must not).
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "adhuc/recognition/feature_cache.hpp"

namespace adhuc::fuzz {

struct Target {
  const char* name;  // e.g. "armi_labels"; fuzz/seeds/<name>/
  const char* what;  // the reader, in words
  bool (*run)(const std::uint8_t* data, std::size_t size);
};

const std::vector<Target>& targets();
const Target* findTarget(std::string_view name);

// The feature_cache target's folder key and sequence (fuzz/seeds.cpp writes
// its seeds with the same): fixed, not the engine's fingerprint, so that
// the seeds stay valid as the engine changes. Its input is a sequence's
// file without the final checksum, which the target appends (as the PNG
// mutator makes CRCs right), so that mutations reach the header and the
// instances.
inline recognition::CollectionKey featureCacheFuzzKey() {
  return {"adhuc", "{\"fuzz\": true}", -1, "0000000000000000"};
}
inline SequenceOpener featureCacheFuzzSequence() {
  return {"fuzz:sequence", armi::Split::Train, std::nullopt, {}, "fuzz identity", /*group=*/""};
}

}  // namespace adhuc::fuzz
