#pragma once
// A whole file's bytes, read-only: memory-mapped (the page cache itself, no copy and no
// zeroed buffer, so a 300 MB mesh costs no private memory to read), or read into memory
// where mapping is impossible (pipes, special files).
#include <cstddef>
#include <string>
#include <string_view>

namespace relief {

class MappedFile {
public:
    /// Opens and maps `path`; throws relief::Error (Input) naming the file and the system's
    /// reason when it cannot be opened or read.
    explicit MappedFile(const std::string& path);
    ~MappedFile();
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;

    std::string_view bytes() const { return {m_data, m_size}; }
    std::size_t size() const { return m_size; }

private:
    const char* m_data = nullptr;
    std::size_t m_size = 0;
    bool m_mapped = false;
    std::string m_copy;  // the bytes, when the file could not be mapped
};

}  // namespace relief
