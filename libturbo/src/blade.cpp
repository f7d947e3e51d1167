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
    if (u == "m") return 1.0;
    if (u == "cm") return 0.01;
    if (u == "mm") return 0.001;
    if (u == "in") return 0.0254;
    if (u == "ft") return 0.3048;
    throw InvalidInputError(where + ": unknown length unit '" + units + "' (expected m, cm, mm, in or ft)");
}

}  // namespace turbo
