#include "turbo/stack.h"

#include <array>
#include <cmath>
#include <cstdio>

namespace turbo {

const char* role_name(VertexRole role) {
    switch (role) {
        case VertexRole::interior:
            return "interior";
        case VertexRole::interface:
            return "interface";
        case VertexRole::periodic_lower:
            return "periodic_lower";
        case VertexRole::periodic_upper:
            return "periodic_upper";
        case VertexRole::inlet:
            return "inlet";
        case VertexRole::outlet:
            return "outlet";
        case VertexRole::corner:
            return "corner";
    }
    return "unknown";
}

std::string layer_property_name(int k) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "turbo:q:%03d", k);
    return buf;
}

LayerStack::LayerStack(const Blade& endwalls, std::vector<double> spans, int ni, int nj)
    : endwalls_(endwalls), map_(endwalls), ni_(ni), nj_(nj) {
    endwalls_.sections.clear();
    for (double s : spans) layers_.push_back(Layer{s, false, OGridBlock{ni, nj, {}}});
    register_properties();
}

void LayerStack::register_properties() {
    mesh_.add_property(role_, "turbo:role");
    mesh_.add_property(partner_, "turbo:partner");
    mesh_.property(role_).set_persistent(true);
    mesh_.property(partner_).set_persistent(true);
    coords_.resize(layers_.size());
    for (std::size_t k = 0; k < layers_.size(); ++k) {
        mesh_.add_property(coords_[k], layer_property_name(static_cast<int>(k)));
        mesh_.property(coords_[k]).set_persistent(true);
    }
}

void LayerStack::bind_properties() {
    mesh_.get_property_handle(role_, "turbo:role");
    mesh_.get_property_handle(partner_, "turbo:partner");
    coords_.resize(layers_.size());
    for (std::size_t k = 0; k < layers_.size(); ++k)
        mesh_.get_property_handle(coords_[k], layer_property_name(static_cast<int>(k)));
}

LayerStack::LayerStack(const LayerStack& o)
    : source_layer(o.source_layer),
      blade_file(o.blade_file),
      settings(o.settings),
      endwalls_(o.endwalls_),
      map_(o.map_),
      ni_(o.ni_),
      nj_(o.nj_),
      layers_(o.layers_),
      mesh_(o.mesh_) {
    bind_properties();
}

LayerStack& LayerStack::operator=(const LayerStack& o) {
    if (this != &o) {
        LayerStack copy(o);
        *this = std::move(copy);
    }
    return *this;
}

void LayerStack::adopt_mesh(TriMesh&& m) {
    mesh_ = std::move(m);
    bind_properties();
    mesh_.property(role_).set_persistent(true);
    mesh_.property(partner_).set_persistent(true);
    for (auto& h : coords_) mesh_.property(h).set_persistent(true);
}

void LayerStack::rebuild_topology() {
    std::vector<std::array<OpenMesh::VertexHandle, 3>> faces;
    faces.reserve(mesh_.n_faces());
    for (const auto f : mesh_.faces()) {
        std::array<OpenMesh::VertexHandle, 3> t;
        std::size_t i = 0;
        for (const auto v : mesh_.fv_range(f)) t[i++] = v;
        faces.push_back(t);
    }
    for (const auto f : mesh_.faces()) mesh_.delete_face(f, false);
    mesh_.garbage_collection();
    for (const auto& t : faces) mesh_.add_face(t[0], t[1], t[2]);
}

OpenMesh::VertexHandle LayerStack::add_vertex(VertexRole r, const std::vector<Vec2>& per_layer) {
    const Vec2& src = per_layer[static_cast<std::size_t>(source_layer)];
    const OpenMesh::VertexHandle v = mesh_.add_vertex(TriMesh::Point(src.x(), src.y(), 0.0));
    set_role(v, r);
    set_partner(v, -1);
    for (std::size_t k = 0; k < layers_.size(); ++k) set_point(static_cast<int>(k), v, per_layer[k]);
    return v;
}

}  // namespace turbo
