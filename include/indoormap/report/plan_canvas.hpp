// Top-view drawings of plans (PNG and SVG through Cairo): points as a grey density image underneath,
// polygons, lines, markers and labels in the building frame (metres), a scale bar and a north arrow.
// Drawing calls are recorded and replayed for each output, so one canvas writes both formats.
#pragma once

#include "indoormap/core/point_cloud.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

typedef struct _cairo cairo_t;

namespace indoormap::report {

struct Colour {
    double r = 0, g = 0, b = 0, a = 1;
};

/// A distinct colour for an id (rooms, walls), stable across runs.
Colour palette(int id, double alpha = 1.0);

/// Blue → green → red for t in [0, 1].
Colour ramp(double t);

/// A histogram as a PNG: `counts` per bin over [lo, hi], x axis labelled in `unit`.
void write_histogram_png(const std::filesystem::path& path, const std::vector<std::size_t>& counts, double lo, double hi,
                         const std::string& title, const std::string& unit);

class PlanCanvas {
public:
    /// Covers [min, max] (metres) at `px_per_m`, with a margin in pixels; `title` is printed top-left.
    PlanCanvas(Eigen::Vector2d min, Eigen::Vector2d max, double px_per_m, std::string title = "");

    /// Points with world z in [z_min, z_max], as a grey density image (darker = more points), drawn in
    /// order with the other calls: call it after area fills and before lines to keep both readable.
    void points(const PointCloud& cloud, double z_min = -1e300, double z_max = 1e300);
    /// Points coloured by a value (blue at v_min through green to red at v_max), drawn in order.
    void coloured_points(const PointCloud& cloud, const std::vector<float>& values, double v_min, double v_max);
    /// A filled ring, minus its holes (even-odd).
    void polygon(const std::vector<Eigen::Vector2d>& ring, Colour fill, Colour stroke, double width_px = 1.0,
                 const std::vector<std::vector<Eigen::Vector2d>>& holes = {});
    void polyline(const std::vector<Eigen::Vector2d>& line, Colour stroke, double width_px);
    void circle(const Eigen::Vector2d& c, double radius_px, Colour fill);
    void text(const Eigen::Vector2d& at, const std::string& s, double size_px, Colour c);

    void write_png(const std::filesystem::path& path) const;
    void write_svg(const std::filesystem::path& path) const;

    int width() const { return w_; }
    int height() const { return h_; }

private:
    Eigen::Vector2d to_px(const Eigen::Vector2d& p) const;
    /// A full-canvas layer of premultiplied ARGB32 pixels, drawn in order with the other calls.
    void image(std::shared_ptr<const std::vector<std::uint32_t>> argb);
    void draw(cairo_t* cr) const;

    Eigen::Vector2d min_, max_;
    double scale_;
    int w_, h_, margin_ = 40;
    std::string title_;
    std::vector<std::function<void(cairo_t*)>> ops_;
};

}  // namespace indoormap::report
