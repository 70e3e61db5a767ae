// indoormap.ScanSet: the scans' points (float32 relative to a float64 origin, as PointCloud stores them) with
// their fields, scans and viewpoints; read(), ScanSet.from_numpy() and write().
#include "bind.hpp"

#include "io/binary.hpp"  // io::detail::check_finite, the readers' test of coordinates

#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/scan_set_io.hpp"

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <tbb/parallel_for.h>

namespace indoormap::py {

namespace {

/// N×3 float64 world coordinates into the cloud's float32 arrays relative to an origin picked as the readers
/// pick it (local_origin_for the first point). `xyz` is C-contiguous float64: it is read in place.
void fill_coordinates(PointCloud& cloud, const double* xyz, std::size_t n) {
    cloud.origin = n ? local_origin_for({xyz[0], xyz[1], xyz[2]}) : Eigen::Vector3d::Zero();
    cloud.resize(n);
    const Eigen::Vector3d o = cloud.origin;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 16), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
            cloud.x[i] = float(xyz[3 * i] - o.x());
            cloud.y[i] = float(xyz[3 * i + 1] - o.y());
            cloud.z[i] = float(xyz[3 * i + 2] - o.z());
        }
    });
}

/// The points argument: an N×3 array of floats. float64 C-contiguous arrays are used as they are; others
/// (float32, strided views) are converted by numpy first, a temporary copy.
py::array_t<double, py::array::c_style> points_array(const py::handle& points) {
    if (!py::isinstance<py::array>(points)) throw py::type_error("points must be a numpy array of shape (N, 3), got " + std::string(py::str(points.get_type())));
    const auto a = py::reinterpret_borrow<py::array>(points);
    if (a.ndim() != 2 || a.shape(1) != 3)
        throw py::value_error(fmt::format("points must have shape (N, 3), got {}", std::string(py::str(py::tuple(py::cast(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim())))))));
    const char kind = a.dtype().kind();
    if (kind != 'f') throw py::type_error("points must be float64 (or float32), got " + std::string(py::str(a.dtype())));
    return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
}

template <class T>
py::array_t<T, py::array::c_style> field_array(const py::handle& v, std::size_t n, const std::string& name, std::size_t cols = 0) {
    auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(v);
    if (!a) throw py::type_error(fmt::format("field '{}' must be a numpy array of numbers", name));
    const bool ok = cols ? a.ndim() == 2 && std::size_t(a.shape(0)) == n && std::size_t(a.shape(1)) == cols
                         : a.ndim() == 1 && std::size_t(a.shape(0)) == n;
    if (!ok) throw py::value_error(cols ? fmt::format("field '{}' must have shape ({}, {})", name, n, cols) : fmt::format("field '{}' must have shape ({},)", name, n));
    return a;
}

template <class T, class A>
void copy_into(A& dst, const py::array_t<T, py::array::c_style>& src) {
    dst.resize(std::size_t(src.size()));
    std::copy(src.data(), src.data() + src.size(), dst.begin());
}

void add_fields(PointCloud& c, const py::dict& fields) {
    const std::size_t n = c.size();
    for (const auto& [key, value] : fields) {
        const std::string name = py::str(key);
        if (name == "intensity") copy_into(c.intensity, field_array<float>(value, n, name));
        else if (name == "time") copy_into(c.time, field_array<double>(value, n, name));
        else if (name == "classification") copy_into(c.classification, field_array<std::uint8_t>(value, n, name));
        else if (name == "rgb") {
            const auto a = field_array<std::uint8_t>(value, n, name, 3);
            c.rgb.resize(n);
            std::memcpy(c.rgb.data(), a.data(), 3 * n);
        } else if (name == "scan_id") {
            throw py::value_error("scan ids are given as scan_ids=");
        } else {
            ScalarField& f = c.add_field(name, ScalarType::Float32);
            copy_into(f.values, field_array<float>(value, n, name));
        }
    }
}

