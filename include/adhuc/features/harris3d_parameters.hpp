#pragma once
// The parameters of Laptev's Harris3D detector (include/adhuc/features/
// harris3d.hpp has the method and its sources), apart so that the feature
// parameters a model file records (HumanCenteredFeatures::Parameters) can
// hold them without the detector.

namespace adhuc::features {

struct Harris3dParameters {
  double sigmaSq = 4.0;  // sigma_l^2, pixels^2
  double tauSq = 2.0;    // tau_l^2, frames^2
  double s = 2.0;        // integration scale = s x local scale (Laptev 2005)
  double k = 0.005;      // Laptev 2005, sec. 2
  // H must exceed this, samples being luma / 255 (0 to 1) or depth in cm / 255
  // (1 = 2.55 m; H depends on differences only)
  // (the cuboid detector's sample scale). H grows with contrast^6; at these
  // scales a 50 cm (or 50-level) step appearing gives H = 1.2e-11 at its
  // corners (tests/test_harris3d.cpp), so 1e-14 keeps corners of steps from
  // about 15 cm or 15 levels. Laptev's code thresholds its own image scaling
  // (or keeps the N strongest), so its value does not carry over
  // (docs/recognition.md).
  double threshold = 1e-14;
  bool depth = true;  // true: the depth channel (Depth-Harris3D); false: luma
};

// The volume each Harris3D point is described over: Laptev et al. 2008's
// 18 sigma_l pixels by 8 tau_l frames.
inline constexpr double kHarris3dSideSigmas = 18.0;
inline constexpr double kHarris3dFramesTaus = 8.0;

}  // namespace adhuc::features
