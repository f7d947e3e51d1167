#include "turbo/stack_io.h"

#include "turbo/error.h"

#include "huge_pages.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>

namespace turbo {

namespace {

constexpr const char* kMagic = "libturbo-stack 1";

// The .om bytes pass through memory once each way: OpenMesh reads from a view of the bytes read
// (std::istringstream would copy them) and writes into a string reserved for them
// (std::ostringstream grows by doubling, then str() copies). A stack's bytes are megabytes and
// every fresh page of a copy costs a page fault, in every tool of a pipe.
class ViewBuf : public std::streambuf {
public:
    explicit ViewBuf(const std::string& bytes) {
        char* b = const_cast<char*>(bytes.data());  // read only: no put area
        setg(b, b, b + bytes.size());
    }

protected:
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override {
        if (!(which & std::ios_base::in)) return pos_type(off_type(-1));
        const off_type size = egptr() - eback();
        const off_type base = dir == std::ios_base::beg ? 0 : dir == std::ios_base::cur ? gptr() - eback() : size;
        if (off < -base || off > size - base) return pos_type(off_type(-1));  // (no overflow)
        const off_type at = base + off;
        setg(eback(), eback() + at, egptr());
        return pos_type(at);
    }
    pos_type seekpos(pos_type p, std::ios_base::openmode which) override {
        return seekoff(off_type(p), std::ios_base::beg, which);
    }
};

class AppendBuf : public std::streambuf {
public:
    explicit AppendBuf(std::string& out) : out_(out) {}

protected:
    int_type overflow(int_type c) override {
        if (!traits_type::eq_int_type(c, traits_type::eof())) out_.push_back(traits_type::to_char_type(c));
        return traits_type::not_eof(c);
    }
    std::streamsize xsputn(const char* p, std::streamsize n) override {
        out_.append(p, static_cast<std::size_t>(n));
        return n;
    }

private:
    std::string& out_;
};

// OpenMesh reports through its own streams and, in places, straight to std::clog. Library code
// prints nothing: silence both while OpenMesh works.
class QuietOpenMesh {
public:
    QuietOpenMesh()
        : lock_(mutex()),
          clog_(std::clog.rdbuf(nullptr)),
          out_(omout().is_enabled()),
          log_(omlog().is_enabled()),
          err_(omerr().is_enabled()) {
        omout().disable();
        omlog().disable();
        omerr().disable();
    }
    ~QuietOpenMesh() {
        if (out_) omout().enable();
        if (log_) omlog().enable();
        if (err_) omerr().enable();
        std::clog.rdbuf(clog_);
        std::clog.clear();
    }

private:
    static std::mutex& mutex() {
        static std::mutex m;  // std::clog and OpenMesh's streams are process-wide
        return m;
    }
    std::lock_guard<std::mutex> lock_;
    std::streambuf* clog_;
    bool out_, log_, err_;
};

// FNV-1a, 64 bit.
class Checksum {
public:
    void add(const void* data, std::size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (std::size_t i = 0; i < n; ++i) {
            h_ ^= p[i];
            h_ *= 1099511628211ull;
        }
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

// The checksum and length fields of the header. Both are written after OpenMesh has produced
// the file, into fixed-width fields: the checksum covers every byte of the file with its own
// field read as zeros, so a reader can verify the file before OpenMesh parses any of it (its
// .om reader trusts the indices it reads, and accepts files cut short).
constexpr const char* kChecksumKey = "\nchecksum ";
constexpr const char* kBytesKey = "\nbytes ";
constexpr std::size_t kChecksumWidth = 16, kBytesWidth = 20;

std::string hex_checksum(const std::string& bytes, std::size_t field) {
    Checksum c;
    c.add(bytes.data(), field);
    const std::string zeros(kChecksumWidth, '0');
    c.add(zeros.data(), zeros.size());
    c.add(bytes.data() + field + kChecksumWidth, bytes.size() - field - kChecksumWidth);
    return c.hex();
}

// Offsets of the two fields' values in a file's bytes (npos if absent).
std::pair<std::size_t, std::size_t> header_fields(const std::string& bytes) {
    const auto magic = bytes.find(std::string(kMagic) + "\n");
    if (magic == std::string::npos) return {std::string::npos, std::string::npos};
    const auto c = bytes.find(kChecksumKey, magic);
    const auto n = bytes.find(kBytesKey, magic);
    const std::size_t cv = c == std::string::npos ? c : c + std::strlen(kChecksumKey);
    const std::size_t nv = n == std::string::npos ? n : n + std::strlen(kBytesKey);
    if (cv == std::string::npos || nv == std::string::npos || cv + kChecksumWidth > bytes.size() ||
        nv + kBytesWidth > bytes.size())
        return {std::string::npos, std::string::npos};
    return {cv, nv};
}

std::string header_of(const LayerStack& s) {
    const Blade& b = s.endwalls();
    std::ostringstream os;
    os << kMagic << "\n";
    if (b.kind == MachineKind::annular)
        os << "machine annular " << b.blade_count << "\n";
    else
        os << "machine cascade " << num(b.pitch) << " " << num(b.span_hub) << " " << num(b.span_shroud) << "\n";
    os << "layers " << s.layer_count() << "\n";
    os << "source_layer " << s.source_layer << "\n";
    os << "ogrid " << s.ni() << " " << s.nj() << "\n";
    os << "set ";
    for (int k = 0; k < s.layer_count(); ++k) os << (s.layer(k).interior_set ? '1' : '0');
    os << "\n";
    auto one_line = [](std::string v) {
        for (char& c : v)
            if (c == '\n' || c == '\r') c = ' ';
        return v;
    };
    os << "blade_file " << one_line(s.blade_file) << "\n";
    os << "settings " << one_line(s.settings) << "\n";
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
    const std::string meta =
        header + "checksum " + std::string(kChecksumWidth, '0') + "\nbytes " + std::string(kBytesWidth, '0') + "\n";
    OpenMesh::MPropHandleT<std::string> hmeta;
    OpenMesh::MPropHandleT<std::vector<double>> hspans, hhub, hshroud;
    std::vector<OpenMesh::MPropHandleT<std::vector<double>>> hog(static_cast<std::size_t>(stack.layer_count()));
    // Whatever happens, the stack leaves with the properties it came with.
    struct Detach {
        TriMesh& m;
        decltype(hog)& og;
        OpenMesh::MPropHandleT<std::string>& meta;
        OpenMesh::MPropHandleT<std::vector<double>>&spans, &hub, &shroud;
        ~Detach() {
            for (auto& h : og)
                if (h.is_valid()) m.remove_property(h);
            if (shroud.is_valid()) m.remove_property(shroud);
            if (hub.is_valid()) m.remove_property(hub);
            if (spans.is_valid()) m.remove_property(spans);
            if (meta.is_valid()) m.remove_property(meta);
        }
    } detach{m, hog, hmeta, hspans, hhub, hshroud};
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
    std::string bytes;
    {
        // What the file takes, about: per vertex its points on every layer, role, partner and
        // its connectivity; per layer the O-grid; headroom for the rest.
        std::size_t guess = 1 << 16;
        guess += m.n_vertices() * (16 * static_cast<std::size_t>(stack.layer_count()) + 64) + m.n_faces() * 16 +
                 m.n_edges() * 32;
        for (int k = 0; k < stack.layer_count(); ++k) guess += 16 * stack.layer(k).ogrid.nodes.size();
        bytes.reserve(guess);
        QuietOpenMesh quiet;
        AppendBuf sink(bytes);
        std::ostream buf(&sink);
        if (!OpenMesh::IO::write_mesh(m, buf, ".om", OpenMesh::IO::Options::Binary) || !buf)
            throw IOError("cannot write the stack");
    }
    const auto [cv, nv] = header_fields(bytes);
    if (cv == std::string::npos) throw IOError("cannot write the stack (no header fields)");
    char field[32];
    std::snprintf(field, sizeof field, "%020zu", bytes.size());
    bytes.replace(nv, kBytesWidth, field);
    bytes.replace(cv, kChecksumWidth, hex_checksum(bytes, cv));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw IOError("cannot write the stack");
}

// OpenMesh's .om reader trusts what it reads: a halfedge index out of range is written out of
// bounds, a vector property's length is allocated as read. The checksum stops corruption, not a
// crafted file (libFuzzer made one in minutes: it learns the checksum the reader compares), so
// before OpenMesh sees the bytes they are walked here, chunk by chunk as OpenMesh 9's reader
// (file format 2.2) will read them, and only what write_stack writes is let through: the
// vertex positions as doubles, the topology of vertices, halfedges and faces with every index
// in range, and libturbo's named properties with their exact types and sizes.
class OmPrecheck {
public:
    OmPrecheck(const std::string& bytes, const std::string& name) : b_(bytes), name_(name) {}

    void run() {
        need(16, "the OpenMesh header");
        if (b_[2] != 'T') fail("not a triangle mesh");
        if (static_cast<unsigned char>(b_[3]) != kOmVersion) fail("an .om format version other than 2.2");
        nv_ = u32(4);
        nf_ = u32(8);
        ne_ = u32(12);
        at_ = 16;
        // Every entity takes bytes somewhere in the file: counts beyond its size are a lie.
        if (nv_ > b_.size() || nf_ > b_.size() || ne_ > b_.size()) fail("entity counts larger than the file");
        bool pos = false, vtopo = false, htopo = false, ftopo = false, ended = false;
        while (at_ < b_.size()) {
            need(2, "a chunk header");
            const unsigned h = static_cast<unsigned char>(b_[at_]) |
                               static_cast<unsigned>(static_cast<unsigned char>(b_[at_ + 1])) << 8;
            at_ += 2;
            const unsigned named = (h >> 1) & 1u, entity = (h >> 2) & 7u, type = (h >> 5) & 15u;
            const unsigned is_float = (h >> 10) & 1u, dim = (h >> 11) & 7u, bits = (h >> 14) & 3u;
            std::string prop;
            if (named) prop = property_name();
            if (entity == 7) {  // the end: OpenMesh's reader stops here
                if (at_ != b_.size()) fail("bytes after the end chunk");
                ended = true;
                break;
            }
            if (type == 6) {
                custom(entity, prop);
            } else if (type == 0 && entity == 0 && !named) {  // positions
                if (!is_float || bits != 1 || dim != 2) fail("vertex positions not stored as 3 doubles");
                if (pos) fail("two position chunks");
                pos = true;
                skip(std::size_t{nv_} * 24, "the vertex positions");
            } else if (type == 7 && !named && (entity == 0 || entity == 2 || entity == 6)) {
                if (bits > 2) fail("topology indices wider than 32 bits");
                const std::size_t width = std::size_t{1} << bits;
                if (entity == 0) {
                    if (vtopo) fail("two vertex topology chunks");
                    vtopo = true;
                    for (std::uint32_t v = 0; v < nv_; ++v)
                        index(width, -1, 2 * std::int64_t{ne_}, "a vertex's halfedge");
                } else if (entity == 6) {
                    if (htopo) fail("two halfedge topology chunks");
                    htopo = true;
                    for (std::uint64_t e = 0; e < 2 * std::uint64_t{ne_}; ++e) {
                        index(width, 0, 2 * std::int64_t{ne_}, "a halfedge's next halfedge");
                        index(width, 0, nv_, "a halfedge's vertex");
                        index(width, -1, nf_, "a halfedge's face");
                    }
                } else {
                    if (ftopo) fail("two face topology chunks");
                    ftopo = true;
                    for (std::uint32_t f = 0; f < nf_; ++f) index(width, 0, 2 * std::int64_t{ne_}, "a face's halfedge");
                }
            } else {
                fail("a chunk libturbo does not write (entity " + std::to_string(entity) + ", type " +
                     std::to_string(type) + ")");
            }
        }
        if ((nv_ > 0 && (!pos || !vtopo)) || (ne_ > 0 && !htopo) || (nf_ > 0 && !ftopo))
            fail("positions or topology missing");
        if (!ended) fail("no end chunk");
    }

private:
    static constexpr unsigned kOmVersion = (2u << 5) | 2u;  // OpenMesh's mk_version(2, 2)

    [[noreturn]] void fail(const std::string& why) const {
        throw InvalidInputError(name_ + ": corrupt .om stack at byte " + std::to_string(at_) + ": " + why);
    }
    void need(std::size_t n, const char* what) const {
        if (n > b_.size() - at_) fail(std::string("truncated in ") + what);
    }
    void skip(std::size_t n, const char* what) {
        need(n, what);
        at_ += n;
    }
    std::uint32_t u32(std::size_t at) const {
        std::uint32_t v;
        std::memcpy(&v, b_.data() + at, 4);
        return v;
    }
    std::string property_name() {
        need(1, "a property name");
        const std::size_t n = static_cast<unsigned char>(b_[at_]);
        need(1 + n, "a property name");
        std::string s = b_.substr(at_ + 1, n);
        at_ += 1 + n;
        return s;
    }
    // A signed index of `width` bytes in [lo, hi).
    void index(std::size_t width, std::int64_t lo, std::int64_t hi, const char* what) {
        need(width, what);
        std::int64_t v = 0;
        if (width == 1) v = static_cast<std::int8_t>(b_[at_]);
        if (width == 2) {
            std::int16_t x;
            std::memcpy(&x, b_.data() + at_, 2);
            v = x;
        }
        if (width == 4) {
            std::int32_t x;
            std::memcpy(&x, b_.data() + at_, 4);
            v = x;
        }
        if (v < lo || v >= hi) fail(std::string(what) + " out of range (" + std::to_string(v) + ")");
        at_ += width;
    }
    // A named custom property of write_stack: its type and its data block.
    void custom(unsigned entity, const std::string& prop) {
        const std::string type = property_name();
        need(4, "a property's size");
        const std::size_t block = u32(at_);
        at_ += 4;
        need(block, "a property's data");
        const std::size_t end = at_ + block;
        auto is = [&](unsigned e, const char* t) { return entity == e && type == t; };
        auto fail_prop = [&](const std::string& why) {
            fail("property " + prop + " (" + type + ", " + std::to_string(block) + " bytes) " + why);
        };
        if (prop == "turbo:role" || prop == "turbo:partner") {
            if (!is(0, "int32_t") || block != std::size_t{nv_} * 4) fail_prop("is not one int per vertex");
        } else if (prop.rfind("turbo:q:", 0) == 0) {
            if (!is(0, "Vec2d") || block != std::size_t{nv_} * 16) fail_prop("is not one (m', theta) per vertex");
        } else if (prop == "turbo:meta") {
            // std::string: a 16-bit length, then the characters.
            if (!is(1, "std::string") || block < 2) fail_prop("is not a string");
            std::uint16_t len;
            std::memcpy(&len, b_.data() + at_, 2);
            if (std::size_t{len} + 2 != block) fail_prop("has a length that does not match its size");
        } else if (prop == "turbo:spans" || prop == "turbo:hub" || prop == "turbo:shroud" ||
                   prop.rfind("turbo:ogrid:", 0) == 0) {
            // std::vector<double>: a 32-bit count, then the doubles.
            if (!is(1, "std::vector<double>") || block < 4) fail_prop("is not a list of doubles");
            if (std::size_t{u32(at_)} * 8 + 4 != block) fail_prop("has a count that does not match its size");
        } else {
            fail("a property libturbo does not write ('" + prop + "')");
        }
        at_ = end;
    }

    const std::string& b_;
    const std::string& name_;
    std::size_t at_ = 0;
    std::uint32_t nv_ = 0, nf_ = 0, ne_ = 0;
};

void detail::repair_stack_header(std::string& bytes) {
    const auto [cv, nv] = header_fields(bytes);
    if (cv == std::string::npos) return;
    char field[32];
    std::snprintf(field, sizeof field, "%020zu", bytes.size());
    bytes.replace(nv, kBytesWidth, field, kBytesWidth);
    bytes.replace(cv, kChecksumWidth, hex_checksum(bytes, cv));
}

namespace {

// Appends the rest of \p in to \p bytes, read straight into them. The stream's exception mask
// is set aside meanwhile (an end of input is no error here) and given back; the stream is left
// at its end with its fail and eof bits clear. Throws IOError on a read error.
void read_rest(std::istream& in, const std::string& name, std::string& bytes) {
    const auto mask = in.exceptions();
    in.exceptions(std::ios::goodbit);
    constexpr std::size_t chunk = 1 << 16;
    std::size_t have = bytes.size();
    for (;;) {
        bytes.resize(have + chunk);
        in.read(bytes.data() + have, static_cast<std::streamsize>(chunk));
        have += static_cast<std::size_t>(in.gcount());
        if (!in) break;
    }
    bytes.resize(have);
    const bool bad = in.bad();
    in.clear(in.rdstate() & ~(std::ios::failbit | std::ios::eofbit));
    if (bad) {
        try {
            in.exceptions(mask);
        } catch (const std::ios_base::failure&) {  // the mask asks for it: ours is the error
        }
        throw IOError(name + ": read error");
    }
    in.exceptions(mask);
}

}  // namespace

LayerStack read_stack(std::istream& in, const std::string& name) {
    std::string bytes;
    read_rest(in, name, bytes);
    return read_stack_bytes(bytes, name);
}

namespace {

// The checks on the bytes before OpenMesh reads them: an .om file with a libturbo header whose
// byte count and checksum match.
void check_envelope(const std::string& bytes, const std::string& name) {
    if (bytes.empty()) throw InvalidInputError(name + ": empty input, expected a libturbo stack (.om)");
    if (bytes.size() < 4 || bytes[0] != 'O' || bytes[1] != 'M')
        throw InvalidInputError(name + ": not an OpenMesh .om file (a libturbo stack was expected)");
    const auto [cv, nv] = header_fields(bytes);
    if (cv == std::string::npos)
        throw InvalidInputError(name +
                                ": not a libturbo stack (an .om file without its header), "
                                "or truncated");
    char field[32];
    std::snprintf(field, sizeof field, "%020zu", bytes.size());
    if (bytes.compare(nv, kBytesWidth, field) != 0) {
        const std::string said = bytes.substr(nv, kBytesWidth);
        const auto digits = said.find_first_not_of('0');
        throw InvalidInputError(name + ": truncated or padded: the file has " + std::to_string(bytes.size()) +
                                " bytes, its header says " + (digits == std::string::npos ? "0" : said.substr(digits)));
    }
    if (bytes.compare(cv, kChecksumWidth, hex_checksum(bytes, cv)) != 0)
        throw InvalidInputError(name +
                                ": the stack's checksum does not match: the file is "
                                "corrupt");
}

// OpenMesh's reading of the .om bytes into \p m, without its messages.
void read_om(const std::string& bytes, const std::string& name, TriMesh& m) {
    QuietOpenMesh quiet;
    ViewBuf view(bytes);
    std::istream is(&view);
    OpenMesh::IO::Options opt = OpenMesh::IO::Options::Binary;
    bool ok = false;
    try {
        ok = OpenMesh::IO::read_mesh(m, is, ".om", opt);
    } catch (const std::exception& e) {
        throw InvalidInputError(name + ": unreadable .om file, truncated or corrupt (" + e.what() + ")");
    }
    if (!ok) throw InvalidInputError(name + ": unreadable .om file (truncated or corrupt)");
}

// A bad stack file \p name: why.
InvalidInputError stack_error(const std::string& name, const std::string& why) {
    return InvalidInputError(name + ": " + why);
}

// The header's integer \p s (\p what), which must lie in [lo, hi].
long header_integer(const std::string& name, const std::string& s, const char* what, long lo, long hi) {
    long v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v < lo || v > hi)
        throw stack_error(name, std::string("bad ") + what + " '" + s + "' in the stack header");
    return v;
}

// The header's finite number \p s (\p what).
double header_real(const std::string& name, const std::string& s, const char* what) {
    double v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v))
        throw stack_error(name, std::string("bad ") + what + " '" + s + "' in the stack header");
    return v;
}

// The stack header (turbo:meta), checked.
struct StackHeader {
    std::map<std::string, std::string> kv;  // every line's key and the rest of the line
    int L = 0, src = 0, ni = 0, nj = 0;
    Blade endwalls;   // its kind and blade count or pitch and planes
    std::string set;  // per layer, '1' if its interior is set
};

// The endwalls' kind and their numbers from the header's machine line.
void read_machine(const std::string& machine, const std::string& name, Blade& endwalls) {
    std::istringstream os(machine);
    std::string kind, a, b, c;
    os >> kind >> a >> b >> c;
    if (kind == "annular") {
        endwalls.kind = MachineKind::annular;
        endwalls.blade_count = static_cast<int>(header_integer(name, a, "blade count", 1, 1000000));
    } else if (kind == "cascade") {
        endwalls.kind = MachineKind::cascade;
        endwalls.pitch = header_real(name, a, "pitch");
        endwalls.span_hub = header_real(name, b, "hub plane");
        endwalls.span_shroud = header_real(name, c, "shroud plane");
    } else {
        throw stack_error(name, "unknown machine '" + kind + "' in the stack header");
    }
}

StackHeader read_header(const std::string& meta, const std::string& name) {
    StackHeader h;
    std::map<std::string, std::string>& kv = h.kv;
    std::istringstream ms(meta);
    std::string line;
    std::getline(ms, line);
    if (line != kMagic) throw stack_error(name, "not a libturbo stack, or an unsupported version ('" + line + "')");
    while (std::getline(ms, line)) {
        const auto sp = line.find(' ');
        kv[line.substr(0, sp)] = sp == std::string::npos ? "" : line.substr(sp + 1);
    }
    for (const char* key : {"machine", "layers", "source_layer", "ogrid", "set", "checksum", "bytes"})
        if (!kv.count(key)) throw stack_error(name, std::string("the stack header lacks '") + key + "'");
    h.L = static_cast<int>(header_integer(name, kv["layers"], "layer count", 2, 100000));
    h.src = static_cast<int>(header_integer(name, kv["source_layer"], "source layer", 0, h.L - 1));
    {
        std::istringstream os(kv["ogrid"]);
        std::string a, b;
        os >> a >> b;
        h.ni = static_cast<int>(header_integer(name, a, "O-grid size", 16, 100000));
        if (h.ni % 2 != 0) throw stack_error(name, "the O-grid size ni must be even");
        h.nj = static_cast<int>(header_integer(name, b, "O-grid size", 2, 1000));
    }
    read_machine(kv["machine"], name, h.endwalls);
    h.set = kv["set"];
    if (static_cast<int>(h.set.size()) != h.L || h.set.find_first_not_of("01") != std::string::npos)
        throw stack_error(name, "bad layer flags in the stack header");
    return h;
}

// The stack of \p endwalls and \p spans, an error in the endwalls reported as the file's.
LayerStack new_stack(const Blade& endwalls, const std::vector<double>& spans, const StackHeader& h,
                     const std::string& name) {
    try {
        return LayerStack(endwalls, spans, h.ni, h.nj);
    } catch (const InvalidInputError& e) {
        throw stack_error(name, std::string("bad endwalls: ") + e.what());
    }
}

// Every layer's flag and O-grid, the O-grid's property taken off \p m.
void read_layers(TriMesh& m, const StackHeader& h, const std::string& name, LayerStack& stack) {
    for (int k = 0; k < h.L; ++k) {
        Layer& layer = stack.layer(k);
        layer.interior_set = h.set[static_cast<std::size_t>(k)] == '1';
        OpenMesh::MPropHandleT<std::vector<double>> p;
        if (!m.get_property_handle(p, ogrid_name(k)))
            throw stack_error(name, "layer " + std::to_string(k) + " has no O-grid (truncated?)");
        if (m.property(p).size() != static_cast<std::size_t>(2 * h.ni * h.nj))
            throw stack_error(name, "layer " + std::to_string(k) + "'s O-grid has the wrong size");
        layer.ogrid.nodes = unflatten(m.property(p));
        m.remove_property(p);
    }
}

// The vertex properties a stack needs: roles, partners and every layer's coordinates.
void check_vertex_properties(const TriMesh& m, int L, const std::string& name) {
    OpenMesh::VPropHandleT<int> hrole, hpartner;
    if (!m.get_property_handle(hrole, "turbo:role") || !m.get_property_handle(hpartner, "turbo:partner"))
        throw stack_error(name, "the stack lacks vertex roles (truncated?)");
    for (int k = 0; k < L; ++k) {
        OpenMesh::VPropHandleT<OpenMesh::Vec2d> h;
        if (!m.get_property_handle(h, layer_property_name(k)))
            throw stack_error(name, "layer " + std::to_string(k) + " has no coordinates (truncated?)");
    }
}

// Structure: the ring first, roles known, partners paired.
void check_structure(const LayerStack& stack, int ni, const std::string& name) {
    const TriMesh& tm = stack.mesh();
    if (tm.n_vertices() < static_cast<std::size_t>(ni)) throw stack_error(name, "fewer vertices than the O-grid ring");
    for (const auto v : tm.vertices()) {
        const int r = static_cast<int>(stack.role(v));
        if (r < 0 || r > 6) throw stack_error(name, "vertex " + std::to_string(v.idx()) + " has an unknown role");
        if ((v.idx() < ni) != (stack.role(v) == VertexRole::interface))
            throw stack_error(name, "vertex " + std::to_string(v.idx()) + ": the O-grid ring must come first");
        const int p = stack.partner(v);
        if (p >= static_cast<int>(tm.n_vertices()) || p < -1 ||
            (p >= 0 && stack.partner(OpenMesh::VertexHandle(p)) != v.idx()))
            throw stack_error(name, "vertex " + std::to_string(v.idx()) + " has an inconsistent periodic partner");
    }
}

}  // namespace

LayerStack read_stack_bytes(const std::string& bytes, const std::string& name) {
    check_envelope(bytes, name);
    OmPrecheck(bytes, name).run();
    TriMesh m;
    read_om(bytes, name, m);
    OpenMesh::MPropHandleT<std::string> hmeta;
    if (!m.get_property_handle(hmeta, "turbo:meta"))
        throw stack_error(name, "not a libturbo stack (an OpenMesh file without turbo:meta), or truncated");
    StackHeader h = read_header(m.property(hmeta), name);
    OpenMesh::MPropHandleT<std::vector<double>> hspans, hhub, hshroud;
    if (!m.get_property_handle(hspans, "turbo:spans") || !m.get_property_handle(hhub, "turbo:hub") ||
        !m.get_property_handle(hshroud, "turbo:shroud"))
        throw stack_error(name, "the stack lacks its span or endwall data (truncated?)");
    const std::vector<double> spans = m.property(hspans);
    if (static_cast<int>(spans.size()) != h.L) throw stack_error(name, "the span list does not match the layer count");
    h.endwalls.hub = unflatten(m.property(hhub));
    h.endwalls.shroud = unflatten(m.property(hshroud));
    h.endwalls.source = name;
    LayerStack stack = new_stack(h.endwalls, spans, h, name);
    stack.source_layer = h.src;
    stack.blade_file = h.kv["blade_file"];
    stack.settings = h.kv["settings"];
    read_layers(m, h, name, stack);
    check_vertex_properties(m, h.L, name);
    m.remove_property(hmeta);
    m.remove_property(hspans);
    m.remove_property(hhub);
    m.remove_property(hshroud);
    // Adopt the read mesh: its vertex properties are the stack's, in the file's order.
    stack.adopt_mesh(std::move(m));
    check_structure(stack, h.ni, name);
    return stack;
}

std::string input_name(const std::string& path) { return path.empty() || path == "-" ? "<stdin>" : path; }

std::string read_file_bytes(const std::string& path) {
    std::string bytes;
    if (path.empty() || path == "-") {
        read_rest(std::cin, input_name(path), bytes);
        return bytes;
    }
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw IOError(path + ": is a directory");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IOError(path + ": cannot open file");
    // A regular file in one read of its size (then whatever follows, should it have grown; a
    // pipe or a device has no size and is read in chunks).
    const auto size = std::filesystem::file_size(path, ec);
    if (!ec && size > 0 && size < bytes.max_size()) {
        detail::reserve_huge(bytes, static_cast<std::size_t>(size));
        bytes.resize(static_cast<std::size_t>(size));
        in.read(bytes.data(), static_cast<std::streamsize>(size));
        bytes.resize(static_cast<std::size_t>(in.gcount()));
        if (in.bad()) throw IOError(path + ": read error");
    }
    // Only if more follows: read_rest's first chunk would grow the string past its size, a
    // reallocation and a copy of every byte read.
    if (in && in.peek() != std::ifstream::traits_type::eof()) read_rest(in, path, bytes);
    if (in.bad()) throw IOError(path + ": read error");
    return bytes;
}

LayerStack read_stack_file(const std::string& path) {
    return read_stack_bytes(read_file_bytes(path), input_name(path));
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
                os << "4 " << index(i, j) << " " << index(i, j + 1) << " " << index(i1, j + 1) << " " << index(i1, j)
                   << "\n";
            }
    const std::string text = os.str();
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!out) throw IOError("cannot write the OFF layer");
}

}  // namespace turbo
