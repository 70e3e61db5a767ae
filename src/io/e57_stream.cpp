// E57 read chunk by chunk, with read_e57's own steps (e57_read.hpp): a chunk is a run of the file's records,
// scan after scan (it may hold the end of one scan and the start of the next), decoded in parallel batches
// into the caller's chunk, then its flagged (and, with drop_invalid, non-finite) points dropped.
//
// The header's scan ranges count the points as read, after the drops: the constructor finds them by a first
// pass over each scan's invalid-state field only (a scan without one keeps every record), and with
// drop_invalid over its coordinates too, since only they tell which points are non-finite (that pass costs
// about half a read). Without drop_invalid a non-finite point is an error anyway, raised by the chunk that
// meets it with read_e57's message (its count over the scan comes from a pass over that scan).
//
// Page checksums: as in read_e57, any InputError is preceded by the check of every page, so a damaged page is
// reported as such; a chunk whose reads met a damaged page throws that error, and the chunk that reaches
// the end of the file checks the pages no read touched.
#include "e57_read.hpp"
#include "indoormap/core/error.hpp"
#include "stream_impl.hpp"

#include <algorithm>
#include <memory>

namespace indoormap::io::detail {

namespace {

using namespace e57;

class E57Reader final : public CloudReader::Impl {
public:
    E57Reader(const std::filesystem::path& path, const ReadOptions& options)
        : mapped_(std::make_unique<MappedFile>(path)), file_(std::make_unique<PagedFile>(*mapped_)),
          drop_(options.drop_invalid) {
        streamed = true;
        guarded([&] { open(); });
    }

    bool next(PointCloud& chunk, std::size_t max_points) override {
        return guarded([&] { return next_chunk(chunk, max_points); });
    }

private:
    // A damaged page explains whatever went wrong after it (as in read_e57).
    template <class F>
    auto guarded(F&& f) -> decltype(f()) {
        try {
            return f();
        } catch (const InputError&) {
            file_->check_all_pages();
            throw;
        }
    }

    void open() {
        headers_ = read_scan_headers(*file_);
        plans_ = plan_scans(*file_, headers_);
        header.points = total_records(plans_);
        header.encoding = encoding_of(plans_);
        header.origin = choose_origin(*file_, plans_);
        std::size_t kept = 0;
        for (const ScanPlan& p : plans_) {
            const StateCounts c = scan_states(*file_, p, header.origin, drop_, scratch_);
            header.scans.push_back(file_scan(p, kept, kept + c.kept));
            kept += c.kept;
        }
        if (header.scans.size() == 1) header.viewpoint = header.scans.front().viewpoint;
        if (file_->damage_seen()) file_->check_all_pages();
    }

    bool next_chunk(PointCloud& chunk, std::size_t max_points) {
        while (at_ < header.points) {
            const std::size_t count = std::min(max_points, header.points - at_);
            decode(chunk, at_, count);
            if (file_->damage_seen()) file_->check_all_pages();
            drop(chunk, at_);
            at_ += count;
            if (at_ == header.points) finish();
            if (!chunk.empty()) return true;
        }
        finish();
        chunk = PointCloud{};
        chunk.origin = header.origin;
        return false;
    }

    // The pages no read touched (unused fields, index packets), once.
    void finish() {
        if (finished_) return;
        file_->check_all_pages();
        finished_ = true;
    }

    // The scan that holds record `r` of the file.
    std::size_t scan_of(std::size_t r) const {
        const auto it = std::upper_bound(plans_.begin(), plans_.end(), r,
                                         [](std::size_t v, const ScanPlan& p) { return v < p.begin; });
        return std::size_t(it - plans_.begin()) - 1;
    }

    // Records [first, first + count) into `chunk`, reusing its arrays when it is the previous chunk handed back.
    void decode(PointCloud& chunk, std::size_t first, std::size_t count) {
        if (is_layout(chunk, layout_)) {
            chunk.resize_for_overwrite(count);
        } else {
            chunk = PointCloud{};
            allocate(chunk, plans_, count);
            layout_ = layout_of(chunk);
        }
        chunk.origin = header.origin;
        tasks_.clear();
        for (std::size_t at = 0; at < count;) {
            const std::size_t k = scan_of(first + at);
            const ScanPlan& p = plans_[k];
            const std::size_t r0 = first + at - p.begin;
            const std::size_t n = std::min(count - at, std::size_t(p.header->record_count) - r0);
            fill_scan_fields(plans_, k, at, n, chunk);
            add_tasks(k, r0, n, at, tasks_);
            at += n;
        }
        state_.resize(count);  // every entry is written by the decoding
        decode_tasks(*file_, plans_, tasks_, scratch_, chunk, state_.data());
    }

    // Drops the chunk's flagged points and its non-finite ones (with drop_invalid, else read_e57's error).
    void drop(PointCloud& chunk, std::size_t first) {
        const StateCounts c = count_states(state_.data(), chunk.size());
        if (c.non_finite > 0 && !drop_) {
            const auto i = std::size_t(std::find(state_.begin(), state_.end(), std::uint8_t(kNonFinite)) - state_.begin());
            const ScanPlan& p = plans_[scan_of(first + i)];
            const StateCounts scan = scan_states(*file_, p, header.origin, true, scratch_);
            throw_non_finite(path(), p, first + i - p.begin, scan.non_finite);
        }
        dropped_flagged += c.flagged;
        dropped_invalid += c.non_finite;
        if (c.kept != chunk.size()) keep_points(chunk, state_.data());
    }

    const std::string& path() const { return file_->path(); }

    std::unique_ptr<MappedFile> mapped_;
    std::unique_ptr<PagedFile> file_;  // reads mapped_
    bool drop_ = false, finished_ = false;
    std::vector<ScanHeader> headers_;
    std::vector<ScanPlan> plans_;  // point into headers_
    std::size_t at_ = 0;           // records decoded so far
    ChunkLayout layout_;
    std::vector<Task> tasks_;
    Array<std::uint8_t> state_;
    Scratches scratch_;
};

}  // namespace

std::unique_ptr<CloudReader::Impl> make_e57_reader(const std::filesystem::path& path, const ReadOptions& options) {
    return std::make_unique<E57Reader>(path, options);
}

}  // namespace indoormap::io::detail
