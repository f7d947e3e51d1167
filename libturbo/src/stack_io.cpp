#include "turbo/stack_io.h"

#include "turbo/error.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <sstream>

namespace turbo {

namespace {

constexpr const char* kMagic = "libturbo-stack 1";

// OpenMesh reports through its own streams and, in places, straight to std::clog. Library code
// prints nothing: silence both while OpenMesh works.
class QuietOpenMesh {
public:
    QuietOpenMesh() : clog_(std::clog.rdbuf(nullptr)) {
        omout().disable();
        omlog().disable();
        omerr().disable();
    }
    ~QuietOpenMesh() {
        std::clog.rdbuf(clog_);
        std::clog.clear();
    }

private:
    std::streambuf* clog_;
};

// FNV-1a, 64 bit: a checksum over everything the header does not say itself.
class Checksum {
public:
    void add(const void* data, std::size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (std::size_t i = 0; i < n; ++i) {
            h_ ^= p[i];
            h_ *= 1099511628211ull;
        }
    }
    template <class T>
    void add_value(const T& v) { add(&v, sizeof v); }
    template <class T>
    void add_vector(const std::vector<T>& v) {
        add_value(static_cast<std::uint64_t>(v.size()));
        if (!v.empty()) add(v.data(), v.size() * sizeof(T));
    }
    std::string hex() const {
        char buf[20];
        std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
        return buf;
    }

private:
    std::uint64_t h_ = 1469598103934665603ull;
};

std::string ogrid_name(int k) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "turbo:ogrid:%03d", k);
    return buf;
}

std::vector<double> flatten(const std::vector<Vec2>& v) {
    std::vector<double> out;
    out.reserve(2 * v.size());
    for (const Vec2& p : v) out.push_back(p.x()), out.push_back(p.y());
    return out;
}

std::vector<Vec2> unflatten(const std::vector<double>& v) {
    std::vector<Vec2> out;
    for (std::size_t i = 0; i + 1 < v.size(); i += 2) out.emplace_back(v[i], v[i + 1]);
    return out;
}

std::string num(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

// Everything but the header, in a fixed order.
std::string checksum_of(const LayerStack& s, const std::string& header) {
    Checksum c;
    c.add(header.data(), header.size());
    const TriMesh& m = s.mesh();
    c.add_value(static_cast<std::uint64_t>(m.n_vertices()));
    c.add_value(static_cast<std::uint64_t>(m.n_faces()));
    for (const auto f : m.faces())
        for (const auto v : m.fv_range(f)) c.add_value(static_cast<std::int32_t>(v.idx()));
    for (const auto v : m.vertices()) {
        c.add_value(static_cast<std::int32_t>(s.role(v)));
        c.add_value(static_cast<std::int32_t>(s.partner(v)));
    }
    for (int k = 0; k < s.layer_count(); ++k) {
        c.add_vector(s.coordinates(k));
        c.add_value(s.layer(k).span);
        c.add_vector(flatten(s.layer(k).ogrid.nodes));
    }
    c.add_vector(flatten(s.endwalls().hub));
    c.add_vector(flatten(s.endwalls().shroud));
    return c.hex();
}

std::string header_of(const LayerStack& s) {
    const Blade& b = s.endwalls();
    std::ostringstream os;
    os << kMagic << "\n";
    if (b.kind == MachineKind::annular)
        os << "machine annular " << b.blade_count << "\n";
    else
        os << "machine cascade " << num(b.pitch) << " " << num(b.span_hub) << " "
           << num(b.span_shroud) << "\n";
    os << "layers " << s.layer_count() << "\n";
    os << "source_layer " << s.source_layer << "\n";
    os << "ogrid " << s.ni() << " " << s.nj() << "\n";
    os << "set ";
    for (int k = 0; k < s.layer_count(); ++k) os << (s.layer(k).interior_set ? '1' : '0');
    os << "\n";
    os << "blade_file " << s.blade_file << "\n";
    os << "settings " << s.settings << "\n";
    return os.str();
}

template <class H>
void add_persistent(TriMesh& m, H& h, const std::string& name) {
    m.add_property(h, name);
    m.mproperty(h).set_persistent(true);
}

}  // namespace

