#pragma once
/// \file stack.h
/// \brief The layer stack: one triangle topology shared by every spanwise layer, the 2-D
/// coordinates of every vertex on every layer, vertex roles, and the structured O-grid block of
/// each layer. Every tool reads a stack and writes a stack.

#include "turbo/blade.h"
#include "turbo/layer_surface.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <string>
#include <vector>

namespace turbo {

/// \brief Double-precision OpenMesh traits (OpenMesh's default point type is float).
struct StackTraits : public OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
    typedef OpenMesh::Vec3d Normal;
    VertexAttributes(OpenMesh::Attributes::Status);
    EdgeAttributes(OpenMesh::Attributes::Status);
    FaceAttributes(OpenMesh::Attributes::Status);
};

/// \brief The shared triangle topology. Its points hold the source layer's (m', theta, 0).
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<StackTraits>;

/// \brief What a vertex of the unstructured region is, and so how it may move.
enum class VertexRole : int {
    interior = 0,        ///< free
    interface = 1,       ///< on the O-grid's outer ring: fixed
    periodic_lower = 2,  ///< on the lower periodic rib; partner on the upper one
    periodic_upper = 3,  ///< on the upper periodic rib; partner = lower + one period
    inlet = 4,           ///< on the inlet line m' = const: slides along it
    outlet = 5,          ///< on the outlet line: slides along it
    corner = 6,          ///< where the inlet or outlet meets a periodic rib: fixed, paired
};

/// \brief Name of a role as written in messages and reports ("interior", "interface", ...).
const char* role_name(VertexRole role);

/// \brief The structured O-grid of one layer: ni nodes around (index i, counter-clockwise from
/// the leading edge; i = ni/2 at the trailing edge) times nj nodes off the wall (j = 0 on the
/// blade, j = nj - 1 the ring shared with the triangle region).
struct OGridBlock {
    int ni = 0, nj = 0;
    std::vector<Vec2> nodes;  ///< (m', theta), index i + ni * j
    const Vec2& at(int i, int j) const { return nodes[static_cast<std::size_t>(i + ni * j)]; }
    Vec2& at(int i, int j) { return nodes[static_cast<std::size_t>(i + ni * j)]; }
};

/// \brief One spanwise layer.
struct Layer {
    double span = 0.0;          ///< span fraction of its LayerSurface
    bool interior_set = false;  ///< whether its interior vertices have coordinates
    OGridBlock ogrid;
};

/// \brief The stack. Vertex data live in OpenMesh vertex properties so that topology changes
/// (flip, split) keep them aligned: the role, the periodic partner (-1 if none) and one
/// (m', theta) property per layer. Vertices 0 .. ni-1 are the O-grid ring in ring order.
class LayerStack {
public:
    /// \brief An empty stack over the passage of \p endwalls (a Blade whose sections may be
    /// empty) with the given layers; properties registered, no vertices yet.
    LayerStack(const Blade& endwalls, std::vector<double> spans, int ni, int nj);

    LayerStack(const LayerStack& other);
    LayerStack& operator=(const LayerStack& other);
    LayerStack(LayerStack&&) = default;
    LayerStack& operator=(LayerStack&&) = default;

    TriMesh& mesh() { return mesh_; }
    const TriMesh& mesh() const { return mesh_; }

    int layer_count() const { return static_cast<int>(layers_.size()); }
    Layer& layer(int k) { return layers_[static_cast<std::size_t>(k)]; }
    const Layer& layer(int k) const { return layers_[static_cast<std::size_t>(k)]; }
    int ni() const { return ni_; }
    int nj() const { return nj_; }

    const Blade& endwalls() const { return endwalls_; }
    const MeridionalMap& meridional() const { return map_; }
    LayerSurface surface(int k) const { return LayerSurface(map_, layer(k).span); }
    /// \brief The periodic shift in theta (2*pi/N) or y (the pitch).
    double period() const { return map_.period(); }

    /// \brief Adds a vertex with its role and coordinates on every layer (NaN = unset).
    OpenMesh::VertexHandle add_vertex(VertexRole role, const std::vector<Vec2>& per_layer);

    VertexRole role(OpenMesh::VertexHandle v) const { return static_cast<VertexRole>(mesh_.property(role_, v)); }
    void set_role(OpenMesh::VertexHandle v, VertexRole r) { mesh_.property(role_, v) = static_cast<int>(r); }
    int partner(OpenMesh::VertexHandle v) const { return mesh_.property(partner_, v); }
    void set_partner(OpenMesh::VertexHandle v, int p) { mesh_.property(partner_, v) = p; }

    Vec2 point(int k, OpenMesh::VertexHandle v) const {
        const OpenMesh::Vec2d& p = mesh_.property(coords_[static_cast<std::size_t>(k)], v);
        return {p[0], p[1]};
    }
    void set_point(int k, OpenMesh::VertexHandle v, const Vec2& p) {
        mesh_.property(coords_[static_cast<std::size_t>(k)], v) = OpenMesh::Vec2d(p.x(), p.y());
    }
    /// \brief The raw coordinate array of layer k, one entry per vertex index.
    std::vector<OpenMesh::Vec2d>& coordinates(int k) {
        return mesh_.property(coords_[static_cast<std::size_t>(k)]).data_vector();
    }
    const std::vector<OpenMesh::Vec2d>& coordinates(int k) const {
        return mesh_.property(coords_[static_cast<std::size_t>(k)]).data_vector();
    }

    int source_layer = 0;    ///< the layer the source mesh was generated on
    std::string blade_file;  ///< where the blade came from
    std::string settings;    ///< the options that built the stack, for the record

    /// \brief Rebuilds the halfedge structure from the faces (in index order, each in its own
    /// corner order), as reading the stack from a file does: after topology changes (flips) the
    /// in-memory stack and its file copy then number edges and halfedges alike, so every later
    /// stage gives the same result on either.
    void rebuild_topology();

    /// \brief Replaces the mesh by \p m, which must carry this stack's vertex properties (as
    /// read from a file); binds them and marks them persistent.
    void adopt_mesh(TriMesh&& m);

    /// \brief The mesh, writable through a const stack: the writer attaches its file-only mesh
    /// properties for the duration of a write and removes them again. Not for other uses.
    TriMesh& mesh_for_writing() const { return mesh_; }

    /// \brief Property handles, for the IO module.
    OpenMesh::VPropHandleT<int> role_handle() const { return role_; }
    OpenMesh::VPropHandleT<int> partner_handle() const { return partner_; }
    OpenMesh::VPropHandleT<OpenMesh::Vec2d> coords_handle(int k) const { return coords_[static_cast<std::size_t>(k)]; }

private:
    void register_properties();
    void bind_properties();  // after a copy: find the handles by name

    Blade endwalls_;
    MeridionalMap map_;
    int ni_, nj_;
    std::vector<Layer> layers_;
    mutable TriMesh mesh_;  // mutable only for mesh_for_writing()
    OpenMesh::VPropHandleT<int> role_, partner_;
    std::vector<OpenMesh::VPropHandleT<OpenMesh::Vec2d>> coords_;
};

/// \brief Property name of layer k's coordinates: "turbo:q:000", "turbo:q:001", ...
std::string layer_property_name(int k);

}  // namespace turbo
