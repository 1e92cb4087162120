/// `wovenform`: from a weave to a forming prediction. See README.md and `wovenform --help`.
#include <omp.h>

#include <iostream>
#include <string>

#include "common/config.hpp"
#include "common/errors.hpp"
#include "common/mpi_ranks.hpp"
#include "pipelines/commands.hpp"

namespace {
/// The exit code of a failure. Under MPI with several ranks: MPI ends normally when the others
/// need nothing more from this rank (rank 0 has every case), else every rank is ended with the
/// code (they would wait for this one). Only rank 0 reports bad input: every rank reads the same.
int fail(int code, const std::string& what, bool every_rank) {
  namespace wc = wovenform::common;
  if (wc::ranks::root() || every_rank)
    std::cerr << (wc::ranks::size() > 1 ? "wovenform (rank " + std::to_string(wc::ranks::rank()) +
                                              "): "
                                        : std::string("wovenform: "))
              << what << "\n";
  wc::ranks::end_after_failure(code);
  return code;
}
}  // namespace

int main(int argc, char** argv) {
  namespace wp = wovenform::pipelines;
  namespace wc = wovenform::common;
  wc::ranks::init(argc, argv);
  CLI::App app{
      "wovenform: forming simulation of dry woven reinforcements (meso unit cell -> tables -> "
      "macro woven-cell explicit solver).\nUnits: mm, N, s, tonne, MPa; angles in degrees in "
      "outputs.\nExit codes: 0 ok, 2 bad input, 3 numerical failure, 1 other."};
  app.set_version_flag("--version", std::string("wovenform ") + WOVENFORM_VERSION +
                                        "\ndata: " + wovenform::common::data_dir());
  wp::GlobalOptions global;
  app.add_option("--threads", global.threads, "OpenMP threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", global.quiet, "no progress output");
  app.require_subcommand(1);
  app.fallthrough();
  wp::add_form_command(app, global);
  wp::add_mesh_command(app, global);
  wp::add_compare_command(app, global);
  wp::add_meso_command(app, global);
  wp::add_run_command(app, global);
  wp::add_drape_command(app, global);
  wp::add_identify_command(app, global);
  wp::add_check_command(app, global);
  wp::add_completion_command(app);
  // Under mpirun meso (and run's meso stage) spread their load cases over the ranks, identify
  // its evaluations; the other commands would run once per rank into the same files.
  for (const char* name : {"form", "mesh", "compare", "drape", "check"})
    app.get_subcommand(name)->preparse_callback([name](std::size_t) {
      if (wc::ranks::size() > 1)
        throw wc::InputError(std::string("`wovenform ") + name + "` runs as one process, not on " +
                             std::to_string(wc::ranks::size()) +
                             " MPI ranks; under mpirun, meso, run and identify spread their work "
                             "over the ranks");
    });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = wc::ranks::root() ? app.exit(e) : (e.get_exit_code() == 0 ? 0 : 1);
    if (code == 0) {
      wc::ranks::finalize();
      return 0;
    }
    wc::ranks::end_after_failure(wc::exit_bad_input);
    return wc::exit_bad_input;
  } catch (const wc::InputError& e) {
    return fail(wc::exit_bad_input, std::string("bad input: ") + e.what(), false);
  } catch (const wc::NumericalError& e) {
    return fail(wc::exit_numerical, std::string("numerical failure: ") + e.what(), true);
  } catch (const std::exception& e) {
    return fail(wc::exit_other, std::string("error: ") + e.what(), true);
  }
  wc::ranks::finalize();
  return 0;
}
