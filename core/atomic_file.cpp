#include "core/atomic_file.h"

#include "core/error.h"
#include "core/live_temporaries.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace relief {
namespace fs = std::filesystem;

namespace {

fs::path directory_of(const std::string& target) {
    const fs::path p(target);
    return p.has_parent_path() ? p.parent_path() : fs::path(".");
}

long name_max_of(const fs::path& dir) {
    const long n = ::pathconf(dir.c_str(), _PC_NAME_MAX);
    return n > 0 ? n : 255;
}

// Extensions longer than this are not kept in temporary names (no writer needs them: images
// are created by the target's name, see core/image_io.cpp).
constexpr std::size_t kMaxKeptExtension = 16;
// ".tmp-" + up to 10 digits of PID + "-" + up to 10 digits of counter, plus the leading dot.
constexpr std::size_t kTempNameFixed = 1 + 5 + 10 + 1 + 10;

std::string kept_extension(const fs::path& p) {
    const std::string ext = p.extension().string();
    return ext.size() <= kMaxKeptExtension ? ext : std::string();
}

uint64_t fnv1a64(std::string_view s) {
    uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : s) {
        h ^= c;
        h *= 0x100000001b3ull;
    }
    return h;
}

bool all_digits(std::string_view s) {
    if (s.empty() || s.size() > 10) return false;
    for (char c : s)
        if (c < '0' || c > '9') return false;
    return true;
}

bool process_alive(long pid) {
    if (pid <= 0) return true;  // not a process id: never treat as stale
    if (::kill(static_cast<pid_t>(pid), 0) == 0) return true;
    return errno != ESRCH;  // EPERM: alive, someone else's
}

}  // namespace

std::string temporary_prefix(const std::string& target) {
    const fs::path p(target);
    const std::string name = p.filename().string();
    const std::string ext = kept_extension(p);
    const std::string base = name.substr(0, name.size() - ext.size());
    const long name_max = name_max_of(directory_of(target));
    const std::size_t budget = static_cast<std::size_t>(std::max<long>(name_max, 64));
    std::string key = base;
    if (base.size() + kTempNameFixed + ext.size() > budget) {
        // Shortened stem + "~" + hash of the whole name: still unique per target.
        char hash[20];
        std::snprintf(hash, sizeof hash, "~%016llx", static_cast<unsigned long long>(fnv1a64(name)));
        const std::size_t room = budget - kTempNameFixed - ext.size();
        std::size_t cut = room > 17 ? room - 17 : 0;
        cut = std::min(cut, base.size());
        while (cut > 0 && (static_cast<unsigned char>(base[cut]) & 0xC0) == 0x80) --cut;  // whole UTF-8 characters
        key = base.substr(0, cut) + hash;
    }
    return "." + key + ".tmp-";
}

bool parse_temporary_name(const std::string& target, const std::string& name, long& pid) {
    const std::string prefix = temporary_prefix(target);
    const std::string ext = kept_extension(fs::path(target));
    if (name.size() <= prefix.size() + ext.size() || name.compare(0, prefix.size(), prefix) != 0) return false;
    if (name.compare(name.size() - ext.size(), ext.size(), ext) != 0) return false;
    const std::string_view rest(name.data() + prefix.size(), name.size() - prefix.size() - ext.size());
    const std::size_t dash = rest.find('-');
    if (dash == std::string_view::npos || !all_digits(rest.substr(0, dash)) || !all_digits(rest.substr(dash + 1)))
        return false;
    pid = std::stol(std::string(rest.substr(0, dash)));
    return true;
}

int remove_stale_temporaries(const std::string& target) {
    const fs::path dir = directory_of(target);
    std::error_code ec;
    fs::directory_iterator it(dir, ec), end;
    int removed = 0;
    const long self = static_cast<long>(::getpid());
    for (; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.empty() || name[0] != '.') continue;
        long pid = 0;
        if (!parse_temporary_name(target, name, pid) || pid == self || process_alive(pid)) continue;
        std::error_code rm;
        if (fs::remove(it->path(), rm)) ++removed;
    }
    return removed;
}

void check_writable_path(const std::string& target) {
    if (target.empty()) throw Error("output path is empty", ErrorKind::Output);
    const fs::path p(target);
    std::error_code ec;
    if (fs::is_directory(p, ec))
        throw Error(target + ": is a directory, not a file path", ErrorKind::Output);
    const fs::path dir = directory_of(target);
    if (!fs::exists(dir, ec))
        throw Error(target + ": directory '" + dir.string() + "' does not exist", ErrorKind::Output);
    if (!fs::is_directory(dir, ec))
        throw Error(target + ": '" + dir.string() + "' is not a directory", ErrorKind::Output);
    if (::access(dir.c_str(), W_OK) != 0)
        throw Error(target + ": directory '" + dir.string() + "' is not writable", ErrorKind::Output);
    const std::size_t len = p.filename().string().size();
    const long name_max = name_max_of(dir);
    if (static_cast<long>(len) > name_max)
        throw Error(target + ": the file name is " + std::to_string(len) + " bytes, more than the file system allows (" +
                        std::to_string(name_max) + ")",
                    ErrorKind::Output);
}