void write_stack(std::ostream& out, const LayerStack& stack) {
    // The file-only mesh properties exist only while writing: the stack is unchanged when this
    // returns. (So two threads must not write the same stack at once.)
    TriMesh& m = stack.mesh_for_writing();
    const std::string header = header_of(stack);
    // The file's own length goes in too, written after the fact into a fixed-width field, so a
    // reader can tell a file cut short (OpenMesh's reader does not).
    const std::string placeholder = "bytes " + std::string(20, '0') + "\n";
    const std::string meta = header + "checksum " + checksum_of(stack, header) + "\n" + placeholder;
    OpenMesh::MPropHandleT<std::string> hmeta;
    OpenMesh::MPropHandleT<std::vector<double>> hspans, hhub, hshroud;
    std::vector<OpenMesh::MPropHandleT<std::vector<double>>> hog(static_cast<std::size_t>(stack.layer_count()));
    add_persistent(m, hmeta, "turbo:meta");
    add_persistent(m, hspans, "turbo:spans");
    add_persistent(m, hhub, "turbo:hub");
    add_persistent(m, hshroud, "turbo:shroud");
    m.property(hmeta) = meta;
    for (int k = 0; k < stack.layer_count(); ++k) m.property(hspans).push_back(stack.layer(k).span);
    m.property(hhub) = flatten(stack.endwalls().hub);
    m.property(hshroud) = flatten(stack.endwalls().shroud);
    for (int k = 0; k < stack.layer_count(); ++k) {
        add_persistent(m, hog[static_cast<std::size_t>(k)], ogrid_name(k));
        m.property(hog[static_cast<std::size_t>(k)]) = flatten(stack.layer(k).ogrid.nodes);
    }
    bool ok = false;
    {
        QuietOpenMesh quiet;
        std::ostringstream buf(std::ios::binary);
        ok = OpenMesh::IO::write_mesh(m, buf, ".om", OpenMesh::IO::Options::Binary);
        if (ok) {
            std::string bytes = buf.str();
            const auto at = bytes.find(placeholder);
            if (at == std::string::npos) throw IOError("cannot write the stack (no length field)");
            char field[32];
            std::snprintf(field, sizeof field, "%020zu", bytes.size());
            bytes.replace(at + 6, 20, field);
            out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        }
    }
    for (auto& h : hog) m.remove_property(h);
    m.remove_property(hshroud);
    m.remove_property(hhub);
    m.remove_property(hspans);
    m.remove_property(hmeta);
    if (!ok || !out) throw IOError("cannot write the stack");
}

