#include "turbo/plot.h"

#include "turbo/background.h"
#include "turbo/error.h"
#include "turbo/quality.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

namespace turbo {

Colour tau_colour(double t) {
    if (!(t > 0.0)) return {0.55, 0.0, 0.35};  // inverted or degenerate
    static const double stops[][4] = {{0.0, 0.85, 0.05, 0.05},
                                      {0.25, 1.0, 0.55, 0.0},
                                      {0.5, 1.0, 0.9, 0.2},
                                      {0.75, 0.45, 0.8, 0.4},
                                      {1.0, 0.3, 0.55, 0.95}};
    t = std::min(t, 1.0);
    for (int i = 0; i < 4; ++i)
        if (t <= stops[i + 1][0]) {
            const double f = (t - stops[i][0]) / (stops[i + 1][0] - stops[i][0]);
            return {stops[i][1] + f * (stops[i + 1][1] - stops[i][1]),
                    stops[i][2] + f * (stops[i + 1][2] - stops[i][2]),
                    stops[i][3] + f * (stops[i + 1][3] - stops[i][3])};
        }
    return {stops[4][1], stops[4][2], stops[4][3]};
}

struct Canvas::Impl {
    std::string path;
    int width, height;
    cairo_surface_t* surface = nullptr;
    cairo_t* cr = nullptr;
    bool png = false;
    // World -> page: x' = ox + s x, y' = oy - s y.
    double ox = 0, oy = 0, s = 1;
    void move(const Vec2& p) { cairo_move_to(cr, ox + s * p.x(), oy - s * p.y()); }
    void line(const Vec2& p) { cairo_line_to(cr, ox + s * p.x(), oy - s * p.y()); }
};

Canvas::Canvas(const std::string& path, int width, int height) : impl_(std::make_unique<Impl>()) {
    impl_->path = path;
    impl_->width = width;
    impl_->height = height;
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (width < 16 || height < 16 || width > 20000 || height > 20000)
        throw InvalidInputError("picture size must be between 16 and 20000 pixels");
    if (ext == ".png") {
        impl_->surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
        impl_->png = true;
    } else if (ext == ".svg") {
        impl_->surface = cairo_svg_surface_create(path.c_str(), width, height);
    } else if (ext == ".pdf") {
        impl_->surface = cairo_pdf_surface_create(path.c_str(), width, height);
    } else {
        throw InvalidInputError(path + ": unknown picture format (use .png, .svg or .pdf)");
    }
    if (cairo_surface_status(impl_->surface) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(impl_->surface);
        throw IOError(path + ": cannot create the picture");
    }
    impl_->cr = cairo_create(impl_->surface);
    cairo_set_source_rgb(impl_->cr, 1, 1, 1);
    cairo_paint(impl_->cr);
    cairo_set_line_join(impl_->cr, CAIRO_LINE_JOIN_ROUND);
}

Canvas::~Canvas() {
    if (impl_->cr) cairo_destroy(impl_->cr);
    if (impl_->surface) cairo_surface_destroy(impl_->surface);
}

void Canvas::panel(double x0, double y0, double w, double h, const Vec2& lo, const Vec2& hi) {
    const double sx = w / std::max(hi.x() - lo.x(), 1e-300), sy = h / std::max(hi.y() - lo.y(), 1e-300);
    impl_->s = std::min(sx, sy);
    impl_->ox = x0 + 0.5 * (w - impl_->s * (hi.x() - lo.x())) - impl_->s * lo.x();
    impl_->oy = y0 + h - 0.5 * (h - impl_->s * (hi.y() - lo.y())) + impl_->s * lo.y();
}

void Canvas::clip(double x0, double y0, double w, double h) {
    cairo_reset_clip(impl_->cr);
    cairo_rectangle(impl_->cr, x0, y0, w, h);
    cairo_clip(impl_->cr);
}

void Canvas::unclip() { cairo_reset_clip(impl_->cr); }

void Canvas::polygon(const std::vector<Vec2>& pts, const Colour* fill, const Colour* stroke, double lw) {
    if (pts.empty()) return;
    cairo_t* cr = impl_->cr;
    impl_->move(pts[0]);
    for (std::size_t i = 1; i < pts.size(); ++i) impl_->line(pts[i]);
    cairo_close_path(cr);
    if (fill) {
        cairo_set_source_rgb(cr, fill->r, fill->g, fill->b);
        if (stroke)
            cairo_fill_preserve(cr);
        else
            cairo_fill(cr);
    }
    if (stroke) {
        cairo_set_source_rgb(cr, stroke->r, stroke->g, stroke->b);
        cairo_set_line_width(cr, lw);
        cairo_stroke(cr);
    }
}

void Canvas::polyline(const std::vector<Vec2>& pts, const Colour& c, double lw) {
    if (pts.size() < 2) return;
    impl_->move(pts[0]);
    for (std::size_t i = 1; i < pts.size(); ++i) impl_->line(pts[i]);
    cairo_set_source_rgb(impl_->cr, c.r, c.g, c.b);
    cairo_set_line_width(impl_->cr, lw);
    cairo_stroke(impl_->cr);
}

void Canvas::dot(const Vec2& p, double r, const Colour& c) {
    cairo_arc(impl_->cr, impl_->ox + impl_->s * p.x(), impl_->oy - impl_->s * p.y(), r, 0, 2 * M_PI);
    cairo_set_source_rgb(impl_->cr, c.r, c.g, c.b);
    cairo_fill(impl_->cr);
}

namespace {

// \p s with every byte that does not begin or continue a well-formed UTF-8 sequence (RFC 3629)
// replaced by '?': Cairo refuses malformed text by putting its context in an error state, after
// which nothing more is drawn (a label is a file name by default, and a file name is any bytes).
std::string utf8_or_marks(const std::string& s) {
    std::string out;
    out.reserve(s.size());
    const auto* p = reinterpret_cast<const unsigned char*>(s.data());
    const std::size_t n = s.size();
    for (std::size_t i = 0; i < n;) {
        const unsigned char b = p[i];
        std::size_t len = 0;
        unsigned char lo = 0x80, hi = 0xBF;  // the second byte's range
        if (b < 0x80)
            len = 1;
        else if (b >= 0xC2 && b <= 0xDF)
            len = 2;
        else if (b >= 0xE0 && b <= 0xEF) {
            len = 3;
            if (b == 0xE0) lo = 0xA0;
            if (b == 0xED) hi = 0x9F;
        } else if (b >= 0xF0 && b <= 0xF4) {
            len = 4;
            if (b == 0xF0) lo = 0x90;
            if (b == 0xF4) hi = 0x8F;
        }
        bool ok = len > 0 && i + len <= n;
        for (std::size_t j = 1; ok && j < len; ++j)
            ok = j == 1 ? p[i + 1] >= lo && p[i + 1] <= hi : p[i + j] >= 0x80 && p[i + j] <= 0xBF;
        if (ok) {
            out.append(s, i, len);
            i += len;
        } else {
            out.push_back('?');
            ++i;
        }
    }
    return out;
}

}  // namespace

void Canvas::text(double x, double y, const std::string& s, double size, const Colour& c) {
    cairo_select_font_face(impl_->cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(impl_->cr, size);
    cairo_set_source_rgb(impl_->cr, c.r, c.g, c.b);
    cairo_move_to(impl_->cr, x, y);
    cairo_show_text(impl_->cr, utf8_or_marks(s).c_str());
}

double Canvas::text_width(const std::string& s, double size) {
    cairo_select_font_face(impl_->cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(impl_->cr, size);
    cairo_text_extents_t e;
    cairo_text_extents(impl_->cr, utf8_or_marks(s).c_str(), &e);
    return e.x_advance;
}

void Canvas::rect(double x, double y, double w, double h, const Colour& fill) {
    cairo_rectangle(impl_->cr, x, y, w, h);
    cairo_set_source_rgb(impl_->cr, fill.r, fill.g, fill.b);
    cairo_fill(impl_->cr);
}

void Canvas::finish() {
    // A context in an error state has drawn nothing since: that picture is not written.
    if (const cairo_status_t cs = cairo_status(impl_->cr); cs != CAIRO_STATUS_SUCCESS)
        throw IOError(impl_->path + ": cannot draw the picture (" + cairo_status_to_string(cs) + ")");
    cairo_surface_flush(impl_->surface);
    cairo_status_t st = CAIRO_STATUS_SUCCESS;
    if (impl_->png) {
        st = cairo_surface_write_to_png(impl_->surface, impl_->path.c_str());
    } else {
        cairo_surface_finish(impl_->surface);
        st = cairo_surface_status(impl_->surface);
    }
    if (st != CAIRO_STATUS_SUCCESS) throw IOError(impl_->path + ": cannot write the picture");
}

namespace {

const Colour black{0, 0, 0}, grey{0.55, 0.55, 0.55}, light{0.85, 0.85, 0.85};
const Colour inlet_c{0.1, 0.3, 0.9}, outlet_c{0.85, 0.1, 0.1}, lower_c{0.0, 0.6, 0.2}, upper_c{0.6, 0.2, 0.7},
    inverted_c{1.0, 0.0, 1.0};

Colour role_colour(VertexRole r) {
    switch (r) {
        case VertexRole::inlet:
            return inlet_c;
        case VertexRole::outlet:
            return outlet_c;
        case VertexRole::periodic_lower:
            return lower_c;
        case VertexRole::periodic_upper:
            return upper_c;
        default:
            return black;
    }
}

// The colour of the n-th line of a profile or curve plot.
Colour series_colour(std::size_t n) {
    static const Colour palette[] = {{0.85, 0.1, 0.1}, {0.1, 0.35, 0.85}, {0.1, 0.6, 0.2}, {0.6, 0.2, 0.7},
                                     {0.9, 0.5, 0.0},  {0.3, 0.3, 0.3},   {0.0, 0.6, 0.6}, {0.6, 0.4, 0.2}};
    return palette[n % (sizeof palette / sizeof palette[0])];
}

std::string fixed(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

// The legend's width: its longest entry at the legend's size (11) after the 42 px of its line
// sample, and a margin; at least 200 px, at most half the picture. An entry too long for the
// room that leaves is cut short with "..." (at a character boundary), so it ends inside the
// picture.
double legend_width(Canvas& cv, std::vector<std::string>& entries, int width) {
    double longest = 0.0;
    for (const auto& e : entries) longest = std::max(longest, cv.text_width(e, 11));
    const double legend = std::min(0.5 * width, std::max(200.0, longest + 42.0 + 20.0));
    const double room = legend - 42.0 - 10.0;
    for (auto& e : entries) {
        if (cv.text_width(e, 11) <= room) continue;
        std::string cut = e;
        while (!cut.empty() && cv.text_width(cut + "...", 11) > room) {
            // The last character: its continuation bytes, then its first.
            while (!cut.empty() && (static_cast<unsigned char>(cut.back()) & 0xC0) == 0x80) cut.pop_back();
            if (!cut.empty()) cut.pop_back();
        }
        e = cut + "...";
    }
    return legend;
}

void draw_layer(Canvas& cv, const LayerStack& st, int k, double x0, double y0, double w, double h,
                const PlotOptions& o) {
    const TriMesh& m = st.mesh();
    const Layer& layer = st.layer(k);
    const auto& xy = st.coordinates(k);
    auto P = [&](OpenMesh::VertexHandle v) {
        const auto& c = xy[static_cast<std::size_t>(v.idx())];
        return Vec2(c[0], c[1]);
    };
    Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const auto v : m.vertices()) {
        const Vec2 p = P(v);
        if (!std::isfinite(p.x())) continue;
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    const int copies = o.two_pitches ? 2 : 1;
    const double period = st.period();
    Vec2 top = hi;
    top.y() += (copies - 1) * period;
    const OGridBlock& g = layer.ogrid;
    if (o.zoom) {  // a square window round the edge, half as wide as zoom_size of the chord
        const Vec2 le = g.at(0, 0), te = g.at(g.ni / 2, 0), c = o.zoom == 'l' ? le : te;
        const Vec2 half = Vec2(1.0, 1.0) * (o.zoom_size * (te - le).norm());
        lo = c - half;
        top = c + half;
        cv.clip(x0, y0, w, h);
    }
    cv.panel(x0, y0, w, h, lo, top);
    for (int c = 0; c < copies; ++c) {
        const Vec2 shift(0.0, c * period);
        // Blade and O-grid.
        std::vector<Vec2> wall;
        for (int i = 0; i < g.ni; ++i) wall.push_back(g.at(i, 0) + shift);
        cv.polygon(wall, &light, &black, 1.0);
        if (!o.ribs_only) {
            for (int j = 0; j + 1 < g.nj; ++j)
                for (int i = 0; i < g.ni; ++i) {
                    const int i1 = (i + 1) % g.ni;
                    cv.polygon(
                        {g.at(i, j) + shift, g.at(i, j + 1) + shift, g.at(i1, j + 1) + shift, g.at(i1, j) + shift},
                        nullptr, &grey, 0.3);
                }
        }
        // Triangles, filled by tau.
        if (layer.interior_set && !o.ribs_only) {
            std::vector<std::vector<Vec2>> inverted;  // outlined on top of the others
            for (const auto f : m.faces()) {
                const std::array<Vec2, 3> c = face_corners(st, k, f);
                const std::vector<Vec2> tri{c[0] + shift, c[1] + shift, c[2] + shift};
                const double t = tau(c[0], c[1], c[2]);
                const Colour fill = tau_colour(t);
                cv.polygon(tri, &fill, &black, 0.25);
                if (t <= 0.0) inverted.push_back(tri);
            }
            for (const auto& tri : inverted) cv.polygon(tri, nullptr, &inverted_c, 2.0);
        }
        // Background blocks of the mapping: grid lines thin, block sides and dividers bold.
        if (o.background) {
            const BackgroundMesh bg(st, o.background_reference < 0 ? st.source_layer : o.background_reference);
            const Colour grid_c{0.35, 0.35, 0.85}, side_c{0.1, 0.1, 0.6};
            for (int b = 0; b < bg.block_count(); ++b) {
                const auto g = bg.grid(k, b);
                const int bi = bg.block(b).ni, bj = bg.block(b).nj;
                auto at = [&](int i, int j) -> Vec2 { return g[static_cast<std::size_t>(i + (bi + 1) * j)] + shift; };
                for (int j = 0; j <= bj; ++j) {
                    std::vector<Vec2> line;
                    for (int i = 0; i <= bi; ++i) line.push_back(at(i, j));
                    cv.polyline(line, j == 0 || j == bj ? side_c : grid_c, j == 0 || j == bj ? 1.5 : 0.3);
                }
                for (int i = 0; i <= bi; ++i) {
                    std::vector<Vec2> line;
                    for (int j = 0; j <= bj; ++j) line.push_back(at(i, j));
                    cv.polyline(line, i == 0 || i == bi ? side_c : grid_c, i == 0 || i == bi ? 1.5 : 0.3);
                }
            }
        }
        // Boundary edges coloured by role.
        for (const auto e : m.edges()) {
            if (!m.is_boundary(e)) continue;
            const auto h0 = m.halfedge_handle(e, 0);
            const auto a = m.from_vertex_handle(h0), b = m.to_vertex_handle(h0);
            if (!std::isfinite(P(a).x()) || !std::isfinite(P(b).x())) continue;
            VertexRole ra = st.role(a), rb = st.role(b);
            VertexRole r = ra == VertexRole::corner ? rb : ra;
            if (ra == VertexRole::interface && rb == VertexRole::interface) r = VertexRole::interface;
            cv.polyline({P(a) + shift, P(b) + shift}, role_colour(r), r == VertexRole::interface ? 1.0 : 2.0);
        }
        for (const auto v : m.vertices())
            if (st.role(v) != VertexRole::interior && st.role(v) != VertexRole::interface && std::isfinite(P(v).x()))
                cv.dot(P(v) + shift, 1.8, role_colour(st.role(v)));
    }
    cv.unclip();
    char buf[128];
    std::snprintf(buf, sizeof buf, "layer %d, span %.1f %%%s", k, 100.0 * layer.span,
                  layer.interior_set ? "" : " (interior unset)");
    cv.text(x0 + 8, y0 + 18, buf, 14);
}

void draw_histogram(Canvas& cv, const LayerStack& st, int k, double x0, double y0, double w, double h) {
    const TriMesh& m = st.mesh();
    const int bins = 40;
    std::vector<int> count(bins, 0);
    double lo = 0.0;
    std::vector<double> taus;
    for (const auto f : m.faces()) {
        const std::array<Vec2, 3> p = face_corners(st, k, f);
        taus.push_back(tau(p[0], p[1], p[2]));
        lo = std::min(lo, taus.back());
    }
    lo = std::floor(lo * 10.0) / 10.0;
    for (double t : taus)
        ++count[static_cast<std::size_t>(std::clamp(static_cast<int>((t - lo) / (1.0 - lo) * bins), 0, bins - 1))];
    const int top = std::max(1, *std::max_element(count.begin(), count.end()));
    const double left = x0 + 45, base = y0 + h - 30, bw = (w - 60) / bins, bh = h - 70;
    cv.rect(left, y0 + 40, w - 60, bh, {0.97, 0.97, 0.97});
    for (int b = 0; b < bins; ++b) {
        const double t = lo + (b + 0.5) * (1.0 - lo) / bins;
        const double hh = bh * count[static_cast<std::size_t>(b)] / top;
        cv.rect(left + b * bw, base - hh, bw - 1, hh, tau_colour(t));
    }
    cv.text(left, base + 16, fixed(lo, 1), 11);
    cv.text(left + (w - 60) - 10, base + 16, "1", 11);
    cv.text(left + 0.5 * (w - 60) - 10, base + 16, "tau", 12);
    cv.text(x0 + 4, y0 + 48, std::to_string(top), 11);
    char buf[128];
    std::snprintf(buf, sizeof buf, "layer %d, span %.1f %%: %zu cells", k, 100.0 * st.layer(k).span, taus.size());
    cv.text(x0 + 8, y0 + 18, buf, 14);
}

}  // namespace

void plot_layers(const LayerStack& st, const std::vector<int>& layers, const std::string& path, const PlotOptions& o) {
    validate(o);
    if (layers.empty()) throw InvalidInputError("no layers to plot");
    for (int k : layers)
        if (k < 0 || k >= st.layer_count())
            throw InvalidInputError("layer " + std::to_string(k) + " does not exist (0 to " +
                                    std::to_string(st.layer_count() - 1) + ")");
    if (o.histogram)
        for (int k : layers)
            if (!st.layer(k).interior_set)
                throw InvalidInputError("layer " + std::to_string(k) + "'s interior nodes are unset: no histogram");
    Canvas cv(path, o.width, o.height);
    const double legend = o.histogram || o.ribs_only ? 0.0 : 70.0;
    const double top = o.title.empty() ? 0.0 : 30.0;
    if (!o.title.empty()) cv.text(10, 22, o.title, 16);
    const double w = (o.width - legend) / static_cast<double>(layers.size());
    for (std::size_t n = 0; n < layers.size(); ++n) {
        if (o.histogram)
            draw_histogram(cv, st, layers[n], n * w, top, w, o.height - top);
        else
            draw_layer(cv, st, layers[n], n * w + 5, top + 25, w - 10, o.height - top - 35, o);
    }
    if (!o.histogram && !o.ribs_only) {
        // Colour scale of tau.
        const double x = o.width - legend + 15, y0 = top + 40, hh = o.height - top - 120;
        for (int i = 0; i < 100; ++i) {
            const double t = 1.0 - i / 99.0;
            cv.rect(x, y0 + hh * i / 100.0, 18, hh / 100.0 + 1, tau_colour(t));
        }
        cv.text(x - 5, y0 - 8, "tau", 12);
        cv.text(x + 22, y0 + 8, "1", 11);
        cv.text(x + 22, y0 + hh * 0.5 + 4, "0.5", 11);
        cv.text(x + 22, y0 + hh, "0", 11);
        cv.rect(x, y0 + hh + 10, 18, 14, tau_colour(-1.0));
        cv.text(x + 22, y0 + hh + 22, "<= 0", 11);
    }
    cv.finish();
}

Profile min_tau_profile(const LayerStack& st, const std::string& label) {
    Profile p;
    p.label = label;
    for (const LayerQuality& q : stack_quality(st))
        if (q.set) {
            p.span.push_back(q.span);
            p.min_tau.push_back(q.min_tau);
        }
    return p;
}

void plot_profiles(const std::vector<Profile>& profiles, const std::vector<ReferenceLine>& refs,
                   const std::string& path, const PlotOptions& o) {
    validate(o);
    if (profiles.empty()) throw InvalidInputError("no profiles to plot");
    double lo = 0.0, hi = 0.0;
    for (const auto& p : profiles)
        for (double t : p.min_tau) {
            lo = std::min(lo, t);
            hi = std::max(hi, t);
        }
    for (const auto& r : refs) {
        lo = std::min(lo, r.value);
        hi = std::max(hi, r.value);
    }
    lo = std::floor(lo * 10.0 - 1e-9) / 10.0;
    hi = std::min(1.0, std::ceil(hi * 10.0 + 1e-9) / 10.0);
    if (hi <= lo) hi = lo + 0.1;
    Canvas cv(path, o.width, o.height);
    const double top = o.title.empty() ? 10.0 : 40.0;
    if (!o.title.empty()) cv.text(10, 24, o.title, 16);
    // The legend's entries, and room for the longest (the plot keeps at least half the width).
    std::vector<std::string> entries;
    for (const auto& r : refs) entries.push_back(r.label + " (" + fixed(r.value, 4) + ")");
    for (const auto& p : profiles) {
        double m = 1.0;
        for (double t : p.min_tau) m = std::min(m, t);
        entries.push_back(p.label + " (min " + fixed(m, 4) + ")");
    }
    const double left = 110, legend = legend_width(cv, entries, o.width), w = o.width - left - legend,
                 h = o.height - top - 60;
    // Pixel coordinates with y up inside the plot box.
    cv.panel(left, top, w, h, Vec2(0, 0), Vec2(w, h));
    auto X = [&](double span) { return span * w; };
    auto Y = [&](double t) { return (t - lo) / (hi - lo) * h; };
    cv.rect(left, top, w, h, {0.97, 0.97, 0.97});
    const Colour grid{0.8, 0.8, 0.8}, axis{0.2, 0.2, 0.2};
    for (int i = 0; i <= 10; ++i) {
        cv.polyline({Vec2(X(i / 10.0), 0), Vec2(X(i / 10.0), h)}, grid, 0.5);
        cv.text(left + X(i / 10.0) - 8, top + h + 18, std::to_string(10 * i), 11);
    }
    const int steps = static_cast<int>(std::lround((hi - lo) * 10.0));
    for (int i = 0; i <= steps; ++i) {
        const double t = lo + i * 0.1;
        cv.polyline({Vec2(0, Y(t)), Vec2(w, Y(t))}, std::abs(t) < 1e-9 ? axis : grid, std::abs(t) < 1e-9 ? 1.0 : 0.5);
        cv.text(left - 40, top + h - Y(t) + 4, fixed(t, 1), 11);
    }
    cv.text(left + 0.5 * w - 30, top + h + 40, "span %", 13);
    cv.text(8, top + 0.5 * h, "min tau", 13);  // left of the tick labels
    double ly = top + 20;
    for (std::size_t n = 0; n < refs.size(); ++n) {
        // Dashed: short segments.
        for (double x = 0; x < w; x += 12)
            cv.polyline({Vec2(x, Y(refs[n].value)), Vec2(std::min(w, x + 6), Y(refs[n].value))}, axis, 1.0);
        cv.polyline({Vec2(w + 15, h - (ly - top) + 4), Vec2(w + 35, h - (ly - top) + 4)}, axis, 1.0);
        cv.text(left + w + 42, ly, entries[n], 11);
        ly += 18;
    }
    for (std::size_t n = 0; n < profiles.size(); ++n) {
        const Colour c = series_colour(n);
        std::vector<Vec2> pts;
        for (std::size_t i = 0; i < profiles[n].span.size(); ++i)
            pts.emplace_back(X(profiles[n].span[i]), Y(profiles[n].min_tau[i]));
        cv.polyline(pts, c, 2.0);
        for (const Vec2& p : pts) cv.dot(p, 2.5, c);
        cv.polyline({Vec2(w + 15, h - (ly - top) + 4), Vec2(w + 35, h - (ly - top) + 4)}, c, 2.0);
        cv.text(left + w + 42, ly, entries[refs.size() + n], 11);
        ly += 18;
    }
    cv.finish();
}

namespace {

// Tick values over [lo, hi] (finite, lo < hi): decades on a log axis, 1-2-5 steps on a linear
// one; counted by index, at most a few dozen.
std::vector<double> ticks(double lo, double hi, bool log) {
    std::vector<double> t;
    if (log) {
        const double e0 = std::floor(std::log10(lo)), e1 = std::ceil(std::log10(hi));
        for (int i = 0; i <= 40 && e0 + i <= e1 + 1e-9; ++i) {
            const double v = std::pow(10.0, e0 + i);
            if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) t.push_back(v);
        }
        return t;
    }
    const double raw = (hi - lo) / 6.0, mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double step = raw / mag < 1.5 ? mag : raw / mag < 3.5 ? 2 * mag : raw / mag < 7.5 ? 5 * mag : 10 * mag;
    const double first = std::ceil(lo / step - 1e-9);
    for (int i = 0; i <= 40; ++i) {
        const double v = (first + i) * step;
        if (v > hi + 1e-9 * step) break;
        t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
    }
    return t;
}

std::string tick_label(double v, bool log) {
    std::ostringstream os;
    if (log) {
        const int e = static_cast<int>(std::lround(std::log10(v)));
        if (e >= 0 && e <= 3)
            os << static_cast<long>(std::lround(v));
        else
            os << "1e" << e;
    } else {
        os << v;
    }
    return os.str();
}

}  // namespace

void plot_curves(const std::vector<Curve>& curves, const CurveAxes& axes, const std::string& path,
                 const PlotOptions& o) {
    validate(o);
    if (curves.empty()) throw InvalidInputError("no curves to plot");
    double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
    for (const Curve& c : curves) {
        if (c.x.empty() || c.x.size() != c.y.size())
            throw InvalidInputError("curve '" + c.label + "': needs as many y values as x values, at least one");
        for (std::size_t i = 0; i < c.x.size(); ++i) {
            const double x = c.x[i], y = c.y[i];
            if (!std::isfinite(x) || !std::isfinite(y) || (axes.log_x && !(x > 0.0)) || (axes.log_y && !(y > 0.0)))
                throw InvalidInputError("curve '" + c.label + "', point " + std::to_string(i + 1) +
                                        ": not a finite value (positive on a log axis)");
            xlo = std::min(xlo, x);
            xhi = std::max(xhi, x);
            ylo = std::min(ylo, y);
            yhi = std::max(yhi, y);
        }
    }
    // Axis ranges: whole decades on log axes; a linear y axis starts at zero for positive data.
    auto range = [](double& lo, double& hi, bool log, const char* axis) {
        if (log) {
            lo = std::pow(10.0, std::floor(std::log10(lo) + 1e-9));
            hi = std::pow(10.0, std::ceil(std::log10(hi) - 1e-9));
            if (!(hi > lo)) hi = lo * 10.0;
        } else {
            if (lo > 0.0) lo = 0.0;
            if (!(hi > lo)) hi = lo + std::max(1.0, std::abs(lo));
            hi += 0.05 * (hi - lo);
        }
        // Values so large or so close together that the axis cannot be divided.
        if (!(std::isfinite(lo) && std::isfinite(hi) && hi > lo && std::isfinite(hi - lo) &&
              (log ? lo > 0.0 : lo + (hi - lo) / 1e6 > lo)))
            throw InvalidInputError(std::string("curves: the ") + axis + " values span no drawable range");
    };
    range(xlo, xhi, axes.log_x, "x");
    range(ylo, yhi, axes.log_y, "y");
    auto unit = [](double v, double lo, double hi, bool log) {
        return log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) : (v - lo) / (hi - lo);
    };
    Canvas cv(path, o.width, o.height);
    const double top = o.title.empty() ? 10.0 : 40.0;
    if (!o.title.empty()) cv.text(10, 24, o.title, 16);
    std::vector<std::string> entries;
    for (const auto& c : curves) entries.push_back(c.label);
    const double left = 80, legend = legend_width(cv, entries, o.width), w = o.width - left - legend,
                 h = o.height - top - 60;
    cv.panel(left, top, w, h, Vec2(0, 0), Vec2(w, h));
    auto X = [&](double x) { return unit(x, xlo, xhi, axes.log_x) * w; };
    auto Y = [&](double y) { return unit(y, ylo, yhi, axes.log_y) * h; };
    cv.rect(left, top, w, h, {0.97, 0.97, 0.97});
    const Colour grid{0.8, 0.8, 0.8};
    for (const double t : ticks(xlo, xhi, axes.log_x)) {
        cv.polyline({Vec2(X(t), 0), Vec2(X(t), h)}, grid, 0.5);
        cv.text(left + X(t) - 12, top + h + 18, tick_label(t, axes.log_x), 11);
    }
    for (const double t : ticks(ylo, yhi, axes.log_y)) {
        cv.polyline({Vec2(0, Y(t)), Vec2(w, Y(t))}, grid, 0.5);
        cv.text(left - 50, top + h - Y(t) + 4, tick_label(t, axes.log_y), 11);
    }
    cv.text(left + 0.5 * w - 40, top + h + 40, axes.x_label, 13);
    cv.text(8, top - 2 + (o.title.empty() ? 12 : 0), axes.y_label, 13);
    double ly = top + 20;
    for (std::size_t n = 0; n < curves.size(); ++n) {
        const Colour c = series_colour(n);
        std::vector<Vec2> pts;
        for (std::size_t i = 0; i < curves[n].x.size(); ++i) pts.emplace_back(X(curves[n].x[i]), Y(curves[n].y[i]));
        if (pts.size() > 1) cv.polyline(pts, c, 2.0);
        for (const Vec2& p : pts) cv.dot(p, 3.0, c);
        cv.polyline({Vec2(w + 15, h - (ly - top) + 4), Vec2(w + 35, h - (ly - top) + 4)}, c, 2.0);
        cv.text(left + w + 42, ly, entries[n], 11);
        ly += 18;
    }
    cv.finish();
}

}  // namespace turbo
