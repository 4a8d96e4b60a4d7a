// mlsph-run: run a case file.
//   mlsph-run CASE.toml [-o DIR] [--threads N] [--set key.path=value ...] [--dry-run] [-q]
// Exit codes: 0 done, 1 I/O or internal error, 2 invalid input (case file or command line),
// 3 the run stopped itself with a diagnosis (non-finite state or collapsed time step).
#include <mlsph/case/case_reader.hpp>
#include <mlsph/solver/run_case.hpp>
#include <mlsph/version.hpp>

#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

int main(int argc, char** argv) {
    CLI::App app{"mlsph-run: Moving Least Squares Particle Hydrodynamics for free-surface and "
                 "multi-fluid flows"};
    app.set_version_flag("--version", std::string("mlsph-run ") + mlsph::version_string);
    std::string case_file;
    std::string output_dir;
    int threads = 0;
    std::vector<std::string> overrides;
    bool dry_run = false, quiet = false;
    std::string progress = "auto";
    std::int64_t max_steps = -1;
    app.add_option("case", case_file, "case file (TOML), see docs/case-files.md")->required();
    app.add_option("-o,--output", output_dir, "output directory (overrides [output] directory)");
    app.add_option("--threads", threads, "OpenMP threads (default: all cores)")
        ->check(CLI::Range(1, 4096));
    app.add_option("--set", overrides, "override a case value: key.path=value (repeatable)");
    app.add_flag("--dry-run", dry_run,
                 "validate, build the scene and print the summary without running");
    app.add_flag("-q,--quiet", quiet, "no progress output");
    app.add_option("--progress", progress, "progress display: auto, bar, lines, none")
        ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
    app.add_option("--max-steps", max_steps, "stop after this many steps (for tests)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? 0 : mlsph::exit_bad_input;
    }

    mlsph::CaseSpec spec;
    try {
        spec = mlsph::read_case_file(case_file, overrides);
    } catch (const mlsph::CaseError& e) {
        std::cerr << e.what() << "\n";
        return mlsph::exit_bad_input;
    }

    mlsph::RunOptions opt;
    if (!output_dir.empty())
        opt.output_directory = output_dir;
    opt.threads = threads;
    opt.dry_run = dry_run;
    opt.quiet = quiet;
    opt.max_steps = max_steps;
    using P = mlsph::RunOptions::Progress;
    opt.progress = progress == "bar"     ? P::Bar
                   : progress == "lines" ? P::Lines
                   : progress == "none"  ? P::None
                                         : P::Auto;
    try {
        const auto summary = mlsph::run_case(spec, opt, std::cout, std::cerr);
        return summary.exit_code;
    } catch (const mlsph::CaseError& e) {
        std::cerr << e.what() << "\n";
        return mlsph::exit_bad_input;
    } catch (const std::exception& e) {
        std::cerr << "mlsph-run: error: " << e.what() << "\n";
        return mlsph::exit_failure;
    }
}
