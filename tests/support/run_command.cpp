#include "tests/support/run_command.h"

#include "tests/support/temp_dir.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

namespace relief::tests {

std::pair<int, std::string> run_command(const std::string& command, Capture capture) {
    const std::string cmd = command + (capture == Capture::Stderr ? " 2>&1 >/dev/null" : " 2>&1");
    std::string out;
    std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
    std::array<char, 512> buf;
    while (p && fgets(buf.data(), buf.size(), p.get())) out += buf.data();
    const int status = p ? pclose(p.release()) : -1;
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string relief_exe() { return std::string("'") + RELIEF_BINARY + "'"; }

std::pair<int, std::string> run_relief(const std::string& args, Capture capture) {
    return run_command(relief_exe() + " " + args, capture);
}

CommandResult run_relief_streams(const std::string& args) {
    const TempDir dir("streams");
    CommandResult r;
    // (In a subshell: run_command adds its own redirections after the command.)
    r.status = run_command("( " + relief_exe() + " " + args + " >" + dir.quoted("out") + " 2>" + dir.quoted("err") + " )",
                           Capture::Stderr)
                   .first;
    auto slurp = [&](const std::string& name) {
        std::ifstream f(dir / name, std::ios::binary);
        std::ostringstream s;
        s << f.rdbuf();
        return s.str();
    };
    r.out = slurp("out");
    r.err = slurp("err");
    return r;
}

}  // namespace relief::tests
