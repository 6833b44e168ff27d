// Polyline simplification for drawing (canvas.cpp): llvmpipe's cost is per triangle, and a
// curve sampled every pixel is mostly straight at the pixel scale.
#pragma once

#include <vector>

#include "panservo/core/types.hpp"

namespace panservo::render {

// A subsequence of pts, with the first and last, such that every left-out point lies within
// tol of the segment between the kept points around it. A point that is not finite is kept
// with its neighbours (no segment spans it). O(n), one pass; tol not > 0: pts as they are.
std::vector<Vec2> simplified(const std::vector<Vec2>& pts, double tol);

}  // namespace panservo::render
