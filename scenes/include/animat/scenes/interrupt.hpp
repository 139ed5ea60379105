#pragma once
// Stopping a long run cleanly on SIGINT, SIGTERM, SIGHUP and SIGXFSZ. The handler only records
// the signal; the run notices it at its next step (Experiment::advance, the trace reader's rows,
// a sweep's points), throws Interrupted, and the stack unwinds through PendingFile's destructors,
// which remove the temporary files and leave the previous outputs as they were.
// docs/architecture.md ("Interrupted and concurrent runs") gives the exit statuses.
#include <stdexcept>
#include <string>

namespace animat::scenes {

// Thrown at the next step after one of the handled signals arrived.
struct Interrupted : std::runtime_error {
  explicit Interrupted(int signal);
  int signal;
};

// Installs the recording handler for SIGINT, SIGTERM, SIGHUP and SIGXFSZ (the latter so that a
// write beyond the file size limit fails with EFBIG instead of killing the process before its
// temporaries are removed), and ignores SIGPIPE (a broken pipe to ffmpeg is then an error that
// unwinds like any other). A signal the process was started ignoring (SIGHUP under nohup) stays
// ignored. Idempotent: a later call reinstalls the handlers (after a library replaced them).
void install_interrupt_handlers();

// The first handled signal received since the handlers were installed, or 0.
int interrupt_signal();

// Throws Interrupted if a handled signal has arrived. Cheap: one relaxed load.
void check_interrupt();

// The exit status for a run stopped by `signal`: 128 + the signal number, as a shell reports a
// process killed by it (SIGINT 130, SIGTERM 143, SIGHUP 129, SIGXFSZ 153).
int interrupt_exit_status(int signal);

// "SIGTERM" and the like.
std::string signal_name(int signal);

}  // namespace animat::scenes
