#include "turbo/blade.h"

#include "turbo/error.h"

#include <algorithm>
#include <cctype>

namespace turbo {

double Blade::period() const {
    return kind == MachineKind::annular ? 2.0 * 3.14159265358979323846 / blade_count : pitch;
}

double unit_scale(const std::string& units, const std::string& where) {
    std::string u = units;
    std::transform(u.begin(), u.end(), u.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    // The abbreviations and the words exports write, singular or plural, metre or meter.
    struct Unit {
        const char* name;
        double metres;
    };
    static constexpr Unit units_known[] = {
        {"m", 1.0},      {"meter", 1.0},        {"meters", 1.0},        {"metre", 1.0},        {"metres", 1.0},
        {"cm", 0.01},    {"centimeter", 0.01},  {"centimeters", 0.01},  {"centimetre", 0.01},  {"centimetres", 0.01},
        {"mm", 0.001},   {"millimeter", 0.001}, {"millimeters", 0.001}, {"millimetre", 0.001}, {"millimetres", 0.001},
        {"in", 0.0254},  {"inch", 0.0254},      {"inches", 0.0254},     {"ft", 0.3048},        {"foot", 0.3048},
        {"feet", 0.3048}};
    for (const Unit& k : units_known)
        if (u == k.name) return k.metres;
    throw InvalidInputError(where + ": unknown length unit '" + units + "' (expected m, cm, mm, in or ft)");
}

}  // namespace turbo
