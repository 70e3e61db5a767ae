// Internal: the E57 reader's decoding steps (e57.cpp), shared by read_e57 (every record at once) and the
// streaming reader (e57_stream.cpp, a chunk of records at a time), so both give the same points bit for bit.
#pragma once

#include "e57_format.hpp"
#include "indoormap/core/point_cloud.hpp"
#include "indoormap/io/cloud_io.hpp"

#include <tbb/enumerable_thread_specific.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace indoormap::io::e57 {

// The prototype fields a point is made of. Spherical scans put range, azimuth, elevation in kX, kY, kZ.
enum Role { kX, kY, kZ, kIntensity, kRed, kGreen, kBlue, kTime, kInvalid, kRoleCount };

// Records decoded per task: enough to amortise the stream look-ups, few enough for the values to stay in
// the core's cache.
constexpr std::size_t kBatch = 8192;

// Per point while decoding: kept, or why it is dropped.
enum PointState : std::uint8_t { kKeep = 0, kFlagged = 1, kNonFinite = 2 };

struct ScanPlan {
    const ScanHeader* header = nullptr;
    std::string label;
    std::array<int, kRoleCount> field{};  // prototype index per role, -1 when absent
    bool spherical = false;
    ByteStreams streams;
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();
    std::size_t begin = 0;  // index of its first record among all the file's records
    bool has(Role r) const { return field[r] >= 0; }
};

struct Scratch {
    PageWindow window;
    std::vector<std::byte> bytes;
    std::array<std::vector<double>, kRoleCount> values;
    PointCloud batch;  // count_states: one batch's coordinates
};
using Scratches = tbb::enumerable_thread_specific<Scratch>;

/// The scans the XML section describes (at most 65535). Throws InputError.
std::vector<ScanHeader> read_scan_headers(const PagedFile& file);
/// Every scan's roles and bytestreams; `headers` must outlive the plans. Throws InputError for scans that
/// declare more points than the file can hold.
std::vector<ScanPlan> plan_scans(const PagedFile& file, const std::vector<ScanHeader>& headers);
std::size_t total_records(const std::vector<ScanPlan>& plans);
std::string encoding_of(const std::vector<ScanPlan>& plans);  ///< CloudFile::encoding
/// The cloud's origin from its first point (see local_origin_for), so far-off coordinates keep float precision.
Eigen::Vector3d choose_origin(const PagedFile& file, const std::vector<ScanPlan>& plans);

/// Sizes `cloud` for n points with the fields the scans give (uninitialised: see fill_scan_fields).
void allocate(PointCloud& cloud, const std::vector<ScanPlan>& plans, std::size_t n);
/// Points [at, at + n) of `cloud` come from scan k: their scan_id (several scans), and zero for the
/// fields the cloud has but the scan lacks.
void fill_scan_fields(const std::vector<ScanPlan>& plans, std::size_t k, std::size_t at, std::size_t n, PointCloud& cloud);

/// Records [first, first + count) of plans[scan] go to points [at, at + count) of the cloud and state.
struct Task {
    std::size_t scan;
    std::uint64_t first;
    std::size_t count;
    std::size_t at;
};
/// Appends tasks of at most kBatch records for records [first, first + count) of scan k, placed from `at`.
void add_tasks(std::size_t k, std::uint64_t first, std::size_t count, std::size_t at, std::vector<Task>& tasks);
/// Decodes the tasks in parallel (they write disjoint ranges: the result does not depend on the thread count)
/// into the cloud, in its local frame (cloud.origin), and each point's state.
void decode_tasks(const PagedFile& file, const std::vector<ScanPlan>& plans, const std::vector<Task>& tasks,
                  Scratches& scratch, PointCloud& cloud, std::uint8_t* state);

struct StateCounts {
    std::size_t kept = 0, flagged = 0, non_finite = 0;
};
StateCounts count_states(const std::uint8_t* state, std::size_t n);
/// The states of every record of a scan without keeping its points: its invalid-state field only, or with
/// `coordinates` its coordinates too (what is non-finite is then known). In parallel.
StateCounts scan_states(const PagedFile& file, const ScanPlan& p, const Eigen::Vector3d& origin, bool coordinates,
                        Scratches& scratch);
/// The error read_e57 gives for a non-finite point (index in its scan) when they are not dropped.
[[noreturn]] void throw_non_finite(const std::string& path, const ScanPlan& p, std::size_t index, std::size_t count);
/// The FileScan of a scan whose kept points are [begin, end).
FileScan file_scan(const ScanPlan& p, std::size_t begin, std::size_t end);
/// Keeps the points whose state is kKeep (cloud.size() states).
void keep_points(PointCloud& cloud, const std::uint8_t* state);

}  // namespace indoormap::io::e57
