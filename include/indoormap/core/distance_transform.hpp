// Exact squared Euclidean distance transform along one line of a grid (Felzenszwalb & Huttenlocher, linear
// time). Applied along each axis in turn it gives the exact N-D transform: the rooms stage uses it in 3D,
// navigation in 2D. Values: 0 at obstacles, a large number (e.g. 1e20) elsewhere; in place.
#pragma once

#include <cstddef>
#include <vector>

namespace indoormap {

struct EdtScratch {
    std::vector<float> d, z;
    std::vector<int> v;
};

void squared_edt_1d(float* f, std::size_t n, std::size_t stride, EdtScratch& s);
/// The exact 2D transform of a row-major w x h grid: rows, then columns, each in parallel.
void squared_edt_2d(float* f, std::size_t w, std::size_t h);

}  // namespace indoormap
