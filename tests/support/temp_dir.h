#pragma once
// A unique scratch directory per test object: created empty under the system temporary
// directory with mkdtemp (so two ctest runs, two suites of one run, or two tests of one
// process never share a name), removed with everything in it when the object goes away.
#include <cstddef>
#include <filesystem>
#include <string>

namespace relief::tests {

class TempDir {
public:
    /// `tag` becomes part of the name (relief-<tag>-XXXXXX), to tell leftovers apart.
    explicit TempDir(const std::string& tag = "test");
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;

    const std::filesystem::path& path() const { return m_path; }
    /// The path of `name` inside the directory, as a string.
    std::string operator/(const std::string& name) const { return (m_path / name).string(); }
    /// `name` inside the directory, single-quoted for a shell command line.
    std::string quoted(const std::string& name) const;
    /// Entries directly inside the directory.
    std::size_t file_count() const;

private:
    std::filesystem::path m_path;
};

}  // namespace relief::tests
