// turbo-blade: write a bundled preset blade, or report the geometry of any blade file.

#include "cli.h"

#include "turbo/blade_io.h"
#include "turbo/blade_surface.h"
#include "turbo/layer_surface.h"
#include "turbo/preset.h"
#include "turbo/section_metrics.h"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace {

using namespace turbo;

constexpr double pi = 3.14159265358979323846;

std::string row(const SectionMetrics& m, bool annular) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%7.2f %8.4f %8.4f %8.4f %8.4f %8.2f %8.2f %8.2f %8.2f %8.4f %6.3f", 100.0 * m.span,
                  annular ? m.r_min : m.r_min, annular ? m.r_max : m.r_max, m.chord, m.axial_chord, m.stagger,
                  m.inlet_angle, m.exit_angle, m.camber, m.max_thickness, m.max_thickness / m.chord);
    return buf;
}

void report(std::ostream& out, const std::string& path, const BladeSurface& surface,
            const std::vector<double>& layers) {
    const Blade& b = surface.blade();
    const bool annular = b.kind == MachineKind::annular;
    out << "blade " << b.name << " (" << path << ")\n";
    if (annular) {
        out << "  annular row, " << b.blade_count << " blades, pitch " << 360.0 / b.blade_count << " deg; file units "
            << b.units << "\n";
        auto extent = [&](const char* name, const std::vector<Vec2>& c) {
            double z0 = 1e300, z1 = -1e300, r0 = 1e300, r1 = -1e300;
            for (const Vec2& p : c) {
                z0 = std::min(z0, p.x()), z1 = std::max(z1, p.x());
                r0 = std::min(r0, p.y()), r1 = std::max(r1, p.y());
            }
            out << "  " << name << ": " << c.size() << " points, z " << z0 << " .. " << z1 << " m, r " << r0 << " .. "
                << r1 << " m\n";
        };
        extent("hub   ", b.hub);
        extent("shroud", b.shroud);
    } else {
        out << "  linear cascade, pitch " << b.pitch << " m, span z " << b.span_hub << " .. " << b.span_shroud
            << " m; file units " << b.units << "\n";
    }
    const char* header =
        annular ? "   span%    r_min    r_max    chord  ax.chrd  stagger    inlet     exit   camber    t_max    t/c"
                : "   span%    z_min    z_max    chord  ax.chrd  stagger    inlet     exit   camber    t_max    t/c";
    out << "\nsections (" << b.sections.size() << "; angles in deg from the meridional direction, lengths in m)\n";
    out << "  #" << header << "\n";
    const auto& spans = surface.section_spans();
    for (std::size_t k = 0; k < spans.size(); ++k) {
        char idx[32];
        std::snprintf(idx, sizeof idx, "%3zu", k + 1);
        out << idx << row(measure_section(surface.section(spans[k])), annular) << "\n";
    }
    const SectionMetrics hub = measure_section(surface.section(0.0));
    const SectionMetrics tip = measure_section(surface.section(1.0));
    char buf[160];
    std::snprintf(buf, sizeof buf, "\nstagger hub %.2f deg, tip %.2f deg: variation %.2f deg\n", hub.stagger,
                  tip.stagger, std::abs(hub.stagger - tip.stagger));
    out << buf;
    if (!layers.empty()) {
        out << "\nlayers (" << layers.size() << ", blade section interpolated on each)\n";
        out << "  #" << header << "\n";
        for (std::size_t k = 0; k < layers.size(); ++k) {
            char idx[32];
            std::snprintf(idx, sizeof idx, "%3zu", k);
            out << idx << row(measure_section(surface.section(layers[k])), annular) << "\n";
        }
    }
}

