// turbo-quality: per-layer and overall statistics of a stack (or of a plain OFF mesh); with
// --volume also the stack's volume mesh, extruded in memory: its certificate and TurboGrid's
// measures of its 3-D cells.

#include "cli.h"

#include "turbo/extrude.h"
#include "turbo/off_io.h"

#include <Eigen/Geometry>
#include "turbo/quality.h"
#include "turbo/stack_io.h"
#include "turbo/volume_mesh.h"
#include "turbo/volume_stats.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>

namespace {

using namespace turbo;

using turbo::cli::json_number;

// The volume mesh of a stack as turbo-extrude (or turbo mesh -o MESH.vtu) makes it: its
// certificate and its figures.
struct VolumeReport {
    VolumeCheck check;
    VolumeStats stats;
};
VolumeReport volume_report(const LayerStack& st, bool tets, int threads) {
    ExtrudeOptions o;
    o.tets = tets;
    o.threads = threads;
    const VolumeMesh vm = extrude(st, o);
    return {check_volume(vm, threads), volume_stats(vm, threads)};
}

std::string volume_json(const VolumeReport& v) {
    const VolumeStats& s = v.stats;
    std::ostringstream os;
    os << "{\"nodes\": " << s.nodes << ", \"hexahedra\": " << s.hexes << ", \"prisms\": " << s.prisms
       << ", \"tetrahedra\": " << s.tets << ", \"valid\": " << (v.check.valid() ? "true" : "false")
       << ", \"invalid_cells\": " << v.check.invalid_cells
       << ", \"min_scaled_jacobian\": " << json_number(s.min_scaled_jacobian)
       << ", \"min_dihedral\": " << json_number(s.min_dihedral) << ", \"max_dihedral\": " << json_number(s.max_dihedral)
       << ",\n \"measures\": " << turbo::cli::volume_measures_json(s) << "}";
    return os.str();
}

std::string volume_text(const VolumeReport& v) {
    const VolumeStats& s = v.stats;
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "volume mesh (extruded in memory): %zu nodes, %zu hexahedra, %zu prisms, %zu tetrahedra; %s; min "
                  "scaled Jacobian %.4f, dihedral angles %.2f .. %.2f deg\n",
                  s.nodes, s.hexes, s.prisms, s.tets, v.check.valid() ? "valid" : v.check.describe().c_str(),
                  s.min_scaled_jacobian, s.min_dihedral, s.max_dihedral);
    return buf + turbo::cli::volume_measures_text(s, "");
}

