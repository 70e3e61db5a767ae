// LAS read chunk by chunk: each chunk's records read with pread and converted by the LAS reader's own
// LasCloudBuilder. What only the whole file tells (8-bit or 16-bit colour, whether the point source ids are
// scan ids) is found first by a scan of the records that stops as soon as it is settled. A compressed file
// goes to the LAZ streaming reader (laz_stream.cpp).
#include "binary.hpp"
#include "las_internal.hpp"
#include "laz_chunks.hpp"

#include <fmt/format.h>
#include <tbb/parallel_reduce.h>

namespace indoormap::io::detail {

namespace {

class LasReader final : public StreamedReader {
public:
    LasReader(std::unique_ptr<MappedFile> file, LasHeader h, bool drop)
        : StreamedReader(file->path(), drop), file_(std::move(file)), h_(std::move(h)) {
        check_point_data_fits(*file_, h_);
        header.points = std::size_t(h_.count);
        header.encoding = fmt::format("LAS {}.{} format {}", h_.major, h_.minor, h_.format);
        if (header.points == 0) return;
        std::vector<std::byte> first(h_.record_length);
        file_->read_at(h_.point_offset, first.size(), first.data());
        header.origin = las_origin(h_, first.data());
        traits_ = scan_traits();
    }

protected:
    void decode(PointCloud& chunk, std::size_t first, std::size_t count) override {
        LasCloudBuilder builder(h_, count, header.origin, storage_.take(chunk));
        const std::size_t rl = h_.record_length;
        for_each_record_block(
            *file_, h_.point_offset + first * rl, rl, count,
            [&](const std::byte* recs, std::size_t at, std::size_t n) { builder.add(recs, at, n); }, buffer_);
        chunk = storage_.keep(builder);
    }

private:
    // The records in blocks of 8 MiB read with pread (each scanned in parallel), until the traits are settled.
    LasTraits scan_traits() const {
        const std::size_t rl = h_.record_length, n = header.points;
        const std::size_t per_block = std::max<std::size_t>(1, (std::size_t(8) << 20) / rl);
        std::vector<std::byte> buf(std::min(n, per_block) * rl);
        LasTraitScan all(h_);
        for (std::size_t first = 0; first < n && !all.settled(); first += per_block) {
            const std::size_t count = std::min(per_block, n - first);
            file_->read_at(h_.point_offset + first * rl, count * rl, buf.data());
            all.traits.merge(tbb::parallel_reduce(
                tbb::blocked_range<std::size_t>(0, count, 1 << 14), LasTraits{},
                [&](const tbb::blocked_range<std::size_t>& r, LasTraits t) {
                    LasTraitScan scan(h_);
                    scan.add(buf.data() + r.begin() * rl, r.size());
                    t.merge(scan.traits);
                    return t;
                },
                [](LasTraits a, const LasTraits& b) {
                    a.merge(b);
                    return a;
                }));
        }
        return all.traits;
    }

    std::unique_ptr<MappedFile> file_;
    LasHeader h_;
    LasTraits traits_;
    LasStorage storage_{traits_};
    Array<std::byte> buffer_;
};

}  // namespace

std::unique_ptr<CloudReader::Impl> make_las_reader(const std::filesystem::path& path, const ReadOptions& options) {
    auto file = std::make_unique<MappedFile>(path);
    LasHeader h = parse_las_header(*file);
    // A compressed body is decoded whatever the extension says, as read_las does.
    if (h.compressed) return make_laz_reader(std::move(file), std::move(h), options);
    return std::make_unique<LasReader>(std::move(file), std::move(h), options.drop_invalid);
}

}  // namespace indoormap::io::detail
