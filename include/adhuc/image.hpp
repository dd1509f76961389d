#pragma once
// Images and regions: the data layout every backend shares. An Image is dense
// and row-major (pixel (x, y) at index y * width + x), with no row padding, so
// that its bytes are what the conformance suite compares.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "adhuc/error.hpp"

namespace adhuc {

// An axis-aligned pixel rectangle [x, x + width) x [y, y + height).
struct Rect {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;

  bool empty() const noexcept { return width <= 0 || height <= 0; }
  std::int64_t area() const noexcept {
    return empty() ? 0 : std::int64_t(width) * std::int64_t(height);
  }
  bool contains(int px, int py) const noexcept {
    return px >= x && py >= y && std::int64_t(px) < std::int64_t(x) + width &&
           std::int64_t(py) < std::int64_t(y) + height;
  }
  bool operator==(const Rect&) const = default;
  std::string toString() const;
};

template <class T>
class Image {
 public:
  using value_type = T;

  Image() = default;
  Image(int width, int height, T fill = T{}) : width_(width), height_(height) {
    if (width < 0 || height < 0)
      throw InvalidArgument("Image: negative size " + std::to_string(width) + "x" +
                            std::to_string(height));
    data_.assign(std::size_t(width) * std::size_t(height), fill);
  }

  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  bool empty() const noexcept { return data_.empty(); }
  std::size_t pixelCount() const noexcept { return data_.size(); }
  std::size_t sizeBytes() const noexcept { return data_.size() * sizeof(T); }

  T& at(int x, int y) noexcept {
    return data_[std::size_t(y) * std::size_t(width_) + std::size_t(x)];
  }
  const T& at(int x, int y) const noexcept {
    return data_[std::size_t(y) * std::size_t(width_) + std::size_t(x)];
  }
  T* data() noexcept { return data_.data(); }
  const T* data() const noexcept { return data_.data(); }
  std::span<T> pixels() noexcept { return data_; }
  std::span<const T> pixels() const noexcept { return data_; }

  bool contains(const Rect& r) const noexcept {
    return r.x >= 0 && r.y >= 0 && r.width >= 0 && r.height >= 0 &&
           std::int64_t(r.x) + r.width <= width_ && std::int64_t(r.y) + r.height <= height_;
  }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<T> data_;
};

}  // namespace adhuc
