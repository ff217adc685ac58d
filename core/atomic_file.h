#pragma once
// Write-to-temporary-then-rename, so readers never see a half-written output, and an error,
// a full disk or a signal never replaces a good file with a bad one.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace relief {

/// Owns a temporary file beside `target`. The constructor creates it (exclusively, mode 0666
/// less the umask) and registers it in core/live_temporaries.h; write() appends to it with
/// checked write(2); commit() fsyncs it, closes it, renames it over the target and fsyncs the
/// directory, checking every step. The destructor removes the temporary if commit() was not
/// reached (an error unwinds).
///
/// Temporary names are ".STEM.tmp-PID-N.EXT" in the target's directory (hidden, unique per
/// process and call, the target's extension kept). When that would exceed the file system's
/// NAME_MAX, STEM is shortened and followed by "~" and a 64-bit hash of the target's name.
/// Before creating its own, the constructor removes the temporaries of the same target left
/// by processes that are no longer alive (kill -9, power loss): their names say whose they are.
class AtomicOutput {
public:
    /// Throws relief::Error (kind Output) naming the target if it cannot be written (see
    /// check_writable_path) or the temporary cannot be created.
    explicit AtomicOutput(const std::string& target);
    ~AtomicOutput();
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    /// The temporary. Writers that open it by name (a library, an external program) may;
    /// commit() then syncs whatever file is at this path.
    const std::string& temp_path() const { return m_temp; }
    const std::string& target_path() const { return m_target; }
    /// The temporary's descriptor (read/write), or -1 once committed.
    int fd() const { return m_fd; }

    /// Appends all `size` bytes at the descriptor's position (EINTR and partial writes are
    /// retried); throws relief::Error (Output) naming the target and the system's reason
    /// (ENOSPC, EFBIG, EIO, ...) otherwise.
    void write(const void* data, std::size_t size);
    void write(std::string_view bytes) { write(bytes.data(), bytes.size()); }

    /// fsync, close, rename over the target, fsync the directory; throws relief::Error
    /// (Output) naming the target and the step that failed.
    void commit();

    /// Throws relief::Error (Output) "TARGET: WHAT: strerror(err)".
    [[noreturn]] void fail(const std::string& what, int err) const;

private:
    std::string m_target;
    std::string m_temp;
    int m_fd = -1;
    int m_slot = -1;  ///< live-temporary registry slot
    bool m_committed = false;
};

/// Checks up front that `target` could be written: not empty, not a directory, its name
/// within NAME_MAX, its directory existing, a directory and writable. Throws relief::Error
/// (kind Output) naming the path otherwise. Lets a command fail before expensive work.
void check_writable_path(const std::string& target);

/// Throws relief::Error (kind Usage) when `output` is the same file as one of `inputs`
/// (same device and inode, so another spelling, a symbolic or a hard link are caught too):
/// writing it would replace an input. An output that does not exist yet matches nothing;
/// inputs that do not exist are skipped (their readers report them). `option` names the
/// output's option in the message ("-o", "--diff").
void check_output_not_input(const std::string& output, const std::vector<std::string>& inputs,
                            const std::string& option = "-o");

/// The temporary-name stem AtomicOutput uses for `target` (".STEM.tmp-"), and whether `name`
/// (a directory entry) is one of its temporaries; if so, `pid` is the writer's process id.
/// Exposed for tests and the stale-temporary sweep.
std::string temporary_prefix(const std::string& target);
bool parse_temporary_name(const std::string& target, const std::string& name, long& pid);

/// Removes the temporaries of `target` whose writer process is no longer alive; returns how
/// many were removed. AtomicOutput's constructor calls it.
int remove_stale_temporaries(const std::string& target);

}  // namespace relief