void check_output_not_input(const std::string& output, const std::vector<std::string>& inputs,
                            const std::string& option) {
    struct stat out {};
    if (output.empty() || ::stat(output.c_str(), &out) != 0) return;  // not there yet: nothing to overwrite
    for (const std::string& in : inputs) {
        struct stat st {};
        if (in.empty() || ::stat(in.c_str(), &st) != 0) continue;
        if (st.st_dev == out.st_dev && st.st_ino == out.st_ino)
            throw Error(option + " " + output + ": is the input " + in +
                            " (the same file); relief does not overwrite its inputs",
                        ErrorKind::Usage);
    }
}

AtomicOutput::AtomicOutput(const std::string& target) : m_target(target) {
    check_writable_path(target);
    remove_stale_temporaries(target);
    static std::atomic<unsigned> counter{0};
    const fs::path dir = directory_of(target);
    const std::string prefix = temporary_prefix(target);
    const std::string ext = kept_extension(fs::path(target));
    for (int attempt = 0;; ++attempt) {
        // (appended piecewise: GCC 12 warns falsely on a chain of operator+ here)
        std::string name = prefix;
        name.append(std::to_string(::getpid()));
        name.push_back('-');
        name.append(std::to_string(counter++));
        name.append(ext);
        m_temp = (dir / name).string();
        // Registered before it exists, so a signal between open() and here cannot leak it.
        std::error_code ec;
        const fs::path abs = fs::absolute(m_temp, ec);
        m_slot = register_temporary(ec ? m_temp : abs.string());
        m_fd = ::open(m_temp.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (m_fd >= 0) break;
        const int err = errno;
        unregister_temporary(m_slot);
        m_slot = -1;
        // EEXIST: a dead process with our PID left this very name; take the next one.
        if (err != EEXIST || attempt >= 100) fail("cannot create the temporary file " + m_temp, err);
    }
}

AtomicOutput::~AtomicOutput() {
    if (m_committed) return;
    if (m_fd >= 0) ::close(m_fd);
    ::unlink(m_temp.c_str());
    unregister_temporary(m_slot);
}

void AtomicOutput::fail(const std::string& what, int err) const {
    throw Error(m_target + ": " + what + ": " + std::strerror(err), ErrorKind::Output);
}

void AtomicOutput::write(const void* data, std::size_t size) {
    if (m_fd < 0) throw Error(m_target + ": write after commit", ErrorKind::Internal);
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = ::write(m_fd, p, size);
        if (n < 0) {
            if (errno == EINTR) continue;
            fail("write failed", errno);
        }
        if (n == 0) fail("write failed", ENOSPC);
        p += n;
        size -= static_cast<std::size_t>(n);
    }
}

void AtomicOutput::commit() {
    if (m_committed) return;
    if (m_fd < 0) throw Error(m_target + ": commit without a temporary file", ErrorKind::Internal);
    // A writer that opened the temporary by name wrote to the same inode unless it replaced
    // the file; sync whatever is at the path now.
    struct stat by_fd {}, by_name {};
    if (::stat(m_temp.c_str(), &by_name) != 0) fail("the temporary file " + m_temp + " vanished", errno);
    if (::fstat(m_fd, &by_fd) != 0) fail("cannot stat the temporary file", errno);
    int sync_fd = m_fd;
    if (by_fd.st_ino != by_name.st_ino || by_fd.st_dev != by_name.st_dev) {
        sync_fd = ::open(m_temp.c_str(), O_RDONLY | O_CLOEXEC);
        if (sync_fd < 0) fail("cannot open the temporary file to sync it", errno);
    }
    // EINVAL: the file system cannot sync (it keeps no data a crash could lose).
    if (::fsync(sync_fd) != 0 && errno != EINVAL) {
        const int err = errno;
        if (sync_fd != m_fd) ::close(sync_fd);
        fail("cannot write the data to disk (fsync)", err);
    }
    if (sync_fd != m_fd && ::close(sync_fd) != 0) fail("close failed", errno);
    const int fd = m_fd;
    m_fd = -1;
    if (::close(fd) != 0) fail("close failed", errno);
    if (::rename(m_temp.c_str(), m_target.c_str()) != 0) fail("cannot rename the temporary file over it", errno);
    m_committed = true;
    unregister_temporary(m_slot);
    m_slot = -1;
    // The rename is durable only once the directory is.
    const std::string dir = directory_of(m_target).string();
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd < 0) fail("written, but cannot open its directory to sync it", errno);
    if (::fsync(dfd) != 0 && errno != EINVAL) {
        const int err = errno;
        ::close(dfd);
        fail("written, but cannot sync its directory", err);
    }
    ::close(dfd);
}

}  // namespace relief
