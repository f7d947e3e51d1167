#pragma once
/// \file plot.h
/// \brief Pictures of layers and quality histograms (Cairo: PNG, SVG or PDF by extension).

#include "turbo/geometry.h"
#include "turbo/stack.h"

#include <memory>
#include <string>
#include <vector>

namespace turbo {

/// \brief An RGB colour, components in [0, 1].
struct Colour {
    double r = 0, g = 0, b = 0;
};

/// \brief The colour of tau on the plots' scale: red (tau <= 0, inverted) through yellow to
/// green and blue (tau = 1).
Colour tau_colour(double tau);

/// \brief A drawing surface in world coordinates (y up), fitted to a bounding box. Panels are
/// laid out left to right.
class Canvas {
public:
    /// \param path output file: .png, .svg or .pdf. \throw InvalidInputError for another
    /// extension.
    Canvas(const std::string& path, int width, int height);
    ~Canvas();
    Canvas(const Canvas&) = delete;
    Canvas& operator=(const Canvas&) = delete;

    /// \brief Selects the panel [x0, x0 + w] x [y0, y0 + h] of the page (pixels, y down) and
    /// maps the world box [lo, hi] into it keeping the aspect ratio.
    void panel(double x0, double y0, double w, double h, const Vec2& lo, const Vec2& hi);
    /// \brief Draws only inside the panel [x0, x0 + w] x [y0, y0 + h] from now on (pixels).
    void clip(double x0, double y0, double w, double h);
    /// \brief Draws anywhere on the page again.
    void unclip();
    void polygon(const std::vector<Vec2>& pts, const Colour* fill, const Colour* stroke, double line_width = 0.5);
    void polyline(const std::vector<Vec2>& pts, const Colour& stroke, double line_width = 1.0);
    void dot(const Vec2& p, double radius_px, const Colour& c);
    /// \brief Text at page pixel position (x, y).
    void text(double x, double y, const std::string& s, double size = 12.0, const Colour& c = {});
    /// \brief The width in pixels text() would give \p s at \p size.
    double text_width(const std::string& s, double size = 12.0);
    /// \brief A filled rectangle at page pixel position.
    void rect(double x, double y, double w, double h, const Colour& fill);
    /// \brief Writes the file. \throw IOError on failure.
    void finish();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// \brief Options of plot_layers.
struct PlotOptions {
    int width = 1600, height = 900;  ///< picture size in pixels, 16 .. 20000 each
    std::string title;               ///< drawn at the top; empty: none
    bool histogram = false;          ///< draw tau histograms instead of the layers (the paper's Fig. 10)
    bool two_pitches = false;        ///< draw the passage twice, one period apart
    bool ribs_only = false;          ///< only the boundary ribs and the O-grid ring
    bool background = false;         ///< overlay the mapping's background blocks (background.h)
    int background_reference = -1;   ///< their reference layer (-1: the source layer)
    /// \brief A window round one edge instead of the whole passage: 'l' the leading edge,
    /// 't' the trailing edge, 0 none; zoom_size is its half-width as a part of the chord.
    char zoom = 0;
    double zoom_size = 0.05;  ///< (0, 10]
};

/// \brief Draws the given layers side by side: O-grid quads, triangles filled by tau on the
/// colour scale with a legend, inverted triangles outlined, boundaries coloured by role; or
/// with `histogram`, one tau histogram per layer.
/// \throw InvalidInputError for a bad layer index or file extension; IOError on write failure.
void plot_layers(const LayerStack& stack, const std::vector<int>& layers, const std::string& path,
                 const PlotOptions& options = {});

/// \brief The smallest tau of every set layer of a stack against its span, for plot_profiles.
struct Profile {
    std::string label;
    std::vector<double> span, min_tau;
};
Profile min_tau_profile(const LayerStack& stack, const std::string& label);

/// \brief A horizontal reference line of a profile plot (e.g. a figure from the paper).
struct ReferenceLine {
    double value = 0.0;
    std::string label;
};

/// \brief Draws min tau against span (%) for each profile, one coloured line each with a
/// legend, and the reference lines dashed.
/// \throw InvalidInputError for no profiles or a bad extension; IOError on write failure.
void plot_profiles(const std::vector<Profile>& profiles, const std::vector<ReferenceLine>& references,
                   const std::string& path, const PlotOptions& options = {});

/// \brief A named series of (x, y) points for plot_curves.
struct Curve {
    std::string label;
    std::vector<double> x, y;
};

/// \brief Axes of plot_curves.
struct CurveAxes {
    std::string x_label, y_label;
    bool log_x = false, log_y = false;  ///< decades instead of a linear scale (positive values)
};

/// \brief Draws each curve as a coloured line with dots and a legend on common axes (e.g. time
/// per node against node count: tests/bench/scaling.sh).
/// \throw InvalidInputError for no curves, a curve without points or with x and y of different
/// lengths, a non-finite value or a non-positive one on a log axis, or a bad extension; IOError
/// on write failure.
void plot_curves(const std::vector<Curve>& curves, const CurveAxes& axes, const std::string& path,
                 const PlotOptions& options = {});

/// \brief Checks every field of \p options that has a range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const PlotOptions& options);

}  // namespace turbo
