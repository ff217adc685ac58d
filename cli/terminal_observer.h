#pragma once
// How a single job run from the command line shows itself: info lines on stderr (unless
// --quiet), warnings always, and a progress bar when stderr is a terminal.
#include "cli/commands.h"
#include "jobs/job.h"

#include <string>

namespace relief::cli {

class TerminalObserver : public jobs::JobObserver {
public:
    /// `what` labels the bar ("baking").
    TerminalObserver(const GlobalOptions& g, std::string what);
    ~TerminalObserver() override;  // clears the bar's line however the job ends
    TerminalObserver(const TerminalObserver&) = delete;
    TerminalObserver& operator=(const TerminalObserver&) = delete;

    void progress(double fraction) override;
    void info(const std::string& line) override;
    void warning(const std::string& line) override;
    /// Clears the bar's line (before printing the summary).
    void finish();

private:
    const GlobalOptions& m_global;
    std::string m_what;
    bool m_bar;
    bool m_shown = false;
    int m_percent = -1;
};

}  // namespace relief::cli
