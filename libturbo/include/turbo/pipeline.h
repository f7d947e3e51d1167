#pragma once
/// \file pipeline.h
/// \brief The whole method in one call: what `turbo mesh` makes, from a blade to the layer stack
/// and the certified volume mesh (Kim & Cizmas 2002, the stages in the paper's order).
///
/// The stages: the source stack (O-grids, ribs and the Delaunay source mesh, source.h), the
/// mapping to every layer with layer advancing and smoothing (advance.h), rounds of smoothing
/// and edge swapping on the quad-tubes with the angle polish (improve.h), node insertion in the
/// worst triangle tubes (refine.h), and extrusion into hexahedra and prisms (extrude.h) with the
/// exact validity certificate (volume_mesh.h). The global relaxation (relax.h) runs once, in the last of
/// those stages that smooths and swaps: node insertion's if vertices are inserted (its trials
/// judge the node-by-node state, and the relaxation then moves the inserted nodes too), else the
/// swapping stage's.

#include "turbo/advance.h"
#include "turbo/blade.h"
#include "turbo/blade_surface.h"
#include "turbo/endwall.h"
#include "turbo/extrude.h"
#include "turbo/improve.h"
#include "turbo/quality.h"
#include "turbo/refine.h"
#include "turbo/source.h"
#include "turbo/stack.h"
#include "turbo/volume_mesh.h"

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace turbo {

/// \brief Options of mesh_blade: one value for every stage; the defaults are `turbo mesh`'s.
struct MeshOptions {
    SourceOptions source;    ///< layers, endwall clustering, O-grid, source mesh size
    RefineOptions refine;    ///< vertices to insert (`add`, 400), or `until_size`
    ImproveOptions improve;  ///< smoothing, swapping, angle polish and relaxation of every stage
    /// Mapping and layer advancing; its `improve` is replaced by `improve` above.
    AdvanceOptions advance;
    bool volume = true;      ///< extrude and certify the volume mesh (false: the stack only)
    ExtrudeOptions extrude;  ///< hexahedra + prisms, or tetrahedra; `threads` is replaced
    /// Measure the paper's first two rows (mapping only, MS) on a copy of the stack when layer
    /// advancing interleaves them (advance.step > 0); with step 0 they are measured on the way.
    bool paper_rows = true;
    int threads = 1;  ///< worker threads of every stage (>= 1); the output does not depend on it
};

/// \brief One row of the paper's Tables 1-2: its figures, and ours over all layers.
struct PaperRow {
    const char* name = "";
    double paper_tau = 0.0;
    const char* paper_angles = "";
    bool measured = false;  ///< false: the stage did not run (or the row was not asked for)
    OverallQuality ours;
};

/// \brief One stage's wall time and its one-line summary.
struct StageTime {
    std::string stage;  ///< "source", "tables", "advance", "swap", "refine", "extrude"
    double seconds = 0.0;
    std::string summary;  ///< what it did, as `turbo mesh` prints it
};

/// \brief What mesh_blade did: per stage, the paper's rows and the end state.
struct MeshReport {
    std::vector<StageTime> stages;  ///< in the order they ran
    SourceReport source;
    AdvanceReport advance;
    ImproveReport improve;               ///< the swapping stage
    std::optional<RefineReport> refine;  ///< node insertion, if it ran
    EndwallReport endwall;               ///< layers clustered at an endwall made to follow it
    /// Mapping only, MS (smoothing), MS + ES (edge swapping), MS + ES + NI (node insertion).
    std::array<PaperRow, 4> paper;
    /// Notes on the way (defaults moved, a repair or a fallback of the mapping, fewer vertices
    /// added than asked), one line each, in order; `stage` says which stage made it.
    struct Note {
        std::string stage, text;
    };
    std::vector<Note> notes;
    double min_tau = 0.0;  ///< over every layer at the end
    int inverted = 0;      ///< triangles with tau <= 0 at the end
    bool settled = false;  ///< the last smoothing and swapping converged (within its limits)
};

/// \brief The stack, the volume mesh (empty unless MeshOptions::volume) and the report.
struct MeshResult {
    LayerStack stack;
    VolumeMesh volume;
    MeshReport report;
};

/// \brief Progress callbacks of mesh_blade (each may be empty; none may throw).
struct MeshProgress {
    std::function<void(const char* stage)> on_start;                     ///< a stage starts
    std::function<void(int done, int total, const char* what)> on_step;  ///< within a stage
    std::function<void(const StageTime&)> on_done;                       ///< a stage ended
    std::function<void(const MeshReport::Note&)> on_note;                ///< a note was added
};

/// \brief Runs the whole method on \p blade (see the file's description).
/// \throw InvalidOptionError for options out of range (validate(MeshOptions)); MeshingError
/// when a stage cannot make a valid result, its message starting with the stage ("extrude
/// stage: ...") and naming the layer and the cell.
MeshResult mesh_blade(const BladeSurface& blade, const MeshOptions& options = {}, const MeshProgress& progress = {});

/// \brief The same from a blade definition (BladeSurface with its default options).
MeshResult mesh_blade(const Blade& blade, const MeshOptions& options = {}, const MeshProgress& progress = {});

/// \brief ", K of N layers relaxed in I iterations in all (min tau A -> B)" for a relaxation's
/// reports (the layers it ran on; I over them all, second passes included); "" if it did not run.
std::string relaxation_summary(const std::vector<RelaxReport>& reports);

/// \brief The notes on mapping every layer at once that needed the repair or the fallback.
std::vector<std::string> advance_notes(const AdvanceReport& report, const AdvanceOptions& options);

/// \brief Checks every field of \p options (and of the options it holds) against its range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const MeshOptions& options);

}  // namespace turbo
