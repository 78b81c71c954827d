#include "io/interrupt.hpp"

#include <csignal>
#include <string>

namespace tricept::app {
namespace {

std::atomic<bool> g_interrupted{false};
volatile std::sig_atomic_t g_signal = 0;
static_assert(std::atomic<bool>::is_always_lock_free, "the flag is set from a signal handler");

extern "C" void on_signal(int sig) {
  g_signal = sig;
  g_interrupted.store(true);
  std::signal(sig, SIG_DFL);  // a second signal ends the process
}

}  // namespace

Interrupted::Interrupted(int sig)
    : std::runtime_error(sig == 0 ? std::string("cancelled") : std::string("interrupted by ") + (sig == SIGTERM ? "SIGTERM" : "SIGINT")),
      signal(sig) {}

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking wait returns
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

const std::atomic<bool>* interrupt_flag() { return &g_interrupted; }

void raise_interrupt_flag(int sig) noexcept {
  g_signal = sig;
  g_interrupted.store(true);
}

void clear_interrupt() {
  g_interrupted.store(false);
  g_signal = 0;
}

void throw_if_interrupted() {
  if (g_interrupted.load()) throw Interrupted(g_signal == 0 ? SIGINT : static_cast<int>(g_signal));
}

const std::atomic<bool>* cancel_flag(const std::atomic<bool>* token) { return token != nullptr ? token : &g_interrupted; }

void throw_if_cancelled(const std::atomic<bool>* token) {
  if (token == nullptr || token == &g_interrupted) return throw_if_interrupted();
  if (token->load()) throw Interrupted(0);
}

}  // namespace tricept::app
