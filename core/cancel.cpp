#include "core/cancel.h"

#include "core/error.h"

#include <atomic>
#include <csignal>
#include <string>

namespace relief {
namespace {
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "signal handlers need lock-free atomics");
}  // namespace

void request_cancel(int signo) noexcept { g_signal.store(signo > 0 ? signo : SIGTERM, std::memory_order_release); }
bool cancel_requested() noexcept { return g_signal.load(std::memory_order_acquire) != 0; }
int cancel_signal() noexcept { return g_signal.load(std::memory_order_acquire); }
void reset_cancel() noexcept { g_signal.store(0, std::memory_order_release); }

void throw_if_cancelled(const char* what) {
    const int s = cancel_signal();
    if (s == 0) return;
    throw Error(std::string(what) + ": interrupted (" + (s == SIGINT ? "SIGINT" : s == SIGTERM ? "SIGTERM" : "signal " + std::to_string(s)) + ")",
                ErrorKind::Cancelled);
}

}  // namespace relief
