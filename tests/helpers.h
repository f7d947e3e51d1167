#pragma once
// Small blades and files built in code for the tests.

#include "turbo/blade.h"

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
};

/// Writes \p blade (annular) as a BladeGen .inf with hub, shroud and profile curve files.
inline std::filesystem::path write_bladegen(const std::filesystem::path& dir, const Blade& blade,
                                            const ExportOptions& o = {}) {
    const double f = o.units == "MM"   ? 1000.0
                     : o.units == "CM" ? 100.0
                     : o.units == "IN" ? 1.0 / 0.0254
                     : o.units == "FT" ? 1.0 / 0.3048
                                       : 1.0;
    // Inverse of the reader's permutation taking the axis to z.
    auto out = [&](std::ostream& os, const Vec3& p) {
        Vec3 q = p * f;
        if (o.axis == 'X') q = {q.z(), q.x(), q.y()};
        if (o.axis == 'Y') q = {q.y(), q.z(), q.x()};
        os << q.x() << "\t" << q.y() << "\t" << q.z() << "\n";
    };
    auto curve = [&](const std::string& name, const std::vector<Vec2>& c) {
        std::ofstream os(dir / name);
        os << std::setprecision(17);
        for (const Vec2& p : c) out(os, Vec3(p.y(), 0.0, p.x()));
    };
    curve("hub.curve", blade.hub);
    curve("shroud.curve", blade.shroud);
    {
        std::ofstream os(dir / "profile.curve");
        os << std::setprecision(17);
        for (std::size_t k = 0; k < blade.sections.size(); ++k) {
            os << "# Profile " << k + 1 << " at " << std::fixed << std::setprecision(4)
               << 100.0 * k / (blade.sections.size() - 1) << "%\n"
               << std::defaultfloat << std::setprecision(17);
            for (const Vec3& p : blade.sections[k].points) out(os, p);
            if (o.repeat_first_point) out(os, blade.sections[k].points.front());
        }
    }
    const std::string pre = o.stale_paths ? "C:\\Users\\designer\\export\\" : "";
    std::ofstream inf(dir / "BladeGen.inf");
    inf << "!======  CFX-BladeGen Export  ========\n"
        << "Axis of Rotation: " << o.axis << "\n"
        << "Number of Blade Sets: " << blade.blade_count << "\n"
        << "Number of Blades Per Set: 1\n"
        << "Geometry Units: " << o.units << "\n"
        << "Blade 0 LE: EllipseEnd\nBlade 0 TE: EllipseEnd\n"
        << "Hub Data File: " << pre << "hub.curve\n"
        << "Shroud Data File: " << pre << "shroud.curve\n"
        << "Profile Data File: " << pre << "profile.curve\n";
    return dir / "BladeGen.inf";
}

}  // namespace turbo::test
