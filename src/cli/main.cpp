// tricept-unc: kinematics and positioning uncertainty of Tricept-type machines.
#include "cli/commands.hpp"
#include "io/interrupt.hpp"

int main(int argc, char** argv) {
  tricept::app::install_interrupt_handlers();
  return tricept::cli::run_cli(argc, argv);
}
