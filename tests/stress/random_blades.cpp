// random_blades: the stress run. Random blade rows from fixed seeds
// (turbo::random_blade: the ranges are documented in turbo/preset.h), each meshed by the real
// driver `turbo mesh BLADE --layers L -o MESH.cgns` as a user runs it, --jobs at a time.
//
// Every blade must either give a mesh (exit 0: the driver certified it exactly before writing)
// or exit 2 with one clear line naming what failed, and leave no file behind. Anything else
// (exit 1 on a generated blade, a signal, a hang past --timeout, a message missing, a file left
// by a failed run) is a defect. The run fails (exit 1) on any defect, or if fewer than
// --min-valid of the blades give meshes.
//
// One row per blade on stdout (Markdown) as each finishes, then the summary; progress on stderr.

#include "turbo/blade_io.h"
#include "turbo/error.h"
#include "turbo/preset.h"

#include <boost/program_options.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Options {
    fs::path bin, work;
    std::uint64_t first = 1;
    int count = 200, jobs = 2, add = 50;
    double timeout = 900.0, min_valid = 0.97;
    bool keep = false;
};

struct Result {
    std::uint64_t seed = 0;
    std::string summary;
    int layers = 0;
    int status = -1;  // exit status, or -1
    int signal = 0;   // the signal that ended it, or 0
    bool timed_out = false;
    double seconds = 0.0;
    std::string message;  // the error line (exit != 0) or the quality line (exit 0)
    std::string defect;   // why this result breaks the contract; empty if it keeps it
    long long nodes = 0;
};

struct Job {
    pid_t pid = -1;
    Result result;
    fs::path blade, mesh, log;
    Clock::time_point start;
};

