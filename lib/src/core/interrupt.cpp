#include "granjump/core/interrupt.h"

#include <csignal>
#include <fmt/format.h>
#include <signal.h>

namespace granjump {

namespace {

volatile std::sig_atomic_t received = 0;

extern "C" void record_signal(int signal_number) { received = signal_number; }

}  // namespace

void install_stop_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = record_signal;
  sigemptyset(&sa.sa_mask);
  // SA_RESETHAND: the second signal takes the default action; SA_RESTART: no EINTR in file writes.
  sa.sa_flags = SA_RESETHAND | SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int stop_signal_received() { return received; }

std::string signal_name(int signal_number) {
  if (signal_number == SIGINT) return "SIGINT";
  if (signal_number == SIGTERM) return "SIGTERM";
  return fmt::format("signal {}", signal_number);
}

void set_stop_signal_for_testing(int signal_number) { received = signal_number; }

}  // namespace granjump
