#include "adhuc/conformance.hpp"

#include <algorithm>

#include "adhuc/backend.hpp"
#include "conformance/compare.hpp"
#include "description/hog3d_binning_op.hpp"
#include "recognition/nearest_word_op.hpp"
#include "saliency/local_maxima_op.hpp"
#include "saliency/response_maxima_op.hpp"
#include "saliency/saliency_response_op.hpp"
#include "saliency/spatial_filter_op.hpp"

namespace adhuc::conformance {

bool OperationReport::passed() const {
  return std::all_of(cases.begin(), cases.end(), [](const CaseResult& c) { return c.passed; });
}

namespace {

// Runs one problem on the reference and on the device; any exception is a
// failure of that case, reported with its message.
template <class Op>
CaseResult runCase(Backend& device, const typename Op::Problem& problem) {
  CaseResult r;
  r.label = problem.label;
  try {
    const auto reference = Op::runReference(problem);
    const auto actual = Op::runOn(device, problem);
    r.bytesCompared = reference.sizeBytes();
    if (auto diff = firstDifference(reference, actual))
      r.mismatch = *diff;
    else
      r.passed = true;
  } catch (const std::exception& e) {
    r.mismatch = std::string("exception: ") + e.what();
  }
  return r;
}

template <class Op>
OperationReport runOperation(
    Backend& device, const Options& options,
    const std::function<void(const std::string&, const CaseResult&)>& onCase) {
  OperationReport report;
  report.operation = Op::kName;
  if (!options.operation.empty() && options.operation != Op::kName) return report;
  for (const auto& problem : Op::conformanceProblems(options)) {
    if (options.maxOperations > 0 && Op::operations(problem) > options.maxOperations) {
      ++report.skipped;
      continue;
    }
    report.cases.push_back(runCase<Op>(device, problem));
    if (onCase) onCase(report.operation, report.cases.back());
  }
  return report;
}

}  // namespace

std::vector<std::string> operationNames() {
  return {saliency::SpatialFilterOp::kName,   saliency::ResponseOp::kName,
          saliency::LocalMaximaOp::kName,     saliency::ResponseMaximaOp::kName,
          description::Hog3dBinningOp::kName, recognition::NearestWordOp::kName,
          recognition::ChiSquaredOp::kName};
}

std::vector<OperationReport> run(
    Backend& device, const Options& options,
    const std::function<void(const std::string&, const CaseResult&)>& onCase) {
  const auto names = operationNames();
  if (!options.operation.empty() &&
      std::find(names.begin(), names.end(), options.operation) == names.end())
    throw InvalidArgument("conformance: no operation named '" + options.operation + "'");
  std::vector<OperationReport> reports{
      runOperation<saliency::SpatialFilterOp>(device, options, onCase),
      runOperation<saliency::ResponseOp>(device, options, onCase),
      runOperation<saliency::LocalMaximaOp>(device, options, onCase),
      runOperation<saliency::ResponseMaximaOp>(device, options, onCase),
      runOperation<description::Hog3dBinningOp>(device, options, onCase),
      runOperation<recognition::NearestWordOp>(device, options, onCase),
      runOperation<recognition::ChiSquaredOp>(device, options, onCase)};
  if (!options.operation.empty())
    std::erase_if(reports,
                  [&](const OperationReport& r) { return r.operation != options.operation; });
  return reports;
}

}  // namespace adhuc::conformance
