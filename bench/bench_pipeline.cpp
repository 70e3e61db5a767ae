// The project's benchmark table: generates the benchmark scenes with `indoormap synth` (kept between runs),
// runs `indoormap run` on each several times, and prints one table — scene, points, median seconds per
// stage, peak RSS, and the quality of each stage against the truth (walls completeness/correctness/RMS,
// rooms P/R, navigation connectivity P/R and coverage) — plus the PCL preprocessing chain measured side by
// side (bench_preprocess) and the seeds' published timings for reference. Writes results.json, results.csv,
// the scaling curve (scaling.png) and a Markdown page (--doc, e.g. docs/benchmarks.md).
//
//   build/bin/bench_pipeline [--runs 3] [--out build/bench-pipeline] [--doc docs/benchmarks.md]
//                            [--scaling 1,5,20,50] [--quick]
//
// Each scene runs in its own process, so peak RSS is that scene's (the summary.json of `indoormap run`).
#include <cairo.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Scene {
    std::string name, preset, sensor;
    int seed = 1;
    long points = 300000;
    bool scaling = false;  ///< part of the scaling curve
    std::string real;      ///< a real dataset (files glob), no truth
};

std::string sh_quote(const std::string& s) { return "'" + s + "'"; }

int shell(const std::string& cmd, std::string* out = nullptr) {
    std::string c = cmd + (out ? " 2>/dev/null" : " >/dev/null 2>&1");
    FILE* p = popen(c.c_str(), "r");
    if (!p) return -1;
    char buf[4096];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, p))
        if (out) out->append(buf, n);
    const int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}

nlohmann::json eval_json(const std::string& bin, const std::string& what, const fs::path& truth, const fs::path& dir) {
    std::string out;
    if (shell(bin + "/indoormap eval " + what + " --json --truth " + sh_quote(truth.string()) + " " + sh_quote(dir.string()), &out) != 0)
        return nullptr;
    try {
        return nlohmann::json::parse(out);
    } catch (...) {
        return nullptr;
    }
}

std::string machine() {
    std::string cpu, mem;
    shell("lscpu | sed -n 's/^Model name: *//p' | head -1", &cpu);
    shell("awk '/MemTotal/ {printf \"%.0f GiB\", $2/1048576}' /proc/meminfo", &mem);
    while (!cpu.empty() && cpu.back() == '\n') cpu.pop_back();
    return fmt::format("{}, {} cores, {}", cpu.empty() ? "unknown CPU" : cpu, sysconf(_SC_NPROCESSORS_ONLN), mem);
}

void plot_scaling(const fs::path& png, const std::vector<std::pair<double, std::pair<double, double>>>& pts) {
    const int W = 720, H = 440, L = 70, R = 70, T = 40, B = 55;
    cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, W, H);
    cairo_t* cr = cairo_create(s);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    double xmax = 1, tmax = 1, mmax = 1;
    for (const auto& [x, tm] : pts) xmax = std::max(xmax, x), tmax = std::max(tmax, tm.first), mmax = std::max(mmax, tm.second);
    xmax *= 1.05, tmax *= 1.15, mmax *= 1.15;
    auto X = [&](double x) { return L + (W - L - R) * x / xmax; };
    auto Yt = [&](double t) { return H - B - (H - T - B) * t / tmax; };
    auto Ym = [&](double m) { return H - B - (H - T - B) * m / mmax; };
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, L, T, W - L - R, H - T - B);
    cairo_stroke(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 12);
    auto text = [&](double x, double y, const std::string& t) {
        cairo_move_to(cr, x, y);
        cairo_show_text(cr, t.c_str());
    };
    text(L, 25, "indoormap run on the 'large' scene (3 storeys, mobile): time and peak memory vs points");
    for (int k = 0; k <= 5; ++k) {
        const double x = xmax / 1.05 * k / 5;
        text(X(x) - 8, H - B + 18, fmt::format("{:.0f}", x));
        const double t = tmax / 1.15 * k / 5, m = mmax / 1.15 * k / 5;
        cairo_set_source_rgb(cr, 0.1, 0.3, 0.8);
        text(10, Yt(t) + 4, fmt::format("{:.0f} s", t));
        cairo_set_source_rgb(cr, 0.8, 0.3, 0.1);
        text(W - R + 6, Ym(m) + 4, fmt::format("{:.1f} GB", m));
        cairo_set_source_rgb(cr, 0, 0, 0);
    }
    text(W / 2 - 60, H - 15, "points [millions]");
    for (int series = 0; series < 2; ++series) {
        if (series == 0) cairo_set_source_rgb(cr, 0.1, 0.3, 0.8);
        else cairo_set_source_rgb(cr, 0.8, 0.3, 0.1);
        cairo_set_line_width(cr, 2);
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const double x = X(pts[i].first), y = series == 0 ? Yt(pts[i].second.first) : Ym(pts[i].second.second);
            if (i == 0) cairo_move_to(cr, x, y);
            else cairo_line_to(cr, x, y);
        }
        cairo_stroke(cr);
        for (const auto& [x, tm] : pts) {
            cairo_arc(cr, X(x), series == 0 ? Yt(tm.first) : Ym(tm.second), 4, 0, 6.2832);
            cairo_fill(cr);
        }
    }
    cairo_set_source_rgb(cr, 0.1, 0.3, 0.8);
    text(L + 10, T + 18, "seconds (left)");
    cairo_set_source_rgb(cr, 0.8, 0.3, 0.1);
    text(L + 10, T + 34, "peak RSS (right)");
    cairo_surface_write_to_png(s, png.c_str());
    cairo_destroy(cr);
    cairo_surface_destroy(s);
}

}  // namespace

