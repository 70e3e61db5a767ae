// Array<T>: the std::vector used for per-point data.
//
// Two differences from a plain std::vector, both measured on 10 M-point reads (docs/design/arrays.md):
//  - resize(n) without a value leaves trivial elements uninitialised, so a reader that overwrites every
//    element does not pay for zero-filling first (resize(n, T{}) still zero-fills);
//  - blocks of 4 MiB and more are 2 MiB aligned and advised as transparent huge pages, which cuts the page
//    faults of first touch by 512x on machines whose THP mode is "madvise".
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace indoormap {

template <class T>
class PointAllocator {
public:
    using value_type = T;
    PointAllocator() noexcept = default;
    template <class U>
    PointAllocator(const PointAllocator<U>&) noexcept {}

    T* allocate(std::size_t n) {
        if (n > (std::size_t(1) << 48) / sizeof(T)) throw std::bad_alloc();
        const std::size_t bytes = n * sizeof(T);
        void* p = nullptr;
        if (bytes >= kHugeThreshold) {
            const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
            p = std::aligned_alloc(kHugePage, rounded);
            if (p) ::madvise(p, rounded, MADV_HUGEPAGE);
        } else {
            p = std::malloc(bytes ? bytes : 1);
        }
        if (!p) throw std::bad_alloc();
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t) noexcept { std::free(p); }

    /// Default-initialise (no zero-fill) when constructed without arguments.
    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }

    template <class U>
    bool operator==(const PointAllocator<U>&) const noexcept { return true; }

private:
    static constexpr std::size_t kHugePage = std::size_t(2) << 20;
    static constexpr std::size_t kHugeThreshold = std::size_t(4) << 20;
};

template <class T>
using Array = std::vector<T, PointAllocator<T>>;

}  // namespace indoormap
