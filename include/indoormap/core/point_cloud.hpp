// The point cloud: a structure of arrays in the building's frame (metres, z up).
//
// Coordinates are stored as float *relative to a double-precision origin*: world = origin + local.
// A float's spacing is 8 µm at 100 m and 61 µm at 1 km from the origin, fine for any building, and it halves
// memory against doubles (12 bytes a point for xyz), which matters for 50 M-point clouds. Inputs far from
// their frame's zero (UTM, national grids, orthometric heights: 10^2..10^7 m) get a non-zero origin picked
// by the reader (see local_origin_for), so no precision is lost to the large offset.
//
// Every optional field is either empty (absent) or holds exactly size() values.
#pragma once

#include "indoormap/core/array.hpp"

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace indoormap {

/// Storage type a field had in its source file; kept so a writer can write it back the same way.
enum class ScalarType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::string_view to_string(ScalarType t);
std::size_t size_of(ScalarType t);
bool is_integer(ScalarType t);

/// A named per-point attribute that has no dedicated array (labels, room ids, c2c distances, ...).
/// Values are kept as float: exact for integers up to 2^24 (16.7 M labels), enough for labels and ids.
struct ScalarField {
    std::string name;
    ScalarType type = ScalarType::Float32;
    Array<float> values;
};

struct Rgb {
    std::uint8_t r = 0, g = 0, b = 0;
    bool operator==(const Rgb&) const = default;
};

/// Axis-aligned bounds in world coordinates. Default-constructed bounds are empty.
struct Bounds {
    Eigen::Vector3d min{+1e300, +1e300, +1e300};
    Eigen::Vector3d max{-1e300, -1e300, -1e300};

    bool empty() const { return min.x() > max.x(); }
    void extend(const Eigen::Vector3d& p) {
        min = min.cwiseMin(p);
        max = max.cwiseMax(p);
    }
    void extend(const Bounds& b) {
        if (!b.empty()) {
            extend(b.min);
            extend(b.max);
        }
    }
    Eigen::Vector3d size() const { return empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(max - min); }
};

class PointCloud {
public:
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< world = origin + (x, y, z)
    Array<float> x, y, z;                                ///< local coordinates [m]
    Array<float> intensity;                              ///< optional, as stored by the sensor
    Array<Rgb> rgb;                                      ///< optional, 8 bits per channel
    Array<double> time;                                  ///< optional, seconds (GPS or sensor time)
    Array<std::uint16_t> scan_id;                        ///< optional, index into ScanSet::scans
    Array<std::uint8_t> classification;                  ///< optional, LAS-style class code
    std::vector<ScalarField> extra;                      ///< optional named fields (labels, ...)

    std::size_t size() const { return x.size(); }
    bool empty() const { return x.empty(); }

    bool has_intensity() const { return !intensity.empty(); }
    bool has_rgb() const { return !rgb.empty(); }
    bool has_time() const { return !time.empty(); }
    bool has_scan_id() const { return !scan_id.empty(); }
    bool has_classification() const { return !classification.empty(); }

    /// Resize the coordinates and every field that is present; new elements are zero.
    void resize(std::size_t n);
    /// As resize(), but new elements are left uninitialised: for readers that overwrite all of them.
    void resize_for_overwrite(std::size_t n);
    void reserve(std::size_t n);

    Eigen::Vector3d world(std::size_t i) const {
        return origin + Eigen::Vector3d(double(x[i]), double(y[i]), double(z[i]));
    }
    Eigen::Vector3f local(std::size_t i) const { return {x[i], y[i], z[i]}; }

    /// Bounds in world coordinates (one pass over the points).
    Bounds bounds() const;

    const ScalarField* find_field(std::string_view name) const;
    ScalarField* find_field(std::string_view name);
    /// Returns the field with this name, creating it (filled with `fill`) if absent. Adding a field may move
    /// the others: references from earlier add_field/find_field calls are invalid afterwards.
    ScalarField& add_field(std::string_view name, ScalarType type, float fill = 0.0f);

    /// Names of all present fields, coordinates first ("x", "y", "z", "intensity", "red", ..., extras).
    std::vector<std::string> field_names() const;

    /// Express the coordinates relative to `origin` instead (float(shift + local), as append re-expresses).
    void move_origin(const Eigen::Vector3d& origin);

    /// Append another cloud. Coordinates are re-expressed relative to this cloud's origin. A field present
    /// in only one of the two is kept and filled with zeros for the points of the other.
    void append(const PointCloud& other);

    /// Keep the points whose mask entry is true (mask.size() == size()), in order.
    void filter(const std::vector<bool>& mask);
    /// The points [begin, end), every field with them, in the same origin.
    PointCloud slice(std::size_t begin, std::size_t end) const;

    /// Throws std::logic_error if a present field's length differs from size().
    void check_consistent() const;
};

/// The origin a reader should use for a cloud whose first point is `p`: each coordinate whose magnitude
/// exceeds 100 m is rounded to 100 m, the others are 0, so local-frame clouds keep origin 0.
Eigen::Vector3d local_origin_for(const Eigen::Vector3d& p);

}  // namespace indoormap
