// Filters a small frame through the public API on the CPU reference.
#include <adhuc/adhuc.hpp>

#include <iostream>

int main() {
  adhuc::Image<std::uint16_t> channel(16, 12, 100);
  adhuc::Image<float> depth(16, 12, 2.0f);
  auto backend = adhuc::makeCpuReferenceBackend();
  const adhuc::saliency::SpatialSaliencyFilter filter;
  const auto out = filter.apply(*backend, channel, depth, {2, 2, 10, 8}, 2.0);
  std::cout << "adhuc " << adhuc::kVersionString << ": " << backend->description() << ", "
            << out.width() << "x" << out.height() << " filtered\n";
  return out.width() == 10 && out.height() == 8 ? 0 : 1;
}