std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Spawns `turbo mesh`, stdout to /dev/null, stderr to the job's log.
void spawn(const Options& o, Job& job) {
    const std::string turbo = (o.bin / "turbo").string();
    std::vector<std::string> args{turbo,
                                  "mesh",
                                  job.blade.string(),
                                  "--layers",
                                  std::to_string(job.result.layers),
                                  "--add",
                                  std::to_string(o.add),
                                  "--threads",
                                  "1",
                                  "-o",
                                  job.mesh.string()};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, job.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    job.start = Clock::now();
    const int e = ::posix_spawn(&job.pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (e != 0) throw turbo::IOError(turbo + ": cannot run: " + std::strerror(e));
}

// The contract on a finished job; fills message, nodes and defect.
void judge(const Options& o, Job& job) {
    Result& r = job.result;
    const std::string log = read_text(job.log);
    std::smatch m;
    if (std::regex_search(log, m, std::regex("= (\\d+) nodes"))) r.nodes = std::stoll(m[1]);
    const bool file = fs::exists(job.mesh);
    if (r.timed_out) {
        r.defect = "hang: killed after " + std::to_string(static_cast<int>(o.timeout)) + " s";
    } else if (r.signal != 0) {
        r.defect = std::string("crash: ") + strsignal(r.signal);
    } else if (r.status == 0) {
        if (std::regex_search(
                log, m,
                std::regex(
                    "min tau (\\S+) \\(layer \\d+\\), (\\d+) inverted triangles, angles (\\S+) \\.\\. (\\S+) deg")))
            r.message = "min tau " + m[1].str() + ", angles " + m[3].str() + " .. " + m[4].str();
        if (!file)
            r.defect = "exit 0 but no mesh written";
        else if (log.find("extrude") == std::string::npos || log.find("valid") == std::string::npos)
            r.defect = "exit 0 without the driver's validity certificate";
    } else {
        // The error: the tool's one line "turbo: ...".
        std::istringstream lines(log);
        std::string line, error;
        int errors = 0;
        while (std::getline(lines, line))
            if (line.rfind("turbo: ", 0) == 0) {
                error = line;
                ++errors;
            }
        r.message = error;
        if (errors != 1)
            r.defect = "exit " + std::to_string(r.status) + " with " + std::to_string(errors) + " error lines";
        else if (r.status != 2)
            r.defect = "exit " + std::to_string(r.status) + " on a generated blade (2 expected for a failure)";
        if (file) r.defect += std::string(r.defect.empty() ? "" : "; ") + "a failed run left " + job.mesh.string();
    }
    if (!o.keep && r.defect.empty()) {
        fs::remove(job.mesh);
        fs::remove(job.blade);
        fs::remove(job.log);
    }
}

std::string cell(std::string s) {
    for (char& c : s)
        if (c == '|') c = '/';
    return s;
}

// One Markdown row per blade, printed as soon as it is judged (a long run interrupted keeps
// what it found).
void print_row(const Result& r) {
    const bool ok = r.defect.empty();
    char secs[32];
    std::snprintf(secs, sizeof secs, "%.1f", r.seconds);
    std::cout << "| " << r.seed << " | " << cell(r.summary) << " | "
              << (!ok             ? "DEFECT"
                  : r.status == 0 ? "mesh"
                                  : "exit 2")
              << " | " << secs << " | " << r.nodes << " | "
              << cell(ok ? r.message : r.defect + (r.message.empty() ? "" : ": " + r.message)) << " |" << std::endl;
}

Options parse(int argc, char** argv) {
    namespace po = boost::program_options;
    Options o;
    std::string bin, work;
    po::options_description opts("random_blades options");
    // clang-format off
    opts.add_options()
        ("help,h", "this help")
        ("bin", po::value(&bin)->required(), "folder of the turbo driver")
        ("work", po::value(&work)->required(), "folder for the blades, meshes and logs (created)")
        ("first", po::value(&o.first)->default_value(1), "first seed")
        ("count", po::value(&o.count)->default_value(200), "number of blades (seeds first .. first + count - 1)")
        ("jobs", po::value(&o.jobs)->default_value(2), "blades meshed at once (each with --threads 1)")
        ("add", po::value(&o.add)->default_value(50), "turbo mesh --add: vertices inserted per blade")
        ("timeout", po::value(&o.timeout)->default_value(900.0), "seconds a blade may take before it counts as a hang")
        ("min-valid", po::value(&o.min_valid)->default_value(0.97), "fraction of blades that must give a mesh")
        ("keep", po::bool_switch(&o.keep), "keep every blade, mesh and log (default: only those of defects)");
    // clang-format on
    po::variables_map vm;
    po::store(po::parse_command_line(argc, argv, opts), vm);
    if (vm.count("help")) {
        std::cout << "usage: random_blades --bin DIR --work DIR [options]\n" << opts;
        std::exit(0);
    }
    po::notify(vm);
    if (o.count < 1 || o.jobs < 1 || !(o.timeout > 0) || !(o.min_valid >= 0 && o.min_valid <= 1) || o.add < 0)
        throw turbo::InvalidInputError(
            "--count and --jobs must be at least 1, --timeout positive, --min-valid in [0, 1], --add >= 0");
    o.bin = bin;
    o.work = work;
    return o;
}

int run(const Options& o) {
    fs::create_directories(o.work);
    std::cout
        << "| seed | blade row | result | seconds | nodes | quality or message |\n| --- | --- | --- | --- | --- | --- |"
        << std::endl;
    std::vector<Result> done;
    std::vector<Job> running;
    std::uint64_t next = o.first;
    const std::uint64_t end = o.first + static_cast<std::uint64_t>(o.count);
    while (next < end || !running.empty()) {
        while (next < end && static_cast<int>(running.size()) < o.jobs) {
            Job job;
            Result& r = job.result;
            r.seed = next++;
            const std::string name = "random" + std::to_string(r.seed);
            job.blade = o.work / (name + ".blade");
            job.mesh = o.work / (name + ".cgns");
            job.log = o.work / (name + ".log");
            fs::remove(job.mesh);
            try {
                const turbo::RandomBlade rb = turbo::random_blade(r.seed);
                r.summary = rb.summary;
                r.layers = rb.layers;
                const turbo::Blade blade = turbo::generate_blade(rb.design);
                std::ofstream out(job.blade);
                turbo::write_native_blade(out, blade,
                                          "random_blades seed " + std::to_string(r.seed) + ": " + rb.summary);
                if (!out) throw turbo::IOError(job.blade.string() + ": write error");
            } catch (const turbo::InvalidInputError& e) {
                r.defect = std::string("the generator made no blade: ") + e.what();
                print_row(r);
                done.push_back(r);
                continue;
            }
            spawn(o, job);
            running.push_back(std::move(job));
        }
        // Reap whichever finished; kill what ran too long.
        bool reaped = false;
        for (std::size_t i = 0; i < running.size(); ++i) {
            Job& job = running[i];
            int status = 0;
            const pid_t p = ::waitpid(job.pid, &status, WNOHANG);
            const double s = std::chrono::duration<double>(Clock::now() - job.start).count();
            if (p == 0 && s > o.timeout) {
                ::kill(job.pid, SIGKILL);
                ::waitpid(job.pid, &status, 0);
                job.result.timed_out = true;
            } else if (p == 0) {
                continue;
            }
            job.result.seconds = s;
            if (!job.result.timed_out) {
                if (WIFEXITED(status)) job.result.status = WEXITSTATUS(status);
                if (WIFSIGNALED(status)) job.result.signal = WTERMSIG(status);
            }
            judge(o, job);
            const Result& r = job.result;
            std::cerr << "random_blades: seed " << r.seed << ": "
                      << (r.status == 0 ? "mesh" : "exit " + std::to_string(r.status)) << " in "
                      << static_cast<int>(r.seconds + 0.5) << " s" << (r.defect.empty() ? "" : "  DEFECT: " + r.defect)
                      << "\n";
            print_row(job.result);
            done.push_back(job.result);
            running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
            reaped = true;
            break;
        }
        if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }

    int valid = 0, failed = 0, defects = 0;
    double seconds = 0.0;
    long long nodes = 0;
    for (const Result& r : done) {
        const bool ok = r.defect.empty();
        if (r.status == 0 && ok) {
            ++valid;
            nodes += r.nodes;
        } else if (ok) {
            ++failed;
        } else {
            ++defects;
        }
        seconds += r.seconds;
    }
    const int n = static_cast<int>(done.size());
    char line[400];
    std::snprintf(line, sizeof line,
                  "\n%d blades (seeds %llu .. %llu, turbo mesh --add %d): %d meshes (%.1f %%), %d exit 2 with a "
                  "message, %d defects; "
                  "%.0f s of meshing, %lld nodes meshed\n",
                  n, static_cast<unsigned long long>(o.first), static_cast<unsigned long long>(end - 1), o.add, valid,
                  100.0 * valid / n, failed, defects, seconds, nodes);
    std::cout << line;
    const bool pass = defects == 0 && valid >= o.min_valid * n;
    if (!pass)
        std::cerr << "random_blades: FAILED: " << defects << " defects, " << valid << " of " << n
                  << " meshes (at least " << o.min_valid * 100.0 << " % required)\n";
    return pass ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        return run(parse(argc, argv));
    } catch (const std::exception& e) {
        std::cerr << "random_blades: " << e.what() << "\n";
        return 1;
    }
}
