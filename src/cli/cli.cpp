// The whole command line of tricept-unc as a function: main() and the CLI fuzzer call it.
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "errors.hpp"
#include "output.hpp"
#include "interrupt.hpp"
#include "tricept/version.hpp"

namespace tricept::cli {

int run_cli(int argc, const char* const* argv, bool run_actions) {
  CLI::App app{"tricept-unc: kinematics and positioning uncertainty (GUM) of Tricept-type parallel kinematic machines"};
  app.set_version_flag("--version", std::string("tricept-unc ") + tricept::kVersion);
  app.require_subcommand(1);
  Action action;
  setup_ik(app, action);
  setup_fk(app, action);
  setup_point(app, action);
  setup_sweep(app, action);
  setup_maps(app, action);
  setup_cube(app, action);
  setup_mc(app, action);
  setup_budget(app, action);
  setup_certify(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::fprintf(stderr, "tricept-unc: usage error: %s (see --help)\n", e.what());
    return kExitUsage;
  }
  if (!run_actions) return kExitOk;
  try {
    return action ? action() : kExitUsage;
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "tricept-unc: %s; no partial output was left\n", e.what());
    return 128 + e.signal;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "tricept-unc: config error: %s\n", e.what());
    return kExitUsage;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "tricept-unc: usage error: %s\n", e.what());
    return kExitUsage;
  } catch (const KinematicsError& e) {
    std::fprintf(stderr, "tricept-unc: %s\n", e.what());
    return kExitKinematics;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tricept-unc: error: %s\n", e.what());
    return kExitInternal;
  }
}

}  // namespace tricept::cli
