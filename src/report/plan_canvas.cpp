#include "indoormap/report/plan_canvas.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/file.hpp"

#include <cairo-svg.h>
#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <cmath>

namespace indoormap::report {

Colour palette(int id, double alpha) {
    // Golden-angle hues, fixed saturation/value: neighbouring ids get clearly different colours.
    const double h = std::fmod(double(id) * 137.508, 360.0) / 60.0, s = 0.65, v = 0.85;
    const double c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
    double r = 0, g = 0, b = 0;
    switch (int(h)) {
        case 0: r = c, g = x; break;
        case 1: r = x, g = c; break;
        case 2: g = c, b = x; break;
        case 3: g = x, b = c; break;
        case 4: r = x, b = c; break;
        default: r = c, b = x; break;
    }
    return {r + m, g + m, b + m, alpha};
}

Colour ramp(double t) {
    t = std::clamp(t, 0.0, 1.0);
    if (t < 0.5) return {0, 2 * t, 1 - 2 * t, 1};
    return {2 * (t - 0.5), 1 - 2 * (t - 0.5), 0, 1};
}

void PlanCanvas::coloured_points(const PointCloud& cloud, const std::vector<float>& values, double v_min, double v_max) {
    auto img = std::make_shared<std::vector<std::uint32_t>>(std::size_t(w_) * std::size_t(h_), 0);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector2d q = to_px(cloud.world(i).head<2>());
        const int x = int(q.x()), y = int(q.y());
        if (x < 0 || y < 0 || x >= w_ || y >= h_) continue;
        const Colour c = ramp((values[i] - v_min) / std::max(1e-12, v_max - v_min));
        (*img)[std::size_t(y) * std::size_t(w_) + std::size_t(x)] =
            0xFF000000u | (std::uint32_t(c.r * 255) << 16) | (std::uint32_t(c.g * 255) << 8) | std::uint32_t(c.b * 255);
    }
    image(std::move(img));
}

PlanCanvas::PlanCanvas(Eigen::Vector2d min, Eigen::Vector2d max, double px_per_m, std::string title)
    : min_(min), max_(max), scale_(px_per_m), title_(std::move(title)) {
    const Eigen::Vector2d size = (max_ - min_).cwiseMax(Eigen::Vector2d(1, 1));
    // Keep images within 4000 px on a side.
    scale_ = std::min(scale_, 4000.0 / std::max(size.x(), size.y()));
    w_ = int(std::ceil(size.x() * scale_)) + 2 * margin_;
    h_ = int(std::ceil(size.y() * scale_)) + 2 * margin_ + 30;
}

Eigen::Vector2d PlanCanvas::to_px(const Eigen::Vector2d& p) const {
    return {margin_ + (p.x() - min_.x()) * scale_, margin_ + 30 + (max_.y() - p.y()) * scale_};
}

void PlanCanvas::points(const PointCloud& cloud, double z_min, double z_max) {
    std::vector<std::uint32_t> count(std::size_t(w_) * std::size_t(h_), 0);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3d p = cloud.world(i);
        if (p.z() < z_min || p.z() > z_max) continue;
        const Eigen::Vector2d q = to_px(p.head<2>());
        const int x = int(q.x()), y = int(q.y());
        if (x < 0 || y < 0 || x >= w_ || y >= h_) continue;
        ++count[std::size_t(y) * std::size_t(w_) + std::size_t(x)];
    }
    std::vector<std::uint32_t> nz;
    for (auto c : count)
        if (c) nz.push_back(c);
    if (nz.empty()) return;
    std::nth_element(nz.begin(), nz.begin() + std::ptrdiff_t(nz.size() * 9 / 10), nz.end());
    const double top = std::max<std::uint32_t>(1, nz[nz.size() * 9 / 10]);
    auto img = std::make_shared<std::vector<std::uint32_t>>(count.size(), 0);
    for (std::size_t i = 0; i < count.size(); ++i) {
        if (!count[i]) continue;
        const std::uint32_t al = std::uint32_t(90 + 165 * std::min(1.0, count[i] / top)), grey = 40 * al / 255;  // premultiplied
        (*img)[i] = (al << 24) | (grey << 16) | (grey << 8) | grey;
    }
    image(std::move(img));
}

