#include "turbo/blade_io.h"

#include "turbo/blade_surface.h"
#include "turbo/error.h"
#include "turbo/layer_surface.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

namespace turbo {

namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return "";
    const auto e = s.find_last_not_of(" \t\r\n");
    return s.substr(b, e - b + 1);
}

// A line-oriented reader that knows where it is, for messages "file:line: ...".
class LineReader {
public:
    LineReader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

    // Next line with its comment (from `comment` on) removed; false at the end of input.
    bool next(std::string& line, const std::string& comment = "#") {
        while (std::getline(in_, raw_)) {
            ++number_;
            if (raw_.find('\0') != std::string::npos) fail("binary data (a NUL byte)");
            line = raw_;
            const auto c = line.find_first_of(comment);
            if (c != std::string::npos) line.erase(c);
            line = trim(line);
            if (!line.empty()) return true;
        }
        if (in_.bad()) throw IOError(name_ + ": read error");
        return false;
    }
    const std::string& raw() const { return raw_; }
    int number() const { return number_; }
    const std::string& name() const { return name_; }
    std::string here() const { return name_ + ":" + std::to_string(number_); }
    [[noreturn]] void fail(const std::string& what) const { throw InvalidInputError(here() + ": " + what); }

private:
    std::istream& in_;
    std::string name_;
    std::string raw_;
    int number_ = 0;
};

// Splits on white space and commas.
std::vector<std::string> tokens(const std::string& line) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : line) {
        if (std::isspace(static_cast<unsigned char>(c)) || c == ',') {
            if (!cur.empty()) out.push_back(std::move(cur)), cur.clear();
        } else {
            cur += c;
        }
    }
    if (!cur.empty()) out.push_back(std::move(cur));
    return out;
}

std::optional<double> parse_double(const std::string& s) {
    double v = 0.0;
    const char* b = s.data();
    const char* e = b + s.size();
    if (b != e && *b == '+') ++b;
    const auto [p, ec] = std::from_chars(b, e, v);
    if (ec != std::errc() || p != e) return std::nullopt;
    return v;
}

// Numbers of a point line: exactly `n` finite numbers, or at least `n` when \p extra_columns
// (all of them read, the first `n` returned).
std::vector<double> numbers(const LineReader& r, const std::string& line, std::size_t n, const char* what,
                            bool extra_columns = false) {
    const std::vector<std::string> t = tokens(line);
    if (t.size() < n || (t.size() > n && !extra_columns))
        r.fail(std::string("expected ") + std::to_string(n) + " numbers (" + what + "), got '" + line + "'");
    std::vector<double> v;
    for (const std::string& s : t) {
        const auto d = parse_double(s);
        if (!d) r.fail("'" + s + "' is not a number");
        if (!std::isfinite(*d)) r.fail("'" + s + "' is not a finite number");
        v.push_back(*d);
    }
    v.resize(n);
    return v;
}

long parse_count(const LineReader& r, const std::string& s, const char* what) {
    long v = 0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size() || v < 1)
        r.fail(std::string("expected a positive whole number for ") + what + ", got '" + s + "'");
    return v;
}

// Drops the repeated closing point of a loop (within round-off of the loop's size).
// Drops the closing points: every trailing point that repeats the first (within 1e-9 of the
// section's size). All of them, so that reading what was written drops nothing more (a section
// whose last two points both repeat the first would otherwise lose one more on each round trip).
void drop_closing_point(std::vector<Vec3>& pts) {
    double size = 0.0;
    for (const Vec3& p : pts) size = std::max(size, (p - pts.front()).norm());
    while (pts.size() >= 2 && (pts.back() - pts.front()).norm() <= 1e-9 * size) pts.pop_back();
}

