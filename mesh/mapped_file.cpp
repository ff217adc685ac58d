#include <fmt/format.h>

#include "mesh/mapped_file.h"

#include "core/error.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace relief {

MappedFile::MappedFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw Error(fmt::format("{}: cannot open file: {}", path, std::strerror(errno)));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        const int e = errno;
        ::close(fd);
        throw Error(fmt::format("{}: cannot read file size: {}", path, std::strerror(e)));
    }
    if (S_ISREG(st.st_mode) && st.st_size > 0) {
        // MAP_POPULATE maps every page up front: one pass through the page cache instead of
        // a page fault per 4 KiB while parsing.
        void* p = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
        if (p != MAP_FAILED) {
            ::close(fd);
            m_data = static_cast<const char*>(p);
            m_size = static_cast<std::size_t>(st.st_size);
            m_mapped = true;
            return;
        }
    }
    // Not mappable (or empty): read until end of file.
    char buf[1 << 16];
    for (;;) {
        const ssize_t r = ::read(fd, buf, sizeof buf);
        if (r == 0) break;
        if (r < 0) {
            if (errno == EINTR) continue;
            const int e = errno;
            ::close(fd);
            throw Error(fmt::format("{}: read error: {}", path, std::strerror(e)));
        }
        m_copy.append(buf, static_cast<std::size_t>(r));
    }
    ::close(fd);
    m_data = m_copy.data();
    m_size = m_copy.size();
}

MappedFile::~MappedFile() {
    if (m_mapped) ::munmap(const_cast<char*>(m_data), m_size);
}

}  // namespace relief