void PlanCanvas::image(std::shared_ptr<const std::vector<std::uint32_t>> argb) {
    const int w = w_, h = h_;
    ops_.push_back([argb, w, h](cairo_t* cr) {
        cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
        cairo_surface_flush(s);
        unsigned char* data = cairo_image_surface_get_data(s);
        const int stride = cairo_image_surface_get_stride(s);
        for (int y = 0; y < h; ++y) std::memcpy(data + y * stride, argb->data() + std::size_t(y) * std::size_t(w), std::size_t(w) * 4);
        cairo_surface_mark_dirty(s);
        cairo_set_source_surface(cr, s, 0, 0);
        cairo_paint(cr);
        cairo_surface_destroy(s);
    });
}

void PlanCanvas::polygon(const std::vector<Eigen::Vector2d>& ring, Colour fill, Colour stroke, double width_px,
                         const std::vector<std::vector<Eigen::Vector2d>>& holes) {
    std::vector<std::vector<Eigen::Vector2d>> rings(1);
    for (const auto& p : ring) rings[0].push_back(to_px(p));
    for (const auto& h : holes) {
        auto& r = rings.emplace_back();
        for (const auto& p : h) r.push_back(to_px(p));
    }
    ops_.push_back([rings, fill, stroke, width_px](cairo_t* cr) {
        if (rings[0].empty()) return;
        cairo_save(cr);
        cairo_new_path(cr);
        for (const auto& px : rings) {
            if (px.empty()) continue;
            cairo_move_to(cr, px[0].x(), px[0].y());
            for (std::size_t i = 1; i < px.size(); ++i) cairo_line_to(cr, px[i].x(), px[i].y());
            cairo_close_path(cr);
        }
        cairo_set_fill_rule(cr, CAIRO_FILL_RULE_EVEN_ODD);
        cairo_set_source_rgba(cr, fill.r, fill.g, fill.b, fill.a);
        cairo_fill_preserve(cr);
        cairo_set_source_rgba(cr, stroke.r, stroke.g, stroke.b, stroke.a);
        cairo_set_line_width(cr, width_px);
        cairo_stroke(cr);
        cairo_restore(cr);
    });
}

void PlanCanvas::polyline(const std::vector<Eigen::Vector2d>& line, Colour stroke, double width_px) {
    std::vector<Eigen::Vector2d> px;
    for (const auto& p : line) px.push_back(to_px(p));
    ops_.push_back([px, stroke, width_px](cairo_t* cr) {
        if (px.size() < 2) return;
        cairo_new_path(cr);
        cairo_move_to(cr, px[0].x(), px[0].y());
        for (std::size_t i = 1; i < px.size(); ++i) cairo_line_to(cr, px[i].x(), px[i].y());
        cairo_set_source_rgba(cr, stroke.r, stroke.g, stroke.b, stroke.a);
        cairo_set_line_width(cr, width_px);
        cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
        cairo_stroke(cr);
    });
}

void PlanCanvas::circle(const Eigen::Vector2d& c, double radius_px, Colour fill) {
    const Eigen::Vector2d p = to_px(c);
    ops_.push_back([p, radius_px, fill](cairo_t* cr) {
        cairo_new_path(cr);
        cairo_arc(cr, p.x(), p.y(), radius_px, 0, 2 * M_PI);
        cairo_set_source_rgba(cr, fill.r, fill.g, fill.b, fill.a);
        cairo_fill(cr);
    });
}

void PlanCanvas::text(const Eigen::Vector2d& at, const std::string& s, double size_px, Colour c) {
    const Eigen::Vector2d p = to_px(at);
    ops_.push_back([p, s, size_px, c](cairo_t* cr) {
        cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
        cairo_set_font_size(cr, size_px);
        cairo_text_extents_t ext;
        cairo_text_extents(cr, s.c_str(), &ext);
        cairo_move_to(cr, p.x() - ext.width / 2, p.y() + ext.height / 2);
        cairo_set_source_rgba(cr, c.r, c.g, c.b, c.a);
        cairo_show_text(cr, s.c_str());
    });
}

