// PNG images as grey values (libpng's simplified API), for plans given as images.
#include "indoormap/core/error.hpp"
#include "indoormap/synth/plan.hpp"

#include <png.h>

#include <fmt/format.h>

#include <filesystem>
#include <vector>

namespace indoormap::synth {

GreyImage read_png_grey(const std::filesystem::path& path) {
    if (!std::filesystem::is_regular_file(path)) throw InputError(path.string(), "no such file");
    png_image img{};
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path.c_str()))
        throw InputError(path.string(), fmt::format("not a readable PNG ({})", img.message));
    // Read as RGBA, then grey as luminance (ITU-R BT.601, as image libraries read a map in grey); alpha is
    // ignored, not blended, so a transparent pixel keeps the value its colour has.
    img.format = PNG_FORMAT_RGBA;
    GreyImage out;
    out.width = int(img.width);
    out.height = int(img.height);
    if (out.width <= 0 || out.height <= 0 || std::size_t(img.width) * img.height > (std::size_t(1) << 30)) {
        png_image_free(&img);
        throw InputError(path.string(), fmt::format("unsupported image size {} x {}", img.width, img.height));
    }
    std::vector<std::uint8_t> rgba(PNG_IMAGE_SIZE(img));
    if (!png_image_finish_read(&img, nullptr, rgba.data(), 0, nullptr)) {
        const std::string why = img.message;
        png_image_free(&img);
        throw InputError(path.string(), fmt::format("cannot decode the PNG ({})", why));
    }
    out.grey.resize(std::size_t(out.width) * std::size_t(out.height));
    for (std::size_t i = 0; i < out.grey.size(); ++i) {
        const std::uint8_t* p = &rgba[4 * i];
        out.grey[i] = std::uint8_t((299 * unsigned(p[0]) + 587 * unsigned(p[1]) + 114 * unsigned(p[2]) + 500) / 1000);
    }
    return out;
}

void write_png_grey(const std::filesystem::path& path, const GreyImage& image) {
    png_image img{};
    img.version = PNG_IMAGE_VERSION;
    img.width = png_uint_32(image.width);
    img.height = png_uint_32(image.height);
    img.format = PNG_FORMAT_GRAY;
    const auto tmp = path.string() + ".tmp";
    if (!png_image_write_to_file(&img, tmp.c_str(), 0, image.grey.data(), 0, nullptr))
        throw InputError(path.string(), fmt::format("cannot write the PNG ({})", img.message));
    std::filesystem::rename(tmp, path);
}

}  // namespace indoormap::synth
