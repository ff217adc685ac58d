#pragma once
// The one error type the library reports bad input with. Library code never prints or exits:
// it throws relief::Error with a message that names the file and, where it has one, the
// line, face or texel; only main() turns it into a message and an exit code.
#include <stdexcept>
#include <string>

namespace relief {

/// Kinds of failure, so the CLI can map them to documented exit codes.
enum class ErrorKind {
    Input,     ///< unreadable, malformed or unsupported input file
    Usage,     ///< invalid option value or combination
    Output,    ///< output could not be written
    Internal,  ///< a third-party library failed unexpectedly
    Cancelled, ///< stopped by a request to cancel (core/cancel.h: SIGINT, SIGTERM)
};

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message, ErrorKind kind = ErrorKind::Input)
        : std::runtime_error(message), m_kind(kind) {}
    ErrorKind kind() const { return m_kind; }

private:
    ErrorKind m_kind;
};

}  // namespace relief
