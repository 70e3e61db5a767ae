// Typed errors. The CLI maps each kind to an exit code (see apps/indoormap/main.cpp):
// InputError -> 1 (bad input data), UsageError -> 2 (bad options), Cancelled -> 130, anything else -> 3.
#pragma once

#include <stdexcept>
#include <string>

namespace indoormap {

/// A file (or stream) that cannot be used: missing, empty, truncated, malformed, unsupported format.
/// what() is one line of the form "<path>: <problem>" so it can be shown to the user as is.
class InputError : public std::runtime_error {
public:
    InputError(const std::string& path, const std::string& problem)
        : std::runtime_error(path.empty() ? problem : path + ": " + problem), path_(path), problem_(problem) {}
    const std::string& path() const noexcept { return path_; }
    const std::string& problem() const noexcept { return problem_; }

private:
    std::string path_;
    std::string problem_;
};

/// Options or parameters out of their documented range (negative radius, k = 0, ...).
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Raised by Context::check_cancelled() after Ctrl-C or an explicit cancel().
class Cancelled : public std::runtime_error {
public:
    Cancelled() : std::runtime_error("cancelled") {}
};

}  // namespace indoormap
