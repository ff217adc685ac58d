#pragma once
// Cancellation: main's SIGINT/SIGTERM handler sets the flag (request_cancel is
// async-signal-safe: one lock-free atomic store); library code polls it where stopping is
// clean (between the jobs of a batch, between tiles of a long loop) and throws. The flag
// never changes anything by itself: main decides whether a signal exits at once or asks the
// running work to stop (cli/main.cpp).
namespace relief {

/// Records that the process was asked to stop by `signo` (SIGINT, SIGTERM). Async-signal-safe.
void request_cancel(int signo) noexcept;
/// True once request_cancel() was called.
bool cancel_requested() noexcept;
/// The signal that asked, or 0.
int cancel_signal() noexcept;
/// Throws relief::Error (kind Cancelled) naming `what` if cancellation was requested.
void throw_if_cancelled(const char* what);
/// Clears the flag (tests).
void reset_cancel() noexcept;

}  // namespace relief
