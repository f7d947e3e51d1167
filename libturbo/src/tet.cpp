// TetGen 1.5 (libtet) on a passage's boundary surface: the all-tetrahedral baseline. The only
// file that includes TetGen (library turbo::tet).

#include "turbo/tet.h"

#include "turbo/error.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <sstream>

#include <sys/resource.h>
#include <sys/wait.h>
#include <csignal>
#include <cstdint>

#include <unistd.h>

// Debian's libtet is built as a library (TETLIBRARY): TetGen's terminatetetgen() throws its
// exit code as an int instead of calling exit(). The header must agree, or our inline copy of
// terminatetetgen() would exit the process.
#define TETLIBRARY
#include <tetgen.h>

namespace turbo {

namespace {

// tetgenio owns plain arrays (allocated with new[], freed by its destructor) and must not be
// copied (a copy would free them twice). This holds one, filled from a surface.
class TetgenInput {
public:
    explicit TetgenInput(const BoundarySurface& s) {
        io_.firstnumber = 0;
        io_.numberofpoints = static_cast<int>(s.nodes.size());
        io_.pointlist = new REAL[3 * s.nodes.size()];
        for (std::size_t i = 0; i < s.nodes.size(); ++i)
            for (int k = 0; k < 3; ++k) io_.pointlist[3 * i + static_cast<std::size_t>(k)] = s.nodes[i][k];
        // One facet per triangle, marked with its patch + 1 (TetGen's 0 means "no marker").
        // Every facet initialised (empty) before the next allocation, so that tetgenio's
        // destructor frees only what exists if one of them throws.
        io_.facetlist = new tetgenio::facet[s.triangles.size()];
        for (std::size_t t = 0; t < s.triangles.size(); ++t) tetgenio::init(&io_.facetlist[t]);
        io_.numberoffacets = static_cast<int>(s.triangles.size());
        io_.facetmarkerlist = new int[s.triangles.size()];
        for (std::size_t t = 0; t < s.triangles.size(); ++t) {
            tetgenio::facet& f = io_.facetlist[t];
            f.numberofpolygons = 1;
            f.polygonlist = new tetgenio::polygon[1];
            tetgenio::init(&f.polygonlist[0]);
            f.polygonlist[0].numberofvertices = 3;
            f.polygonlist[0].vertexlist = new int[3];
            for (int k = 0; k < 3; ++k)
                f.polygonlist[0].vertexlist[k] = static_cast<int>(s.triangles[t][static_cast<std::size_t>(k)]);
            io_.facetmarkerlist[t] = static_cast<int>(s.patch[t]) + 1;
        }
    }
    TetgenInput(const TetgenInput&) = delete;
    TetgenInput& operator=(const TetgenInput&) = delete;
    tetgenio* get() { return &io_; }

private:
    tetgenio io_;
};

// TetGen's printed lines, joined into one (its reason for stopping is among them).
std::string one_line(const std::string& text) {
    std::istringstream in(text);
    std::string line, out;
    while (std::getline(in, line)) {
        const auto b = line.find_first_not_of(" \t"), e = line.find_last_not_of(" \t\r");
        if (b == std::string::npos) continue;
        line = line.substr(b, e - b + 1);
        if (line.rfind("Hint:", 0) == 0) continue;  // TetGen's advice on its own command line
        out += (out.empty() ? "" : "; ") + line;
        if (out.size() > 400) break;
    }
    return out;
}

const char* reason(int code) {
    switch (code) {
        case 1:
            return "out of memory";
        case 2:
            return "internal error";
        case 3:
            return "the surface intersects itself";
        case 4:
            return "a very small input feature (below TetGen's tolerance)";
        case 5:
            return "two input facets are very close to each other";
        case 10:
            return "input error";
    }
    return "unknown failure";
}

double orient(const double* p, const int* t) {
    const double* a = p + 3 * static_cast<std::size_t>(t[0]);
    const double* b = p + 3 * static_cast<std::size_t>(t[1]);
    const double* c = p + 3 * static_cast<std::size_t>(t[2]);
    const double* d = p + 3 * static_cast<std::size_t>(t[3]);
    const Vec3 u(b[0] - a[0], b[1] - a[1], b[2] - a[2]), v(c[0] - a[0], c[1] - a[1], c[2] - a[2]),
        w(d[0] - a[0], d[1] - a[1], d[2] - a[2]);
    return u.dot(v.cross(w));
}

// A file that goes away with this object (what TetGen printed).
class TempFile {
public:
    TempFile() : file_(std::tmpfile()) {
        if (file_ == nullptr)
            throw IOError("cannot create a temporary file for TetGen's output: " + std::string(std::strerror(errno)));
    }
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;
    ~TempFile() { std::fclose(file_); }
    int fd() const { return ::fileno(file_); }
    std::string text() const {
        std::string t;
        ::lseek(fd(), 0, SEEK_SET);
        char buf[4096];
        for (ssize_t n; (n = ::read(fd(), buf, sizeof buf)) > 0;) t.append(buf, static_cast<std::size_t>(n));
        return t;
    }

private:
    std::FILE* file_;
};

// Both ends of a pipe, closed on every path.
struct Pipe {
    int fd[2] = {-1, -1};
    Pipe() {
        if (::pipe(fd) != 0) throw IOError("cannot create a pipe for TetGen: " + std::string(std::strerror(errno)));
    }
    Pipe(const Pipe&) = delete;
    Pipe& operator=(const Pipe&) = delete;
    ~Pipe() {
        close_end(0);
        close_end(1);
    }
    void close_end(int k) {
        if (fd[k] >= 0) ::close(fd[k]);
        fd[k] = -1;
    }
};

bool write_all(int fd, const void* data, std::size_t n) {
    const char* p = static_cast<const char*>(data);
    while (n > 0) {
        const ssize_t w = ::write(fd, p, n);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return false;
        p += w;
        n -= static_cast<std::size_t>(w);
    }
    return true;
}
bool read_all(int fd, void* data, std::size_t n) {
    char* p = static_cast<char*>(data);
    while (n > 0) {
        const ssize_t r = ::read(fd, p, n);
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) return false;
        p += r;
        n -= static_cast<std::size_t>(r);
    }
    return true;
}

// What the TetGen process sends back: a header, then the points and the tetrahedra.
struct Header {
    std::int64_t code = 0;  // 0: done; else TetGen's failure code
    std::int64_t points = 0, corners = 0, tets = 0, trifaces = 0;
    std::int64_t baseline_kb = 0;  // the child's resident memory before TetGen ran
};

// This process's resident memory (VmRSS), kB; 0 if unknown.
std::int64_t resident_kb() {
    std::FILE* f = std::fopen("/proc/self/status", "r");
    if (f == nullptr) return 0;
    char line[256];
    long kb = 0;
    while (std::fgets(line, sizeof line, f) != nullptr)
        if (std::sscanf(line, "VmRSS: %ld kB", &kb) == 1) break;
    std::fclose(f);
    return kb;
}

// Reaps the child on every path: killed and waited for if the parent leaves early (an
// exception between fork and wait4), so no zombie is left.
struct ChildGuard {
    pid_t pid = -1;
    ~ChildGuard() {
        if (pid <= 0) return;
        ::kill(pid, SIGKILL);
        while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {}
    }
};
struct TetgenOutput {
    Header h;
    std::vector<double> points;
    std::vector<int> tets, trifaces;
    double peak_mb = 0.0;  // the TetGen process's peak resident memory
    std::string failure;   // why TetGen gave no mesh (empty: it did)
    std::string printed;   // what it printed
};

// TetGen runs in a child process (fork). TetGen 1.5.0 frees its memory twice when it gives up
// in library mode (terminatetetgen() frees it, then the unwinding destructor again), which
// aborts the process; and it prints to stdout, which carries mesh data in our pipes. The child
// prints into a temporary file and sends its result through a pipe; whatever happens to it,
// the caller gets an answer, and the caller's stdout is untouched.
TetgenOutput run_tetgen(tetgenbehavior& b, tetgenio* in) {
    TempFile printed;
    Pipe pipe;
    std::fflush(stdout);
    std::fflush(stderr);
    const pid_t pid = ::fork();
    if (pid < 0) throw IOError("cannot start TetGen's process: " + std::string(std::strerror(errno)));
    if (pid == 0) {
        // The child: TetGen, its printing into the file, its result down the pipe, then _exit
        // (no destructors: after a failure TetGen's memory is already freed).
        ::close(pipe.fd[0]);
        // Unbuffered, so that what TetGen printed survives its abort; glibc's own abort message
        // into the same file rather than the terminal.
        ::dup2(printed.fd(), STDOUT_FILENO);
        ::dup2(printed.fd(), STDERR_FILENO);
        Header h;
        std::setvbuf(stdout, nullptr, _IONBF, 0);
        // TetGen 1.5.0 aborts when it gives up (see above): no core dump of this copy of the
        // caller's memory.
        const rlimit no_core{0, 0};
        ::setrlimit(RLIMIT_CORE, &no_core);
        // Memory in use when TetGen starts (the caller's, shared with it), for TetGen's own peak.
        h.baseline_kb = resident_kb();
        tetgenio out;
        try {
            ::tetrahedralize(&b, in, &out);
            h.points = out.numberofpoints;
            h.corners = out.numberofcorners;
            h.tets = out.numberoftetrahedra;
            h.trifaces = out.numberoftrifaces;
        } catch (int code) {
            h.code = code == 0 ? 2 : code;
        } catch (...) {
            h.code = 1;  // std::bad_alloc from TetGen's new
        }
        std::fflush(stdout);
        bool ok = write_all(pipe.fd[1], &h, sizeof h);
        if (ok && h.code == 0)
            ok = write_all(pipe.fd[1], out.pointlist, sizeof(REAL) * 3 * static_cast<std::size_t>(h.points)) &&
                 write_all(pipe.fd[1], out.tetrahedronlist,
                           sizeof(int) * static_cast<std::size_t>(h.corners * h.tets)) &&
                 write_all(pipe.fd[1], out.trifacelist, sizeof(int) * 3 * static_cast<std::size_t>(h.trifaces));
        ::_exit(ok ? 0 : 3);
    }
    ChildGuard guard{pid};
    pipe.close_end(1);
    TetgenOutput r;
    bool got = read_all(pipe.fd[0], &r.h, sizeof r.h);
    bool malformed = false;
    if (got && r.h.code == 0) {
        malformed = !(r.h.points >= 0 && r.h.points <= INT32_MAX && r.h.tets >= 0 && r.h.tets <= INT32_MAX &&
                      r.h.trifaces >= 0 && r.h.trifaces <= INT32_MAX && (r.h.corners == 4 || r.h.tets == 0));
        got =
            !malformed && r.h.points >= 0 && r.h.tets >= 0 && r.h.trifaces >= 0 && (r.h.corners == 4 || r.h.tets == 0);
        if (got) try {
                r.points.resize(3 * static_cast<std::size_t>(r.h.points));
                r.tets.resize(4 * static_cast<std::size_t>(r.h.tets));
                r.trifaces.resize(3 * static_cast<std::size_t>(r.h.trifaces));
                got = read_all(pipe.fd[0], r.points.data(), sizeof(double) * r.points.size()) &&
                      read_all(pipe.fd[0], r.tets.data(), sizeof(int) * r.tets.size()) &&
                      read_all(pipe.fd[0], r.trifaces.data(), sizeof(int) * r.trifaces.size());
            } catch (const std::bad_alloc&) {
                throw MeshingError("TetGen's mesh (" + std::to_string(r.h.points) + " nodes, " +
                                   std::to_string(r.h.tets) + " tetrahedra) does not fit in memory twice");
            }
    }
    pipe.close_end(0);
    int status = 0;
    rusage ru{};
    while (::wait4(pid, &status, 0, &ru) < 0 && errno == EINTR) {}
    guard.pid = -1;
    // TetGen's own peak: the child's, less what it shared with the caller when it started.
    r.peak_mb = static_cast<double>(std::max<std::int64_t>(0, ru.ru_maxrss - r.h.baseline_kb)) / 1024.0;
    if (malformed)
        r.failure = "its process sent a malformed result";
    else if (got && r.h.code != 0)
        r.failure = reason(static_cast<int>(r.h.code));
    else if (WIFSIGNALED(status))
        // TetGen 1.5.0 aborts in its double free after giving up: its printed text says why.
        r.failure = "it gave up and its process died (signal " + std::to_string(WTERMSIG(status)) + ")";
    else if (!got || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        r.failure = "its process ended without a result";
    if (!r.failure.empty()) r.printed = one_line(printed.text());
    return r;
}

}  // namespace

void validate(const TetOptions& o) {
    if (o.quality && !(o.radius_edge > 1.0 && std::isfinite(o.radius_edge)))
        throw InvalidOptionError("TetOptions::radius_edge",
                                 "must exceed 1 (TetGen), not " + std::to_string(o.radius_edge));
    if (o.quality && !(o.radius_edge < 1e6))
        throw InvalidOptionError("TetOptions::radius_edge", "must be below 1e6, not " + std::to_string(o.radius_edge));
    if (o.quality && !(o.min_dihedral >= 0.0 && o.min_dihedral < 70.0))
        throw InvalidOptionError("TetOptions::min_dihedral",
                                 "must lie in [0, 70) degrees, not " + std::to_string(o.min_dihedral));
    if (!(o.max_volume >= 0.0 && std::isfinite(o.max_volume)))
        throw InvalidOptionError("TetOptions::max_volume",
                                 "must be finite and >= 0, not " + std::to_string(o.max_volume));
}

std::string tetgen_switches(const TetOptions& o) {
    validate(o);
    // TetGen reads the numbers after q and a by hand: digits and '.' (and for a, an exponent),
    // so q's values are written without an exponent.
    auto plain = [](double v) {
        char b[64];
        std::snprintf(b, sizeof b, "%.17g", v);
        if (std::strchr(b, 'e') != nullptr) {
            std::snprintf(b, sizeof b, "%.12f", v);
            for (std::size_t n = std::strlen(b); n > 0 && b[n - 1] == '0'; --n) b[n - 1] = '\0';
            if (b[std::strlen(b) - 1] == '.') b[std::strlen(b) - 1] = '\0';
        }
        return std::string(b);
    };
    std::string s;
    s += "p";  // the input is a piecewise linear complex (our closed surface), to be tetrahedralized
    s += "Y";  // keep the surface as given: no Steiner node on it, so both periodic surfaces stay alike
    s += "z";  // number points and tetrahedra from 0, as the input
    s += "Q";  // quiet (what it still prints goes to a file, see run_tetgen)
    if (o.quality) {
        // q<ratio>/<angle>: refine until every tetrahedron's circumradius / shortest edge is at
        // most <ratio> and (where TetGen manages) its dihedral angles at least <angle> degrees.
        s += "q" + plain(o.radius_edge) + "/" + plain(o.min_dihedral);
    }
    if (o.max_volume > 0.0) {
        char a[64];
        std::snprintf(a, sizeof a, "a%.17g", o.max_volume);  // a<volume>: no tetrahedron larger than <volume>
        s += a;
    }
    return s;
}

VolumeMesh tetrahedralize(const BoundarySurface& surface, const TetOptions& options, TetReport* report) {
    const SurfaceCheck sc = check_surface(surface);
    if (!sc.valid()) throw InvalidInputError("the boundary surface is not closed and outward: " + sc.describe());
    const std::string switches = tetgen_switches(options);
    tetgenbehavior b;
    std::vector<char> sw(switches.begin(), switches.end());
    sw.push_back('\0');
    if (!b.parse_commandline(sw.data())) throw InvalidInputError("TetGen refused the switches " + switches);
    // TetGen must have read what we meant (its parser is its own).
    auto near = [](double a, double e) { return std::abs(a - e) <= 1e-9 * std::max(1.0, std::abs(e)); };
    if ((options.max_volume > 0.0 && b.maxvolume != options.max_volume) ||
        (options.quality && (!near(b.minratio, options.radius_edge) || !near(b.mindihedral, options.min_dihedral))))
        throw Error("internal error: TetGen read the switches " + switches + " as ratio " + std::to_string(b.minratio) +
                    ", dihedral " + std::to_string(b.mindihedral) + ", volume " + std::to_string(b.maxvolume));
    if (surface.nodes.size() > static_cast<std::size_t>(INT32_MAX / 3) ||
        surface.triangles.size() > static_cast<std::size_t>(INT32_MAX))
        throw InvalidInputError("the surface has " + std::to_string(surface.nodes.size()) +
                                " nodes: more than TetGen's int indices hold");

    const auto t0 = std::chrono::steady_clock::now();
    TetgenInput in(surface);
    const TetgenOutput out = run_tetgen(b, in.get());
    if (!out.failure.empty()) {
        // Where the surface crosses itself TetGen names points; TetGen's detection mode (-d)
        // names the triangles, which we name by patch.
        std::string where;
        tetgenbehavior d;
        char detect[] = "pdzQ";  // p: the surface; d: only detect its self-intersections; z, Q as above
        d.parse_commandline(detect);
        const TetgenOutput found = run_tetgen(d, in.get());
        if (found.failure.empty() && !found.trifaces.empty()) {
            std::map<std::array<NodeId, 3>, std::size_t> index;
            for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
                std::array<NodeId, 3> k = surface.triangles[t];
                std::sort(k.begin(), k.end());
                index.emplace(k, t);
            }
            const std::size_t n = found.trifaces.size() / 3;
            std::array<NodeId, 3> k{found.trifaces[0], found.trifaces[1], found.trifaces[2]};
            std::sort(k.begin(), k.end());
            const auto it = index.find(k);
            where = "the surface intersects itself: " + std::to_string(n) + " triangles cross others";
            if (it != index.end())
                where += ", the first triangle " + std::to_string(it->second) + " (" +
                         patch_name(surface.patch[it->second]) + ", nodes " + std::to_string(k[0]) + ", " +
                         std::to_string(k[1]) + ", " + std::to_string(k[2]) + ")";
        }
        const bool said = out.failure == reason(3);  // "the surface intersects itself" once
        throw MeshingError("TetGen failed: " +
                           (where.empty() ? out.failure
                            : said        ? where
                                          : where + "; " + out.failure) +
                           (out.printed.empty() ? "" : " (TetGen: " + out.printed + ")"));
    }