void report_stack(const LayerStack& st, bool json, const std::optional<VolumeReport>& volume) {
    const std::vector<LayerQuality> q = stack_quality(st);
    LayerQuality all;
    all.min_tau = 1e300;
    all.min_angle = 1e300;
    all.max_angle = -1e300;
    all.ogrid.min_jacobian_ratio = 1e300;
    all.ogrid.min_angle = 1e300;
    all.ogrid.max_angle = -1e300;
    int set = 0;
    for (const LayerQuality& l : q) {
        all.periodic_error = std::max(all.periodic_error, l.periodic_error);
        if (l.set) all.rib_turning = std::max(all.rib_turning, l.rib_turning);
        all.ogrid.min_jacobian_ratio = std::min(all.ogrid.min_jacobian_ratio, l.ogrid.min_jacobian_ratio);
        all.ogrid.min_angle = std::min(all.ogrid.min_angle, l.ogrid.min_angle);
        all.ogrid.max_angle = std::max(all.ogrid.max_angle, l.ogrid.max_angle);
        all.ogrid.invalid_quads += l.ogrid.invalid_quads;
        if (!l.set) continue;
        ++set;
        all.min_tau = std::min(all.min_tau, l.min_tau);
        all.inverted += l.inverted;
        all.min_angle = std::min(all.min_angle, l.min_angle);
        all.max_angle = std::max(all.max_angle, l.max_angle);
    }
    std::ostringstream os;
    if (json) {
        os << "{\"layers\": [";
        for (std::size_t i = 0; i < q.size(); ++i) {
            const LayerQuality& l = q[i];
            os << (i ? ",\n  " : "\n  ") << "{\"layer\": " << l.layer << ", \"span\": " << json_number(l.span)
               << ", \"set\": " << (l.set ? "true" : "false") << ", \"nodes\": " << l.nodes
               << ", \"triangles\": " << l.triangles;
            if (l.set)
                os << ", \"min_tau\": " << json_number(l.min_tau) << ", \"mean_tau\": " << json_number(l.mean_tau)
                   << ", \"p1_tau\": " << json_number(l.p1_tau) << ", \"inverted\": " << l.inverted
                   << ", \"min_angle\": " << json_number(l.min_angle) << ", \"max_angle\": " << json_number(l.max_angle)
                   << ", \"rib_turning\": " << json_number(l.rib_turning);
            os << ", \"ogrid\": {\"min_jacobian_ratio\": " << json_number(l.ogrid.min_jacobian_ratio)
               << ", \"min_angle\": " << json_number(l.ogrid.min_angle)
               << ", \"max_angle\": " << json_number(l.ogrid.max_angle)
               << ", \"invalid_quads\": " << l.ogrid.invalid_quads
               << "}, \"periodic_error\": " << json_number(l.periodic_error) << "}";
        }
        os << "\n],\n\"overall\": {\"layers\": " << q.size() << ", \"set_layers\": " << set;
        if (set)
            os << ", \"min_tau\": " << json_number(all.min_tau) << ", \"inverted\": " << all.inverted
               << ", \"min_angle\": " << json_number(all.min_angle) << ", \"max_angle\": " << json_number(all.max_angle)
               << ", \"rib_turning\": " << json_number(all.rib_turning);
        os << ", \"ogrid\": {\"min_jacobian_ratio\": " << json_number(all.ogrid.min_jacobian_ratio)
           << ", \"min_angle\": " << json_number(all.ogrid.min_angle)
           << ", \"max_angle\": " << json_number(all.ogrid.max_angle)
           << ", \"invalid_quads\": " << all.ogrid.invalid_quads
           << "}, \"periodic_error\": " << json_number(all.periodic_error) << "}";
        if (volume) os << ",\n\"volume\": " << volume_json(*volume);
        os << "}\n";
    } else {
        char buf[256];
        os << "layer   span%  nodes  tris   min_tau  mean_tau    p1_tau  inv  min_ang  max_ang | "
              "quad_jac  q_min_ang  q_max_ang bad | periodic_err rib_turn\n";
        for (const LayerQuality& l : q) {
            if (l.set)
                std::snprintf(buf, sizeof buf, "%5d %7.2f %6d %5d %9.4f %9.4f %9.4f %4d %8.2f %8.2f", l.layer,
                              100 * l.span, l.nodes, l.triangles, l.min_tau, l.mean_tau, l.p1_tau, l.inverted,
                              l.min_angle, l.max_angle);
            else
                std::snprintf(buf, sizeof buf, "%5d %7.2f %6d %5d %9s %9s %9s %4s %8s %8s", l.layer, 100 * l.span,
                              l.nodes, l.triangles, "unset", "-", "-", "-", "-", "-");
            os << buf;
            std::snprintf(buf, sizeof buf, " | %8.4f %10.2f %10.2f %3d | %12.3g", l.ogrid.min_jacobian_ratio,
                          l.ogrid.min_angle, l.ogrid.max_angle, l.ogrid.invalid_quads, l.periodic_error);
            os << buf;
            if (l.set)
                std::snprintf(buf, sizeof buf, " %8.2f\n", l.rib_turning);
            else
                std::snprintf(buf, sizeof buf, " %8s\n", "-");
            os << buf;
        }
        if (set)
            std::snprintf(buf, sizeof buf,
                          "overall: %zu layers (%d set): min tau %.4f, %d inverted, angles %.2f .. %.2f deg, "
                          "periodic rib turning at most %.2f deg; ",
                          q.size(), set, all.min_tau, all.inverted, all.min_angle, all.max_angle, all.rib_turning);
        else
            std::snprintf(buf, sizeof buf, "overall: %zu layers (none set); ", q.size());
        os << buf;
        std::snprintf(buf, sizeof buf,
                      "O-grid min Jacobian ratio %.4f, angles %.2f .. %.2f deg, %d invalid quads; "
                      "periodic error %.3g\n",
                      all.ogrid.min_jacobian_ratio, all.ogrid.min_angle, all.ogrid.max_angle, all.ogrid.invalid_quads,
                      all.periodic_error);
        os << buf;
        if (volume) os << volume_text(*volume);
    }
    std::cout << os.str();
}

