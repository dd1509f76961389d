#pragma once
// The public API of the AdHuC engine.
#include "adhuc/backend.hpp"
#include "adhuc/conformance.hpp"
#include "adhuc/device.hpp"
#include "adhuc/error.hpp"
#include "adhuc/frame.hpp"
#include "adhuc/image.hpp"
#include "adhuc/saliency/spatial_filter.hpp"
#include "adhuc/sources/armi_dataset.hpp"
#include "adhuc/sources/frame_source.hpp"
#include "adhuc/sources/pcd_sequence.hpp"
#include "adhuc/sources/utd_mhad.hpp"
#include "adhuc/version.hpp"
