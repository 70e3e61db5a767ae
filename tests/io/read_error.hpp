// Shared by the I/O tests: reading a bad file gives one InputError line naming the file and the problem.
#pragma once

#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace indoormap::test {

/// Reads `p` expecting an InputError whose one-line message names the file and contains `needle`.
inline void expect_read_error(const std::filesystem::path& p, const std::string& needle, io::ReadOptions o = {}) {
    try {
        io::read_cloud(p, o);
        ADD_FAILURE() << "no error for " << p;
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(p.string()), std::string::npos) << m;
        EXPECT_NE(m.find(needle), std::string::npos) << "expected '" << needle << "' in: " << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << "message is not one line: " << m;
    }
}

}  // namespace indoormap::test