/// Scans from scan_ids (non-decreasing, each scan's points together), one scan when none are given.
void add_scans(ScanSet& s, const py::object& scan_ids, const py::object& viewpoints) {
    const std::size_t n = s.points.size();
    std::size_t count = 1;
    if (!scan_ids.is_none()) {
        const auto ids = field_array<std::int64_t>(scan_ids, n, "scan_ids");
        const std::int64_t* v = ids.data();
        for (std::size_t i = 0; i < n; ++i) {
            if (v[i] < 0 || v[i] > 65534) throw py::value_error(fmt::format("scan_ids[{}] = {}: scan ids are 0 to 65534", i, v[i]));
            if (i && v[i] < v[i - 1]) throw py::value_error(fmt::format("scan_ids must not decrease (the points of a scan together): scan_ids[{}] = {} after {}", i, v[i], v[i - 1]));
        }
        count = n ? std::size_t(v[n - 1]) + 1 : 1;
        s.points.scan_id.assign(v, v + n);
    } else {
        s.points.scan_id.assign(n, 0);
    }
    std::vector<Eigen::Vector3d> vps;
    if (!viewpoints.is_none()) {
        auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(viewpoints);
        if (!a || !((a.ndim() == 2 && a.shape(1) == 3) || (a.ndim() == 1 && a.shape(0) == 3)))
            throw py::value_error("viewpoints must be an array of shape (scans, 3), one scanner position per scan");
        const std::size_t k = a.ndim() == 1 ? 1 : std::size_t(a.shape(0));
        if (scan_ids.is_none() ? k != 1 : k < count)
            throw py::value_error(fmt::format("{} viewpoints for {} scans", k, count));
        count = std::max(count, k);
        for (std::size_t i = 0; i < k; ++i) vps.emplace_back(a.data()[3 * i], a.data()[3 * i + 1], a.data()[3 * i + 2]);
        for (const auto& p : vps)
            if (!p.allFinite()) throw py::value_error("viewpoints must be finite");
    }
    std::size_t begin = 0;
    for (std::size_t k = 0; k < count; ++k) {
        Scan scan;
        scan.source = "points";
        scan.name = count > 1 ? fmt::format("scan {}", k) : std::string();
        scan.begin = begin;
        while (begin < n && s.points.scan_id[begin] == k) ++begin;
        scan.end = begin;
        if (k < vps.size()) scan.viewpoint = Viewpoint{vps[k]};
        s.scans.push_back(std::move(scan));
    }
}

// The readers' message for non-finite coordinates names the CLI's flag; here it is the keyword argument.
template <class F>
auto naming_the_keyword(F&& f) {
    try {
        return f();
    } catch (const InputError& e) {
        std::string problem = e.problem();
        const std::string flag = "--drop-invalid skips them";
        if (const auto at = problem.find(flag); at != std::string::npos) problem.replace(at, flag.size(), "drop_invalid=True skips them");
        throw InputError(e.path(), problem);
    }
}

ScanSetPtr from_numpy(const py::handle& points, const py::object& scan_ids, const py::object& viewpoints, bool drop_invalid, const py::kwargs& fields) {
    const auto xyz = points_array(points);
    auto s = std::make_shared<ScanSet>();
    {
        py::gil_scoped_release release;
        fill_coordinates(s->points, xyz.data(), std::size_t(xyz.shape(0)));
    }
    add_fields(s->points, fields);
    add_scans(*s, scan_ids, viewpoints);
    if (drop_invalid) {
        // Dropping points moves the scans' ranges: count each scan's survivors.
        std::vector<bool> keep(s->points.size());
        for (std::size_t i = 0; i < keep.size(); ++i) keep[i] = std::isfinite(s->points.x[i]) && std::isfinite(s->points.y[i]) && std::isfinite(s->points.z[i]);
        s->points.filter(keep);
        std::size_t at = 0;
        for (auto& scan : s->scans) {
            std::size_t kept = 0;
            for (std::size_t i = scan.begin; i < scan.end; ++i) kept += keep[i];
            scan.begin = at;
            scan.end = at += kept;
        }
    } else {
        naming_the_keyword([&] { return io::detail::check_finite(s->points, "points", false); });
    }
    return s;
}

ScanSetPtr read(const py::object& paths, const std::optional<std::filesystem::path>& viewpoints,
                const std::optional<std::filesystem::path>& trajectory, bool drop_invalid, int threads) {
    std::vector<std::filesystem::path> files;
    if (py::isinstance<py::str>(paths) || py::hasattr(paths, "__fspath__")) files.push_back(py::cast<std::filesystem::path>(paths));
    else
        for (const auto& p : paths) files.push_back(py::cast<std::filesystem::path>(p));
    io::ScanSetOptions so;
    so.read.drop_invalid = drop_invalid;
    if (viewpoints) so.viewpoints_file = *viewpoints;
    if (trajectory) so.trajectory_file = *trajectory;
    py::gil_scoped_release release;
    ContextOptions co;
    co.threads = threads;
    co.log_level = spdlog::level::warn;
    co.progress = ProgressStyle::None;
    Context ctx(co);
    return std::make_shared<ScanSet>(naming_the_keyword([&] { return io::read_scan_set(files, so, ctx); }));
}

void write(const ScanSet& s, const std::filesystem::path& path, bool ascii) {
    io::WriteOptions wo;
    wo.encoding = ascii ? io::Encoding::Ascii : io::Encoding::Binary;
    if (s.scans.size() == 1) wo.viewpoint = s.scans.front().viewpoint;
    if (io::format_for_path(path) == io::CloudFormat::E57)
        for (const auto& scan : s.scans) wo.scans.push_back({scan.name, scan.viewpoint, scan.begin, scan.end});
    py::gil_scoped_release release;
    io::write_cloud(path, s.points, wo);
}

py::dict fields_of(const py::object& self) {
    const ScanSet& s = *self.cast<ScanSetPtr>();
    const PointCloud& c = s.points;
    py::dict d;
    if (c.has_intensity()) d["intensity"] = view(c.intensity.data(), c.size(), self);
    if (c.has_rgb()) d["rgb"] = view(reinterpret_cast<const std::uint8_t*>(c.rgb.data()), c.size(), self, 3);
    if (c.has_time()) d["time"] = view(c.time.data(), c.size(), self);
    if (c.has_scan_id()) d["scan_id"] = view(c.scan_id.data(), c.size(), self);
    if (c.has_classification()) d["classification"] = view(c.classification.data(), c.size(), self);
    for (const auto& f : c.extra) d[py::str(f.name)] = view(f.values.data(), c.size(), self);
    return d;
}