// Drops every point that repeats the point kept before it to within 1e-9 of the curve's length
// (exports repeat points exactly or to their print precision), with one note per curve naming
// the file line of the first and the points dropped. \p lines holds each point's line in
// \p file; \p what names the curve.
template <class P>
void drop_repeated_points(std::vector<P>& pts, const std::vector<int>& lines, const std::string& file,
                          const std::string& what, std::vector<std::string>& notes) {
    double length = 0.0;
    for (std::size_t i = 1; i < pts.size(); ++i) length += (pts[i] - pts[i - 1]).norm();
    std::vector<P> kept;
    kept.reserve(pts.size());
    std::vector<std::size_t> dropped;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        if (!kept.empty() && (pts[i] - kept.back()).norm() <= 1e-9 * length)
            dropped.push_back(i);
        else
            kept.push_back(pts[i]);
    }
    if (dropped.empty()) return;
    pts = std::move(kept);
    std::string note = file + ":" + std::to_string(lines[dropped.front()]) + ": " + what;
    if (dropped.size() == 1) {
        notes.push_back(note + " point " + std::to_string(dropped.front() + 1) +
                        " repeats the point before it; dropped");
        return;
    }
    note += " points";
    constexpr std::size_t listed = 6;
    for (std::size_t i = 0; i < std::min(dropped.size(), listed); ++i)
        note += (i ? ", " : " ") + std::to_string(dropped[i] + 1);
    if (dropped.size() > listed) note += ", ... (" + std::to_string(dropped.size()) + " in all)";
    notes.push_back(note + " repeat the points before them; dropped");
}

std::string section_name(std::size_t k, const BladeSection& s) {
    std::string name = "section " + std::to_string(k + 1);
    if (!s.label.empty()) name += " (" + s.label + ")";
    return name;
}

// Mean span fraction of a section's points.
double mean_span(const Blade& b, const MeridionalMap& map, const BladeSection& s) {
    double sum = 0.0;
    for (const Vec3& p : s.points) {
        const Vec2 mer = b.kind == MachineKind::annular ? Vec2(p.z(), std::hypot(p.x(), p.y())) : Vec2(p.x(), p.z());
        sum += map.to_ts(mer).y();
    }
    return sum / static_cast<double>(s.points.size());
}

// Exports list the sections from hub to shroud or from shroud to hub; sections that run
// strictly downwards in span are turned round, with a note.
void order_hub_to_shroud(Blade& b) {
    if (b.sections.size() < 2) return;
    for (const BladeSection& s : b.sections)
        for (const Vec3& p : s.points)
            if (!p.allFinite()) return;  // refused with its line by the validation
    const MeridionalMap map(b);
    double before = mean_span(b, map, b.sections.front());
    for (std::size_t k = 1; k < b.sections.size(); ++k) {
        const double here = mean_span(b, map, b.sections[k]);
        if (!(here < before)) return;
        before = here;
    }
    std::reverse(b.sections.begin(), b.sections.end());
    b.notes.push_back(b.sections.back().file + ": the sections run from shroud to hub; read in reverse order");
}

void validate(Blade& blade) {
    order_hub_to_shroud(blade);
    (void)BladeSurface(blade);
}

void scale_blade(Blade& b, double f) {
    for (Vec2& p : b.hub) p *= f;
    for (Vec2& p : b.shroud) p *= f;
    for (BladeSection& s : b.sections)
        for (Vec3& p : s.points) p *= f;
    b.span_hub *= f;
    b.span_shroud *= f;
    b.pitch *= f;
}

}  // namespace

