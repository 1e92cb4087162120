/// `wovenform`: from a weave to a forming prediction. See README.md and `wovenform --help`.
#include <omp.h>

#include <iostream>

#include "common/errors.hpp"
#include "pipelines/commands.hpp"

int main(int argc, char** argv) {
  namespace wp = wovenform::pipelines;
  namespace wc = wovenform::common;
  CLI::App app{
      "wovenform: forming simulation of dry woven reinforcements (meso unit cell -> tables -> "
      "macro woven-cell explicit solver).\nUnits: mm, N, s, tonne, MPa; angles in degrees in "
      "outputs.\nExit codes: 0 ok, 2 bad input, 3 numerical failure, 1 other."};
  app.set_version_flag("--version", std::string("wovenform ") + WOVENFORM_VERSION);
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : wc::exit_bad_input;
  } catch (const wc::InputError& e) {
    std::cerr << "wovenform: bad input: " << e.what() << "\n";
    return wc::exit_bad_input;
  } catch (const wc::NumericalError& e) {
    std::cerr << "wovenform: numerical failure: " << e.what() << "\n";
    return wc::exit_numerical;
  } catch (const std::exception& e) {
    std::cerr << "wovenform: error: " << e.what() << "\n";
    return wc::exit_other;
  }
  return 0;
}
