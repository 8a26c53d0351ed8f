#include "segmix/io/interrupt.hpp"

#include <fmt/format.h>

#include <csignal>

namespace segmix::io {

namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_stop_signal(int sig) { g_signal = sig; }
// StopSignals alive; a nested one (the DEM driver's inside `segmix dem`'s) keeps the signal an
// outer one has seen.
int g_depth = 0;

}  // namespace

StopSignals::StopSignals() {
  if (g_depth++ == 0) g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int_);
  sigaction(SIGTERM, &sa, &old_term_);
}

StopSignals::~StopSignals() {
  --g_depth;
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

int StopSignals::requested() noexcept { return static_cast<int>(g_signal); }

std::string StopSignals::status() {
  const int sig = requested();
  return sig ? fmt::format("interrupted by signal {}", sig)
             : std::string("interrupted by a signal");
}

}  // namespace segmix::io