    const std::size_t n_in = surface.nodes.size();
    if (out.h.points < static_cast<std::int64_t>(n_in))
        throw MeshingError("TetGen's output has fewer nodes than its input surface");
    for (std::size_t i = 0; i < n_in; ++i)
        for (int k = 0; k < 3; ++k)
            if (out.points[3 * i + static_cast<std::size_t>(k)] != surface.nodes[i][k])
                throw MeshingError("TetGen moved surface node " + std::to_string(i));
    if (out.h.trifaces != static_cast<std::int64_t>(surface.triangles.size()))
        throw MeshingError("TetGen's boundary has " + std::to_string(out.h.trifaces) + " faces, the surface " +
                           std::to_string(surface.triangles.size()) + ": it was not preserved");

    VolumeMesh m;
    m.kind = surface.kind;
    m.period = surface.period;
    m.nodes.resize(static_cast<std::size_t>(out.h.points));
    for (std::size_t i = 0; i < m.nodes.size(); ++i)
        m.nodes[i] = {out.points[3 * i], out.points[3 * i + 1], out.points[3 * i + 2]};
    CellBlock tets;
    tets.type = CellType::tet;
    const std::size_t nt = static_cast<std::size_t>(out.h.tets);
    tets.nodes.resize(4 * nt);
    tets.layer.assign(nt, -1);
    // TetGen's handedness is one for all its tetrahedra; ours is orient > 0 (taken by majority,
    // so a tetrahedron against it shows in the certificate instead of being flipped).
    std::size_t negative = 0;
    for (int v : out.tets)
        if (v < 0 || v >= out.h.points)
            throw MeshingError("TetGen's output names node " + std::to_string(v) + " of " +
                               std::to_string(out.h.points));
    for (std::size_t t = 0; t < nt; ++t) negative += orient(out.points.data(), out.tets.data() + 4 * t) < 0.0 ? 1 : 0;
    const bool swap = 2 * negative > nt;
    for (std::size_t t = 0; t < nt; ++t) {
        const int* q = out.tets.data() + 4 * t;
        NodeId* n = tets.nodes.data() + 4 * t;
        n[0] = q[0];
        n[1] = swap ? q[2] : q[1];
        n[2] = swap ? q[1] : q[2];
        n[3] = q[3];
    }
    m.cells.push_back(std::move(tets));
    for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
        auto& f = m.patches[static_cast<std::size_t>(surface.patch[t])].triangles;
        f.insert(f.end(), surface.triangles[t].begin(), surface.triangles[t].end());
    }
    m.periodic = surface.periodic;
    if (report != nullptr) {
        report->switches = switches;
        report->input_nodes = n_in;
        report->steiner_nodes = m.nodes.size() - n_in;
        report->boundary_faces = static_cast<std::size_t>(out.h.trifaces);
        report->peak_mb = out.peak_mb;
        report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return m;
}

