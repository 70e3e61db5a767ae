// Context: what every stage needs besides its input and parameters — logging, progress, timers,
// the thread count and cancellation (the role rcContext plays in Recast).
#pragma once

#include <spdlog/logger.h>
#include <tbb/global_control.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>


namespace indoormap {

enum class ProgressStyle {
    Auto,   ///< a bar when stderr is a terminal, plain lines otherwise
    Bar,    ///< always a redrawn bar
    Lines,  ///< "label: 40%" lines at every 10 %
    None,   ///< silent
};

struct ContextOptions {
    int threads = 0;                         ///< worker threads; 0 = all cores
    spdlog::level::level_enum log_level = spdlog::level::info;
    ProgressStyle progress = ProgressStyle::Auto;
};

class Context;

/// One unit of long work. Thread-safe: advance() may be called from worker threads.
/// Finishing (explicitly or by destruction) prints the final state once.
class Progress {
public:
    Progress(Context& ctx, std::string label, std::uint64_t total);
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;
    ~Progress();

    void advance(std::uint64_t n = 1);
    void finish();
    std::uint64_t done() const { return done_.load(std::memory_order_relaxed); }

private:
    void draw(bool final);

    Context& ctx_;
    std::string label_;
    std::uint64_t total_;
    std::atomic<std::uint64_t> done_{0};
    std::atomic<bool> finished_{false};
    std::mutex draw_mutex_;
    std::chrono::steady_clock::time_point start_, last_draw_;
    int last_decile_ = -1;
    bool shown_ = false;
};

struct Timing {
    std::string name;
    double seconds = 0.0;
};

class Context {
public:
    explicit Context(const ContextOptions& options = {});
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    spdlog::logger& log() { return *logger_; }
    int threads() const { return threads_; }
    ProgressStyle progress_style() const { return progress_style_; }

    /// Request cancellation; long loops call check_cancelled() and stop with Cancelled.
    void cancel() { cancelled_.store(true); }
    bool cancelled() const;
    void check_cancelled() const;

    /// Measures the scope it lives in and records it under `name` (see timings()).
    class ScopedTimer {
    public:
        ScopedTimer(Context& ctx, std::string name);
        ~ScopedTimer();
        ScopedTimer(const ScopedTimer&) = delete;
        ScopedTimer& operator=(const ScopedTimer&) = delete;
        double elapsed() const;

    private:
        Context& ctx_;
        std::string name_;
        std::chrono::steady_clock::time_point start_;
    };
    ScopedTimer timer(std::string name) { return ScopedTimer(*this, std::move(name)); }
    void record_timing(const std::string& name, double seconds);
    std::vector<Timing> timings() const;

private:
    std::shared_ptr<spdlog::logger> logger_;
    std::unique_ptr<tbb::global_control> thread_limit_;
    int threads_ = 1;
    ProgressStyle progress_style_;
    std::atomic<bool> cancelled_{false};
    mutable std::mutex timings_mutex_;
    std::vector<Timing> timings_;
};

/// Route SIGINT/SIGTERM to a process-wide flag that every Context's cancelled() sees (for the CLI).
void install_interrupt_handler();
/// True once SIGINT/SIGTERM arrived after install_interrupt_handler().
bool interrupt_requested();

/// Peak resident set size of this process so far [bytes] (0 where unknown).
std::uint64_t peak_rss_bytes();

}  // namespace indoormap
