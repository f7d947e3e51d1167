#pragma once
/// \file cli.h
/// \brief The tools' own library: the common options, the option tables of the stages, output
/// to a file or stdout, and the one place where library exceptions become messages and exit
/// codes (turbo::cli::run). Library defaults come from the options structs; ranges are checked
/// here only for what the library does not check itself.

#include "turbo/advance.h"
#include "turbo/atomic_file.h"
#include "turbo/blade_io.h"
#include "turbo/error.h"
#include "turbo/improve.h"
#include "turbo/pipeline.h"
#include "turbo/refine.h"
#include "turbo/relax.h"
#include "turbo/source.h"
#include "turbo/stack_io.h"
#include "turbo/version.h"
#include "turbo/volume_stats.h"

#include <boost/program_options.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

namespace turbo::cli {

namespace po = boost::program_options;

/// Exit codes: 0 done, 1 bad input or usage, 2 the method could not produce a valid result.
enum Exit { ok = 0, bad_input = 1, failed = 2 };

/// Thrown for option errors the tools detect themselves.
struct UsageError : InvalidInputError {
    using InvalidInputError::InvalidInputError;
};

/// The options every tool takes: --help, --version, --quiet, --verbose, --threads.
struct Common {
    bool quiet = false;
    bool verbose = false;
    int threads = 1;
    bool help = false;
    bool help_all = false;  ///< --help-all, where a tool has it
    bool version = false;
};

po::options_description common_options(Common& c);
/// The same split: --help (and --help-all if \p help_all), --quiet, --verbose, --threads into
/// \p main, --version into \p rest.
void add_common_options(po::options_description& main, po::options_description& rest, Common& c, bool help_all);

/// Parses \p argv against \p options (and positional \p pos); returns false when --help or
/// --version was handled. With \p brief, --help prints only \p brief and --help-all everything.
bool parse(const char* tool, const char* usage, int argc, char** argv, const po::options_description& options,
           Common& common, const po::positional_options_description& pos = {},
           const po::options_description* brief = nullptr);

/// The flag that sets an options field ("SourceOptions::layers": "--layers",
/// "RelaxOptions::tuning.drop": "--relax-drop"); the field itself for one no flag sets.
std::string flag_of(const std::string& field);

/// Runs a tool's body, mapping every exception to one line on stderr and an exit code.
int run(const char* tool, const std::function<int()>& body);

/// Writes through \p write to \p path, or to stdout for "" or "-".
void write_output(const std::string& path, const std::function<void(std::ostream&)>& write);

/// Fails early, before any work, if the folder of output \p path does not exist.
void check_output_folder(const std::string& path);

/// Writes a picture through \p draw, which writes the file itself (Cairo): to a temporary name
/// beside \p path, renamed when complete, removed on failure.
void write_picture(const std::string& path, const std::function<void(const std::string&)>& draw);

/// Refuses to write binary data to a terminal.
void check_binary_stdout(const std::string& path, const char* what);

/// Parses a length: a plain number (returned with absolute = false) or a number followed by a
/// unit m, cm, mm, in or ft (converted to metres, absolute = true).
std::pair<double, bool> parse_length(const std::string& text, const char* option);

/// The shortest text that reads back as \p v (for option defaults in --help).
std::string shortest(double v);

/// A whole input, read into memory: \p input names a file, or stdin for "" or "-".
struct Input {
    std::string name;  ///< the file name, or "<stdin>"
    std::string bytes;
    bool is_stack() const { return bytes.compare(0, 2, "OM") == 0; }
    bool is_off() const {
        const auto first = bytes.find_first_not_of(" \t\r\n");
        return first != std::string::npos && bytes.compare(first, 3, "OFF") == 0;
    }
};
Input read_input(const std::string& input);

// The stages' option tables. Each `*_options` function returns (or adds to) a description
// whose defaults are the options struct's; the matching `finish_*` applies the switches and
// text options once parsed, and checks what the library does not.

/// The source stage's options kept as text until checked (O-grid size, lengths with units).
struct SourceFlags {
    std::string ogrid, first_cell, inlet, outlet;  ///< as given (empty: not given)
    std::string wall = "auto";                     ///< --wall-spacing
    int ni = 0, nj = 0;                            ///< the defaults of --ogrid
    double first_cell_default = 0.0;               ///< and of --first-cell
    bool first_cell_absolute = false;
};
po::options_description source_options(SourceOptions& o, SourceFlags& f, const char* title);
/// The same split: layers, O-grid size, first cell, growth and source nodes into \p main.
void add_source_options(po::options_description& main, po::options_description& rest, SourceOptions& o, SourceFlags& f);
void finish_source_options(SourceOptions& o, const SourceFlags& f);

/// The negated switches of the smoothing, polish and relaxation options.
struct SmoothFlags {
    bool no_periodic = false, no_slide = false;
    bool no_polish = false;
    bool no_relax = false;
    bool plain_relax = false;
};
po::options_description smoothing_options(SmoothOptions& o, SmoothFlags& f, const char* title);
void finish_smoothing_options(SmoothOptions& o, const SmoothFlags& f, const Common& c);

/// --max-passes, --max-rounds and the smoothing options; \p rounds says what a round limit
/// applies to in the tool.
po::options_description improve_options(ImproveOptions& o, SmoothFlags& f, const char* rounds);
/// --polish-min-angle, --polish-max-angle, --no-polish.
po::options_description polish_options(ImproveOptions& o, SmoothFlags& f);
/// --relax-*, --rounds-before-relax, --no-relax.
po::options_description relax_options(ImproveOptions& o, SmoothFlags& f);
void finish_improve_options(ImproveOptions& o, const SmoothFlags& f, const Common& c);

/// --advance, --fallback-advance, --no-repair, --no-warm-start, added to \p d.
struct AdvanceFlags {
    bool no_repair = false, no_warm = false;
};
void add_advance_options(po::options_description& d, AdvanceOptions& o, AdvanceFlags& f);
void finish_advance_options(AdvanceOptions& o, const AdvanceFlags& f);

/// --add, --step-fraction, --until-size and the other node insertion options; \p add_help says
/// what --add does in the tool.
struct RefineFlags {
    bool no_remove = false;
};
po::options_description refine_options(RefineOptions& o, RefineFlags& f, const char* add_help);
/// The same split: --add into \p main.
void add_refine_options(po::options_description& main, po::options_description& rest, RefineOptions& o, RefineFlags& f,
                        const char* add_help);
void finish_refine_options(RefineOptions& o, const RefineFlags& f);

/// The whole method's options (turbo mesh, turbo-tet --mesh-option): the ones a user sets
/// first in \p brief, the rest (every stage's tuning) in \p rest.
struct MeshFlags {
    SourceFlags source;
    SmoothFlags smooth;
    AdvanceFlags advance;
    RefineFlags refine;
    std::string method;
};
void add_mesh_options(po::options_description& brief, po::options_description& rest, MeshOptions& o, MeshFlags& f);
void finish_mesh_options(MeshOptions& o, const MeshFlags& f, const Common& c);

/// Reads a blade file (read_blade) and prints what reading tolerated, one "note:" line each on
/// stderr unless \p quiet.
Blade read_blade(const char* tool, const std::string& path, bool quiet);

/// The source stage's notes on stderr (defaults moved, targets missed, little room to the ribs).
void source_notes(const char* tool, const SourceReport& r);

/// The whole method's notes on its end state: inverted triangles left, smoothing and swapping
/// unsettled within its limits.
void end_notes(const char* tool, const MeshReport& r, const MeshOptions& o);

/// The notes on stderr when mapping every layer at once needed the repair or the fallback.
void advance_notes(const char* tool, const AdvanceReport& r, const AdvanceOptions& o);

/// TurboGrid's measures of a volume mesh's 3-D cells (VolumeStats::hex, prism, tet): a heading
/// with TurboGrid's OK limits, then two lines per cell kind that has cells (its measures; the
/// counts outside the OK limits, those outside the bad ones in parentheses, and the wall cells'
/// share of the edge ratio's), every line starting with \p indent.
std::string volume_measures_text(const VolumeStats& s, const std::string& indent);
/// The same as one JSON object: "limits", then "hexahedra", "prisms" and "tetrahedra" with the
/// fields of CellKindQuality by name (every kind, with 0 cells where it has none).
std::string volume_measures_json(const VolumeStats& s);
/// A number for JSON: %.10g, or null when not finite.
std::string json_number(double v);

}  // namespace turbo::cli