Blade read_native_blade(std::istream& in, const std::string& name) {
    LineReader r(in, name);
    Blade b;
    b.source = name;
    b.name = fs::path(name).stem().string();
    std::string line;
    if (!r.next(line)) throw InvalidInputError(name + ": empty file, not a libturbo blade file");
    {
        const auto t = tokens(line);
        if (t.size() != 2 || t[0] != "libturbo-blade")
            r.fail("not a libturbo blade file (expected 'libturbo-blade 1' first)");
        if (t[1] != "1") r.fail("unsupported libturbo-blade format version '" + t[1] + "'");
    }
    std::optional<std::string> units;
    int units_line = 0;
    bool have_kind = false;
    auto once = [&](bool seen, const std::string& key) {
        if (seen) r.fail("'" + key + "' given twice");
    };
    while (r.next(line)) {
        const auto t = tokens(line);
        if (t.empty()) r.fail("expected a keyword, got '" + line + "'");
        const std::string& key = t[0];
        if (key == "name") {
            if (t.size() < 2) r.fail("'name' needs a value");
            b.name = trim(line.substr(4));
        } else if (key == "units") {
            once(units.has_value(), key);
            if (t.size() != 2) r.fail("'units' needs one value: m, cm, mm, in or ft");
            unit_scale(t[1], r.here());
            units = t[1];
            units_line = r.number();
        } else if (key == "annular" || key == "cascade") {
            once(have_kind, "annular/cascade");
            have_kind = true;
            if (t.size() != 2) r.fail("'" + key + "' needs one value");
            if (key == "annular") {
                b.kind = MachineKind::annular;
                const auto n = parse_double(t[1]);
                if (!n || *n != std::floor(*n) || *n < 1 || *n > 1e6)
                    r.fail("the blade count must be a whole number >= 1, got '" + t[1] + "'");
                b.blade_count = static_cast<int>(*n);
            } else {
                b.kind = MachineKind::cascade;
                const auto p = parse_double(t[1]);
                if (!p || !std::isfinite(*p) || !(*p > 0.0))
                    r.fail("the pitch must be a positive number, got '" + t[1] + "'");
                b.pitch = *p;
            }
        } else if (key == "hub" || key == "shroud") {
            auto& curve = key == "hub" ? b.hub : b.shroud;
            once(!curve.empty(), key);
            if (t.size() != 2) r.fail("'" + key + "' needs the number of (z r) points");
            const long n = parse_count(r, t[1], "the point count");
            (key == "hub" ? b.hub_line : b.shroud_line) = r.number();
            std::vector<int> lines;
            for (long i = 0; i < n; ++i) {
                if (!r.next(line))
                    throw InvalidInputError(name + ": truncated: the " + key + " curve has " + std::to_string(i) +
                                            " of " + std::to_string(n) + " points");
                const auto v = numbers(r, line, 2, "z r");
                curve.emplace_back(v[0], v[1]);
                lines.push_back(r.number());
            }
            drop_repeated_points(curve, lines, name, key, b.notes);
        } else if (key == "span") {
            if (t.size() != 3) r.fail("'span' needs two values: z of the hub and shroud planes");
            const auto v = numbers(r, line.substr(4), 2, "z_hub z_shroud");
            b.span_hub = v[0];
            b.span_shroud = v[1];
            b.hub_line = b.shroud_line = r.number();
        } else if (key == "section") {
            if (t.size() < 2) r.fail("'section' needs the number of (x y z) points");
            const long n = parse_count(r, t[1], "the point count");
            BladeSection s;
            s.file = name;
            const auto lab = line.find(t[1], 7) + t[1].size();
            s.label = trim(line.substr(lab));
            s.points.reserve(static_cast<std::size_t>(std::min(n, 4096L)));
            std::vector<int> lines;
            for (long i = 0; i < n; ++i) {
                if (!r.next(line))
                    throw InvalidInputError(name + ": truncated: section " + std::to_string(b.sections.size() + 1) +
                                            " has " + std::to_string(i) + " of " + std::to_string(n) + " points");
                if (i == 0) s.line = r.number();
                const auto v = numbers(r, line, 3, "x y z");
                s.points.emplace_back(v[0], v[1], v[2]);
                lines.push_back(r.number());
            }
            drop_repeated_points(s.points, lines, name, section_name(b.sections.size(), s), b.notes);
            drop_closing_point(s.points);
            b.sections.push_back(std::move(s));
        } else {
            r.fail("unknown keyword '" + key + "'");
        }
    }
    if (!units) throw InvalidInputError(name + ": units missing (add 'units m', cm, mm, in or ft)");
    if (!have_kind) throw InvalidInputError(name + ": the machine is missing ('annular N' or 'cascade PITCH')");
    if (b.kind == MachineKind::annular) {
        if (b.hub.empty()) throw InvalidInputError(name + ": the hub curve is missing");
        if (b.shroud.empty()) throw InvalidInputError(name + ": the shroud curve is missing");
    } else if (b.hub_line == 0) {
        throw InvalidInputError(name + ": the cascade's 'span z_hub z_shroud' is missing");
    }
    if (b.sections.empty()) throw InvalidInputError(name + ": no blade sections");
    b.units = *units;
    scale_blade(b, unit_scale(*units, name + ":" + std::to_string(units_line)));
    validate(b);
    return b;
}

