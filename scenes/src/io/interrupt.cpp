#include "animat/scenes/interrupt.hpp"

#include <csignal>
#include <iterator>

namespace animat::scenes {
namespace {

// Written by the handler only; the first signal wins so the exit status names the cause.
volatile std::sig_atomic_t g_signal = 0;

extern "C" void record_signal(int sig) {
  if (g_signal == 0) g_signal = sig;
}

constexpr int kHandled[] = {SIGINT, SIGTERM, SIGHUP, SIGXFSZ};

// Which of kHandled the process was started ignoring, recorded by the first installation.
bool g_recorded = false;
bool g_ignored_at_start[std::size(kHandled)] = {};

}  // namespace

Interrupted::Interrupted(int sig) : std::runtime_error("interrupted by " + signal_name(sig)), signal(sig) {}

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = record_signal;
  sigemptyset(&sa.sa_mask);
  // No SA_RESTART: a blocking read or write returns EINTR, so a run waiting on I/O stops too.
  sa.sa_flags = 0;
  // A signal ignored when the program started stays ignored, as is the convention for programs
  // that catch signals: SIGHUP under nohup, SIGINT of a background job of a non-interactive shell.
  for (std::size_t k = 0; k < std::size(kHandled); ++k) {
    if (!g_recorded) {
      struct sigaction old {};
      sigaction(kHandled[k], nullptr, &old);
      g_ignored_at_start[k] = old.sa_handler == SIG_IGN;
    }
    if (!g_ignored_at_start[k]) sigaction(kHandled[k], &sa, nullptr);
  }
  g_recorded = true;
  // A write to a pipe whose reader is gone (ffmpeg stopped by the same Ctrl-C) fails with EPIPE
  // and surfaces as an error that unwinds, instead of SIGPIPE killing the run with its temporaries.
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGPIPE, &ignore, nullptr);
}

int interrupt_signal() { return g_signal; }

void check_interrupt() {
  if (const int sig = g_signal) throw Interrupted(sig);
}

int interrupt_exit_status(int sig) { return 128 + sig; }

std::string signal_name(int sig) {
  switch (sig) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    case SIGXFSZ:
      return "SIGXFSZ (file size limit exceeded)";
    default:
      return "signal " + std::to_string(sig);
  }
}

}  // namespace animat::scenes
