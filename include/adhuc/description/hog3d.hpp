#pragma once
// The adaptive multi-channel HOG3D descriptor, METHOD.md sec. 4 (after
// Klaser, Marszalek and Schmid, BMVC 2008): 3D (x, y, t) gradients of the
// masked samples, each voting into the 20 face normals of an icosahedron
// (full orientation), summed over Nx x Ny x Nt = 4 x 4 x 3 cells of the
// adaptive support region; intensity and depth described separately and
// each normalized by its gradient count (eq. 12). The integer binning runs
// on the backend (kernel_abi.h); the division of eq. (12) on the host.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "adhuc/image.hpp"
#include "adhuc/saliency/frame_history.hpp"
#include "adhuc/saliency/spatial_filter.hpp"

namespace adhuc::description {

// One support region: a square of `side` pixels from (x, y) (top-left; may
// reach past the frame, where samples are zero), over `frames` frames from
// `firstFrame`. Only samples whose depth passes `window` count (the support
// depth z_s +- delta_s): the support never takes another object's gradients.
struct SupportRegion {
  std::int64_t firstFrame = 0;
  int frames = 0;  // >= ADHUC_HOG3D_CELLS_T
  int x = 0, y = 0;
  int side = 0;  // ADHUC_HOG3D_CELLS_X .. ADHUC_HOG3D_MAX_SIDE
  saliency::PassThroughWindow window;
};

struct Hog3dInput {
  const saliency::FrameHistory& history;  // frames firstFrame - 1 .. firstFrame + frames
  std::span<const SupportRegion> supports;
  void validate() const;
};

// The 20 face normals of the regular icosahedron (the dodecahedron's
// vertices, normalized), Q10, and the Q10 cosine between neighbouring normals
// (sqrt(5)/3, Klaser's threshold that lets a gradient vote into the 1-3
// nearest bins).
const std::array<std::array<std::int32_t, 3>, 20>& icosahedronNormalsQ10();
std::int32_t neighbourThresholdQ10();

// The CPU reference: one row of ADHUC_HOG3D_ROW_VALUES integers per support
// (layout in kernel_abi.h). A depth-only history gives zeros for intensity.
Image<std::int64_t> hog3dBinningReference(const Hog3dInput& input);

// eq. (12): h = [h_i / M_i, h_d / M_d], one 2 x 960 float descriptor from a
// row of the binning; votes are in Q10 sample units, so the values are the
// mean vote per counted gradient in sample units. A channel with M = 0 is
// all zeros.
inline constexpr int kDescriptorLength = 2 * 4 * 4 * 3 * 20;
std::vector<float> normalizeDescriptor(std::span<const std::int64_t> row);

}  // namespace adhuc::description