LayerStack read_stack(std::istream& in, const std::string& name) {
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw IOError(name + ": read error");
    if (bytes.empty()) throw InvalidInputError(name + ": empty input, expected a libturbo stack (.om)");
    if (bytes.size() < 4 || bytes[0] != 'O' || bytes[1] != 'M')
        throw InvalidInputError(name + ": not an OpenMesh .om file (a libturbo stack was expected)");
    TriMesh m;
    {
        QuietOpenMesh quiet;
        std::istringstream is(bytes, std::ios::binary);
        OpenMesh::IO::Options opt = OpenMesh::IO::Options::Binary;
        bool ok = false;
        try {
            ok = OpenMesh::IO::read_mesh(m, is, ".om", opt);
        } catch (const std::exception& e) {
            throw InvalidInputError(name + ": unreadable .om file, truncated or corrupt (" + e.what() + ")");
        }
        if (!ok) throw InvalidInputError(name + ": unreadable .om file (truncated or corrupt)");
    }
    auto bad = [&](const std::string& why) -> InvalidInputError {
        return InvalidInputError(name + ": " + why);
    };
    OpenMesh::MPropHandleT<std::string> hmeta;
    if (!m.get_property_handle(hmeta, "turbo:meta"))
        throw bad("not a libturbo stack (an OpenMesh file without turbo:meta), or truncated");
    const std::string meta = m.property(hmeta);
    std::map<std::string, std::string> kv;
    std::istringstream ms(meta);
    std::string line;
    std::getline(ms, line);
    if (line != kMagic) throw bad("not a libturbo stack, or an unsupported version ('" + line + "')");
    while (std::getline(ms, line)) {
        const auto sp = line.find(' ');
        kv[line.substr(0, sp)] = sp == std::string::npos ? "" : line.substr(sp + 1);
    }
    for (const char* key : {"machine", "layers", "source_layer", "ogrid", "set", "checksum", "bytes"})
        if (!kv.count(key)) throw bad(std::string("the stack header lacks '") + key + "'");
    if (kv["bytes"] != [&] {
            char field[32];
            std::snprintf(field, sizeof field, "%020zu", bytes.size());
            return std::string(field);
        }())
        throw bad("truncated or padded: the file has " + std::to_string(bytes.size()) +
                  " bytes, its header says " +
                  kv["bytes"].substr(std::min(kv["bytes"].find_first_not_of('0'), kv["bytes"].size() - 1)));
    auto integer = [&](const std::string& s, const char* what, long lo, long hi) {
        long v = 0;
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v < lo || v > hi)
            throw bad(std::string("bad ") + what + " '" + s + "' in the stack header");
        return v;
    };
    auto real = [&](const std::string& s, const char* what) {
        double v = 0;
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v))
            throw bad(std::string("bad ") + what + " '" + s + "' in the stack header");
        return v;
    };
    const int L = static_cast<int>(integer(kv["layers"], "layer count", 2, 100000));
    const int src = static_cast<int>(integer(kv["source_layer"], "source layer", 0, L - 1));
    int ni = 0, nj = 0;
    {
        std::istringstream os(kv["ogrid"]);
        std::string a, b;
        os >> a >> b;
        ni = static_cast<int>(integer(a, "O-grid size", 16, 100000));
        nj = static_cast<int>(integer(b, "O-grid size", 2, 1000));
    }
    Blade endwalls;
    {
        std::istringstream os(kv["machine"]);
        std::string kind, a, b, c;
        os >> kind >> a >> b >> c;
        if (kind == "annular") {
            endwalls.kind = MachineKind::annular;
            endwalls.blade_count = static_cast<int>(integer(a, "blade count", 1, 1000000));
        } else if (kind == "cascade") {
            endwalls.kind = MachineKind::cascade;
            endwalls.pitch = real(a, "pitch");
            endwalls.span_hub = real(b, "hub plane");
            endwalls.span_shroud = real(c, "shroud plane");
        } else {
            throw bad("unknown machine '" + kind + "' in the stack header");
        }
    }
    const std::string set = kv["set"];
    if (static_cast<int>(set.size()) != L || set.find_first_not_of("01") != std::string::npos)
        throw bad("bad layer flags in the stack header");

    OpenMesh::MPropHandleT<std::vector<double>> hspans, hhub, hshroud;
    if (!m.get_property_handle(hspans, "turbo:spans") || !m.get_property_handle(hhub, "turbo:hub") ||
        !m.get_property_handle(hshroud, "turbo:shroud"))
        throw bad("the stack lacks its span or endwall data (truncated?)");
    const std::vector<double> spans = m.property(hspans);
    if (static_cast<int>(spans.size()) != L) throw bad("the span list does not match the layer count");
    endwalls.hub = unflatten(m.property(hhub));
    endwalls.shroud = unflatten(m.property(hshroud));
    endwalls.source = name;
    LayerStack stack = [&] {
        try {
            return LayerStack(endwalls, spans, ni, nj);
        } catch (const InvalidInputError& e) {
            throw bad(std::string("bad endwalls: ") + e.what());
        }
    }();
    stack.source_layer = src;
    stack.blade_file = kv["blade_file"];
    stack.settings = kv["settings"];
    for (int k = 0; k < L; ++k) {
        Layer& layer = stack.layer(k);
        layer.interior_set = set[static_cast<std::size_t>(k)] == '1';
        OpenMesh::MPropHandleT<std::vector<double>> h;
        if (!m.get_property_handle(h, ogrid_name(k))) throw bad("layer " + std::to_string(k) + " has no O-grid (truncated?)");
        if (m.property(h).size() != static_cast<std::size_t>(2 * ni * nj))
            throw bad("layer " + std::to_string(k) + "'s O-grid has the wrong size");
        layer.ogrid.nodes = unflatten(m.property(h));
        m.remove_property(h);
    }
    OpenMesh::VPropHandleT<int> hrole, hpartner;
    if (!m.get_property_handle(hrole, "turbo:role") || !m.get_property_handle(hpartner, "turbo:partner"))
        throw bad("the stack lacks vertex roles (truncated?)");
    for (int k = 0; k < L; ++k) {
        OpenMesh::VPropHandleT<OpenMesh::Vec2d> h;
        if (!m.get_property_handle(h, layer_property_name(k)))
            throw bad("layer " + std::to_string(k) + " has no coordinates (truncated?)");
    }
    m.remove_property(hmeta);
    m.remove_property(hspans);
    m.remove_property(hhub);
    m.remove_property(hshroud);
    // Adopt the read mesh: its vertex properties are the stack's, in the file's order.
    stack.adopt_mesh(std::move(m));
    const std::string header = meta.substr(0, meta.find("checksum "));  // as when written
    if (checksum_of(stack, header) != kv["checksum"])
        throw bad("the stack's checksum does not match: the file is truncated or corrupt");
    // Structure: the ring first, roles known, partners paired.
    const TriMesh& tm = stack.mesh();
    if (tm.n_vertices() < static_cast<std::size_t>(ni))
        throw bad("fewer vertices than the O-grid ring");
    for (const auto v : tm.vertices()) {
        const int r = static_cast<int>(stack.role(v));
        if (r < 0 || r > 6) throw bad("vertex " + std::to_string(v.idx()) + " has an unknown role");
        if ((v.idx() < ni) != (stack.role(v) == VertexRole::interface))
            throw bad("vertex " + std::to_string(v.idx()) + ": the O-grid ring must come first");
        const int p = stack.partner(v);
        if (p >= static_cast<int>(tm.n_vertices()) || p < -1 ||
            (p >= 0 && stack.partner(OpenMesh::VertexHandle(p)) != v.idx()))
            throw bad("vertex " + std::to_string(v.idx()) + " has an inconsistent periodic partner");
    }
    return stack;
}

