// Internal: the state the point14 v3 decoder and encoder share — the unpacked point, the models of one
// scanner-channel context, and the order of the nine layers in a chunk.
#pragma once

#include "laz_items.hpp"

#include <array>
#include <memory>
#include <vector>

namespace indoormap::io::laz {

// Layers of the point14 item, in the order the chunk stores their sizes and bytes.
enum Point14Layer : std::size_t {
    kXY, kZ, kClassification, kFlags, kIntensity, kScanAngle, kUserData, kPointSource, kGpsTime, kPoint14Layers
};

/// The 30-byte core of point formats 6-10, unpacked.
struct Point14 {
    std::int32_t x = 0, y = 0, z = 0;
    std::uint16_t intensity = 0;
    std::uint8_t r = 0, n = 0;  // return number, number of returns (4 bits each)
    std::uint8_t class_flags = 0, channel = 0, scan_dir = 0, edge = 0;
    std::uint8_t classification = 0, user_data = 0;
    std::int16_t scan_angle = 0;
    std::uint16_t point_source = 0;
    std::uint64_t gps = 0;    // the double's bits
    bool gps_change = false;  // whether this point's time differed from its predecessor's (a context)

    static Point14 from(const std::uint8_t* p);
    void to(std::uint8_t* p) const;
};

/// The byte14 item's state on one scanner channel, the same for decoding and encoding: the last bytes seen on it
/// and one 256-symbol model per byte, made when the channel is first met.
struct Byte14Context {
    bool used = false;
    std::vector<std::uint8_t> last;
    std::vector<SymbolModel> models;

    void start(const std::uint8_t* from, std::size_t n) {
        models.clear();
        models.reserve(n);
        for (std::size_t i = 0; i < n; ++i) models.emplace_back(256);
        last.assign(from, from + n);
        used = true;
    }
};

/// A symbol model per previous value, created when that value first occurs (as LASzip does).
struct LazySymbolModels {
    std::array<std::unique_ptr<SymbolModel>, 64> m;
    std::uint32_t symbols;
    explicit LazySymbolModels(std::uint32_t n) : symbols(n) {}
    SymbolModel& operator[](std::size_t i) {
        if (!m[i]) m[i] = std::make_unique<SymbolModel>(symbols);
        return *m[i];
    }
};

struct Point14Models {
    Point14Models();
    std::vector<SymbolModel> changed;  // 8, by the previous point's return and time-change context
    SymbolModel channel{3};
    LazySymbolModels number_of_returns{16}, return_number{16};
    SymbolModel return_number_gps_same{13};
    IntegerCodec dx{32, 2}, dy{32, 22}, z{32, 20};
    LazySymbolModels classification{256}, flags{64}, user_data{256};
    IntegerCodec intensity{16, 4}, scan_angle{16, 2}, point_source{16};
    GpsTimeCoder gps{true};
};

/// One scanner channel's predictions.
struct Point14Context {
    bool used = false;
    Point14 last;
    std::uint16_t last_intensity[8] = {};
    Median5 last_dx[12], last_dy[12];
    std::int32_t last_z[8] = {};
    std::unique_ptr<Point14Models> m;

    void start(const Point14& item);
};

}  // namespace indoormap::io::laz