void PlanCanvas::draw(cairo_t* cr) const {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    for (const auto& op : ops_) op(cr);
    // Title, scale bar, north arrow.
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 14);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, margin_, 22);
    cairo_show_text(cr, title_.c_str());
    const double span = (max_.x() - min_.x());
    double bar = 1;
    for (double c : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0})
        if (c <= span / 4) bar = c;
    const double x0 = margin_, y0 = h_ - 14;
    cairo_set_line_width(cr, 3);
    cairo_move_to(cr, x0, y0);
    cairo_line_to(cr, x0 + bar * scale_, y0);
    cairo_stroke(cr);
    cairo_set_font_size(cr, 12);
    cairo_move_to(cr, x0 + bar * scale_ + 6, y0 + 4);
    cairo_show_text(cr, fmt::format("{} m", bar).c_str());
    const double ax = w_ - margin_ / 2.0, ay = 20;
    cairo_move_to(cr, ax, ay);
    cairo_line_to(cr, ax - 6, ay + 16);
    cairo_line_to(cr, ax + 6, ay + 16);
    cairo_close_path(cr);
    cairo_fill(cr);
    cairo_move_to(cr, ax - 4, ay + 30);
    cairo_show_text(cr, "y");
}

namespace {
cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
}
// Encode an image surface as PNG into `path` (atomically) and release the surface.
void write_png_surface(cairo_surface_t* s, const std::filesystem::path& path) {
    std::string bytes;
    const auto st = cairo_surface_write_to_png_stream(s, append, &bytes);
    cairo_surface_destroy(s);
    if (st != CAIRO_STATUS_SUCCESS) throw InputError(path.string(), "cannot encode PNG");
    io::write_text_file(path, bytes);
}

}  // namespace

void PlanCanvas::write_png(const std::filesystem::path& path) const {
    cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w_, h_);
    cairo_t* cr = cairo_create(s);
    draw(cr);
    cairo_destroy(cr);
    write_png_surface(s, path);
}

void PlanCanvas::write_svg(const std::filesystem::path& path) const {
    std::string bytes;
    cairo_surface_t* s = cairo_svg_surface_create_for_stream(append, &bytes, w_, h_);
    cairo_t* cr = cairo_create(s);
    draw(cr);
    cairo_destroy(cr);
    cairo_surface_finish(s);
    cairo_surface_destroy(s);
    io::write_text_file(path, bytes);
}

}  // namespace indoormap::report

namespace indoormap::report {

void write_histogram_png(const std::filesystem::path& path, const std::vector<std::size_t>& counts, double lo, double hi,
                         const std::string& title, const std::string& unit) {
    const int W = 800, H = 420, L = 70, R = 20, T = 40, B = 50;
    cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, W, H);
    cairo_t* cr = cairo_create(s);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    std::size_t top = 1;
    for (auto c : counts) top = std::max(top, c);
    const double bw = double(W - L - R) / double(std::max<std::size_t>(1, counts.size()));
    for (std::size_t i = 0; i < counts.size(); ++i) {
        const double hgt = double(counts[i]) / double(top) * (H - T - B);
        const Colour c = ramp(double(i) / double(std::max<std::size_t>(1, counts.size() - 1)));
        cairo_set_source_rgb(cr, c.r, c.g, c.b);
        cairo_rectangle(cr, L + double(i) * bw, H - B - hgt, std::max(1.0, bw - 1), hgt);
        cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_move_to(cr, L, T);
    cairo_line_to(cr, L, H - B);
    cairo_line_to(cr, W - R, H - B);
    cairo_stroke(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 14);
    cairo_move_to(cr, L, 24);
    cairo_show_text(cr, title.c_str());
    cairo_set_font_size(cr, 11);
    for (int k = 0; k <= 5; ++k) {
        const double v = lo + (hi - lo) * k / 5.0;
        cairo_move_to(cr, L + (W - L - R) * k / 5.0 - 10, H - B + 16);
        cairo_show_text(cr, fmt::format("{:.3g}", v).c_str());
    }
    cairo_move_to(cr, W / 2.0 - 20, H - 12);
    cairo_show_text(cr, unit.c_str());
    cairo_move_to(cr, 8, T + 10);
    cairo_show_text(cr, fmt::format("{}", top).c_str());
    cairo_destroy(cr);
    write_png_surface(s, path);
}

}  // namespace indoormap::report
