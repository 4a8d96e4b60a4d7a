// mlsph-run: run a case file, or continue a run from its checkpoint.
//   mlsph-run CASE.toml [-o DIR] [--threads N] [--set key.path=value ...] [--dry-run] [-q]
//   mlsph-run --restart CHECKPOINT [CASE.toml] [--set time.end=T] [-o DIR] ...
//   mlsph-run --list-keys    (the case-file key tables of docs/case-files.md, as Markdown)
// Exit codes: 0 done, 1 I/O or internal error, 2 invalid input (case file, checkpoint or command
// line), 3 the run stopped itself with a diagnosis (non-finite state or collapsed time step),
// 4 interrupted by SIGINT / SIGTERM after writing a checkpoint.
#include <mlsph/case/case_keys.hpp>
#include <mlsph/case/case_reader.hpp>
#include <mlsph/io/checkpoint.hpp>
#include <mlsph/solver/run_case.hpp>
#include <mlsph/version.hpp>

#include <CLI/CLI.hpp>

#include <csignal>
#include <exception>
#include <fstream>
#include <iostream>
#include <sstream>

namespace {

volatile std::sig_atomic_t stop_request = 0;

// Only sets the flag (async-signal-safe); the run loop finishes its step, writes a checkpoint
// and closes its files. SA_RESETHAND: a second signal then ends the process at once, which is
// safe too because every output file is written under a temporary name and renamed.
extern "C" void on_stop_signal(int sig) {
    stop_request = sig;
}

void install_stop_handlers() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_RESTART;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"mlsph-run: Moving Least Squares Particle Hydrodynamics for free-surface and "
                 "multi-fluid flows"};
    app.set_version_flag("--version", std::string("mlsph-run ") + mlsph::version_string);
    std::string case_file;
    std::string output_dir;
    int threads = 0;
    std::vector<std::string> overrides;
    bool dry_run = false, quiet = false, list_keys = false;
    std::string progress = "auto";
    std::int64_t max_steps = -1;
    std::string restart;
    app.add_option("case", case_file,
                   "case file (TOML), see docs/case-files.md; with --restart optional (checked "
                   "against the case stored in the checkpoint)");
    app.add_option("--restart", restart,
                   "continue the run saved in this checkpoint (NAME.checkpoint.h5), in its "
                   "directory; see docs/restart.md");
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
    app.add_flag("--list-keys", list_keys,
                 "print every case-file key (type, range, default, unit, meaning) as the Markdown "
                 "tables of docs/case-files.md, and exit");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? 0 : mlsph::exit_bad_input;
    }

    if (list_keys) {
        std::cout << mlsph::case_keys_markdown();
        return 0;
    }
    if (case_file.empty() && restart.empty()) {
        std::cerr << "mlsph-run: a case file (or --restart CHECKPOINT) is required\n" << app.help();
        return mlsph::exit_bad_input;
    }

    mlsph::RunOptions opt;
    mlsph::CaseSpec spec;
    try {
        if (!restart.empty()) {
            std::optional<std::filesystem::path> file;
            if (!case_file.empty())
                file = case_file;
            spec = mlsph::restart_case(restart, file, overrides, opt);
        } else {
            spec = mlsph::read_case_file(case_file, overrides);
            // Stored in checkpoints, so that a restart runs exactly this case.
            std::ifstream in(case_file, std::ios::binary);
            std::ostringstream text;
            text << in.rdbuf();
            opt.case_text = text.str();
            opt.case_overrides = overrides;
        }
    } catch (const mlsph::CaseError& e) {
        std::cerr << e.what() << "\n";
        return mlsph::exit_bad_input;
    } catch (const mlsph::CheckpointError& e) {
        std::cerr << "mlsph-run: " << e.what() << "\n";
        return mlsph::exit_bad_input;
    }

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
    if (!dry_run) {
        install_stop_handlers();
        opt.stop_request = &stop_request;
    }
    try {
        const auto summary = mlsph::run_case(spec, opt, std::cout, std::cerr);
        return summary.exit_code;
    } catch (const mlsph::CaseError& e) {
        std::cerr << e.what() << "\n";
        return mlsph::exit_bad_input;
    } catch (const mlsph::CheckpointError& e) {
        std::cerr << "mlsph-run: " << e.what() << "\n";
        return mlsph::exit_bad_input;
    } catch (const std::exception& e) {
        std::cerr << "mlsph-run: error: " << e.what() << "\n";
        return mlsph::exit_failure;
    }
}
