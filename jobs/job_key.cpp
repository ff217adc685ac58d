#include <fmt/format.h>  // before any OpenImageIO header (debian-deps.md, trap D)

#include "jobs/job_key.h"

#include "bake/map_metadata.h"
#include "core/version.h"

#include <OpenImageIO/hash.h>
#include <OpenImageIO/imageio.h>

#include <fcntl.h>
#include <unistd.h>

#include <fstream>
#include <vector>

namespace relief::jobs {

namespace {

// Two independent 64-bit xxhash streams (different seeds) give 128 bits: collisions are not
// a concern for telling whether an output is up to date, and xxhash runs at memory speed
// (SHA-1 would add ~0.7 s to a bake of a 300 MB sculpt).
struct Hash128 {
    uint64_t a = 0x9e3779b97f4a7c15ull, b = 0xc2b2ae3d27d4eb4full;
    void add(const void* data, std::size_t n) {
        a = OIIO::xxhash::XXH64(data, n, a);
        b = OIIO::xxhash::XXH64(data, n, b);
    }
    void add(const std::string& s) {
        const uint64_t n = s.size();
        add(&n, sizeof n);  // length first: "ab"+"c" differs from "a"+"bc"
        add(s.data(), s.size());
    }
    std::string hex() const { return fmt::format("{:016x}{:016x}", a, b); }
};

}  // namespace

std::string file_content_hash(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return "";
    Hash128 h;
    std::vector<char> buf(1 << 20);
    uint64_t total = 0;
    for (;;) {
        const ssize_t n = ::read(fd, buf.data(), buf.size());
        if (n < 0) {
            ::close(fd);
            return "";
        }
        if (n == 0) break;
        h.add(buf.data(), std::size_t(n));
        total += uint64_t(n);
    }
    ::close(fd);
    h.add(&total, sizeof total);
    return h.hex();
}

std::string job_key_of(const std::string& kind, const std::string& canonical_options,
                       const std::vector<std::string>& inputs) {
    Hash128 h;
    h.add(std::string("relief ") + version());
    h.add(kind);
    h.add(canonical_options);
    for (const std::string& p : inputs) {
        h.add(p);
        const std::string c = file_content_hash(p);
        h.add(c.empty() ? std::string("unreadable") : c);
    }
    return h.hex();
}

std::string job_key(const BakeJob& job) {
    return job_key_of("bake", canonical_options(bake_job_options(), job, false), input_paths(job));
}

std::string job_key(const ShadeJob& job) {
    return job_key_of("shade", canonical_options(shade_job_options(), job, false), input_paths(job));
}

std::string recorded_job_key(const std::string& output) {
    if (::access(output.c_str(), R_OK) != 0) return "";
    auto in = OIIO::ImageInput::open(output);
    if (in) {
        const OIIO::ImageSpec& spec = in->spec();
        std::string key = spec.get_string_attribute(kMetaJobKey);
        if (key.empty()) {
            // Formats that drop attributes keep relief's metadata in the ImageDescription.
            const std::string d = spec.get_string_attribute("ImageDescription");
            const std::string tag = std::string(kMetaJobKey) + "=";
            const std::size_t at = d.find(tag);
            if (at != std::string::npos) {
                const std::size_t end = d.find(';', at);
                key = d.substr(at + tag.size(), end == std::string::npos ? std::string::npos : end - at - tag.size());
            }
        }
        in->close();
        if (!key.empty()) return key;
    } else {
        (void)OIIO::geterror();  // clear OIIO's per-thread error
    }
    std::ifstream side(output + ".relief-key");
    std::string key;
    if (side && std::getline(side, key)) return key;
    return "";
}

}  // namespace relief::jobs
