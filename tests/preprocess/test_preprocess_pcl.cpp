// Our statistical outlier removal against PCL's on the apartment scans.
#include "indoormap/io/scan_set_io.hpp"
#include "indoormap/preprocess/outliers.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_types.h>

using namespace indoormap;

TEST(OutliersVsPcl, ApartmentKeptSetsAgree) {
    INDOORMAP_REQUIRE_SHARED(dir, "a1-apartment");
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().extension() == ".pcd") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    Context ctx(ContextOptions{0, spdlog::level::warn, ProgressStyle::None});
    const ScanSet s = io::read_scan_set(files, {}, ctx);
    const auto ours = statistical_outlier_mask(s.points, {20, 1.0}, ctx);
    pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>);
    pc->resize(s.points.size());
    for (std::size_t i = 0; i < s.points.size(); ++i) (*pc)[i] = pcl::PointXYZ(s.points.x[i], s.points.y[i], s.points.z[i]);
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor(true);
    sor.setInputCloud(pc);
    sor.setMeanK(20);
    sor.setStddevMulThresh(1.0);
    pcl::Indices kept;
    sor.filter(kept);
    std::vector<bool> theirs(s.points.size(), false);
    for (auto i : kept) theirs[std::size_t(i)] = true;
    std::size_t agree = 0;
    for (std::size_t i = 0; i < ours.size(); ++i) agree += ours[i] == theirs[i];
    const double share = double(agree) / double(ours.size());
    RecordProperty("agreement", std::to_string(share));
    EXPECT_GE(share, 0.999) << agree << " of " << ours.size();
}
