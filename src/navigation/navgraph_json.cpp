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
    return g;
}

}  // namespace indoormap
