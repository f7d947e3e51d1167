#pragma once
/// \file advance.h
/// \brief The paper's layer-advancing procedure ("Results"): with the source mesh on one layer,
/// control layers are added one step of span at a time, each mapped from the previous control
/// layer and smoothed, and the connectivity swapped on all control layers so far; then every
/// other layer is mapped from its nearest control layer and smoothed.

#include "turbo/improve.h"
#include "turbo/map.h"
#include "turbo/quality.h"

#include <functional>
#include <string>
#include <vector>

namespace turbo {

/// \brief Options of advance_layers.
struct AdvanceOptions {
    /// Span fraction between control layers, [0, 1]; 0: every layer mapped from the source at
    /// once, the paper's way (with the angle polish after it, better and faster than a step).
    double step = 0.0;
    MapMethod method = MapMethod::patched;  ///< how a layer is mapped from another (map.h)
    /// Smoothing and swapping of the control layers (threads: smooth.threads). `improve.angles`
    /// is not used: the caller polishes the whole stack after advancing, and polishing control
    /// layers costs time for no better end.
    ImproveOptions improve;
    /// Called after each control layer is added, with its number (1-based) and the count of
    /// control layers after the source (progress reports); must not throw.
    std::function<void(int done, int total)> on_step;
    /// \brief Expert tuning: the defaults suit every blade row we mesh.
    struct Tuning {
        /// With step 0: if mapping every layer at once leaves a coordinate that is not finite, an
        /// inverted triangle after smoothing or periodic pairs off, start again from the source
        /// advancing this span fraction at a time, [0, 1] (AdvanceReport::fell_back says why); 0: never.
        double fallback_step = 0.1;
        /// With step 0, before falling back (fallback_step > 0): map each unusable layer again from
        /// its neighbour toward the source and smooth it; fall back only if one stays unusable. A
        /// strong twist spoils a few layers, whose neighbours share the topology and nearly the shape.
        bool repair = true;
        /// With step 0: smooth as smooth_layers_outward does (turbo-smooth --warm-start), each layer
        /// starting from its mapped points moved by its neighbours' smoothing displacement: faster,
        /// fewer layers to repair. false: from the mapped points, the paper's way.
        bool warm_start = true;
        int map_steps = 1;  ///< harmonic mapping: sub-steps per layer, 1 .. 1000 (MapOptions::tuning.steps)
    };
    Tuning tuning;
};

/// \brief One control layer added.
struct AdvanceStep {
    int layer = 0, from = 0;  ///< the control layer and the one it was mapped from
    int swaps = 0;            ///< swaps on all control layers after adding it
    int rounds = 0;           ///< rounds of smoothing and swapping that took
    int sweeps = 0;           ///< smoothing sweeps, summed over the control layers
    double min_tau = 0.0;     ///< over the control layers so far, after smoothing and swapping
};

/// \brief What advance_layers did.
struct AdvanceReport {
    std::vector<int> control_layers;  ///< in the order they were added (the source first)
    std::vector<AdvanceStep> steps;
    int swaps = 0;
    double min_tau = 0.0;  ///< over every layer at the end
    int inverted = 0;      ///< triangles with tau <= 0 on every layer at the end
    /// With step 0: the stack's quality after mapping every layer from the source, before and
    /// after smoothing (the paper's "mapping only" and "MS"), also when it fell back or was
    /// repaired (before the repair); with a
    /// step, unset (`mapped_set` false): mapping and smoothing interleave.
    OverallQuality mapped, smoothed;
    bool mapped_set = false;
    std::string fell_back;  ///< why mapping at once was given up for advancing ("" if it was not)
    /// With step 0: the layers that mapping at once left unusable and that were mapped again
    /// from their neighbour toward the source, then smoothed (AdvanceOptions::tuning.repair); `why`
    /// says what was wrong. Empty if none (or if it fell back).
    std::vector<int> repaired;
    std::string repaired_why;
};

/// \brief The control layers for \p step: the source layer, then away from it (both ways) the
/// layer whose span is nearest one step beyond the last control layer, until the end layers.
std::vector<int> control_layers(const LayerStack& stack, double step);

/// \brief Maps, smooths and swaps every layer except the source by the advancing procedure; with
/// step 0, maps every layer from the source at once and smooths them (no swapping). Layers other
/// than the source are overwritten. \throw InvalidInputError if the step is outside [0, 1] or
/// the source layer is unset; as map_layers otherwise.
AdvanceReport advance_layers(LayerStack& stack, const AdvanceOptions& options = {});

/// \brief Checks every field of \p options (and of the options it holds) against its range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const AdvanceOptions& options);

}  // namespace turbo
