// The output folder of a command that writes files (the CLI's --out, the Python module's run()).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace indoormap::pipeline {

/// An output folder that may be written: refused (UsageError) when it is a file, when it is not empty
/// and `overwrite` is off, or when one of the files to be written there is one of the inputs.
void prepare_output_dir(const std::filesystem::path& dir, bool overwrite, const std::vector<std::filesystem::path>& inputs,
                        const std::vector<std::string>& outputs);

}  // namespace indoormap::pipeline
