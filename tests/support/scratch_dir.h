#pragma once
// A unique temporary directory per test (mkdtemp), removed with everything in it.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace relief::tests {

struct ScratchDir {
    std::filesystem::path path;
    explicit ScratchDir(const std::string& tag = "relief-test") {
        std::string t = (std::filesystem::temp_directory_path() / (tag + "-XXXXXX")).string();
        std::vector<char> buf(t.begin(), t.end());
        buf.push_back('\0');
        if (::mkdtemp(buf.data())) path = buf.data();
    }
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    std::string file(const std::string& name) const { return (path / name).string(); }
    /// Names of the entries in the directory (hidden ones too), sorted.
    std::vector<std::string> entries() const {
        std::vector<std::string> names;
        std::error_code ec;
        for (const auto& e : std::filesystem::directory_iterator(path, ec)) names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }
};

}  // namespace relief::tests
