#include "saliency/response_maxima_op.hpp"

namespace adhuc::saliency {

std::vector<ResponseMaximaProblem> ResponseMaximaOp::conformanceProblems(
    const conformance::Options& options) {
  conformance::Options some = options;
  some.randomCases = (options.randomCases + 3) / 4;
  std::vector<Problem> problems;
  int i = 0;
  for (auto& r : ResponseOp::conformanceProblems(some)) {
    Problem p;
    // A surface inside the frames' pass-through window, or all of it.
    const PassThroughWindow& w = r.windows[r.windows.size() / 2];
    p.surface = i % 3 == 2 ? w : PassThroughWindow{w.nearM + 0.05f, w.farM - 0.05f};
    p.threshold = i % 2 == 0 ? 0 : std::int64_t(1) << 40;
    p.radius = i % 8;
    p.label = r.label + ", surface [" + std::to_string(p.surface.nearM).substr(0, 5) + ", " +
              std::to_string(p.surface.farM).substr(0, 5) + "), threshold " +
              std::to_string(p.threshold) + ", radius " + std::to_string(p.radius);
    p.response = std::move(r);
    problems.push_back(std::move(p));
    ++i;
  }
  return problems;
}

Image<std::int64_t> ResponseMaximaOp::stack(const Image<std::int64_t>& response,
                                            const Image<std::uint8_t>& maxima) {
  Image<std::int64_t> out(response.width(), 2 * response.height());
  for (int y = 0; y < response.height(); ++y)
    for (int x = 0; x < response.width(); ++x) {
      out.at(x, y) = response.at(x, y);
      out.at(x, response.height() + y) = maxima.at(x, y);
    }
  return out;
}

Image<std::int64_t> ResponseMaximaOp::runReference(const Problem& p) {
  const auto in = p.response.input();
  const Image<std::int64_t> r = saliencyResponseReference(in);
  const Image<std::uint8_t> m = localMaximaReference(
      {r, in.history.at(in.centreFrame).depthM, in.region, p.surface, p.threshold, p.radius});
  return stack(r, m);
}

Image<std::int64_t> ResponseMaximaOp::runOn(Backend& backend, const Problem& p) {
  const auto r = backend.responseAndMaxima(p.response.input(), p.surface, p.threshold, p.radius);
  return stack(r.response, r.maxima);
}

}  // namespace adhuc::saliency