namespace {

// Points of a BladeGen curve file: lines of "x y z"; '#' and '!' start comments. In a profile
// file a comment line naming a "profile" starts a new section.
struct CurveFile {
    struct Part {
        std::string label;
        int line = 0;
        std::vector<Vec3> points;
        std::vector<int> lines;  // of each point
    };
    std::vector<Part> parts;
    std::vector<std::string> notes;
};

CurveFile read_curve_file(const std::string& path, bool split_profiles) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IOError(path + ": cannot open file");
    CurveFile f;
    std::string pending_label;
    bool new_part = true;
    LineReader rr(in, path);  // keeps comment lines: they may be profile headers
    std::string raw;
    std::size_t columns = 0;  // of the first line with more than three
    while (rr.next(raw, "")) {
        const char c0 = raw[0];
        if (c0 == '#' || c0 == '!') {
            if (split_profiles && lower(raw).find("profile") != std::string::npos) {
                pending_label = trim(raw.substr(1));
                new_part = true;
            }
            continue;
        }
        std::string data = raw;
        const auto c = data.find_first_of("#!");
        if (c != std::string::npos) data = trim(data.erase(c));
        const auto v = numbers(rr, data, 3, "x y z", true);
        if (columns == 0 && tokens(data).size() > 3) {
            columns = tokens(data).size();
            f.notes.push_back(rr.here() + ": " + std::to_string(columns) +
                              " columns; the first three read as x y z, the others ignored");
        }
        if (new_part || f.parts.empty()) {
            f.parts.push_back({pending_label, rr.number(), {}, {}});
            pending_label.clear();
            new_part = false;
        }
        f.parts.back().points.emplace_back(v[0], v[1], v[2]);
        f.parts.back().lines.push_back(rr.number());
    }
    if (f.parts.empty()) throw InvalidInputError(path + ": no points in the curve file");
    return f;
}

// Cyclic permutation taking the rotation axis to z (handedness preserved).
Vec3 to_z_axis(const Vec3& p, char axis) {
    if (axis == 'x') return {p.y(), p.z(), p.x()};
    if (axis == 'y') return {p.z(), p.x(), p.y()};
    return p;
}

std::string resolve(const fs::path& inf, const std::string& named, const std::string& key, int line) {
    const fs::path dir = inf.parent_path();
    fs::path p(named);
    if (p.is_relative()) p = dir / p;
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.string();
    // Stale paths are common (exports made on another machine, often Windows): fall back to the
    // file's base name beside the .inf.
    std::string base = named;
    const auto slash = base.find_last_of("/\\");
    if (slash != std::string::npos) base = base.substr(slash + 1);
    const fs::path beside = dir / base;
    if (fs::is_regular_file(beside, ec)) return beside.string();
    throw IOError(inf.string() + ":" + std::to_string(line) + ": " + key + " '" + named +
                  "' not found (also looked for " + beside.string() + ")");
}

}  // namespace

Blade read_bladegen(const std::string& inf_path) {
    std::ifstream in(inf_path, std::ios::binary);
    if (!in) throw IOError(inf_path + ": cannot open file");
    LineReader r(in, inf_path);
    std::map<std::string, std::pair<std::string, int>> keys;
    std::string line;
    while (r.next(line, "!#")) {
        const auto colon = line.find(':');
        if (colon == std::string::npos || colon == 0) r.fail("expected 'Key: value'");
        // Windows drive letters ("C:\...") sit in the value, after the first colon.
        keys[lower(trim(line.substr(0, colon)))] = {trim(line.substr(colon + 1)), r.number()};
    }
    if (keys.empty()) throw InvalidInputError(inf_path + ": empty file, not a BladeGen export");
    auto need = [&](const std::string& key) -> const std::pair<std::string, int>& {
        const auto it = keys.find(lower(key));
        if (it == keys.end() || it->second.first.empty())
            throw InvalidInputError(inf_path + ": '" + key + ":' is missing");
        return it->second;
    };
    auto at = [&](int l) { return inf_path + ":" + std::to_string(l); };

    Blade b;
    b.source = inf_path;
    b.name = fs::path(inf_path).stem().string();
    b.kind = MachineKind::annular;

    char axis = 'z';
    if (const auto it = keys.find("axis of rotation"); it != keys.end()) {
        const std::string a = lower(it->second.first);
        if (a != "x" && a != "y" && a != "z")
            throw InvalidInputError(at(it->second.second) + ": unknown axis of rotation '" + it->second.first +
                                    "' (expected X, Y or Z)");
        axis = a[0];
    }
    const auto& units = need("Geometry Units");
    const double scale = unit_scale(units.first, at(units.second));
    b.units = lower(units.first);

    const auto& sets = need("Number of Blade Sets");
    const auto n = parse_double(sets.first);
    if (!n || *n != std::floor(*n) || *n < 1 || *n > 1e6)
        throw InvalidInputError(at(sets.second) +
                                ": the number of blade sets must be a whole "
                                "number >= 1, got '" +
                                sets.first + "'");
    b.blade_count = static_cast<int>(*n);
    if (const auto it = keys.find("number of blades per set"); it != keys.end()) {
        const auto per = parse_double(it->second.first);
        if (!per || *per != std::floor(*per) || *per < 1)
            throw InvalidInputError(at(it->second.second) +
                                    ": the number of blades per set must be a whole number >= 1");
        if (*per != 1)
            throw InvalidInputError(at(it->second.second) + ": blade sets with splitter blades are not supported");
    }

    const fs::path inf(inf_path);
    for (const char* key : {"Hub Data File", "Shroud Data File"}) {
        const auto& v = need(key);
        const std::string path = resolve(inf, v.first, key, v.second);
        const CurveFile f = read_curve_file(path, false);
        const bool hub = std::string(key) == "Hub Data File";
        std::vector<Vec2>& curve = hub ? b.hub : b.shroud;
        for (const Vec3& q : f.parts.front().points) {
            const Vec3 p = to_z_axis(q, axis) * scale;
            curve.emplace_back(p.z(), std::hypot(p.x(), p.y()));
        }
        b.notes.insert(b.notes.end(), f.notes.begin(), f.notes.end());
        drop_repeated_points(curve, f.parts.front().lines, path, hub ? "hub" : "shroud", b.notes);
        (std::string(key) == "Hub Data File" ? b.hub_line : b.shroud_line) = v.second;
    }
    const auto& prof = need("Profile Data File");
    const std::string ppath = resolve(inf, prof.first, "Profile Data File", prof.second);
    const CurveFile profiles = read_curve_file(ppath, true);
    b.notes.insert(b.notes.end(), profiles.notes.begin(), profiles.notes.end());
    for (const CurveFile::Part& part : profiles.parts) {
        BladeSection s;
        s.file = ppath;
        s.line = part.line;
        s.label = part.label;
        for (const Vec3& q : part.points) s.points.push_back(to_z_axis(q, axis) * scale);
        drop_repeated_points(s.points, part.lines, ppath, section_name(b.sections.size(), s), b.notes);
        drop_closing_point(s.points);
        b.sections.push_back(std::move(s));
    }
    validate(b);
    return b;
}

