#include "indoormap/pipeline/output_dir.hpp"

#include "indoormap/core/error.hpp"

namespace indoormap::pipeline {

void prepare_output_dir(const std::filesystem::path& dir, bool overwrite, const std::vector<std::filesystem::path>& inputs,
                        const std::vector<std::string>& outputs) {
    namespace fs = std::filesystem;
    if (fs::exists(dir) && !fs::is_directory(dir)) throw UsageError("--out " + dir.string() + ": exists and is not a folder");
    if (fs::exists(dir) && !fs::is_empty(dir) && !overwrite)
        throw UsageError("--out " + dir.string() + ": folder is not empty (use --overwrite to replace its files)");
    for (const auto& in : inputs) {
        std::error_code ec;
        for (const auto& o : outputs)
            if (fs::exists(dir / o) && fs::equivalent(in, dir / o, ec))
                throw UsageError("--out " + dir.string() + ": would overwrite the input " + in.string());
    }
}

}  // namespace indoormap::pipeline
