// A program outside the project that links the installed libturbo.
#include <turbo/blade_surface.h>
#include <turbo/preset.h>
#include <turbo/section_metrics.h>
#include <turbo/version.h>

#include <cmath>
#include <iostream>

int main() {
    const turbo::BladeSurface s(turbo::generate_blade(turbo::preset("rotor88")));
    const double twist = turbo::measure_section(s.section(0.0)).stagger -
                         turbo::measure_section(s.section(1.0)).stagger;
    std::cout << "libturbo " << TURBO_VERSION << ": rotor88 twist " << twist << " deg\n";
    return std::abs(twist - 88.0) < 1.0 ? 0 : 1;
}
