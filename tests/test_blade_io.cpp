#include "helpers.h"

#include "turbo/blade_io.h"
#include "turbo/blade_surface.h"
#include "turbo/error.h"
#include "turbo/preset.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <sstream>

using namespace turbo;
using namespace turbo::test;

namespace {

Blade parse(const std::string& text) {
    std::istringstream in(text);
    return read_native_blade(in, "t.blade");
}

// The message of the InvalidInputError that parsing \p text throws ("" if none).
std::string error_of(const std::string& text) {
    try {
        parse(text);
    } catch (const InvalidInputError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(NativeFormat, ParsesAndConvertsUnits) {
    TextBlade t = TextBlade::simple();
    const Blade m = parse(t.str());
    EXPECT_EQ(m.kind, MachineKind::annular);
    EXPECT_EQ(m.blade_count, 40);
    ASSERT_EQ(m.sections.size(), 3u);
    EXPECT_EQ(m.sections[0].points.size(), 40u);
    EXPECT_EQ(m.sections[1].line, 53);  // 4 header lines, hub 3, shroud 3, section 1 41, header
    // The same blade in millimetres reads to the same metres.
    TextBlade mm = t;
    mm.units = "units mm";
    for (auto& p : mm.hub) p *= 1000.0;
    for (auto& p : mm.shroud) p *= 1000.0;
    for (auto& s : mm.sections)
        for (auto& p : s) p *= 1000.0;
    const Blade b = parse(mm.str());
    EXPECT_EQ(b.units, "mm");
    EXPECT_NEAR((b.sections[2].points[5] - m.sections[2].points[5]).norm(), 0.0, 1e-15);
    EXPECT_NEAR(b.shroud[1].y(), 1.5, 1e-15);
}

TEST(NativeFormat, RoundTripIsExact) {
    for (const std::string& name : preset_names()) {
        const Blade b = generate_blade(preset(name));
        std::ostringstream first;
        write_native_blade(first, b, "comment line 1\nline 2");
        std::istringstream in(first.str());
        const Blade c = read_native_blade(in, name + ".blade");
        ASSERT_EQ(c.sections.size(), b.sections.size());
        for (std::size_t k = 0; k < b.sections.size(); ++k) {
            ASSERT_EQ(c.sections[k].points.size(), b.sections[k].points.size());
            for (std::size_t j = 0; j < b.sections[k].points.size(); ++j)
                EXPECT_EQ(c.sections[k].points[j], b.sections[k].points[j]);
            EXPECT_EQ(c.sections[k].label, b.sections[k].label);
        }
        EXPECT_EQ(c.hub, b.hub);
        EXPECT_EQ(c.pitch, b.pitch);
        std::ostringstream second;
        write_native_blade(second, c, "comment line 1\nline 2");
        EXPECT_EQ(first.str(), second.str());
    }
}

TEST(NativeFormat, RepeatedClosingPointIsDropped) {
    TextBlade t = TextBlade::simple();
    for (auto& s : t.sections) s.push_back(s.front());
    const Blade b = parse(t.str());
    EXPECT_EQ(b.sections[0].points.size(), 40u);
}

TEST(NativeFormat, ClockwiseSectionsAreAccepted) {
    TextBlade ccw = TextBlade::simple(), cw = ccw;
    cw.sections[1] = ellipse_section(1.25, 40, 0.05, 0.01, 0.3, 0.0, true);
    const BladeSurface a(parse(ccw.str())), b(parse(cw.str()));
    const LayerSection sa = a.section(0.5), sb = b.section(0.5);
    EXPECT_GT(signed_area(sb.points), 0.0);
    for (double u : {0.0, 0.25, 0.5, 1.0, 1.5}) EXPECT_NEAR((sa.at(u) - sb.at(u)).norm(), 0.0, 1e-9) << u;
}

TEST(NativeFormat, Cascade) {
    const std::string text =
        "libturbo-blade 1\nunits cm\ncascade 10\nspan 0 10\n"
        "section 8\n0 0 0\n2 -1 0\n4 -1 0\n6 0 0\n6 1 0\n4 2 0\n2 2 0\n0 1 0\n"
        "section 8\n0 0 10\n2 -1 10\n4 -1 10\n6 0 10\n6 1 10\n4 2 10\n2 2 10\n0 1 10\n";
    const Blade b = parse(text);
    EXPECT_EQ(b.kind, MachineKind::cascade);
    EXPECT_DOUBLE_EQ(b.pitch, 0.1);
    EXPECT_DOUBLE_EQ(b.span_shroud, 0.1);
    EXPECT_DOUBLE_EQ(b.period(), 0.1);
}

struct BadCase {
    const char* what;
    std::function<void(TextBlade&)> edit;
    const char* message;
};

TEST(NativeFormat, ValidationErrors) {
    const std::vector<BadCase> cases = {
        {"wrong magic", [](TextBlade& t) { t.magic = "blade 1"; }, "not a libturbo blade file"},
        {"version", [](TextBlade& t) { t.magic = "libturbo-blade 7"; }, "unsupported"},
        {"unknown units", [](TextBlade& t) { t.units = "units furlong"; }, "unknown length unit 'furlong'"},
        {"units missing", [](TextBlade& t) { t.units = ""; }, "units missing"},
        {"punctuation line", [](TextBlade& t) { t.units = ", ,"; }, "expected a keyword"},
        {"blade count 0", [](TextBlade& t) { t.machine = "annular 0"; }, "blade count"},
        {"blade count 2.5", [](TextBlade& t) { t.machine = "annular 2.5"; }, "blade count"},
        {"machine missing", [](TextBlade& t) { t.machine = ""; }, "machine is missing"},
        {"hub missing", [](TextBlade& t) { t.hub.clear(); }, ""},
        {"nan", [](TextBlade& t) { t.sections[1][3].x() = NAN; }, "not a finite number"},
        {"inf", [](TextBlade& t) { t.hub[0].y() = INFINITY; }, "not a finite number"},
        {"too few points", [](TextBlade& t) { t.sections[1] = ellipse_section(1.25, 7); }, "at least 8"},
        {"open section", [](TextBlade& t) { t.sections[2].resize(25); }, "is open"},
        {"self-intersecting", [](TextBlade& t) { std::swap(t.sections[1][10], t.sections[1][30]); },
         "intersects itself"},
        {"out of span order", [](TextBlade& t) { std::swap(t.sections[0], t.sections[1]); },
         "not above the section before"},
        {"crossing sections",
         [](TextBlade& t) {
             // A section tilted in span so that it reaches into the next one's span range.
             for (auto& p : t.sections[1]) {
                 const double r = 1.25 + 3.0 * p.z();
                 const double th = std::atan2(p.y(), p.x());
                 p = {r * std::cos(th), r * std::sin(th), p.z()};
             }
             t.sections[2] = ellipse_section(1.3, 40);
             t.sections.push_back(ellipse_section(1.5, 40));
         },
         "section 3 crosses section 2"},
        {"hub above shroud", [](TextBlade& t) { std::swap(t.hub, t.shroud); }, "above the shroud"},
        {"beyond extrapolation", [](TextBlade& t) { t.sections[0] = ellipse_section(1.1, 40); }, "at most 5 %"},
        {"single section", [](TextBlade& t) { t.sections.resize(1); }, "at least two"},
        {"truncated", [](TextBlade& t) { t.sections[2].resize(30); }, ""},
    };
    for (const BadCase& c : cases) {
        TextBlade t = TextBlade::simple();
        c.edit(t);
        std::string text = t.str();
        if (std::string(c.what) == "truncated") text = text.substr(0, text.size() - 200);
        const std::string msg = error_of(text);
        EXPECT_FALSE(msg.empty()) << c.what << ": accepted";
        EXPECT_NE(msg.find(c.message), std::string::npos) << c.what << ": " << msg;
        EXPECT_EQ(msg.rfind("t.blade", 0), 0u) << c.what << ": names no file: " << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << c.what << ": more than one line";
    }
}

TEST(NativeFormat, RepeatedPointsAreDroppedWithOneNotePerCurve) {
    const TextBlade clean = TextBlade::simple();
    TextBlade t = clean;
    t.sections[0].insert(t.sections[0].begin() + 5, t.sections[0][4]);                            // exact
    t.sections[0].insert(t.sections[0].begin() + 20, t.sections[0][19] + Vec3(1e-11, 0.0, 0.0));  // near
    t.hub.insert(t.hub.begin() + 1, t.hub[0]);
    std::istringstream a(t.str()), b(clean.str());
    const Blade read = read_native_blade(a, "t.blade"), reference = read_native_blade(b, "t.blade");
    // 4 header lines, hub from line 6: the repeat is point 2 on line 7; section 1 from line 13,
    // its point 6 on line 18.
    ASSERT_EQ(read.notes.size(), 2u);
    EXPECT_EQ(read.notes[0], "t.blade:7: hub point 2 repeats the point before it; dropped");
    EXPECT_EQ(read.notes[1], "t.blade:18: section 1 points 6, 21 repeat the points before them; dropped");
    EXPECT_TRUE(reference.notes.empty());
    ASSERT_EQ(read.hub.size(), reference.hub.size());
    for (std::size_t k = 0; k < read.sections.size(); ++k) {
        ASSERT_EQ(read.sections[k].points.size(), reference.sections[k].points.size());
        for (std::size_t j = 0; j < read.sections[k].points.size(); ++j)
            EXPECT_EQ(read.sections[k].points[j], reference.sections[k].points[j]);
    }
    // Points apart by more than 1e-9 of the curve's length are kept (and refused if they fold).
    TextBlade apart = clean;
    apart.sections[1][7] = apart.sections[1][6] + Vec3(0.0, 0.0, 1e-6);
    std::istringstream c(apart.str());
    EXPECT_TRUE(read_native_blade(c, "t.blade").notes.empty());
}

TEST(NativeFormat, SectionsListedFromShroudToHubAreTurnedRound) {
    TextBlade t = TextBlade::simple();
    std::istringstream a(t.str());
    const Blade reference = read_native_blade(a, "t.blade");
    std::reverse(t.sections.begin(), t.sections.end());
    std::istringstream b(t.str());
    const Blade read = read_native_blade(b, "t.blade");
    ASSERT_EQ(read.notes.size(), 1u);
    EXPECT_EQ(read.notes[0], "t.blade: the sections run from shroud to hub; read in reverse order");
    for (std::size_t k = 0; k < read.sections.size(); ++k)
        EXPECT_EQ(read.sections[k].points, reference.sections[k].points);
    // Out of order but not reversed: refused.
    std::swap(t.sections[0], t.sections[1]);
    EXPECT_NE(error_of(t.str()).find("not above the section before"), std::string::npos) << error_of(t.str());
}

TEST(Units, WordsAndAbbreviationsInAnyCase) {
    EXPECT_EQ(unit_scale("Millimeters", ""), 0.001);
    EXPECT_EQ(unit_scale("MILLIMETRES", ""), 0.001);
    EXPECT_EQ(unit_scale("mm", ""), 0.001);
    EXPECT_EQ(unit_scale("Meter", ""), 1.0);
    EXPECT_EQ(unit_scale("Centimeters", ""), 0.01);
    EXPECT_EQ(unit_scale("Inches", ""), 0.0254);
    EXPECT_EQ(unit_scale("FEET", ""), 0.3048);
    EXPECT_THROW(unit_scale("furlong", "x"), InvalidInputError);
    EXPECT_THROW(unit_scale("", "x"), InvalidInputError);
}

TEST(NativeFormat, MessagesNameTheLine) {
    TextBlade t = TextBlade::simple();
    t.sections[1][3].x() = NAN;
    // 4 header lines, hub 3, shroud 3, section 1 41, header 52, points from 53
    EXPECT_NE(error_of(t.str()).find("t.blade:56:"), std::string::npos) << error_of(t.str());
    t = TextBlade::simple();
    t.sections[1] = ellipse_section(1.25, 7);
    EXPECT_NE(error_of(t.str()).find("t.blade:53: section 2"), std::string::npos) << error_of(t.str());
}

TEST(NativeFormat, HugeCountIsTruncationNotAllocation) {
    TextBlade t = TextBlade::simple();
    std::string text = t.str();
    const auto at = text.rfind("section 40");
    text.replace(at, 10, "section 999999999999");
    EXPECT_NE(error_of(text).find("truncated"), std::string::npos) << error_of(text);
}

class BladeGen : public ::testing::Test {
protected:
    Blade reference = generate_blade(preset("rotor88"));
};

TEST_F(BladeGen, ReadsExportWithStalePathsAndUnits) {
    for (const char* units : {"MM", "M", "IN"})
        for (char axis : {'Z', 'X', 'Y'}) {
            const auto dir = temp_dir(std::string("bladegen-") + units + axis);
            ExportOptions o;
            o.units = units;
            o.axis = axis;
            o.repeat_first_point = axis != 'Y';
            const auto inf = write_bladegen(dir, reference, o);
            const Blade b = read_blade(inf.string());
            EXPECT_EQ(b.blade_count, 50);
            ASSERT_EQ(b.sections.size(), reference.sections.size());
            EXPECT_EQ(b.sections[3].label, "Profile 4 at 30.0000%");
            for (std::size_t k = 0; k < b.sections.size(); ++k) {
                ASSERT_EQ(b.sections[k].points.size(), reference.sections[k].points.size());
                for (std::size_t j = 0; j < b.sections[k].points.size(); j += 17)
                    EXPECT_NEAR((b.sections[k].points[j] - reference.sections[k].points[j]).norm(), 0.0, 1e-12);
            }
            // The same surface as the native file's.
            const BladeSurface s(b), r(reference);
            for (std::size_t k = 0; k < s.section_spans().size(); ++k)
                EXPECT_NEAR(s.section_spans()[k], r.section_spans()[k], 1e-12);
        }
}

TEST_F(BladeGen, ReadsExportsWithTheirQuirks) {
    // Each quirk alone, then all at once: the same blade surface as the clean export's, and one
    // note for each thing tolerated.
    const BladeSurface r(reference);
    struct Case {
        const char* name;
        std::function<void(ExportOptions&)> quirk;
        std::vector<std::string> notes;  // parts of the expected notes, in order
    };
    const std::vector<Case> cases = {
        {"crlf", [](ExportOptions& o) { o.line_end = "\r\n"; }, {}},
        {"blank", [](ExportOptions& o) { o.blank_lines = true; }, {}},
        {"words", [](ExportOptions& o) { o.units = "Millimeters"; }, {}},
        {"columns",
         [](ExportOptions& o) { o.extra_column = true; },
         {"hub.curve:1: 4 columns; the first three read as x y z", "shroud.curve:1: 4 columns",
          "profile.curve:2: 4 columns"}},
        {"reversed",
         [](ExportOptions& o) { o.shroud_to_hub = true; },
         {"profile.curve: the sections run from shroud to hub; read in reverse order"}},
        {"repeat",
         [](ExportOptions& o) { o.repeat_point = 3; },
         {"hub.curve:3: hub point 3 repeats", "shroud.curve:3: shroud point 3 repeats",
          "profile.curve:5: section 1 (Profile 1 at 0.0000%) point 4 repeats"}},
        {"all",
         [](ExportOptions& o) {
             o.line_end = "\r\n";
             o.blank_lines = true;
             o.units = "millimetres";
             o.shroud_to_hub = true;
             o.repeat_point = 12;
             o.repeat_first_point = false;
         },
         {"hub point 3 repeats", "shroud point 3 repeats", "(Profile 11 at 100.0000%) point 13 repeats",
          "the sections run from shroud to hub"}},
    };
    for (const Case& c : cases) {
        ExportOptions o;
        c.quirk(o);
        const Blade b = read_blade(write_bladegen(temp_dir(std::string("quirk-") + c.name), reference, o).string());
        std::size_t profile_notes = 0;
        for (const std::string& n : b.notes) profile_notes += n.find("(Profile") != std::string::npos;
        ASSERT_EQ(b.sections.size(), reference.sections.size()) << c.name;
        const BladeSurface s(b);
        for (double span : {0.0, 0.37, 1.0}) {
            const LayerSection x = s.section(span), y = r.section(span);
            ASSERT_EQ(x.points.size(), y.points.size()) << c.name;
            for (std::size_t i = 0; i < x.points.size(); i += 13)
                EXPECT_NEAR((x.points[i] - y.points[i]).norm(), 0.0, 1e-12) << c.name << " span " << span;
        }
        std::size_t at = 0;
        for (const std::string& part : c.notes) {
            while (at < b.notes.size() && b.notes[at].find(part) == std::string::npos) ++at;
            EXPECT_LT(at, b.notes.size()) << c.name << ": no note '" << part << "' in order, first note '"
                                          << (b.notes.empty() ? "" : b.notes.front()) << "'";
        }
        if (c.notes.empty()) {
            EXPECT_TRUE(b.notes.empty()) << c.name << ": " << b.notes.front();
        }
        if (std::string(c.name) == "repeat" || std::string(c.name) == "all") {
            EXPECT_EQ(profile_notes, reference.sections.size()) << c.name;  // one per section
        }
    }
}

TEST_F(BladeGen, SpansComeFromGeometryNotLabels) {
    // Sections at 0.5 % and 99.5 % span, as real exports have them, labelled 0 % and 100 %.
    Blade b = reference;
    b.sections.front().points.clear();
    b.sections.back().points.clear();
    for (const Vec3& p : reference.sections.front().points) {
        const double r = 1.005, th = std::atan2(p.y(), p.x());
        b.sections.front().points.emplace_back(r * std::cos(th), r * std::sin(th), p.z());
    }
    for (const Vec3& p : reference.sections.back().points) {
        const double r = 1.995, th = std::atan2(p.y(), p.x());
        b.sections.back().points.emplace_back(r * std::cos(th), r * std::sin(th), p.z());
    }
    const auto dir = temp_dir("bladegen-spans");
    const Blade c = read_blade(write_bladegen(dir, b).string());
    const BladeSurface s(c);
    EXPECT_NEAR(s.section_spans().front(), 0.005, 1e-12);
    EXPECT_NEAR(s.section_spans().back(), 0.995, 1e-12);
    // Extrapolated to the endwalls.
    const LayerSection hub = s.section(0.0);
    EXPECT_GT(signed_area(hub.points), 0.0);
    EXPECT_FALSE(find_self_intersection(hub.points));

    // A lowest section at 12 % span is refused.
    Blade far = reference;
    far.sections.erase(far.sections.begin());
    const auto dir2 = temp_dir("bladegen-far");
    try {
        read_blade(write_bladegen(dir2, far).string());
        ADD_FAILURE() << "accepted a blade starting at 10 % span";
    } catch (const InvalidInputError& e) {
        EXPECT_NE(std::string(e.what()).find("profile.curve"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("at most 5 %"), std::string::npos) << e.what();
    }
}

TEST_F(BladeGen, Errors) {
    const auto dir = temp_dir("bladegen-errors");
    const auto inf = write_bladegen(dir, reference);
    auto with = [&](const std::string& from, const std::string& to) {
        std::ifstream in(inf);
        std::stringstream ss;
        ss << in.rdbuf();
        std::string text = ss.str();
        const auto at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        text.replace(at, from.size(), to);
        const auto p = dir / "edited.inf";
        write_text(p, text);
        try {
            read_blade(p.string());
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(with("Geometry Units: MM", "Geometry Units: YD").find("unknown length unit"), std::string::npos);
    EXPECT_NE(with("Geometry Units: MM\n", "").find("'Geometry Units:' is missing"), std::string::npos);
    EXPECT_NE(with("Number of Blade Sets: 50", "Number of Blade Sets: 0").find("blade sets"), std::string::npos);
    EXPECT_NE(with("Blades Per Set: 1", "Blades Per Set: 2").find("splitter"), std::string::npos);
    EXPECT_NE(with("hub.curve", "nothere.curve").find("not found"), std::string::npos);
    EXPECT_NE(with("Axis of Rotation: Z", "Axis of Rotation: W").find("axis"), std::string::npos);
    // A broken number in a curve file names that file and line.
    {
        std::ofstream(dir / "bad.curve") << "1 2 3\n1 2 x\n";
        const std::string m = with("shroud.curve", "bad.curve");
        EXPECT_NE(m.find("bad.curve:2:"), std::string::npos) << m;
    }
}

TEST(ReadBlade, RefusesDirectoriesAndMissingFiles) {
    const auto dir = temp_dir("dir-as-file");
    EXPECT_THROW(read_blade(dir.string()), IOError);
    EXPECT_THROW(read_blade((dir / "missing.blade").string()), IOError);
    write_text(dir / "empty.blade", "");
    EXPECT_THROW(read_blade((dir / "empty.blade").string()), InvalidInputError);
    write_text(dir / "garbage.blade", std::string("\x7f"
                                                  "ELF\0\0\x01",
                                                  7));
    EXPECT_THROW(read_blade((dir / "garbage.blade").string()), InvalidInputError);
}
