#pragma once
/// \file blade.h
/// \brief A blade row as read from a file: endwall curves, blade count or pitch, and the blade
/// sections. All lengths are stored in metres whatever the units of the source file.

#include "turbo/geometry.h"

#include <string>
#include <vector>

namespace turbo {

/// \brief Annular row (rotation about z) or linear cascade (x axial, y pitchwise, z span).
enum class MachineKind { annular, cascade };

/// \brief One blade section: a closed loop of points, as given (orientation and starting point
/// are normalised later by BladeSurface).
struct BladeSection {
    std::vector<Vec3> points;  ///< #points by 3 list of (x, y, z), metres; no repeated closing point
    std::string label;         ///< the file's label for it, e.g. "Profile 3 at 10.0000%", or ""
    std::string file;          ///< the file it came from, for messages
    int line = 0;              ///< line of its first point in that file, for messages
};

/// \brief A blade row.
///
/// Annular rows: `hub` and `shroud` are meridional polylines of (z, r) points from inlet to
/// outlet, the periodic angle is 2*pi/blade_count. Linear cascades: the endwalls are the planes
/// z = span_hub and z = span_shroud, the periodic shift is `pitch` along y.
struct Blade {
    std::string name;  ///< a short name, e.g. "rotor88"
    MachineKind kind = MachineKind::annular;
    int blade_count = 0;                 ///< annular rows: N
    double pitch = 0.0;                  ///< cascades: the pitch, metres
    std::string units = "m";             ///< units of the file it was read from (informative)
    std::vector<Vec2> hub;               ///< annular: #hub by 2 list of (z, r), metres
    std::vector<Vec2> shroud;            ///< annular: #shroud by 2 list of (z, r), metres
    double span_hub = 0.0;               ///< cascades: z of the hub plane, metres
    double span_shroud = 0.0;            ///< cascades: z of the shroud plane, metres
    std::vector<BladeSection> sections;  ///< hub to shroud
    std::string source;                  ///< the file it was read from, for messages
    int hub_line = 0, shroud_line = 0;   ///< where the endwalls were defined, for messages
    std::vector<std::string> notes;      ///< what reading tolerated (a repeated point dropped, ...): one line each

    /// \brief The periodic shift: 2*pi/N radians (annular) or the pitch (cascade).
    double period() const;
};

/// \brief Length of one unit in metres for "m", "cm", "mm", "in", "ft" and their words
/// ("Millimeters", "metre", "inches", "feet", ...), in any case.
/// \throw InvalidInputError naming \p where for any other unit.
double unit_scale(const std::string& units, const std::string& where);

}  // namespace turbo