int main(int argc, char** argv) {
    int runs = 3;
    fs::path out = "build/bench-pipeline", doc;
    std::vector<double> scaling{1, 5, 20, 50};
    bool quick = false;
    std::string bin = fs::canonical("/proc/self/exe").parent_path().string();
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "%s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--runs") runs = std::max(1, std::stoi(next()));
        else if (a == "--out") out = next();
        else if (a == "--doc") doc = next();
        else if (a == "--bin") bin = next();
        else if (a == "--quick") quick = true;
        else if (a == "--scaling") {
            scaling.clear();
            std::stringstream ss(next());
            for (std::string t; std::getline(ss, t, ',');) scaling.push_back(std::stod(t));
        } else {
            std::fprintf(stderr, "usage: bench_pipeline [--runs N] [--out DIR] [--doc FILE.md] [--scaling 1,5,20,50] [--quick] [--bin DIR]\n");
            return 2;
        }
    }
    if (quick) scaling = {1, 5};
    auto scene = [](std::string name, std::string preset, std::string sensor, long points = 300000, bool scaling = false) {
        Scene s;
        s.name = std::move(name);
        s.preset = std::move(preset);
        s.sensor = std::move(sensor);
        s.points = points;
        s.scaling = scaling;
        return s;
    };
    std::vector<Scene> scenes{scene("apartment/tls", "apartment", "tls"), scene("apartment/mobile", "apartment", "mobile"),
                              scene("office/tls", "office", "tls"),       scene("office/mobile", "office", "mobile"),
                              scene("house/tls", "house", "tls"),         scene("hall/tls", "hall", "tls"),
                              scene("nonmanhattan/tls", "nonmanhattan", "tls")};
    const fs::path a1 = fs::path(INDOORMAP_SHARED_DATA) / "a1-apartment";
    if (fs::exists(a1)) {
        Scene s = scene("a1 apartment (real)", "", "rgbd", 561113);
        s.real = (a1 / "scan*.pcd").string();
        scenes.push_back(s);
    }
    for (double m : scaling) scenes.push_back(scene(fmt::format("large/mobile {:g}M", m), "large", "mobile", long(m * 1e6), true));
    fs::create_directories(out);

    nlohmann::json results = nlohmann::json::array();
    const std::vector<std::string> stages{"read", "preprocess", "walls", "rooms", "navigation", "exports", "report"};
    std::printf("%-22s %10s %7s %7s %7s %7s %7s %7s %8s %7s  %-17s %-11s %-11s\n", "scene", "points", "read", "prep", "walls", "rooms", "nav",
                "total", "RSS MB", "", "walls C/C/RMS", "rooms P/R", "nav P/R/cov");
    for (const auto& sc : scenes) {
        const std::string slug = [&] {
            std::string s = sc.name;
            for (char& c : s)
                if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
            return s;
        }();
        const fs::path sdir = out / "scenes" / slug, rdir = out / "runs" / slug;
        std::string inputs, extra;
        if (sc.real.empty()) {
            const std::string stamp = fmt::format("{} {} {} {}", sc.preset, sc.sensor, sc.seed, sc.points);
            std::string old;
            if (std::ifstream f(sdir / "stamp.txt"); f) std::getline(f, old);
            if (old != stamp || !fs::exists(sdir / "truth.json")) {
                fs::remove_all(sdir);
                if (shell(fmt::format("{}/indoormap -q synth --preset {} --sensor {} --seed {} --points {} --no-render --out {}", bin, sc.preset,
                                      sc.sensor, sc.seed, sc.points, sh_quote(sdir.string()))) != 0) {
                    std::fprintf(stderr, "%s: synth failed\n", sc.name.c_str());
                    return 1;
                }
                std::ofstream(sdir / "stamp.txt") << stamp << "\n";
            }
            inputs = fs::exists(sdir / "scan.ply") ? sh_quote((sdir / "scan.ply").string()) : sh_quote(sdir.string()) + "/scan_*.ply";
            if (fs::exists(sdir / "trajectory.txt")) extra = " --trajectory " + sh_quote((sdir / "trajectory.txt").string());
        } else {
            inputs = sc.real;
        }
        std::map<std::string, std::vector<double>> secs;
        std::vector<double> totals;
        double rss = 0;
        nlohmann::json summary;
        for (int r = 0; r < runs; ++r) {
            if (shell(fmt::format("{}/indoormap -q run {}{} --overwrite --out {}", bin, inputs, extra, sh_quote(rdir.string()))) != 0) {
                std::fprintf(stderr, "%s: indoormap run failed\n", sc.name.c_str());
                return 1;
            }
            std::ifstream f(rdir / "summary.json");
            summary = nlohmann::json::parse(f);
            for (const auto& s : summary["stages"]) secs[s["stage"].get<std::string>()].push_back(s["seconds"].get<double>());
            totals.push_back(summary["seconds"].get<double>());
            rss = std::max(rss, summary["peak_rss_mb"].get<double>());
        }
        nlohmann::json row{{"scene", sc.name}, {"points", summary["points"]}, {"runs", runs}, {"peak_rss_mb", rss}, {"seconds", median(totals)},
                           {"storeys", summary["storeys"]}, {"walls", summary["walls"]}, {"rooms", summary["rooms"]}, {"nodes", summary["nodes"]}};
        for (const auto& st : stages) row["stage_seconds"][st] = median(secs[st]);
        std::string wq = "-", rq = "-", nq = "-";
        if (sc.real.empty()) {
            const auto w = eval_json(bin, "walls", sdir / "truth.json", rdir), rm = eval_json(bin, "rooms", sdir / "truth.json", rdir),
                       nv = eval_json(bin, "navgraph", sdir / "truth.json", rdir);
            row["walls_eval"] = w;
            row["rooms_eval"] = rm;
            row["navgraph_eval"] = nv;
            if (w.is_object())
                wq = fmt::format("{:.0f}/{:.0f}/{:.1f}cm", 100 * w["completeness"].get<double>(), 100 * w["correctness"].get<double>(),
                                 100 * w["rms_m"].get<double>());
            if (rm.is_object()) rq = fmt::format("{:.0f}/{:.0f}%", 100 * rm["precision"].get<double>(), 100 * rm["recall"].get<double>());
            if (nv.is_object())
                nq = fmt::format("{:.0f}/{:.0f}/{:.0f}%", 100 * nv["precision"].get<double>(), 100 * nv["recall"].get<double>(),
                                 100 * nv["coverage"].get<double>());
        } else {
            rq = fmt::format("{} rooms", summary["rooms"].get<int>());
        }
        row["quality"] = {{"walls", wq}, {"rooms", rq}, {"navigation", nq}};
        std::printf("%-22s %10ld %7.2f %7.2f %7.2f %7.2f %7.2f %7.2f %8.0f %7s  %-17s %-11s %-11s\n", sc.name.c_str(),
                    summary["points"].get<long>(), median(secs["read"]), median(secs["preprocess"]), median(secs["walls"]), median(secs["rooms"]),
                    median(secs["navigation"]), median(totals), rss, "", wq.c_str(), rq.c_str(), nq.c_str());
        std::fflush(stdout);
        results.push_back(row);
        if (sc.scaling) fs::remove_all(rdir);  // large runs write gigabytes of labelled points
    }
    // The PCL preprocessing chain side by side with ours (same process, same input: bench_preprocess).
    std::string pcl_out, chain_line;
    nlohmann::json pcl = nullptr;
    if (fs::exists(a1) && shell(bin + "/bench_preprocess --repeat 3", &pcl_out) == 0) {
        std::stringstream ss(pcl_out);
        for (std::string line; std::getline(ss, line);)
            if (line.rfind("chain", 0) == 0) chain_line = line;
        double ours = 0, theirs = 0;
        if (std::sscanf(chain_line.c_str(), "chain %lf %lf", &ours, &theirs) == 2)
            pcl = {{"ours_s", ours}, {"pcl_s", theirs}, {"ratio", theirs / ours}};
    }
    std::printf("\npreprocessing chain (SOR k=20 a=1 -> 5 cm voxel -> MLS) on the a1 apartment, median of 3: ");
    if (pcl.is_object()) std::printf("ours %.2f s, PCL %.2f s, %.1fx\n", pcl["ours_s"].get<double>(), pcl["pcl_s"].get<double>(), pcl["ratio"].get<double>());
    else std::printf("not measured (needs the shared apartment scans)\n");
    std::printf("published timings for reference: seed 001 rooms A1 25.4 s, C1 461.6 s (i7-10750H); seed 002 rasterisation 91.2 s "
                "for 21.2 M points (MATLAB)\n");

    std::vector<std::pair<double, std::pair<double, double>>> curve;
    for (const auto& r : results)
        if (r["scene"].get<std::string>().rfind("large/", 0) == 0)
            curve.push_back({r["points"].get<double>() / 1e6, {r["seconds"].get<double>(), r["peak_rss_mb"].get<double>() / 1024}});
    plot_scaling(out / "scaling.png", curve);
    const nlohmann::json all{{"machine", machine()}, {"runs", runs}, {"scenes", results}, {"pcl_chain", pcl}};
    std::ofstream(out / "results.json") << all.dump(1) << "\n";
    {
        std::ofstream csv(out / "results.csv");
        csv << "scene,points,seconds,peak_rss_mb";
        for (const auto& st : stages) csv << "," << st << "_s";
        csv << ",walls,rooms,navigation\n";
        for (const auto& r : results) {
            csv << '"' << r["scene"].get<std::string>() << "\"," << r["points"] << "," << r["seconds"] << "," << r["peak_rss_mb"];
            for (const auto& st : stages) csv << "," << r["stage_seconds"][st];
            csv << "," << r["quality"]["walls"].get<std::string>() << "," << r["quality"]["rooms"].get<std::string>() << ","
                << r["quality"]["navigation"].get<std::string>() << "\n";
        }
    }
    if (!doc.empty()) {
        std::string md = "# Benchmarks\n\nRegenerate with `build/bin/bench_pipeline --doc docs/benchmarks.md` (about 20 minutes on the 2-core machine; "
                         "`--quick` skips the 20 M and 50 M point scenes). The scaling plot is copied from `build/bench-pipeline/scaling.png` "
                         "to `docs/benchmarks-scaling.png`.\n\n";
        md += fmt::format("Machine: {}. Each scene: `indoormap run` (defaults) in its own process, median of {} runs; peak RSS is the "
                          "largest of the runs. Quality is measured against the generator's truth with `indoormap eval walls|rooms|navgraph`: "
                          "walls completeness/correctness/RMS, rooms precision/recall (> 85 % overlap, one-to-one), navigation room-pair "
                          "precision/recall (open doors) and the share of the truth floor within 1 m of the graph.\n\n",
                          machine(), runs);
        md += "| scene | points | read s | preprocess s | walls s | rooms s | navigation s | exports s | total s | peak RSS MB | walls C/C/RMS | "
              "rooms P/R | nav P/R/coverage |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|---|\n";
        for (const auto& r : results) {
            md += fmt::format("| {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.0f} | {} | {} | {} |\n",
                              r["scene"].get<std::string>(), r["points"].get<long>(), r["stage_seconds"]["read"].get<double>(),
                              r["stage_seconds"]["preprocess"].get<double>(), r["stage_seconds"]["walls"].get<double>(),
                              r["stage_seconds"]["rooms"].get<double>(), r["stage_seconds"]["navigation"].get<double>(),
                              r["stage_seconds"]["exports"].get<double>(), r["seconds"].get<double>(), r["peak_rss_mb"].get<double>(),
                              r["quality"]["walls"].get<std::string>(), r["quality"]["rooms"].get<std::string>(),
                              r["quality"]["navigation"].get<std::string>());
        }
        if (pcl.is_object())
            md += fmt::format("\nPreprocessing chain (SOR k=20 α=1 → 5 cm voxel → MLS, one process, same input, median of 3) on the a1 apartment: "
                              "ours {:.2f} s, PCL {:.2f} s — {:.1f}× faster.\n",
                              pcl["ours_s"].get<double>(), pcl["pcl_s"].get<double>(), pcl["ratio"].get<double>());
        md += "\nPublished timings, for reference (other machines, other code): seed 001 room segmentation A1 25.4 s and C1 461.6 s "
              "(i7-10750H); seed 002 rasterisation 91.2 s for 21.2 M points (MATLAB).\n\n![scaling](benchmarks-scaling.png)\n";
        std::ofstream(doc) << md;
        fs::copy_file(out / "scaling.png", doc.parent_path() / "benchmarks-scaling.png", fs::copy_options::overwrite_existing);
    }
    std::printf("wrote %s/results.json, results.csv, scaling.png%s\n", out.c_str(), doc.empty() ? "" : (", " + doc.string()).c_str());
    return 0;
}