Blade read_blade(const std::string& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw IOError(path + ": is a directory, not a blade file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IOError(path + ": cannot open file");
    if (lower(fs::path(path).extension().string()) == ".inf") return read_bladegen(path);
    // Sniff the content: a native file starts with its magic, an export has "Key: value" lines.
    std::string line;
    while (std::getline(in, line)) {
        const std::string t = trim(line);
        if (t.empty() || t[0] == '#') continue;
        if (t.rfind("libturbo-blade", 0) == 0) break;
        if (t[0] == '!' || lower(t).find("profile data file:") != std::string::npos) {
            in.close();
            return read_bladegen(path);
        }
        break;
    }
    in.clear();
    in.seekg(0);
    return read_native_blade(in, path);
}

namespace {
// Shortest text that reads back to the same double.
struct Num {
    double v;
};
std::ostream& operator<<(std::ostream& os, Num n) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, n.v);
    return os.write(buf, r.ptr - buf);
}
}  // namespace

void write_native_blade(std::ostream& out, const Blade& b, const std::string& comment) {
    std::ostringstream os;
    os << "libturbo-blade 1\n";
    if (!comment.empty()) {
        std::istringstream c(comment);
        std::string l;
        while (std::getline(c, l)) os << "# " << l << "\n";
    }
    if (!b.name.empty()) os << "name " << b.name << "\n";
    os << "units m\n";
    if (b.kind == MachineKind::annular) {
        os << "annular " << b.blade_count << "\n";
        for (const auto* c : {&b.hub, &b.shroud}) {
            os << (c == &b.hub ? "hub " : "shroud ") << c->size() << "  # z r\n";
            for (const Vec2& p : *c) os << Num{p.x()} << ' ' << Num{p.y()} << "\n";
        }
    } else {
        os << "cascade " << Num{b.pitch} << "\n";
        os << "span " << Num{b.span_hub} << ' ' << Num{b.span_shroud} << "  # z of hub and shroud planes\n";
    }
    for (const BladeSection& s : b.sections) {
        os << "section " << s.points.size();
        if (!s.label.empty()) os << ' ' << s.label;
        os << "\n";
        for (const Vec3& p : s.points) os << Num{p.x()} << ' ' << Num{p.y()} << ' ' << Num{p.z()} << "\n";
    }
    out << os.str();
    if (!out) throw IOError("write error");
}

}  // namespace turbo
