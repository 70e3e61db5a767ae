// ifc_render IN.ifc OUT_PREFIX [MAX_Z] — pictures of an IFC file's geometry as IfcPlusPlus reads it back: the STEP file
// read by ReaderSTEP, its products meshed by IfcPlusPlus's carve GeometryConverter (placements applied,
// openings cut out of their walls), the faces drawn with Cairo from the top (OUT_PREFIX_top.png) and from
// above at an angle (OUT_PREFIX_oblique.png), far faces first; with MAX_Z, faces wholly above it left out (a cut
// through a storey). A documentation tool (README, docs/).
#include <cairo.h>
#include <ifcpp/geometry/Carve/GeometryConverter.h>
#include <ifcpp/model/BuildingModel.h>
#include <ifcpp/reader/ReaderSTEP.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Face {
    std::vector<Eigen::Vector3d> pts;
    Eigen::Vector3d normal;
    std::string cls;
};

struct Colour {
    double r, g, b, a;
};

Colour colour_of(const std::string& cls) {
    static const std::map<std::string, Colour> c{{"IfcWall", {0.78, 0.78, 0.76, 1}}, {"IfcDoor", {0.62, 0.38, 0.2, 1}},
                                                 {"IfcWindow", {0.45, 0.7, 0.95, 1}}, {"IfcStair", {0.95, 0.6, 0.25, 1}},
                                                 {"IfcSpace", {0.55, 0.8, 0.6, 0.22}}};
    const auto it = c.find(cls);
    return it == c.end() ? Colour{0.6, 0.6, 0.6, 1} : it->second;
}

int messages = 0;
void on_message(void*, shared_ptr<StatusCallback::Message> m) {
    if (m->m_message_type == StatusCallback::MESSAGE_TYPE_WARNING || m->m_message_type == StatusCallback::MESSAGE_TYPE_ERROR) {
        ++messages;
        std::fprintf(stderr, "ifc_render: %ls\n", m->m_message_text.c_str());
    }
}

// Every face of every product's meshes, in world coordinates.
std::vector<Face> read_faces(const std::string& path) {
    auto model = std::make_shared<BuildingModel>();
    ReaderSTEP reader;
    reader.setMessageCallBack(nullptr, on_message);
    model->setMessageCallBack(nullptr, on_message);
    // loadModelFromFile of this IfcPlusPlus (0~git20190402) reads nothing on Linux, and says nothing: the file
    // is read here and parsed from memory.
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    std::string step = text.str();
    reader.loadModelFromString(step, model);
    GeometryConverter geometry(model);
    geometry.setMessageCallBack(nullptr, on_message);
    geometry.convertGeometry();
    std::vector<Face> faces;
    for (const auto& [id, product] : geometry.getShapeInputData()) {
        const auto object = product->m_ifc_object_definition.lock();
        if (!object) continue;
        const carve::math::Matrix T = product->getTransform();
        for (const auto& rep : product->m_vec_representations)
            for (const auto& item : rep->m_vec_item_data)
                for (const auto& meshset : item->m_meshsets)
                    for (const auto* mesh : meshset->meshes)
                        for (const auto* f : mesh->faces) {
                            Face face;
                            face.cls = object->className();
                            const auto* e = f->edge;
                            do {
                                const carve::geom::vector<3> v = T * e->vert->v;
                                face.pts.emplace_back(v.x, v.y, v.z);
                                e = e->next;
                            } while (e != f->edge);
                            if (face.pts.size() < 3) continue;
                            const Eigen::Vector3d n = (face.pts[1] - face.pts[0]).cross(face.pts[2] - face.pts[0]);
                            face.normal = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::UnitZ();
                            faces.push_back(std::move(face));
                        }
    }
    return faces;
}

