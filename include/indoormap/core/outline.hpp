// Outlines of regions of a label raster as polygons with holes (room footprints for GeoJSON, DXF, IndoorGML
// and the report; truth rooms of a synth plan):
// cell boundaries are chained into rings with the region on their left, so outer rings run counter-clockwise
// and holes clockwise; where two cells of a region touch only at a corner the rings are kept apart (regions
// are 4-connected), so every ring is simple. Collinear vertices are dropped.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <vector>

namespace indoormap {

using Ring = std::vector<Eigen::Vector2d>;  ///< open ring (the first vertex is not repeated)
struct Polygon {
    Ring outer;
    std::vector<Ring> holes;
};
using MultiPolygon = std::vector<Polygon>;

/// Raster of labels (row-major, w × h, cell (0,0)'s corner at `origin`): one MultiPolygon per label > 0.
std::map<int, MultiPolygon> label_outlines(const std::vector<std::int32_t>& labels, int w, int h, const Eigen::Vector2d& origin,
                                          double cell);

double signed_area(const Ring& r);

}  // namespace indoormap