void report_off(const PolyMesh& m, const std::string& name, bool json) {
    // Signed quality of 3-D triangles: sign from the mean normal.
    Vec3 mean(0, 0, 0);
    for (const auto& f : m.faces) {
        if (f.size() != 3)
            throw InvalidInputError(name + ": face with " + std::to_string(f.size()) +
                                    " vertices: only triangles are scored");
        mean += (m.points[f[1]] - m.points[f[0]]).cross(m.points[f[2]] - m.points[f[0]]);
    }
    double mn = 1e300, sum = 0, amin = 1e300, amax = -1e300;
    int inverted = 0;
    for (const auto& f : m.faces) {
        const Vec3 &a = m.points[f[0]], &b = m.points[f[1]], &c = m.points[f[2]];
        const Vec3 n = (b - a).cross(c - a);
        const double den = (b - a).squaredNorm() + (c - a).squaredNorm() + (c - b).squaredNorm();
        const double t = den > 0 ? 2 * std::sqrt(3.0) * n.norm() * (n.dot(mean) >= 0 ? 1 : -1) / den : 0;
        mn = std::min(mn, t);
        sum += t;
        inverted += t <= 0;
        auto ang = [](const Vec3& p, const Vec3& q, const Vec3& r) {
            return std::atan2((q - p).cross(r - p).norm(), (q - p).dot(r - p)) * 180 / M_PI;
        };
        for (double x : {ang(a, b, c), ang(b, c, a), ang(c, a, b)}) amin = std::min(amin, x), amax = std::max(amax, x);
    }
    const double mean_tau = m.faces.empty() ? 0 : sum / m.faces.size();
    char buf[256];
    if (json)
        std::snprintf(buf, sizeof buf,
                      "{\"nodes\": %zu, \"triangles\": %zu, \"min_tau\": %s, \"mean_tau\": %s, \"inverted\": %d, "
                      "\"min_angle\": %s, \"max_angle\": %s}\n",
                      m.points.size(), m.faces.size(), json_number(mn).c_str(), json_number(mean_tau).c_str(), inverted,
                      json_number(amin).c_str(), json_number(amax).c_str());
    else
        std::snprintf(buf, sizeof buf,
                      "%zu nodes, %zu triangles: min tau %.4f, mean tau %.4f, %d inverted, angles %.2f .. %.2f deg\n",
                      m.points.size(), m.faces.size(), mn, mean_tau, inverted, amin, amax);
    std::cout << buf;
}

}  // namespace

int main(int argc, char** argv) {
    return turbo::cli::run("turbo-quality", [&] {
        namespace po = boost::program_options;
        turbo::cli::Common common;
        std::string input;
        bool json = false, volume = false, tets = false;
        po::options_description opts("turbo-quality options");
        // clang-format off
        opts.add_options()
            ("input,i", po::value(&input), "stack (.om) or OFF mesh; default stdin; also the first argument")
            ("json", po::bool_switch(&json), "machine-readable output")
            ("volume", po::bool_switch(&volume),
             "a stack: also extrude its volume mesh in memory (as turbo-extrude) and give its certificate and "
             "TurboGrid's measures of its 3-D cells (face angles, edge and volume ratios)")
            ("tets", po::bool_switch(&tets), "with --volume: the volume mesh split into tetrahedra (turbo-extrude --tets)");
        // clang-format on
        opts.add(turbo::cli::common_options(common));
        po::positional_options_description pos;
        pos.add("input", 1);
        if (!turbo::cli::parse("turbo-quality", "[stack.om [--volume [--tets]] | layer.off] [--json]", argc, argv, opts,
                               common, pos))
            return 0;
        if (tets && !volume) throw turbo::cli::UsageError("--tets goes with --volume");
        const turbo::cli::Input data = turbo::cli::read_input(input);
        if (data.is_stack()) {
            const LayerStack st = turbo::read_stack_bytes(data.bytes, data.name);
            std::optional<VolumeReport> v;
            if (volume) v = volume_report(st, tets, common.threads);
            report_stack(st, json, v);
        } else if (data.is_off()) {
            if (volume) throw turbo::cli::UsageError("--volume goes with a stack (.om), not an OFF mesh");
            std::istringstream in(data.bytes);
            report_off(turbo::read_off(in, data.name), data.name, json);
        } else {
            throw turbo::InvalidInputError(data.name + ": neither a libturbo stack (.om) nor an OFF mesh");
        }
        return 0;
    });
}
