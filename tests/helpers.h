#pragma once
// Small blades and files built in code for the tests.

#include "turbo/blade.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

namespace turbo::test {

constexpr double pi = 3.14159265358979323846;

/// A fresh empty folder under the system temp folder.
inline std::filesystem::path temp_dir(const std::string& name) {
    auto d = std::filesystem::temp_directory_path() / ("libturbo-test-" + name);
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
}

/// An elliptical section on the cylinder of radius r: semi-axes a (along the chord, at angle
/// `stagger` from the axis) and b, centred at z = 0, theta = theta0; counter-clockwise in
/// (m', theta) unless `clockwise`.
inline std::vector<Vec3> ellipse_section(double r, int n, double a = 0.05, double b = 0.01, double stagger = 0.0,
                                         double theta0 = 0.0, bool clockwise = false) {
    std::vector<Vec3> pts;
    for (int i = 0; i < n; ++i) {
        const double t = 2.0 * pi * (clockwise ? -i : i) / n;
        const double x = a * std::cos(t), y = b * std::sin(t);
        const double z = x * std::cos(stagger) - y * std::sin(stagger);
        const double arc = x * std::sin(stagger) + y * std::cos(stagger);
        const double th = theta0 + arc / r;
        pts.emplace_back(r * std::cos(th), r * std::sin(th), z);
    }
    return pts;
}

/// A native blade file's text, assembled from parts that tests change one at a time.
struct TextBlade {
    std::string magic = "libturbo-blade 1";
    std::string units = "units m";
    std::string machine = "annular 40";
    std::vector<Vec2> hub{{-0.2, 1.0}, {0.2, 1.0}};
    std::vector<Vec2> shroud{{-0.2, 1.5}, {0.2, 1.5}};
    std::vector<std::vector<Vec3>> sections;

    /// Sections on cylinders at the given radii, staggered linearly from 0 to `twist`.
    static TextBlade simple(std::vector<double> radii = {1.0, 1.25, 1.5}, double twist = 0.6) {
        TextBlade t;
        for (std::size_t k = 0; k < radii.size(); ++k)
            t.sections.push_back(ellipse_section(radii[k], 40, 0.05, 0.01, twist * k / (radii.size() - 1)));
        return t;
    }

    std::string str() const {
        std::ostringstream os;
        os << std::setprecision(17);
        os << magic << "\n# a test blade\n" << units << "\n" << machine << "\n";
        os << "hub " << hub.size() << "\n";
        for (const Vec2& p : hub) os << p.x() << " " << p.y() << "\n";
        os << "shroud " << shroud.size() << "\n";
        for (const Vec2& p : shroud) os << p.x() << " " << p.y() << "\n";
        for (const auto& s : sections) {
            os << "section " << s.size() << "\n";
            for (const Vec3& p : s) os << p.x() << " " << p.y() << " " << p.z() << "\n";
        }
        return os.str();
    }
};

/// Options of a BladeGen export written by the tests.
struct ExportOptions {
    std::string units = "MM";
    char axis = 'Z';
    bool repeat_first_point = true;  ///< close each profile by repeating its first point
    bool stale_paths = true;         ///< name the curve files by paths that do not exist
    // Quirks of real exports.
    std::string line_end = "\n";  ///< "\r\n" for a Windows export
    bool extra_column = false;    ///< a fourth column on every curve-file line
    bool shroud_to_hub = false;   ///< the profiles listed from the shroud down
    int repeat_point = 0;         ///< repeat this point (1-based) of every curve exactly, if > 0
    bool blank_lines = false;     ///< blank lines and '#' comments between the points
};

/// Writes \p blade (annular) as a BladeGen .inf with hub, shroud and profile curve files.
inline std::filesystem::path write_bladegen(const std::filesystem::path& dir, const Blade& blade,
                                            const ExportOptions& o = {}) {
    const double f = 1.0 / unit_scale(o.units, "ExportOptions");
    const std::string& nl = o.line_end;
    // Inverse of the reader's permutation taking the axis to z.
    auto out = [&](std::ostream& os, const Vec3& p) {
        Vec3 q = p * f;
        if (o.axis == 'X') q = {q.z(), q.x(), q.y()};
        if (o.axis == 'Y') q = {q.y(), q.z(), q.x()};
        os << q.x() << "\t" << q.y() << "\t" << q.z() << (o.extra_column ? "\t0" : "") << nl;
    };
    auto points = [&](std::ostream& os, const std::vector<Vec3>& c) {
        for (std::size_t j = 0; j < c.size(); ++j) {
            out(os, c[j]);
            if (j + 1 == std::min(static_cast<std::size_t>(o.repeat_point), c.size())) out(os, c[j]);
            if (o.blank_lines && j % 7 == 3) os << nl << "# a comment" << nl << "  \t" << nl;
        }
    };
    auto curve = [&](const std::string& name, const std::vector<Vec2>& c) {
        std::ofstream os(dir / name, std::ios::binary);
        os << std::setprecision(17);
        std::vector<Vec3> c3;
        for (const Vec2& p : c) c3.emplace_back(p.y(), 0.0, p.x());
        points(os, c3);
    };
    curve("hub.curve", blade.hub);
    curve("shroud.curve", blade.shroud);
    {
        std::ofstream os(dir / "profile.curve", std::ios::binary);
        os << std::setprecision(17);
        const std::size_t K = blade.sections.size();
        for (std::size_t i = 0; i < K; ++i) {
            const std::size_t k = o.shroud_to_hub ? K - 1 - i : i;
            os << "# Profile " << k + 1 << " at " << std::fixed << std::setprecision(4) << 100.0 * k / (K - 1) << "%"
               << nl << std::defaultfloat << std::setprecision(17);
            points(os, blade.sections[k].points);
            if (o.repeat_first_point) out(os, blade.sections[k].points.front());
        }
    }
    const std::string pre = o.stale_paths ? "C:\\Users\\designer\\export\\" : "";
    std::ofstream inf(dir / "BladeGen.inf", std::ios::binary);
    inf << "!======  CFX-BladeGen Export  ========" << nl << "Axis of Rotation: " << o.axis << nl
        << "Number of Blade Sets: " << blade.blade_count << nl << "Number of Blades Per Set: 1" << nl
        << "Geometry Units: " << o.units << nl << "Blade 0 LE: EllipseEnd" << nl << "Blade 0 TE: EllipseEnd" << nl
        << "Hub Data File: " << pre << "hub.curve" << nl << "Shroud Data File: " << pre << "shroud.curve" << nl
        << "Profile Data File: " << pre << "profile.curve" << nl;
    return dir / "BladeGen.inf";
}

}  // namespace turbo::test
