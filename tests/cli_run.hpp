// Running the indoormap binary from a test: its exit code, standard output and standard error.
#pragma once

#include "test_util.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace indoormap::test {

struct CliResult {
    int code = -1;  ///< the exit code; -1 when the process did not exit
    std::string out, err;
};

/// `indoormap ARGS`, after `env` (e.g. "VAR=1") when given, with stdin from /dev/null; its output goes through
/// files in `dir`, removed afterwards.
inline CliResult run_indoormap(const std::string& args, const TempDir& dir, const std::string& env = "") {
    const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
    const std::string cmd = env + (env.empty() ? "" : " ") + std::string(INDOORMAP_BIN_DIR) + "/indoormap " + args + " >" + out.string() + " 2>" +
                            err.string() + " </dev/null";
    const int status = std::system(cmd.c_str());
    CliResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    std::filesystem::remove(out);
    std::filesystem::remove(err);
    return r;
}

/// The lines of s (its newlines).
inline std::size_t lines(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

}  // namespace indoormap::test
