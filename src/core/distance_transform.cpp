#include "indoormap/core/distance_transform.hpp"

#include <tbb/parallel_for.h>

namespace indoormap {

void squared_edt_1d(float* f, std::size_t n, std::size_t stride, EdtScratch& s) {
    if (n == 0) return;
    s.d.resize(n);
    s.v.resize(n);
    s.z.resize(n + 1);
    int k = 0;
    s.v[0] = 0;
    s.z[0] = -1e30f;
    s.z[1] = 1e30f;
    auto F = [&](std::size_t i) { return f[i * stride]; };
    for (std::size_t q = 1; q < n; ++q) {
        float x;
        while (true) {
            const int p = s.v[std::size_t(k)];
            x = ((F(q) + float(q) * float(q)) - (F(std::size_t(p)) + float(p) * float(p))) / (2.0f * float(q) - 2.0f * float(p));
            if (x <= s.z[std::size_t(k)] && k > 0) --k;
            else break;
        }
        ++k;
        s.v[std::size_t(k)] = int(q);
        s.z[std::size_t(k)] = x;
        s.z[std::size_t(k) + 1] = 1e30f;
    }
    k = 0;
    for (std::size_t q = 0; q < n; ++q) {
        while (s.z[std::size_t(k) + 1] < float(q)) ++k;
        const float dq = float(q) - float(s.v[std::size_t(k)]);
        s.d[q] = dq * dq + F(std::size_t(s.v[std::size_t(k)]));
    }
    for (std::size_t q = 0; q < n; ++q) f[q * stride] = s.d[q];
}

void squared_edt_2d(float* f, std::size_t w, std::size_t h) {
    tbb::parallel_for(std::size_t(0), h, [&](std::size_t y) {
        EdtScratch s;
        squared_edt_1d(f + y * w, w, 1, s);
    });
    tbb::parallel_for(std::size_t(0), w, [&](std::size_t x) {
        EdtScratch s;
        squared_edt_1d(f + x, h, w, s);
    });
}

}  // namespace indoormap
