#include "cli/terminal_observer.h"

#include <cstdio>
#include <unistd.h>

namespace relief::cli {

TerminalObserver::TerminalObserver(const GlobalOptions& g, std::string what)
    : m_global(g), m_what(std::move(what)), m_bar(!g.quiet && ::isatty(::fileno(stderr))) {}

TerminalObserver::~TerminalObserver() { finish(); }

void TerminalObserver::progress(double f) {
    if (!m_bar) return;
    const int percent = static_cast<int>(f * 100 + 0.5);
    if (percent == m_percent) return;  // redraw once per percent
    m_percent = percent;
    const int width = 40, filled = static_cast<int>(f * width + 0.5);
    std::string bar(filled, '#');
    bar.append(width - filled, '.');
    std::fprintf(stderr, "\r%s [%s] %3d%%", m_what.c_str(), bar.c_str(), percent);
    std::fflush(stderr);
    m_shown = true;
}

void TerminalObserver::finish() {
    if (m_shown) std::fprintf(stderr, "\r%60s\r", "");
    m_shown = false;
    m_percent = -1;
}

void TerminalObserver::info(const std::string& line) {
    finish();
    log_info(m_global, line);
}

void TerminalObserver::warning(const std::string& line) {
    finish();
    log_warning(line);
}

}  // namespace relief::cli