// A seed: decimal digits only, 0 .. 2^64 - 1.
std::uint64_t seed_value(const std::string& text) {
    const bool digits = !text.empty() && text.size() <= 20 && text.find_first_not_of("0123456789") == std::string::npos;
    errno = 0;
    const unsigned long long v = digits ? std::strtoull(text.c_str(), nullptr, 10) : 0;
    if (!digits || errno == ERANGE)
        throw turbo::cli::UsageError("--random takes a seed 0 .. 18446744073709551615, not '" + text + "'");
    return v;
}

}  // namespace

int main(int argc, char** argv) {
    return turbo::cli::run("turbo-blade", [&] {
        namespace po = boost::program_options;
        turbo::cli::Common common;
        std::string preset_name, info, output;
        std::string random_text;
        int layers = 0;
        double cluster = 0.0;
        bool list = false;
        po::options_description opts("turbo-blade options");
        // clang-format off
        opts.add_options()
            ("preset", po::value(&preset_name), "write the bundled blade NAME (rotor88, flared, cascade)")
            ("random", po::value(&random_text),
             "write the random blade row of seed N (0 .. 2^64 - 1; the ranges: turbo/preset.h); its parameters and "
             "the layer count to mesh it with on stderr")
            ("info", po::value(&info), "report the geometry of blade file FILE (.blade or .inf)")
            ("output,o", po::value(&output), "output file for --preset (default stdout)")
            ("layers", po::value(&layers)->default_value(0), "with --info: also report K layers (0: none)")
            ("cluster", po::value(&cluster)->default_value(0.0),
             "with --layers: first spacing at hub and shroud as a span fraction (0: uniform)")
            ("list-presets", po::bool_switch(&list), "list the bundled presets");
        // clang-format on
        opts.add(turbo::cli::common_options(common));
        if (!turbo::cli::parse("turbo-blade", "--preset NAME | --random N [-o FILE.blade] | --info FILE [--layers K]",
                               argc, argv, opts, common))
            return 0;
        if (list) {
            for (const std::string& n : turbo::preset_names()) std::cout << n << "\n";
            return 0;
        }
        if (int(!preset_name.empty()) + int(!info.empty()) + int(!random_text.empty()) != 1)
            throw turbo::cli::UsageError("give exactly one of --preset NAME, --random N and --info FILE");
        if (!random_text.empty()) {
            if (layers != 0) throw turbo::cli::UsageError("--layers goes with --info");
            const std::uint64_t random_seed = seed_value(random_text);
            const turbo::RandomBlade rb = turbo::random_blade(random_seed);
            const turbo::Blade blade = turbo::generate_blade(rb.design);
            const std::string what = "random blade " + std::to_string(random_seed) + ": " + rb.summary;
            turbo::cli::write_output(output, [&](std::ostream& out) {
                turbo::write_native_blade(out, blade,
                                          "generated by turbo-blade --random " + std::to_string(random_seed) +
                                              " (libturbo " TURBO_VERSION "): " + rb.summary);
            });
            if (!common.quiet) std::cerr << "turbo-blade: " << what << "\n";
            return 0;
        }
        if (!preset_name.empty()) {
            if (layers != 0) throw turbo::cli::UsageError("--layers goes with --info");
            const turbo::Blade blade = turbo::generate_blade(turbo::preset(preset_name));
            turbo::cli::write_output(output, [&](std::ostream& out) {
                turbo::write_native_blade(
                    out, blade, "generated by turbo-blade --preset " + preset_name + " (libturbo " TURBO_VERSION ")");
            });
            return 0;
        }
        if (!output.empty()) throw turbo::cli::UsageError("-o goes with --preset or --random");
        if (layers < 0 || layers == 1) throw turbo::cli::UsageError("--layers must be 0 or at least 2");
        const turbo::BladeSurface surface(turbo::cli::read_blade("turbo-blade", info, common.quiet));
        const std::vector<double> spans = layers ? turbo::layer_spans(layers, cluster) : std::vector<double>{};
        std::ostringstream text;
        report(text, info, surface, spans);
        std::cout << text.str();
        return 0;
    });
}
