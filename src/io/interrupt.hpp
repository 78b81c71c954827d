#pragma once
/// \file
/// SIGINT and SIGTERM: the first one sets a flag that long computations poll (they stop soon,
/// temporary files are removed as the stack unwinds, and tricept-unc exits 128 + signal:
/// 130 or 143); a second one ends the process at once.

#include <atomic>
#include <stdexcept>

namespace tricept::app {

/// Thrown when a computation stopped because of a signal.
struct Interrupted : std::runtime_error {
  explicit Interrupted(int signal);
  int signal;
};

/// Installs the handlers (idempotent).
void install_interrupt_handlers();

/// The flag the handlers set, for SweepOptions::cancel and MonteCarloOptions::cancel.
const std::atomic<bool>* interrupt_flag();

/// Sets the flag as the handlers do (async-signal-safe: for another handler, the Python module's).
void raise_interrupt_flag(int signal) noexcept;

/// Clears the flag (the Python module: after a KeyboardInterrupt, the next call starts afresh).
void clear_interrupt();

/// Throws Interrupted when a signal has arrived.
void throw_if_interrupted();

/// The flag an analysis polls: its own cancellation token (an analysis' options' `cancel`), or,
/// for nullptr, the process's interrupt flag (the command line's: SIGINT and SIGTERM set it).
const std::atomic<bool>* cancel_flag(const std::atomic<bool>* token);

/// Throws Interrupted when the flag that `cancel_flag(token)` names is set: with the signal that
/// set the process's flag, or with signal 0 ("cancelled") for a token set by its owner.
void throw_if_cancelled(const std::atomic<bool>* token);

}  // namespace tricept::app
