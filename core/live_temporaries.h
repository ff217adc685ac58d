#pragma once
// A process-wide registry of the temporary files being written right now (AtomicOutput puts
// each one here from before it exists until it is renamed or removed), so a signal handler
// can remove them all. Fixed storage, no allocation after start-up: remove_live_temporaries()
// is async-signal-safe (atomic loads and unlink(2) only).
#include <cstddef>
#include <string>

namespace relief {

/// Most temporaries registered at once; one more is written unregistered (only the stale-
/// temporary sweep of the next write of that output removes it after a signal).
inline constexpr int kMaxLiveTemporaries = 64;
/// Longest path (bytes, without the terminating NUL) the registry stores.
inline constexpr std::size_t kMaxLiveTemporaryPath = 4095;

/// Registers `path`; returns a slot for unregister_temporary(), or -1 when the registry is
/// full or the path too long.
int register_temporary(const std::string& path) noexcept;
/// Forgets a slot (-1 is ignored).
void unregister_temporary(int slot) noexcept;
/// Unlinks every registered temporary; returns how many unlink() calls succeeded.
/// Async-signal-safe: for SIGINT/SIGTERM handlers (cli/main.cpp).
int remove_live_temporaries() noexcept;
/// Number of registered temporaries (tests).
int live_temporary_count() noexcept;

}  // namespace relief