VolumeMesh tetrahedralize_to_nodes(const BoundarySurface& surface, TetOptions options, std::size_t target_nodes,
                                   double tolerance, int max_runs, std::vector<TetRun>* runs, TetReport* report) {
    const SurfaceCheck sc = check_surface(surface);
    if (!sc.valid()) throw InvalidInputError("the boundary surface is not closed and outward: " + sc.describe());
    const double boundary = static_cast<double>(surface.nodes.size());
    auto run = [&](double volume, TetReport* r) {
        options.max_volume = volume;
        VolumeMesh m = tetrahedralize(surface, options, r);
        if (runs != nullptr) runs->push_back({volume, m.nodes.size(), r->seconds});
        return m;
    };
    auto off = [&](const VolumeMesh& m) {
        return std::abs(static_cast<double>(m.nodes.size()) - static_cast<double>(target_nodes)) /
               static_cast<double>(target_nodes);
    };
    TetReport rep;
    // Without a bound first: the fewest nodes TetGen's quality refinement gives.
    VolumeMesh best = run(0.0, &rep);
    TetReport best_rep = rep;
    if (best.nodes.size() < target_nodes && off(best) > tolerance) {
        // About 6 tetrahedra per node in a Delaunay mesh, each on average below the bound: start
        // with volume / (5 target), then refit interior nodes ~ 1 / bound from the last run.
        double volume = sc.enclosed_volume / (5.0 * static_cast<double>(target_nodes));
        for (int k = 1; k < max_runs; ++k) {
            VolumeMesh m = run(volume, &rep);
            const double got = static_cast<double>(m.nodes.size());
            if (off(m) < off(best)) {
                best = std::move(m);
                best_rep = rep;
            }
            if (off(best) <= tolerance) break;
            const double interior = std::max(1.0, got - boundary);
            const double wanted = std::max(1.0, static_cast<double>(target_nodes) - boundary);
            volume *= std::clamp(interior / wanted, 0.1, 10.0);
        }
    }
    if (report != nullptr) *report = best_rep;
    return best;
}

}  // namespace turbo
