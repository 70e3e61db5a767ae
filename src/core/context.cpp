#include "indoormap/core/context.hpp"

#include "indoormap/core/error.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>

namespace indoormap {

namespace {
std::atomic<bool> g_interrupted{false};

extern "C" void on_interrupt(int) { g_interrupted.store(true); }
}  // namespace

void install_interrupt_handler() {
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
}

bool interrupt_requested() { return g_interrupted.load(); }

std::uint64_t peak_rss_bytes() {
    rusage ru{};
    if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
    return std::uint64_t(ru.ru_maxrss) * 1024u;  // Linux reports KiB
}

Context::Context(const ContextOptions& options) : progress_style_(options.progress) {
    auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
    logger_ = std::make_shared<spdlog::logger>("indoormap", sink);
    logger_->set_pattern("%^%l%$: %v");
    logger_->set_level(options.log_level);
    const int cores = std::max(1, tbb::info::default_concurrency());
    threads_ = options.threads > 0 ? options.threads : cores;
    thread_limit_ = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                          std::size_t(threads_));
    if (progress_style_ == ProgressStyle::Auto)
        progress_style_ = isatty(fileno(stderr)) ? ProgressStyle::Bar : ProgressStyle::Lines;
}

Context::~Context() = default;

bool Context::cancelled() const { return cancelled_.load() || g_interrupted.load(); }

void Context::check_cancelled() const {
    if (cancelled()) throw Cancelled();
}

Context::ScopedTimer::ScopedTimer(Context& ctx, std::string name)
    : ctx_(ctx), name_(std::move(name)), start_(std::chrono::steady_clock::now()) {}

Context::ScopedTimer::~ScopedTimer() { ctx_.record_timing(name_, elapsed()); }

double Context::ScopedTimer::elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Context::record_timing(const std::string& name, double seconds) {
    std::lock_guard lock(timings_mutex_);
    for (auto& t : timings_)
        if (t.name == name) {
            t.seconds += seconds;
            return;
        }
    timings_.push_back({name, seconds});
}

std::vector<Timing> Context::timings() const {
    std::lock_guard lock(timings_mutex_);
    return timings_;
}

// ---------------------------------------------------------------------------------------------------------

Progress::Progress(Context& ctx, std::string label, std::uint64_t total)
    : ctx_(ctx), label_(std::move(label)), total_(std::max<std::uint64_t>(total, 1)),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

Progress::~Progress() { finish(); }

void Progress::advance(std::uint64_t n) {
    done_.fetch_add(n, std::memory_order_relaxed);
    if (ctx_.progress_style() == ProgressStyle::None) return;
    std::unique_lock lock(draw_mutex_, std::try_to_lock);
    if (lock.owns_lock()) draw(false);
}

void Progress::finish() {
    if (finished_.exchange(true)) return;
    if (ctx_.progress_style() == ProgressStyle::None) return;
    std::lock_guard lock(draw_mutex_);
    done_.store(std::max(done_.load(), total_));
    draw(true);
}

void Progress::draw(bool final) {
    const auto now = std::chrono::steady_clock::now();
    const double frac = std::min(1.0, double(done_.load(std::memory_order_relaxed)) / double(total_));
    const double secs = std::chrono::duration<double>(now - start_).count();
    // Work that ends within a moment needs no progress display at all.
    if (!shown_ && secs < (final ? 1.0 : 0.5)) return;
    if (ctx_.progress_style() == ProgressStyle::Bar) {
        if (!final && shown_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
        last_draw_ = now;
        shown_ = true;
        constexpr int width = 30;
        const int filled = int(frac * width + 0.5);
        std::string bar(std::size_t(filled), '#');
        bar.resize(width, '.');
        std::fprintf(stderr, "\r%-24.24s [%s] %3d%% %6.1fs%s", label_.c_str(), bar.c_str(), int(frac * 100.0),
                     secs, final ? "\n" : "");
        std::fflush(stderr);
    } else {
        const int decile = final ? 10 : int(frac * 10.0);
        if (decile == last_decile_ || (!final && decile >= 10)) return;
        last_decile_ = decile;
        shown_ = true;
        std::fprintf(stderr, "%s: %d%% (%.1fs)\n", label_.c_str(), decile * 10, secs);
        std::fflush(stderr);
    }
}

}  // namespace indoormap
