// navgraph.json back into a NavGraph (what `route` and `eval navgraph` read; outputs::write_navgraph writes it).
#include "indoormap/navigation/navgraph.hpp"

#include <nlohmann/json.hpp>

namespace indoormap {

NavGraph navgraph_from_json(const nlohmann::json& j) {
    NavGraph g;
    auto p3 = [](const nlohmann::json& q) { return Eigen::Vector3d(q.at(0).get<double>(), q.at(1).get<double>(), q.at(2).get<double>()); };
    for (const auto& n : j.at("nodes")) {
        NavNode nd;
        nd.id = n.at("id").get<int>();
        nd.storey = n.at("storey").get<int>();
        nd.position = p3(n.at("position"));
        nd.room = n.value("room", 0);
        nd.kind = n.value("kind", std::string("bend"));
        nd.door = n.value("door", 0);
        g.nodes.push_back(nd);
    }
    for (const auto& l : j.at("links")) {
        NavLink lk;
        lk.id = l.at("id").get<int>();
        lk.a = l.at("from").get<int>() - 1;
        lk.b = l.at("to").get<int>() - 1;
        if (lk.a < 0 || lk.b < 0 || std::size_t(lk.a) >= g.nodes.size() || std::size_t(lk.b) >= g.nodes.size())
            throw std::out_of_range("link " + std::to_string(lk.id) + " names a node that does not exist");
        lk.length_m = l.at("length_m").get<double>();
        lk.clearance_m = l.value("clearance_m", 0.0);
        lk.via = l.value("via", std::string());
        lk.step_m = l.value("step_m", 0.0);
        for (const auto& q : l.at("polyline")) lk.polyline.push_back(p3(q));
        g.links.push_back(lk);
    }
    if (j.contains("walkable"))
        for (const auto& r : j.at("walkable")) {
            NavRaster R;
            R.storey = r.at("storey").get<int>();
            R.origin = {r.at("origin").at(0).get<double>(), r.at("origin").at(1).get<double>()};
            R.cell = r.at("cell_m").get<double>();
            R.w = r.at("width").get<int>();
            R.h = r.at("height").get<int>();
            if (R.w < 0 || R.h < 0 || !(R.cell > 0)) throw std::out_of_range("walkable raster of storey " + std::to_string(R.storey) + ": bad size");
            const std::size_t n = std::size_t(R.w) * std::size_t(R.h);
            R.walkable.reserve(n);
            std::uint8_t v = 0;
            for (const auto& run : r.at("runs")) {
                const std::size_t len = run.get<std::size_t>();
                if (len > n - R.walkable.size()) throw std::out_of_range("walkable raster of storey " + std::to_string(R.storey) + ": runs overflow");
                R.walkable.insert(R.walkable.end(), len, v);
                v = !v;
            }
            if (R.walkable.size() != n) throw std::out_of_range("walkable raster of storey " + std::to_string(R.storey) + ": runs do not fill it");
            g.rasters.push_back(std::move(R));
        }
    return g;
}

}  // namespace indoormap
