#pragma once
// A fresh, uniquely named temporary folder (mkdtemp), removed with everything in it when the
// object goes away, so no two tests (or test processes) share a path.
#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace relief::tests {

class TempFolder {
public:
    explicit TempFolder(const std::string& prefix = "relief-test") {
        std::string t = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
        if (!::mkdtemp(t.data())) throw std::runtime_error("mkdtemp failed for " + t);
        m_path = t;
    }
    ~TempFolder() {
        std::error_code ec;
        std::filesystem::remove_all(m_path, ec);
    }
    TempFolder(const TempFolder&) = delete;
    TempFolder& operator=(const TempFolder&) = delete;
    const std::filesystem::path& path() const { return m_path; }
    std::string operator/(const std::string& name) const { return (m_path / name).string(); }

private:
    std::filesystem::path m_path;
};

}  // namespace relief::tests
