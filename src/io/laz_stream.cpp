// LAZ read chunk by chunk. A LAZ file is made of chunks of points (usually 50 000) that decode on their own:
// an output chunk decodes the LAZ chunks it needs, in parallel (each read with pread into its own buffer,
// each record converted by LasCloudBuilder at its place in the output, so the result does not depend on the
// threads), and keeps the records of the last one that go past it for the next output chunk.
//
// The file-wide traits (8-bit colour, scan ids from the point source ids) come first. With the layered
// compressor most chunks settle them without being decoded: a chunk's first point is stored raw, and a layer
// of a field that never changes in the chunk is empty, so its points all have the first point's value. Only
// the chunks that do not settle them that way (and every chunk of the pointwise compressors) are decoded.
#include "binary.hpp"
#include "las_internal.hpp"
#include "laz_chunks.hpp"
#include "laz_point14.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cstring>
#include <mutex>

namespace indoormap::io::detail {

namespace {

enum : std::uint16_t { kLayered = 3 };

class LazReader final : public StreamedReader {
public:
    LazReader(std::unique_ptr<MappedFile> file, LasHeader h, bool drop)
        : StreamedReader(file->path(), drop), file_(std::move(file)), h_(std::move(h)), info_(laz_info(path(), h_)) {
        header.points = std::size_t(h_.count);
        header.encoding = fmt::format("LAZ {}.{} format {}", h_.major, h_.minor, h_.format);
        if (header.points == 0) return;
        chunks_ = laz_chunk_table(*file_, h_, info_.compressor, info_.chunk_size);
        const std::vector<std::byte> first = read_chunk(0, h_.record_length);
        header.origin = las_origin(h_, first.data());
        traits_ = scan_traits();
    }

protected:
    void decode(PointCloud& chunk, std::size_t first, std::size_t count) override {
        LasCloudBuilder builder(h_, count, header.origin, storage_.take(chunk));
        const std::size_t done = take_rest(builder, count);
        if (done < count) decode_chunks(builder, first + done, done, count - done);
        chunk = storage_.keep(builder);
    }

private:
    // The first `limit` bytes (all by default) of LAZ chunk c.
    std::vector<std::byte> read_chunk(std::size_t c, std::size_t limit = SIZE_MAX) const {
        std::vector<std::byte> bytes(std::min<std::size_t>(limit, chunks_[c].bytes));
        file_->read_at(chunks_[c].offset, bytes.size(), bytes.data());
        return bytes;
    }

    void decode_chunk(std::size_t c, const LazRecordSink& emit) const {
        const std::vector<std::byte> bytes = read_chunk(c);
        decode_laz_chunk(path(), h_, info_, chunks_, c, bytes.data(), emit);
    }

    // Records left over from the previous output chunk go first.
    std::size_t take_rest(LasCloudBuilder& builder, std::size_t count) {
        const std::size_t rl = h_.record_length;
        const std::size_t k = std::min(count, rest_.size() / rl - rest_at_);
        if (k > 0) builder.add(rest_.data() + rest_at_ * rl, 0, k);
        rest_at_ += k;
        return k;
    }

    // Points [at, at + n) of the file into the builder from index `to`: the LAZ chunks from next_chunk_ (the first
    // starts at `at`) that hold them, in parallel; the records of the last one past at + n become the rest.
    void decode_chunks(LasCloudBuilder& builder, std::size_t at, std::size_t to, std::size_t n) {
        const std::size_t rl = h_.record_length, end = at + n;
        std::size_t last = next_chunk_;
        while (chunks_[last].first_point + chunks_[last].points < end) ++last;
        rest_.resize((chunks_[last].first_point + chunks_[last].points - end) * rl);
        rest_at_ = 0;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(next_chunk_, last + 1, 1), [&](const auto& r) {
            for (std::size_t c = r.begin(); c < r.end(); ++c) {
                const std::size_t base = std::size_t(chunks_[c].first_point);
                decode_chunk(c, [&](const std::uint8_t* recs, std::size_t first, std::size_t count) {
                    const std::size_t g = base + first;  // the batch's first point in the file
                    const std::size_t in = g >= end ? 0 : std::min(count, end - g);
                    const auto* p = reinterpret_cast<const std::byte*>(recs);
                    if (in > 0) builder.add(p, to + (g - at), in);
                    if (in < count) std::memcpy(rest_.data() + (g + in - end) * rl, p + in * rl, (count - in) * rl);
                });
            }
        });
        next_chunk_ = last + 1;
    }

    LasTraits scan_traits() const;
    bool settled_by_layers(std::size_t c, LasTraitScan& scan) const;

    std::unique_ptr<MappedFile> file_;
    LasHeader h_;
    LazInfo info_;
    std::vector<LazChunk> chunks_;
    LasTraits traits_;
    LasStorage storage_{traits_};
    std::size_t next_chunk_ = 0;
    std::vector<std::byte> rest_;  // decoded records of LAZ chunk next_chunk_ - 1 that no output chunk took yet
    std::size_t rest_at_ = 0;      // records of rest_ taken
};

// Adds chunk c's raw first point to the scan; true when the chunk's other points cannot change the traits
// (their fields' layers are empty, or the traits are settled).
bool LazReader::settled_by_layers(std::size_t c, LasTraitScan& scan) const {
    const std::size_t rl = h_.record_length;
    const std::vector<std::byte> head = read_chunk(c, rl + 4 + 4 * rl);  // never more layers than record bytes
    scan.add(head.data(), 1);
    if (scan.settled() || info_.compressor != kLayered) return scan.settled();
    const std::vector<std::size_t> sizes = laz_layer_sizes(path(), h_, info_, chunks_, c, head.data(), head.size());
    const bool ids = scan.traits.source_ids || sizes[laz::kPointSource] == 0;
    const bool has_rgb = info_.items.size() > 1 && (info_.items[1].type == laz::ItemType::Rgb14 ||
                                                    info_.items[1].type == laz::ItemType::RgbNir14);
    const bool rgb = !has_rgb || !scan.traits.eight_bit_rgb || sizes[laz::kPoint14Layers] == 0;
    return ids && rgb;
}

LasTraits LazReader::scan_traits() const {
    LasTraitScan scan(h_);
    std::vector<std::size_t> undecided;
    for (std::size_t c = 0; c < chunks_.size() && !scan.settled(); ++c)
        if (!settled_by_layers(c, scan)) undecided.push_back(c);
    std::mutex m;
    std::atomic<bool> settled = scan.settled();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, undecided.size(), 1), [&](const auto& r) {
        for (std::size_t k = r.begin(); k < r.end() && !settled; ++k) {
            LasTraitScan mine(h_);
            decode_chunk(undecided[k], [&](const std::uint8_t* recs, std::size_t, std::size_t count) {
                mine.add(reinterpret_cast<const std::byte*>(recs), count);
            });
            const std::lock_guard lock(m);
            scan.traits.merge(mine.traits);
            settled = scan.settled();
        }
    });
    return scan.traits;
}

}  // namespace

std::unique_ptr<CloudReader::Impl> make_laz_reader(std::unique_ptr<MappedFile> file, LasHeader header,
                                                   const ReadOptions& options) {
    return std::make_unique<LazReader>(std::move(file), std::move(header), options.drop_invalid);
}

}  // namespace indoormap::io::detail
