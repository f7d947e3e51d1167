#include "turbo/off_io.h"

#include "turbo/error.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <istream>
#include <ostream>
#include <sstream>

namespace turbo {

namespace {

// Whitespace-separated tokens with their line numbers; '#' starts a comment.
class Tokens {
public:
    Tokens(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}
    bool next(std::string& tok) {
        while (true) {
            if (pos_ < line_.size()) {
                const auto b = line_.find_first_not_of(" \t\r", pos_);
                if (b != std::string::npos && line_[b] != '#') {
                    auto e = line_.find_first_of(" \t\r#", b);
                    if (e == std::string::npos) e = line_.size();
                    tok = line_.substr(b, e - b);
                    pos_ = e;
                    return true;
                }
            }
            if (!std::getline(in_, line_)) return false;
            ++number_;
            pos_ = 0;
            if (line_.find('\0') != std::string::npos) fail("binary data (a NUL byte)");
        }
    }
    std::string need(const char* what) {
        std::string t;
        if (!next(t)) throw InvalidInputError(name_ + ": truncated: expected " + what);
        return t;
    }
    [[noreturn]] void fail(const std::string& why) const {
        throw InvalidInputError(name_ + ":" + std::to_string(number_) + ": " + why);
    }
    long integer(const char* what, long lo, long hi) {
        const std::string t = need(what);
        long v = 0;
        const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
        if (r.ec != std::errc() || r.ptr != t.data() + t.size() || v < lo || v > hi)
            fail(std::string("expected ") + what + ", got '" + t + "'");
        return v;
    }
    double real(const char* what) {
        const std::string t = need(what);
        double v = 0;
        const char* b = t.data();
        if (*b == '+') ++b;
        const auto r = std::from_chars(b, t.data() + t.size(), v);
        if (r.ec != std::errc() || r.ptr != t.data() + t.size()) fail("'" + t + "' is not a number");
        if (!std::isfinite(v)) fail("'" + t + "' is not a finite number");
        return v;
    }

private:
    std::istream& in_;
    std::string name_, line_;
    std::size_t pos_ = 0;
    int number_ = 0;
};

}  // namespace

PolyMesh read_off(std::istream& in, const std::string& name) {
    Tokens t(in, name);
    std::string head;
    if (!t.next(head)) throw InvalidInputError(name + ": empty file, expected OFF");
    if (head != "OFF") t.fail("not an OFF file (expected 'OFF' first, got '" + head.substr(0, 20) + "')");
    const long nv = t.integer("the vertex count", 0, 100000000);
    const long nf = t.integer("the face count", 0, 200000000);
    t.integer("the edge count", 0, 1000000000);
    PolyMesh m;
    for (long i = 0; i < nv; ++i) {
        const double x = t.real("a coordinate"), y = t.real("a coordinate"), z = t.real("a coordinate");
        m.points.emplace_back(x, y, z);
    }
    for (long f = 0; f < nf; ++f) {
        const long n = t.integer("a face's vertex count", 3, 1000);
        std::vector<int> face;
        for (long k = 0; k < n; ++k) {
            const int v = static_cast<int>(t.integer("a vertex index", 0, nv - 1));
            if (std::find(face.begin(), face.end(), v) != face.end())
                t.fail("face " + std::to_string(f) + " names vertex " + std::to_string(v) + " twice");
            face.push_back(v);
        }
        m.faces.push_back(std::move(face));
    }
    return m;
}

void write_off(std::ostream& out, const PolyMesh& mesh) {
    std::string text = "OFF\n" + std::to_string(mesh.points.size()) + " " + std::to_string(mesh.faces.size()) + " 0\n";
    char buf[32];
    auto put = [&](double v, char end) {
        const auto r = std::to_chars(buf, buf + sizeof buf, v);
        text.append(buf, r.ptr);
        text += end;
    };
    for (const Vec3& p : mesh.points) {
        put(p.x(), ' ');
        put(p.y(), ' ');
        put(p.z(), '\n');
    }
    for (const auto& f : mesh.faces) {
        text += std::to_string(f.size());
        for (int v : f) text += " " + std::to_string(v);
        text += '\n';
    }
    out << text;
}

}  // namespace turbo