LayerStack read_stack_file(const std::string& path) {
    if (path.empty() || path == "-") return read_stack(std::cin, "<stdin>");
    std::error_code ec;
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IOError(path + ": cannot open file");
    return read_stack(in, path);
}

void write_layer_off(std::ostream& out, const LayerStack& stack, int k, const OffOptions& o) {
    if (k < 0 || k >= stack.layer_count())
        throw InvalidInputError("layer " + std::to_string(k) + " does not exist (the stack has " +
                                std::to_string(stack.layer_count()) + " layers, 0 to " +
                                std::to_string(stack.layer_count() - 1) + ")");
    if (!stack.layer(k).interior_set)
        throw InvalidInputError("layer " + std::to_string(k) +
                                "'s interior nodes are unset: map the stack first (turbo-map)");
    const TriMesh& m = stack.mesh();
    const LayerSurface surf = stack.surface(k);
    const OGridBlock& g = stack.layer(k).ogrid;
    const int nv = static_cast<int>(m.n_vertices());
    const int extra = o.ogrid ? g.ni * (g.nj - 1) : 0;
    const int nquads = o.ogrid ? g.ni * (g.nj - 1) : 0;
    std::ostringstream os;
    os << "OFF\n" << nv + extra << " " << m.n_faces() + nquads << " 0\n";
    auto put = [&](const Vec2& q) {
        const Vec3 p = surf.to_3d(q);
        os << num(p.x()) << " " << num(p.y()) << " " << num(p.z()) << "\n";
    };
    for (const auto v : m.vertices()) put(stack.point(k, v));
    // O-grid nodes below the ring (the ring is vertices 0 .. ni-1).
    auto index = [&](int i, int j) { return j == g.nj - 1 ? i : nv + i + g.ni * j; };
    if (o.ogrid)
        for (int j = 0; j + 1 < g.nj; ++j)
            for (int i = 0; i < g.ni; ++i) put(g.at(i, j));
    for (const auto f : m.faces()) {
        os << "3";
        for (const auto v : m.fv_range(f)) os << " " << v.idx();
        os << "\n";
    }
    if (o.ogrid)
        for (int j = 0; j + 1 < g.nj; ++j)
            for (int i = 0; i < g.ni; ++i) {
                const int i1 = (i + 1) % g.ni;
                os << "4 " << index(i, j) << " " << index(i, j + 1) << " " << index(i1, j + 1)
                   << " " << index(i1, j) << "\n";
            }
    const std::string text = os.str();
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!out) throw IOError("cannot write the OFF layer");
}

}  // namespace turbo