// Faces seen along `view` (rows of the rotation: screen x, screen y, towards the viewer), far ones first.
void render(const std::vector<Face>& faces, const Eigen::Matrix3d& view, const std::string& out, const std::string& title) {
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const auto& f : faces)
        for (const auto& p : f.pts) {
            const Eigen::Vector3d q = view * p;
            lo = lo.cwiseMin(q.head<2>());
            hi = hi.cwiseMax(q.head<2>());
        }
    // 1400 pixels wide at most and 1000 high at most, the picture's shape the model's.
    const int margin = 40, title_h = 40;
    const double scale = std::min((1400 - 2 * margin) / std::max(1e-9, hi.x() - lo.x()), (1000 - 2 * margin - title_h) / std::max(1e-9, hi.y() - lo.y()));
    const int W = int(std::ceil((hi.x() - lo.x()) * scale)) + 2 * margin, H = int(std::ceil((hi.y() - lo.y()) * scale)) + 2 * margin + title_h;
    std::vector<std::pair<double, const Face*>> order;
    for (const auto& f : faces) {
        double depth = 0;
        for (const auto& p : f.pts) depth += (view * p).z();
        order.push_back({depth / double(f.pts.size()), &f});
    }
    std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, W, H);
    cairo_t* cr = cairo_create(surface);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    const Eigen::Vector3d light = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    for (const auto& [depth, f] : order) {
        const Colour c = colour_of(f->cls);
        const double shade = 0.55 + 0.45 * std::abs(f->normal.dot(light));
        cairo_new_path(cr);
        for (const auto& p : f->pts) {
            const Eigen::Vector3d q = view * p;
            cairo_line_to(cr, margin + (q.x() - lo.x()) * scale, H - margin - (q.y() - lo.y()) * scale);
        }
        cairo_close_path(cr);
        cairo_set_source_rgba(cr, c.r * shade, c.g * shade, c.b * shade, c.a);
        if (c.a < 1) {
            cairo_fill(cr);
            continue;
        }
        // Opaque faces drawn a hair larger (their own colour around them): no seams between the triangles.
        cairo_fill_preserve(cr);
        cairo_set_line_width(cr, 0.8);
        cairo_stroke(cr);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 18);
    cairo_move_to(cr, margin, 28);
    cairo_show_text(cr, title.c_str());
    cairo_surface_write_to_png(surface, out.c_str());
    cairo_destroy(cr);
    cairo_surface_destroy(surface);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3 && argc != 4) {
        std::fprintf(stderr, "usage: ifc_render IN.ifc OUT_PREFIX [MAX_Z]   (writes OUT_PREFIX_top.png and OUT_PREFIX_oblique.png)\n");
        return 2;
    }
    std::vector<Face> faces = read_faces(argv[1]);
    if (argc == 4) {
        const double max_z = std::atof(argv[3]);
        std::erase_if(faces, [&](const Face& f) { return std::all_of(f.pts.begin(), f.pts.end(), [&](const auto& p) { return p.z() > max_z; }); });
    }
    if (faces.empty()) {
        std::fprintf(stderr, "ifc_render: %s: no geometry\n", argv[1]);
        return 1;
    }
    std::map<std::string, std::size_t> n;
    for (const auto& f : faces) ++n[f.cls];
    std::string counts;
    for (const auto& [cls, k] : n) counts += (counts.empty() ? "" : ", ") + cls + " " + std::to_string(k);
    std::printf("%zu faces (%s); %d reader/geometry warnings\n", faces.size(), counts.c_str(), messages);
    // Top: plan; oblique: turned 35 degrees about z, looked at from 40 degrees above the horizon.
    const std::string name = std::string(argv[1]).substr(std::string(argv[1]).find_last_of('/') + 1);
    render(faces, Eigen::Matrix3d::Identity(), std::string(argv[2]) + "_top.png", name + " - top view of the geometry as read back");
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(-35 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Matrix3d tilt = Eigen::AngleAxisd(-50 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
    render(faces, tilt * turn, std::string(argv[2]) + "_oblique.png", name + " - oblique view of the geometry as read back");
    return messages == 0 ? 0 : 1;
}
