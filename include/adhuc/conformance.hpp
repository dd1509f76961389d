#pragma once
// The CPU-vs-device conformance suite: every operation run on both backends
// over seeded inputs (odd sizes, regions on every border, invalid depth,
// one-pixel and empty regions), whole outputs compared byte for byte.
// `adhuc conformance` and the GoogleTest suite run the same cases.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace adhuc {
class Backend;
}

namespace adhuc::conformance {

struct CaseResult {
  std::string label;  // e.g. "641x479 region (x=0 y=0 w=641 h=1) sigma=5"
  bool passed = false;
  std::size_t bytesCompared = 0;
  std::string mismatch;  // first differing index and both values, when failed
};

struct OperationReport {
  std::string operation;  // e.g. "saliency.spatial_filter"
  std::vector<CaseResult> cases;
  std::size_t skipped = 0;  // cases over Options::maxOperations, not run
  bool passed() const;
};

struct Options {
  std::uint64_t seed = 20260613;
  int randomCases = 24;   // seeded random sizes and regions, beyond the fixed ones
  std::string operation;  // run only this one (operationNames()); empty: all
  // Cases of more operations than this (the Op's operations()) are skipped and
  // counted, never silently dropped; 0: no limit. For slow devices such as
  // oclgrind's simulator (tools/oclgrind.sh), where a 640x480 case takes minutes.
  double maxOperations = 0;
};

// Names of the operations the suite covers.
std::vector<std::string> operationNames();

// Runs every case of every operation: reference on the CPU, the other on
// `device`. onCase, if given, is called after each case (for progress output).
std::vector<OperationReport> run(
    Backend& device, const Options& options = {},
    const std::function<void(const std::string& operation, const CaseResult&)>& onCase = {});

}  // namespace adhuc::conformance
