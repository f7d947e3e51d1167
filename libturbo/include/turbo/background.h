#pragma once
/// \file background.h
/// \brief The paper's background meshes for mapping: the unstructured region of every layer is
/// split into the same six four-sided blocks, each covered by a structured grid (transfinite
/// interpolation of its sides) with the same counts on every layer, so that a point located in
/// a cell of one layer has a corresponding place in the same cell of any other layer.
///
/// Block layout, per layer (the same stack vertices on every layer): dividing segments join
/// the O-grid ring to the boundary: D1 from a ring node near the leading edge to the inlet
/// node nearest the inlet's middle, D2 from near the trailing edge to the outlet's middle
/// node, D3 and D5 from the ring's lower side to lower periodic-rib nodes near the leading and
/// trailing edges, D4 and D6 likewise on the upper side. The blocks are upstream lower and
/// upper, passage lower and upper, downstream lower and upper. The dividers are chosen once
/// per stack, as straight segments that meet the ring and the boundary as squarely as possible
/// on every layer and cross nothing on any layer.

#include "turbo/stack.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace turbo {

/// \brief Bilinear point of the cell with corners c = {p00, p10, p11, p01} at (u, v).
Vec2 bilinear(const std::array<Vec2, 4>& c, double u, double v);

/// \brief The (u, v) with bilinear(c, u, v) = x, for a cell whose corners are counter-clockwise
/// and not folded; the root nearest the unit square. None if the cell is degenerate or x has no
/// preimage. Exact to rounding (Newton-polished): |bilinear(c, u, v) - x| ~ 1e-16 cell size.
std::optional<Vec2> invert_bilinear(const std::array<Vec2, 4>& c, const Vec2& x);

/// \brief The stack's outer boundary vertices, counter-clockwise on the source layer from the
/// inlet's lower corner (lower rib, outlet, upper rib, inlet). \throw InvalidInputError if the
/// boundary is not that sequence, a boundary vertex has no position on some layer, or the
/// ring (vertices 0 .. ni-1) is not a counter-clockwise O-grid ring on every layer.
std::vector<int> outer_boundary(const LayerStack& stack);

/// \brief A point's place in the background mesh: block, cell and local coordinates.
struct BackgroundLocation {
    int block = -1, i = 0, j = 0;
    double u = 0.0, v = 0.0;
};

/// \brief The six background blocks of a stack. Topology and counts are fixed at construction
/// from the stack's boundary vertices on all layers; grids are evaluated per layer.
class BackgroundMesh {
public:
    /// \brief One side piece: a chain of stack vertices, parameterised by chord length on the
    /// reference layer, divided into `cells` equal parameter steps.
    struct Leg {
        std::vector<int> vertices;
        int cells = 0;
    };
    /// \brief A block: sides bottom (p00 to p10), right (p10 to p11), top (p01 to p11) and left
    /// (p00 to p01), each a sequence of legs.
    struct Block {
        std::string name;
        std::array<std::vector<Leg>, 4> sides;
        int ni = 0, nj = 0;  ///< cells along bottom/top and along left/right
    };

    /// \brief Chooses the dividers and counts. The stack must outlive this object; only its
    /// boundary vertices (ring, ribs, inlet, outlet) are read, so mapping interior vertices
    /// while it exists is fine. \p reference is the layer whose chord lengths
    /// parameterise the sides (the source layer). \p spacing is the background cell size
    /// (0: the mean spacing of the reference layer's O-grid ring).
    /// \throw InvalidInputError if the stack's boundary is not an O-grid ring inside an inlet,
    /// outlet and periodic pair with unset-free positions; MeshingError if no valid divider
    /// exists for every layer.
    explicit BackgroundMesh(const LayerStack& stack, int reference, double spacing = 0.0);

    int block_count() const { return static_cast<int>(blocks_.size()); }
    const Block& block(int b) const { return blocks_[static_cast<std::size_t>(b)]; }
    int reference_layer() const { return reference_; }
    /// \brief The six dividers as (ring vertex, boundary vertex) pairs, D1 .. D6.
    const std::array<std::pair<int, int>, 6>& dividers() const { return dividers_; }

    /// \brief The grid nodes of block b on layer k, index i + (ni + 1) * j.
    std::vector<Vec2> grid(int k, int b) const;
    /// \brief The grid nodes of every block on layer k.
    std::vector<std::vector<Vec2>> grids(int k) const;

    /// \brief Cells of any block of \p grids with a non-positive corner Jacobian.
    static int folded_cells(const BackgroundMesh& bg, const std::vector<std::vector<Vec2>>& grids);

    /// \brief Locates x in the grids of one layer: the cell containing it, or if none does (x
    /// lies in the sliver between a curved boundary and the grid's chords) the nearest cell
    /// with (u, v) slightly outside the unit square.
    class Locator {
    public:
        Locator(const BackgroundMesh& bg, std::vector<std::vector<Vec2>> grids);
        std::optional<BackgroundLocation> locate(const Vec2& x) const;

    private:
        const BackgroundMesh* bg_;
        std::vector<std::vector<Vec2>> grids_;
        Vec2 lo_, hi_;
        int nx_ = 1, ny_ = 1;
        std::vector<std::vector<int>> buckets_;  // indices into cells_
        std::vector<std::array<int, 3>> cells_;  // (block, i, j)
        std::optional<BackgroundLocation> try_cell(int c, const Vec2& x, double& outside) const;
    };

    /// \brief The point at location \p at of \p grids (from grids(k)).
    Vec2 evaluate(const std::vector<std::vector<Vec2>>& grids, const BackgroundLocation& at) const;

private:
    struct SidePoint {
        int a = 0, b = 0;
        double w = 0.0;  // (1 - w) P(a) + w P(b)
    };
    // Per block: side points (bottom, right, top, left) and TFI weights of interior nodes.
    struct Plan {
        std::array<std::vector<SidePoint>, 4> side;
        std::vector<std::pair<double, double>> xi_eta;  // per node (i, j)
    };
    void plan_block(const LayerStack& stack, Block& block, Plan& plan) const;

    int reference_ = 0;
    std::vector<Block> blocks_;
    std::vector<Plan> plans_;
    std::array<std::pair<int, int>, 6> dividers_{};
    const LayerStack* stack_ = nullptr;
};

}  // namespace turbo
