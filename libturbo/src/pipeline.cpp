#include "turbo/pipeline.h"

#include "turbo/error.h"
#include "turbo/map.h"
#include "turbo/smooth.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <utility>

namespace turbo {

namespace {

std::string fmt(const char* f, double a) {
    char buf[160];
    std::snprintf(buf, sizeof buf, f, a);
    return buf;
}

std::array<PaperRow, 4> paper_rows() {
    std::array<PaperRow, 4> rows;
    rows[0] = {"mapping only (all from the source)", -0.6994, "-", false, {}};
    rows[1] = {"MS (all from the source)", -0.0643, "n/a .. 179.8", false, {}};
    rows[2] = {"MS + ES", 0.2137, "3.5 .. 150.0", false, {}};
    rows[3] = {"MS + ES + NI", 0.2512, "11.9 .. 147.3", false, {}};
    return rows;
}

void fill(PaperRow& row, const OverallQuality& q) {
    row.measured = true;
    row.ours = q;
}

// The stages' common frame: timing, the progress callbacks, the notes, and the stage named in
// a MeshingError.
class Stages {
public:
    Stages(MeshReport& report, const MeshProgress& progress) : report_(report), progress_(progress) {}

    void start(const char* stage) {
        stage_ = stage;
        t0_ = std::chrono::steady_clock::now();
        if (progress_.on_start) progress_.on_start(stage);
    }
    void step(int done, int total, const char* what) const {
        if (progress_.on_step) progress_.on_step(done, total, what);
    }
    void done(std::string summary) {
        StageTime t{stage_, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(),
                    std::move(summary)};
        report_.stages.push_back(t);
        if (progress_.on_done) progress_.on_done(report_.stages.back());
    }
    void note(std::string text) {
        report_.notes.push_back({stage_, std::move(text)});
        if (progress_.on_note) progress_.on_note(report_.notes.back());
    }
    const char* stage() const { return stage_; }

private:
    MeshReport& report_;
    const MeshProgress& progress_;
    const char* stage_ = "";
    std::chrono::steady_clock::time_point t0_;
};

// The options as every stage sees them: the one thread count, and the improve options where a
// stage takes its own copy.
MeshOptions stage_options(const MeshOptions& in) {
    MeshOptions o = in;
    o.source.threads = o.threads;
    o.improve.smooth.threads = o.threads;
    o.extrude.threads = o.threads;
    o.improve.on_round = nullptr;  // progress goes through MeshProgress
    o.advance.improve = o.improve;
    o.refine.improve = o.improve;
    o.refine.improve.on_round = nullptr;
    validate(o);
    return o;
}

// Mapping only and MS, measured on a copy: every layer mapped from the source at once, then
// smoothed (the stages the advancing procedure interleaves).
void measure_paper_rows(const LayerStack& stack, const MeshOptions& o, MeshReport& r) {
    LayerStack copy = stack;
    MapOptions mo;
    mo.method = o.advance.method;
    mo.tuning.steps = o.advance.tuning.map_steps;
    mo.threads = o.improve.smooth.threads;
    map_layers(copy, mo);
    fill(r.paper[0], overall_quality(copy, o.threads));
    smooth_layers(copy, o.improve.smooth);
    fill(r.paper[1], overall_quality(copy, o.threads));
}

void run_advance(LayerStack& stack, MeshOptions& o, Stages& stages, MeshReport& r) {
    stages.start("advance");
    o.advance.on_step = [&](int done, int total) { stages.step(done, total, "control layers"); };
    r.advance = advance_layers(stack, o.advance);
    const AdvanceReport& ar = r.advance;
    stages.done(std::to_string(ar.control_layers.size()) + " control layers, " + std::to_string(ar.swaps) + " swaps, " +
                map_method_name(o.advance.method) + " mapping" + fmt(", min tau %.4f", ar.min_tau));
    if (ar.mapped_set) {  // step 0: the advancing is the first two rows' mapping, then smoothing
        fill(r.paper[0], ar.mapped);
        fill(r.paper[1], ar.smoothed);
    }
    for (std::string& n : advance_notes(ar, o.advance)) stages.note(std::move(n));
}

void run_swap(LayerStack& stack, const MeshOptions& o, bool inserting, Stages& stages, MeshReport& r) {
    stages.start("swap");
    int round = 0;
    ImproveOptions io = o.improve;
    io.relax = o.improve.relax && !inserting;
    io.on_round = [&](const ImproveRound&) { stages.step(++round, o.improve.max_rounds, "rounds"); };
    r.improve = smooth_and_swap(stack, io);
    const ImproveReport& ir = r.improve;
    int swaps = 0;
    for (const auto& rd : ir.rounds) swaps += rd.swaps;
    stages.done(std::to_string(ir.rounds.size()) + " rounds of smoothing and swapping, " + std::to_string(swaps) +
                " swaps" + relaxation_summary(ir.relaxation) + fmt(", min tau %.4f", ir.min_tau_after));
    fill(r.paper[2], overall_quality(stack, o.threads));
    r.min_tau = ir.min_tau_after;
    r.inverted = ir.inverted_after;
    r.settled = ir.converged;
}

void run_refine(LayerStack& stack, const MeshOptions& o, Stages& stages, MeshReport& r) {
    stages.start("refine");
    RefineOptions ro = o.refine;  // its improve options are the stages' (stage_options)
    ro.on_step = [&](int done, int total) { stages.step(done, total, "vertices"); };
    const RefineReport rr = refine(stack, ro);
    int rejected = 0;
    for (const auto& s : rr.steps) rejected += s.rejected;
    stages.done(std::to_string(rr.inserted) + " vertices inserted, " + std::to_string(rr.removed) + " removed in " +
                std::to_string(rr.steps.size()) + " batches (" + std::to_string(rejected) + " candidates undone)" +
                relaxation_summary(rr.relaxation) + fmt(", min tau %.4f", rr.min_tau_after));
    if (ro.until_size && rr.oversize_after > 0)
        stages.note(std::to_string(rr.oversize_after) +
                    " triangle tubes remain larger than the length scale: no insertion in them kept the quality");
    else if (!ro.until_size && rr.inserted - rr.removed < ro.add)
        stages.note(std::to_string(rr.inserted - rr.removed) + " of " + std::to_string(ro.add) +
                    " vertices added: no further candidate kept the quality around it");
    fill(r.paper[3], overall_quality(stack, o.threads));
    r.min_tau = rr.min_tau_after;
    r.inverted = rr.inverted_after;
    if (rr.inserted + rr.removed > 0) r.settled = rr.converged;  // else the swapping's state stands
    r.refine = rr;
}

// Layers clustered at an endwall follow it (endwall.h); a stage only where layers cluster.
void run_endwall(LayerStack& stack, const MeshOptions& o, Stages& stages, MeshReport& r) {
    EndwallOptions eo;
    eo.threads = o.threads;
    std::vector<double> spans;
    for (int k = 0; k < stack.layer_count(); ++k) spans.push_back(stack.layer(k).span);
    if (evenly_spaced(spans)) return;
    stages.start("endwall");
    r.endwall = follow_endwalls(stack, eo);
    const auto q = overall_quality(stack, o.threads);
    r.min_tau = q.min_tau;
    r.inverted = q.inverted;
    stages.done(std::to_string(r.endwall.layers.size()) + " layers follow the endwalls (zones " +
                fmt("%.3g", r.endwall.hub_zone) + " and " + fmt("%.3g", r.endwall.shroud_zone) + " of the span" +
                (r.endwall.reduced > 0 ? ", " + std::to_string(r.endwall.reduced) + " of them less" : std::string()) +
                ")" + fmt(", min tau %.4f", r.min_tau));
}

VolumeMesh run_extrude(const LayerStack& stack, const MeshOptions& o, Stages& stages) {
    stages.start("extrude");
    VolumeMesh mesh = extrude(stack, o.extrude);
    certify_volume(mesh, o.threads);  // throws naming the cell
    stages.done(std::to_string(mesh.cell_count()) + " cells, valid");
    return mesh;
}

MeshResult run(const Blade* definition, const BladeSurface* surface, const MeshOptions& options,
               const MeshProgress& progress) {
    MeshOptions o = stage_options(options);
    MeshReport report;
    report.paper = paper_rows();
    Stages stages(report, progress);
    try {
        stages.start("source");
        std::optional<BladeSurface> built;
        if (surface == nullptr) surface = &built.emplace(*definition);
        LayerStack stack = build_source(*surface, o.source, &report.source);
        const SourceReport& sr = report.source;
        stages.done(std::to_string(sr.source_nodes) + " nodes, " + std::to_string(sr.triangles) +
                    " triangles on layer " + std::to_string(sr.source_layer) + fmt(", min tau %.4f", sr.min_tau));
        for (const std::string& n : sr.notes) stages.note(n);
        if (o.paper_rows && o.advance.step > 0.0) {
            stages.start("tables");
            measure_paper_rows(stack, o, report);
            char buf[96];
            std::snprintf(buf, sizeof buf, "mapping only %.4f, MS %.4f (for the summary)", report.paper[0].ours.min_tau,
                          report.paper[1].ours.min_tau);
            stages.done(buf);
        }
        run_advance(stack, o, stages, report);
        const bool inserting = o.refine.add > 0 || o.refine.until_size;
        run_swap(stack, o, inserting, stages, report);
        if (inserting) run_refine(stack, o, stages, report);
        run_endwall(stack, o, stages, report);
        VolumeMesh volume;
        if (o.volume) volume = run_extrude(stack, o, stages);
        return MeshResult{std::move(stack), std::move(volume), std::move(report)};
    } catch (const MeshingError& e) {
        throw MeshingError(std::string(stages.stage()) + " stage: " + e.what());
    }
}

}  // namespace

MeshResult mesh_blade(const BladeSurface& blade, const MeshOptions& options, const MeshProgress& progress) {
    return run(nullptr, &blade, options, progress);
}

MeshResult mesh_blade(const Blade& blade, const MeshOptions& options, const MeshProgress& progress) {
    return run(&blade, nullptr, options, progress);
}

std::string relaxation_summary(const std::vector<RelaxReport>& reports) {
    int ran = 0, kept = 0;
    long iterations = 0;
    double before = 1.0, after = 1.0;
    for (const auto& r : reports) {
        if (!r.relaxed) continue;
        ++ran;
        kept += r.kept;
        iterations += r.iterations;
        before = std::min(before, r.min_tau_before);
        after = std::min(after, r.min_tau_after);
    }
    if (ran == 0) return "";
    char buf[160];
    std::snprintf(buf, sizeof buf, ", %d of %d layers relaxed in %ld iterations in all (min tau %.4f -> %.4f)", kept,
                  ran, iterations, before, after);
    return buf;
}

std::vector<std::string> advance_notes(const AdvanceReport& r, const AdvanceOptions& o) {
    std::vector<std::string> notes;
    if (!r.repaired.empty())
        notes.push_back("mapping every layer from the source left " + std::to_string(r.repaired.size()) +
                        (r.repaired.size() == 1 ? " layer" : " layers") + " unusable (" + r.repaired_why +
                        "); mapped them again from their neighbours");
    if (!r.fell_back.empty()) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", o.tuning.fallback_step);
        notes.push_back("mapping every layer from the source failed (" + r.fell_back + "); advanced " + buf +
                        " of the span at a time instead");
    }
    return notes;
}

}  // namespace turbo
