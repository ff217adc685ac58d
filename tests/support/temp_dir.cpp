#include "tests/support/temp_dir.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace relief::tests {

TempDir::TempDir(const std::string& tag) {
    const std::string pattern = (std::filesystem::temp_directory_path() / ("relief-" + tag + "-XXXXXX")).string();
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    if (!::mkdtemp(buf.data()))
        throw std::runtime_error("TempDir: mkdtemp(" + pattern + ") failed: " + std::strerror(errno));
    m_path = buf.data();
}

TempDir::~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(m_path, ec);
}

std::string TempDir::quoted(const std::string& name) const {
    // (append, not "'" + s + "'": GCC 12 warns falsely (-Wrestrict) on that form)
    std::string q(1, '\'');
    q.append(*this / name).push_back('\'');
    return q;
}

std::size_t TempDir::file_count() const {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(m_path)) ++n;
    return n;
}

}  // namespace relief::tests