py::list scans_of(const ScanSet& s) {
    py::list l;
    for (const auto& scan : s.scans) {
        py::dict d;
        d["source"] = scan.source;
        d["name"] = scan.name;
        d["begin"] = scan.begin;
        d["end"] = scan.end;
        d["points"] = scan.size();
        if (scan.viewpoint) d["viewpoint"] = py::make_tuple(scan.viewpoint->position.x(), scan.viewpoint->position.y(), scan.viewpoint->position.z());
        else d["viewpoint"] = py::none();
        l.append(d);
    }
    return l;
}

py::object viewpoints_of(const ScanSet& s) {
    if (s.viewpoint_count() != s.scans.size() || s.scans.empty()) return py::none();
    py::array_t<double> a({py::ssize_t(s.scans.size()), py::ssize_t(3)});
    for (std::size_t k = 0; k < s.scans.size(); ++k)
        for (int d = 0; d < 3; ++d) a.mutable_at(py::ssize_t(k), py::ssize_t(d)) = s.scans[k].viewpoint->position[d];
    return a;
}

}  // namespace

void bind_scan_set(py::module_& m) {
    py::class_<ScanSet, ScanSetPtr>(m, "ScanSet",
                                    "The points of one or more scans in one frame (metres, z up), their fields, and where the sensor was.")
        .def_static("from_numpy", &from_numpy, py::arg("points"), py::kw_only(), py::arg("scan_ids") = py::none(),
                    py::arg("viewpoints") = py::none(), py::arg("drop_invalid") = false,
                    "A scan set from an (N, 3) array of world coordinates. scan_ids: each point's scan (non-decreasing); "
                    "viewpoints: (scans, 3) scanner positions; other keywords are per-point fields (intensity, rgb (N, 3) "
                    "uint8, time, classification, or any name as float32). Points are stored as float32 relative to a "
                    "float64 origin, so the coordinates are converted once (12 bytes a point); NaN/Inf points are an "
                    "InputError unless drop_invalid.")
        .def("__len__", [](const ScanSet& s) { return s.points.size(); })
        .def("__repr__", [](const ScanSet& s) { return fmt::format("<indoormap.ScanSet {} points, {} scans>", s.points.size(), s.scans.size()); })
        .def_property_readonly("points", [](const ScanSet& s) { return world_points(s.points); },
                               "(N, 3) float64 world coordinates: a new array on every access (the points are stored as float32 "
                               "relative to `origin`; x, y, z are views of them)")
        .def_property_readonly("origin", [](const ScanSet& s) { return py::make_tuple(s.points.origin.x(), s.points.origin.y(), s.points.origin.z()); })
        .def_property_readonly("x", [](const py::object& self) { const auto& c = self.cast<ScanSetPtr>()->points; return view(c.x.data(), c.size(), self); },
                               "float32 view, relative to origin")
        .def_property_readonly("y", [](const py::object& self) { const auto& c = self.cast<ScanSetPtr>()->points; return view(c.y.data(), c.size(), self); })
        .def_property_readonly("z", [](const py::object& self) { const auto& c = self.cast<ScanSetPtr>()->points; return view(c.z.data(), c.size(), self); })
        .def_property_readonly("fields", &fields_of, "dict of read-only numpy views of the per-point fields")
        .def_property_readonly("scans", &scans_of, "one dict per scan: source, name, begin, end, points, viewpoint")
        .def_property_readonly("viewpoints", &viewpoints_of, "(scans, 3) scanner positions, or None when a scan has none")
        .def_property_readonly("trajectory", [](const ScanSet& s) -> py::object {
            if (s.trajectory.empty()) return py::none();
            py::array_t<double> a({py::ssize_t(s.trajectory.size()), py::ssize_t(4)});
            for (std::size_t k = 0; k < s.trajectory.size(); ++k) {
                const auto& p = s.trajectory.poses[k];
                a.mutable_at(py::ssize_t(k), 0) = p.time;
                for (int d = 0; d < 3; ++d) a.mutable_at(py::ssize_t(k), py::ssize_t(d + 1)) = p.position[d];
            }
            return a;
        }, "(poses, 4) time, x, y, z of a mobile mapper, or None");
    m.def("read", &read, py::arg("paths"), py::arg("viewpoints") = py::none(), py::arg("trajectory") = py::none(), py::kw_only(),
          py::arg("drop_invalid") = false, py::arg("threads") = 0,
          "Read point-cloud files (PLY, PCD, LAS/LAZ, E57, XYZ...) as the scans of one building, as the CLI does");
    m.def("write", &write, py::arg("scan_set"), py::arg("path"), py::kw_only(), py::arg("ascii") = false,
          "Write the points to one file, its format from the extension (an .e57 gets every scan with its pose)");
}

}  // namespace indoormap::py
